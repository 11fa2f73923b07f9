#include "intrude/boundary/mesh.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>

#include "intrude/boundary/shapes.hpp"

namespace intrude {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Two faces are coplanar (their shared edge or vertex is flat) when their unit normals agree
// to this, in 1 - cos(angle): an angle below about 1.4e-6 rad.
constexpr double kFlat = 1e-12;
// A triangle is degenerate when its area is below this times the square of the mesh's size.
constexpr double kDegenerateArea = 1e-12;
// The grid's bound on its cells.
constexpr double kMaxCells = 524288.0;  // 2^19: 2 MiB of seeds

std::runtime_error mesh_error(const std::string& name, const std::string& why) {
  return std::runtime_error(name + ": " + why);
}

double angle_between(const Vec3& u, const Vec3& v) {
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

}  // namespace

TriangleMesh TriangleMesh::from_triangles(std::vector<Vec3> vertices,
                                          std::vector<std::array<std::uint32_t, 3>> faces,
                                          const std::string& name) {
  if (faces.empty()) throw mesh_error(name, "no triangles");
  TriangleMesh m;
  m.name_ = name;
  m.lo_ = {kInf, kInf, kInf};
  m.hi_ = {-kInf, -kInf, -kInf};
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Vec3& v = vertices[i];
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      throw mesh_error(name,
                       "vertex " + std::to_string(i) + " has a coordinate that is not finite");
  }
  for (std::size_t k = 0; k < faces.size(); ++k) {
    for (const std::uint32_t i : faces[k]) {
      if (i >= vertices.size())
        throw mesh_error(name, "triangle " + std::to_string(k) + " names vertex " +
                                   std::to_string(i) + " of " + std::to_string(vertices.size()));
      const Vec3& v = vertices[i];
      m.lo_ = {std::min(m.lo_.x, v.x), std::min(m.lo_.y, v.y), std::min(m.lo_.z, v.z)};
      m.hi_ = {std::max(m.hi_.x, v.x), std::max(m.hi_.y, v.y), std::max(m.hi_.z, v.z)};
    }
  }
  const double size2 = norm2(m.hi_ - m.lo_);
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const Vec3 &a = vertices[faces[k][0]], &b = vertices[faces[k][1]], &c = vertices[faces[k][2]];
    const double area = 0.5 * norm(cross(b - a, c - a));
    if (!(area > kDegenerateArea * size2))
      throw mesh_error(name, "degenerate triangle " + std::to_string(k) + " (vertices " +
                                 std::to_string(faces[k][0]) + ", " + std::to_string(faces[k][1]) +
                                 ", " + std::to_string(faces[k][2]) + ") with area " +
                                 std::to_string(area) + " m^2");
  }
  m.vertices_ = std::move(vertices);
  m.faces_ = std::move(faces);
  m.build_topology();
  if (m.closed_ && m.mass_properties(1.0).volume < 0.0) {
    // Consistently oriented but inwards: turn every face.
    for (auto& f : m.faces_) std::swap(f[1], f[2]);
    m.build_topology();
  }
  return m;
}

