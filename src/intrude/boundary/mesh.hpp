// A triangle-mesh boundary surface in its own local frame: read from STL/OBJ (or built from
// vertices and faces), checked (no degenerate triangle), with its topology (closed, consistently
// oriented, manifold) and per-feature pseudo-normals, a uniform-grid index of the triangles, and
// the same query as the analytic shapes: signed distance and outward normal at the closest point.
// Sign: a closed mesh gives the signed distance (negative inside) by the angle-weighted
// pseudo-normal of the closest feature (Baerentzen & Aanaes 2005); an open mesh (a plate) gives the
// unsigned distance with the normal from the surface towards the point.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "intrude/boundary/triangle.hpp"
#include "intrude/core/vec3.hpp"

namespace intrude {

// Defined in shapes.hpp; declared here so that shapes.hpp can hold a TriangleMesh in its variant.
struct SurfacePoint;

struct MeshMassProperties {
  double mass = 0.0;                               // kg
  double volume = 0.0;                             // m^3
  Vec3 center;                                     // centre of mass, m
  std::array<std::array<double, 3>, 3> inertia{};  // inertia tensor about the centre, kg m^2
};

// The index's size, for tests and reports.
struct MeshGridStats {
  std::array<int, 3> cells{};    // cells along x, y, z
  double cell_size = 0.0;        // m
  std::size_t seeded_cells = 0;  // cells within reach + half a diagonal of the surface
  std::size_t inside_cells = 0;  // empty cells inside a closed mesh
  std::size_t tree_nodes = 0;    // nodes of the bounding-volume tree
};

class TriangleMesh {
 public:
  // Reads an STL (binary or ASCII) or OBJ file through assimp; vertices at the same position are
  // welded so that edges match; coordinates are multiplied by `scale`. A closed mesh whose faces
  // all point inwards (negative volume) is turned outwards. Throws std::runtime_error naming the
  // file and the reason (missing, unreadable, not a mesh, no triangles, a degenerate triangle).
  static TriangleMesh read(const std::string& path, double scale = 1.0);
  // The same checks for given vertices and faces (counter-clockwise seen from outside); `name`
  // names the mesh in error messages.
  static TriangleMesh from_triangles(std::vector<Vec3> vertices,
                                     std::vector<std::array<std::uint32_t, 3>> faces,
                                     const std::string& name = "mesh");
  // Binary STL (single precision, as the format stores it).
  void write_stl(const std::string& path) const;

  std::size_t triangle_count() const { return faces_.size(); }
  std::size_t vertex_count() const { return vertices_.size(); }
  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<std::array<std::uint32_t, 3>>& faces() const { return faces_; }
  const Vec3& face_normal(std::size_t k) const { return tri_[k].n; }  // unit, outward
  Vec3 lower() const { return lo_; }                                  // bounding box, m
  Vec3 upper() const { return hi_; }
  // Every edge shared by exactly two faces that traverse it in opposite directions.
  bool closed() const { return closed_; }

  // Builds the grid for queries within `reach` (> 0) of the surface. Until it is called,
  // closest() searches the tree alone (exact everywhere, no cutoff).
  void prepare(double reach);
  bool prepared() const { return reach_ > 0.0; }
  double reach() const { return reach_; }
  MeshGridStats grid_stats() const;