void TriangleMesh::build_topology() {
  const std::size_t nf = faces_.size();
  tri_.resize(nf);
  area_ = 0.0;
  for (std::size_t k = 0; k < nf; ++k) {
    Tri& t = tri_[k];
    t.a = vertices_[faces_[k][0]];
    t.b = vertices_[faces_[k][1]];
    t.c = vertices_[faces_[k][2]];
    const Vec3 n = cross(t.b - t.a, t.c - t.a);
    const double len = norm(n);
    t.lo = {std::min({t.a.x, t.b.x, t.c.x}), std::min({t.a.y, t.b.y, t.c.y}),
            std::min({t.a.z, t.b.z, t.c.z})};
    t.hi = {std::max({t.a.x, t.b.x, t.c.x}), std::max({t.a.y, t.b.y, t.c.y}),
            std::max({t.a.z, t.b.z, t.c.z})};
    t.n = {n.x / len, n.y / len, n.z / len};  // divided: an axis-aligned face gets exactly +-1
    area_ += 0.5 * len;
  }
  // Edges as (lower vertex, higher vertex, face, k), sorted so that a shared edge's faces meet.
  struct HalfEdge {
    std::uint32_t lo, hi, face, k;
  };
  std::vector<HalfEdge> edges;
  edges.reserve(3 * nf);
  for (std::uint32_t f = 0; f < nf; ++f)
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t u = faces_[f][k], v = faces_[f][(k + 1) % 3];
      edges.push_back({std::min(u, v), std::max(u, v), f, k});
    }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& p, const HalfEdge& q) {
    return std::tie(p.lo, p.hi, p.face, p.k) < std::tie(q.lo, q.hi, q.face, q.k);
  });
  edge_normal_.assign(nf, {});
  edge_flat_.assign(nf, 0);
  std::vector<std::uint8_t> border(vertices_.size(), 0);
  closed_ = true;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const HalfEdge& e = edges[i];
    bool manifold = false;
    if (j - i == 2) {
      const HalfEdge& g = edges[i + 1];
      // Opposite directions: the first vertex of the edge in one face is the second in the other.
      manifold = faces_[e.face][e.k] != faces_[g.face][g.k];
      const Vec3 sum = tri_[e.face].n + tri_[g.face].n;
      edge_normal_[e.face][e.k] = sum;
      edge_normal_[g.face][g.k] = sum;
      if (manifold && dot(tri_[e.face].n, tri_[g.face].n) >= 1.0 - kFlat) {
        edge_flat_[e.face] |= static_cast<std::uint8_t>(1u << e.k);
        edge_flat_[g.face] |= static_cast<std::uint8_t>(1u << g.k);
      }
    } else {
      for (std::size_t q = i; q < j; ++q)
        edge_normal_[edges[q].face][edges[q].k] = tri_[edges[q].face].n;
    }
    if (!manifold) {
      closed_ = false;
      border[e.lo] = border[e.hi] = 1;
    }
    i = j;
  }
  // Angle-weighted vertex pseudo-normals; a vertex is flat when all its faces are coplanar.
  vertex_normal_.assign(vertices_.size(), Vec3{});
  std::vector<Vec3> first(vertices_.size(), Vec3{});
  std::vector<std::uint8_t> seen(vertices_.size(), 0);
  vertex_flat_.assign(vertices_.size(), 1);
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = faces_[f][k];
      const Vec3& p = vertices_[v];
      const Vec3& q = vertices_[faces_[f][(k + 1) % 3]];
      const Vec3& r = vertices_[faces_[f][(k + 2) % 3]];
      vertex_normal_[v] += angle_between(q - p, r - p) * tri_[f].n;
      if (!seen[v]) {
        seen[v] = 1;
        first[v] = tri_[f].n;
      } else if (dot(first[v], tri_[f].n) < 1.0 - kFlat) {
        vertex_flat_[v] = 0;
      }
    }
  for (std::size_t v = 0; v < vertices_.size(); ++v)
    if (border[v]) vertex_flat_[v] = 0;
  build_tree();
  // A grid built for other faces is stale.
  reach_ = 0.0;
  seed_.clear();
  inside_.clear();
}

SurfacePoint TriangleMesh::surface_point(const Vec3& x, std::uint32_t t,
                                         const TrianglePoint& r) const {
  const Tri& tri = tri_[t];
  const TriangleFeature f = r.feature;
  bool flat = f == TriangleFeature::face;
  if (is_edge(f)) flat = (edge_flat_[t] >> feature_index(f)) & 1u;
  if (is_vertex(f)) flat = vertex_flat_[faces_[t][feature_index(f)]] != 0;
  if (flat) {
    // A face, or an edge or vertex amid coplanar faces: the plane's distance and normal.
    const double s = dot(x - tri.a, tri.n);
    if (closed_ || s >= 0.0) return {s, tri.n};
    return {-s, -tri.n};
  }
  const Vec3 pn =
      is_edge(f) ? edge_normal_[t][feature_index(f)] : vertex_normal_[faces_[t][feature_index(f)]];
  const Vec3 d = x - r.point;
  const double len = norm(d);
  if (len == 0.0) return {0.0, (1.0 / norm(pn)) * pn};
  const Vec3 u = (1.0 / len) * d;
  if (!closed_ || dot(d, pn) >= 0.0) return {len, u};
  return {-len, -u};  // inside: the outward normal points from x to the surface
}

SurfacePoint TriangleMesh::closest_brute_force(const Vec3& x) const {
  TrianglePoint best{{}, kInf, TriangleFeature::face};
  std::uint32_t bt = 0;
  for (std::uint32_t t = 0; t < tri_.size(); ++t) {
    const TrianglePoint r = closest_on_triangle(x, tri_[t].a, tri_[t].b, tri_[t].c);
    if (r.distance2 < best.distance2) {
      best = r;
      bt = t;
    }
  }
  return surface_point(x, bt, best);
}

namespace {
// Squared distance from x to the box [lo, hi] (0 inside).
inline double box_distance2(const Vec3& x, const Vec3& lo, const Vec3& hi) {
  const double bx = std::max({lo.x - x.x, 0.0, x.x - hi.x});
  const double by = std::max({lo.y - x.y, 0.0, x.y - hi.y});
  const double bz = std::max({lo.z - x.z, 0.0, x.z - hi.z});
  return bx * bx + by * by + bz * bz;
}
// A box farther than this from x (squared) holds no triangle at least as close as best2: the
// margin covers the rounding of both distances, so that ties are never pruned.
inline double prune_above(double best2) { return best2 * (1.0 + 1e-12) + 1e-300; }
}  // namespace

void TriangleMesh::build_tree() {
  // Median split of the triangles' centroids along the box's longest axis, leaves of at most
  // four triangles: a balanced tree (depth about log2(n / 4)).
  order_.resize(tri_.size());
  for (std::uint32_t t = 0; t < tri_.size(); ++t) order_[t] = t;
  node_.clear();
  node_.reserve(tri_.size() + 1);  // leaves hold two to four triangles: under one node each
  struct Task {
    std::uint32_t node, first, count;
  };
  std::vector<Task> tasks;
  node_.push_back({});
  tasks.push_back({0, 0, static_cast<std::uint32_t>(tri_.size())});
  auto centroid = [&](std::uint32_t t, int a) {
    return tri_[t].a[a] + tri_[t].b[a] + tri_[t].c[a];
  };
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
    for (std::uint32_t q = task.first; q < task.first + task.count; ++q) {
      const Tri& t = tri_[order_[q]];
      lo = {std::min(lo.x, t.lo.x), std::min(lo.y, t.lo.y), std::min(lo.z, t.lo.z)};
      hi = {std::max(hi.x, t.hi.x), std::max(hi.y, t.hi.y), std::max(hi.z, t.hi.z)};
    }
    Node& nd = node_[task.node];
    nd.lo = lo;
    nd.hi = hi;
    if (task.count <= 4) {
      nd.first = task.first;
      nd.count = task.count;
      continue;
    }
    const Vec3 ext = hi - lo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    const std::uint32_t half = task.count / 2;
    auto begin = order_.begin() + task.first;
    std::nth_element(begin, begin + half, begin + task.count,
                     [&](std::uint32_t p, std::uint32_t q) {
                       const double cp = centroid(p, axis), cq = centroid(q, axis);
                       return cp < cq || (cp == cq && p < q);
                     });
    const std::uint32_t left = static_cast<std::uint32_t>(node_.size());
    node_[task.node].first = left;  // children at left and left + 1
    node_[task.node].count = 0;
    node_.push_back({});
    node_.push_back({});
    tasks.push_back({left, task.first, half});
    tasks.push_back({left + 1, task.first + half, task.count - half});
  }
}

std::uint32_t TriangleMesh::nearest(const Vec3& x, std::uint32_t seed, double bound2,
                                    TrianglePoint& best) const {
  best = {{}, kInf, TriangleFeature::face};
  std::uint32_t bt = kNone;
  double limit = bound2;
  if (seed != kNone) {
    best = closest_on_triangle(x, tri_[seed].a, tri_[seed].b, tri_[seed].c);
    bt = seed;
    limit = std::min(limit, prune_above(best.distance2));
  }
  // Depth first, nearer child first; a node is skipped when its box is farther than the best.
  struct Item {
    std::uint32_t node;
    double d2;
  };
  Item stack[128];
  int top = 0;
  const double d0 = box_distance2(x, node_[0].lo, node_[0].hi);
  if (d0 <= limit) stack[top++] = {0, d0};
  while (top > 0) {
    const Item it = stack[--top];
    if (it.d2 > limit) continue;
    const Node& nd = node_[it.node];
    if (nd.count > 0) {
      for (std::uint32_t q = nd.first; q < nd.first + nd.count; ++q) {
        const std::uint32_t k = order_[q];
        const Tri& t = tri_[k];
        if (box_distance2(x, t.lo, t.hi) > limit) continue;
        const TrianglePoint r = closest_on_triangle(x, t.a, t.b, t.c);
        // Ties to the lower triangle index: the same choice as trying the triangles in order.
        if (r.distance2 < best.distance2 || (r.distance2 == best.distance2 && k < bt)) {
          if (r.distance2 > bound2) continue;
          best = r;
          bt = k;
          limit = std::min(limit, prune_above(best.distance2));
        }
      }
      continue;
    }
    const std::uint32_t l = nd.first, r = nd.first + 1;
    const double dl = box_distance2(x, node_[l].lo, node_[l].hi);
    const double dr = box_distance2(x, node_[r].lo, node_[r].hi);
    // Push the farther first so that the nearer is searched first.
    if (dl <= dr) {
      if (dr <= limit) stack[top++] = {r, dr};
      if (dl <= limit) stack[top++] = {l, dl};
    } else {
      if (dl <= limit) stack[top++] = {l, dl};
      if (dr <= limit) stack[top++] = {r, dr};
    }
  }
  return bt;
}