  // Distance and outward normal at the closest point of the surface (one point for the whole
  // mesh): the grid cell's seed triangle bounds a search of the tree. Exact (the same as
  // closest_brute_force, bit for bit) for every point within reach of the surface and every
  // point inside a closed mesh; a point in a cell farther than reach (outside), or off the
  // grid, gets distance +infinity and a zero normal: no contact.
  SurfacePoint closest(const Vec3& x) const;
  // A hint's value before its first query: no triangle to start from.
  static constexpr std::uint32_t kNoHint = 0xffffffffu;
  // closest(x) with a warm start: the search's first bound is the distance of triangle `hint`
  // (the one found for the same grain at its last query: far nearer than the cell's seed, so
  // that the tree search prunes almost everything) instead of the cell's seed's; `hint` is set
  // to the triangle found. The result is closest(x)'s bit for bit, whatever the hint (the search
  // is exact from any start; kNoHint or an index out of range starts from the cell's seed); no
  // contact (+infinity) leaves the hint as it was.
  SurfacePoint closest(const Vec3& x, std::uint32_t& hint) const;
  // The same over every triangle in order, without grid or tree (the tests' reference).
  SurfacePoint closest_brute_force(const Vec3& x) const;

  // Volume, centre of mass and inertia about it for a uniform density (closed meshes only), by
  // the divergence theorem over signed tetrahedra (Mirtich 1996; Eberly, Polyhedral mass
  // properties).
  MeshMassProperties mass_properties(double density) const;

 private:
  static constexpr std::uint32_t kNone = 0xffffffffu;
  struct Tri {
    Vec3 a, b, c;
    Vec3 n;       // unit outward normal
    Vec3 lo, hi;  // bounding box
  };
  struct Node {
    Vec3 lo, hi;              // bounding box of the node's triangles
    std::uint32_t first = 0;  // leaf: first index into order_; inner: the left child
    std::uint32_t count = 0;  // leaf: number of triangles; inner: 0 (children first, first + 1)
  };

  void build_topology();
  void build_tree();
  // The triangle nearest x within sqrt(bound2) (kNone if none), starting from `seed`'s
  // distance; its closest point in `best`. Ties go to the lower triangle index.
  std::uint32_t nearest(const Vec3& x, std::uint32_t seed, double bound2,
                        TrianglePoint& best) const;
  SurfacePoint closest_tree(const Vec3& x, std::uint32_t seed) const;
  // The seed of x's grid cell (kNone if none); false when x gets no contact (off the grid, or
  // in a cell farther than reach from the surface and not inside). Only for a prepared mesh.
  bool cell_seed(const Vec3& x, std::uint32_t& seed) const;
  SurfacePoint surface_point(const Vec3& x, std::uint32_t t, const TrianglePoint& r) const;

  std::string name_;
  std::vector<Vec3> vertices_;
  std::vector<std::array<std::uint32_t, 3>> faces_;
  std::vector<Tri> tri_;
  std::vector<std::array<Vec3, 3>> edge_normal_;  // per face and edge k: sum of the two normals
  std::vector<std::uint8_t> edge_flat_;           // per face: bit k, edge k between coplanar faces
  std::vector<Vec3> vertex_normal_;               // angle-weighted pseudo-normals
  std::vector<std::uint8_t> vertex_flat_;         // every face at the vertex coplanar, no border
  Vec3 lo_, hi_;
  bool closed_ = false;
  double area_ = 0.0;

  // Bounding-volume tree over the triangles (median splits, leaves of at most four).
  std::vector<Node> node_;
  std::vector<std::uint32_t> order_;  // triangle indices in leaf order

  // The grid over the bounding box inflated by reach: per cell the triangle nearest its centre
  // (the search's first bound), or none when no point of the cell is within reach.
  double reach_ = 0.0;
  double cell_ = 0.0;
  Vec3 origin_;
  std::array<int, 3> n_{};
  std::vector<std::uint32_t> seed_;
  std::vector<std::uint8_t> inside_;  // closed mesh: a cell without seed inside the body
};

// Closed, outward test meshes centred on the origin: a box with half extents `half`, each face
// split into divisions x divisions squares of two triangles; a cylinder with its axis along x
// (the analytic Cylinder's convention), `facets` sides inscribed in the circle, flat end caps
// (fans around their centres).
TriangleMesh make_box_mesh(const Vec3& half, int divisions);
TriangleMesh make_cylinder_mesh(double radius, double half_length, int facets);

}  // namespace intrude