SurfacePoint TriangleMesh::closest_tree(const Vec3& x, std::uint32_t seed) const {
  TrianglePoint best;
  const std::uint32_t t = nearest(x, seed, kInf, best);
  return surface_point(x, t, best);
}

bool TriangleMesh::cell_seed(const Vec3& x, std::uint32_t& seed) const {
  const double inv = 1.0 / cell_;
  const double fx = (x.x - origin_.x) * inv, fy = (x.y - origin_.y) * inv,
               fz = (x.z - origin_.z) * inv;
  if (!(fx >= 0.0 && fy >= 0.0 && fz >= 0.0 && fx < n_[0] && fy < n_[1] && fz < n_[2]))
    return false;
  const std::size_t cell =
      (static_cast<std::size_t>(fz) * n_[1] + static_cast<std::size_t>(fy)) * n_[0] +
      static_cast<std::size_t>(fx);
  seed = seed_[cell];
  return seed != kNone || (!inside_.empty() && inside_[cell]);
}

SurfacePoint TriangleMesh::closest(const Vec3& x) const {
  if (!prepared()) return closest_tree(x, kNone);
  std::uint32_t seed = kNone;
  if (!cell_seed(x, seed)) return {kInf, Vec3{}};
  return closest_tree(x, seed);
}

SurfacePoint TriangleMesh::closest(const Vec3& x, std::uint32_t& hint) const {
  std::uint32_t seed = kNone;
  if (prepared() && !cell_seed(x, seed)) return {kInf, Vec3{}};
  if (hint < tri_.size()) seed = hint;
  TrianglePoint best;
  hint = nearest(x, seed, kInf, best);
  return surface_point(x, hint, best);
}

void TriangleMesh::prepare(double reach) {
  if (!(reach > 0.0) || !std::isfinite(reach))
    throw mesh_error(name_, "the index needs a reach > 0, not " + std::to_string(reach));
  reach_ = reach;
  origin_ = lo_ - Vec3{reach, reach, reach};
  const Vec3 ext = hi_ - lo_ + Vec3{2 * reach, 2 * reach, 2 * reach};
  // Cells about a triangle's size, coarser when the grid would have too many cells.
  double cell = std::max(std::sqrt(2.0 * area_ / static_cast<double>(tri_.size())),
                         std::cbrt(ext.x * ext.y * ext.z / kMaxCells));
  for (;; cell *= 1.01) {
    for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>(std::ceil(ext[a] / cell)));
    if (static_cast<double>(n_[0]) * n_[1] * n_[2] <= kMaxCells) break;
  }
  cell_ = cell;
  const std::size_t cells = static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
  const double hd = 0.5 * std::sqrt(3.0) * cell;  // half the cell's diagonal
  // Each cell's seed: the triangle nearest its centre when that is within reach + hd (then
  // some point of the cell may be within reach), else none: every point of the cell is farther
  // than reach from the surface.
  seed_.assign(cells, kNone);
  const double bound2 = (reach + hd) * (reach + hd);
  for (int k = 0; k < n_[2]; ++k)
    for (int j = 0; j < n_[1]; ++j)
      for (int i = 0; i < n_[0]; ++i) {
        const Vec3 c = origin_ + Vec3{(i + 0.5) * cell, (j + 0.5) * cell, (k + 0.5) * cell};
        TrianglePoint best;
        seed_[(static_cast<std::size_t>(k) * n_[1] + j) * n_[0] + i] =
            nearest(c, kNone, bound2, best);
      }
  // A closed mesh: the empty cells not joined to the grid's border through empty cells are
  // inside the body (the cells with a seed, within reach + hd of the surface, wall them in).
  inside_.clear();
  if (closed_) {
    inside_.assign(cells, 1);
    std::vector<std::size_t> stack;
    auto visit = [&](int i, int j, int k) {
      const std::size_t c = (static_cast<std::size_t>(k) * n_[1] + j) * n_[0] + i;
      if (inside_[c] && seed_[c] == kNone) {
        inside_[c] = 0;
        stack.push_back(c);
      }
    };
    for (int k = 0; k < n_[2]; ++k)
      for (int j = 0; j < n_[1]; ++j)
        for (int i = 0; i < n_[0]; ++i)
          if (i == 0 || j == 0 || k == 0 || i == n_[0] - 1 || j == n_[1] - 1 || k == n_[2] - 1)
            visit(i, j, k);
    while (!stack.empty()) {
      const std::size_t c = stack.back();
      stack.pop_back();
      const int i = static_cast<int>(c % n_[0]);
      const int j = static_cast<int>((c / n_[0]) % n_[1]);
      const int k = static_cast<int>(c / (static_cast<std::size_t>(n_[0]) * n_[1]));
      if (i > 0) visit(i - 1, j, k);
      if (i + 1 < n_[0]) visit(i + 1, j, k);
      if (j > 0) visit(i, j - 1, k);
      if (j + 1 < n_[1]) visit(i, j + 1, k);
      if (k > 0) visit(i, j, k - 1);
      if (k + 1 < n_[2]) visit(i, j, k + 1);
    }
    for (std::size_t c = 0; c < cells; ++c)
      if (seed_[c] != kNone) inside_[c] = 0;
  }
}

MeshGridStats TriangleMesh::grid_stats() const {
  MeshGridStats s;
  s.tree_nodes = node_.size();
  if (!prepared()) return s;
  s.cells = n_;
  s.cell_size = cell_;
  for (const std::uint32_t seed : seed_) s.seeded_cells += seed != kNone;
  for (const std::uint8_t in : inside_) s.inside_cells += in;
  return s;
}

MeshMassProperties TriangleMesh::mass_properties(double density) const {
  if (!closed_)
    throw mesh_error(name_,
                     "the mesh is not closed (an edge not shared by exactly two faces of "
                     "opposite orientation), so it encloses no volume");
  // Signed tetrahedra (r0, a, b, c) about the bounding box's centre r0 (less cancellation):
  // volume det/6, first moment det/24 (a + b + c), second moment
  // det/120 (a a^T + b b^T + c c^T + s s^T) with s = a + b + c.
  const Vec3 r0 = 0.5 * (lo_ + hi_);
  double vol = 0.0;
  Vec3 first;
  double s2[3][3] = {};
  for (const Tri& t : tri_) {
    const Vec3 a = t.a - r0, b = t.b - r0, c = t.c - r0;
    const double det = dot(a, cross(b, c));
    vol += det / 6.0;
    const Vec3 s = a + b + c;
    first += (det / 24.0) * s;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        s2[i][j] += det / 120.0 * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j]);
  }
  MeshMassProperties mp;
  mp.volume = vol;
  mp.mass = density * vol;
  const Vec3 com = (1.0 / vol) * first;
  mp.center = r0 + com;
  double cm[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cm[i][j] = s2[i][j] - vol * com[i] * com[j];
  const double tr = cm[0][0] + cm[1][1] + cm[2][2];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) mp.inertia[i][j] = density * ((i == j ? tr : 0.0) - cm[i][j]);
  return mp;
}

void TriangleMesh::write_stl(const std::string& path) const {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot be opened for writing");
  char header[80] = {};
  std::strncpy(header, "intrude binary STL", sizeof header - 1);
  out.write(header, sizeof header);
  const std::uint32_t n = static_cast<std::uint32_t>(tri_.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const Tri& t : tri_) {
    const float rec[12] = {
        static_cast<float>(t.n.x), static_cast<float>(t.n.y), static_cast<float>(t.n.z),
        static_cast<float>(t.a.x), static_cast<float>(t.a.y), static_cast<float>(t.a.z),
        static_cast<float>(t.b.x), static_cast<float>(t.b.y), static_cast<float>(t.b.z),
        static_cast<float>(t.c.x), static_cast<float>(t.c.y), static_cast<float>(t.c.z)};
    out.write(reinterpret_cast<const char*>(rec), sizeof rec);
    const std::uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), 2);
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

TriangleMesh TriangleMesh::read(const std::string& path, double scale) {
  const std::string name = "mesh file '" + path + "'";
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw mesh_error(name, "not found");
  if (fs::is_directory(path, ec)) throw mesh_error(name, "is a directory, not a file");
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw mesh_error(name, "scale must be a finite number > 0, not " + std::to_string(scale));
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw mesh_error(name, "cannot be opened for reading");
  }
  if (fs::file_size(path, ec) == 0) throw mesh_error(name, "is empty");
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_JoinIdenticalVertices | aiProcess_Triangulate);
  if (scene == nullptr)
    throw mesh_error(
        name, std::string("not a mesh assimp can read (STL or OBJ): ") + importer.GetErrorString());
  if (scene->mNumMeshes == 0) throw mesh_error(name, "holds no mesh");
  // Weld vertices at the same position across the file's meshes (assimp keeps vertices apart
  // that differ in normal, which STL gives per face).
  std::map<std::array<double, 3>, std::uint32_t> index;
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    std::vector<std::uint32_t> welded(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      const std::array<double, 3> key{scale * p.x, scale * p.y, scale * p.z};
      const auto [it, added] = index.emplace(key, static_cast<std::uint32_t>(vertices.size()));
      if (added) vertices.push_back({key[0], key[1], key[2]});
      welded[v] = it->second;
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines bound nothing
      faces.push_back(
          {welded[face.mIndices[0]], welded[face.mIndices[1]], welded[face.mIndices[2]]});
    }
  }
  if (faces.empty()) throw mesh_error(name, "no triangles");
  return from_triangles(std::move(vertices), std::move(faces), name);
}

TriangleMesh make_box_mesh(const Vec3& half, int divisions) {
  const int n = std::max(1, divisions);
  // Lattice points (i, j, k) in [0, n]^3 on the box's surface, one vertex each.
  std::map<std::array<int, 3>, std::uint32_t> index;
  std::vector<Vec3> vertices;
  auto vertex = [&](std::array<int, 3> ijk) {
    const auto [it, added] = index.emplace(ijk, static_cast<std::uint32_t>(vertices.size()));
    if (added) {
      Vec3 p;
      double* q[3] = {&p.x, &p.y, &p.z};
      for (int a = 0; a < 3; ++a)
        *q[a] = half[a] * (static_cast<double>(2 * ijk[a] - n) / static_cast<double>(n));
      vertices.push_back(p);
    }
    return it->second;
  };
  std::vector<std::array<std::uint32_t, 3>> faces;
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;  // e_u x e_v = e_a
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto at = [&](int di, int dj) {
            std::array<int, 3> ijk{};
            ijk[a] = side * n;
            ijk[u] = i + di;
            ijk[v] = j + dj;
            return vertex(ijk);
          };
          const std::uint32_t p00 = at(0, 0), p10 = at(1, 0), p11 = at(1, 1), p01 = at(0, 1);
          if (side == 1) {
            faces.push_back({p00, p10, p11});
            faces.push_back({p00, p11, p01});
          } else {
            faces.push_back({p00, p11, p10});
            faces.push_back({p00, p01, p11});
          }
        }
  }
  return TriangleMesh::from_triangles(std::move(vertices), std::move(faces), "box mesh");
}

TriangleMesh make_cylinder_mesh(double radius, double half_length, int facets) {
  const int n = std::max(3, facets);
  std::vector<Vec3> vertices;
  const double two_pi = 2.0 * std::acos(-1.0);
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < n; ++k) {
      const double phi = two_pi * k / n;
      vertices.push_back(
          {side ? half_length : -half_length, radius * std::cos(phi), radius * std::sin(phi)});
    }
  const std::uint32_t cm = static_cast<std::uint32_t>(vertices.size());
  vertices.push_back({-half_length, 0.0, 0.0});
  vertices.push_back({half_length, 0.0, 0.0});
  std::vector<std::array<std::uint32_t, 3>> faces;
  for (int k = 0; k < n; ++k) {
    const std::uint32_t a = k, b = (k + 1) % n, c = n + (k + 1) % n, d = n + k;
    faces.push_back({a, b, c});  // mantle: (B - A) x (C - A) points outwards
    faces.push_back({a, c, d});
    faces.push_back({cm, b, a});      // -x cap
    faces.push_back({cm + 1, d, c});  // +x cap
  }
  return TriangleMesh::from_triangles(std::move(vertices), std::move(faces), "cylinder mesh");
}

}  // namespace intrude
