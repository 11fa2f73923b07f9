// Triangle meshes: the closest point of a triangle by its seven regions against dense sampling,
// topology (closed or not), the index against trying every triangle, mass properties against
// closed forms, and reading STL (binary, ASCII) and OBJ files with their errors.
#include "intrude/boundary/mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "intrude/boundary/shapes.hpp"

namespace intrude {
namespace {

using F = TriangleFeature;

// The closest point by dense sampling of the triangle (barycentric lattice of spacing 1/m).
double sampled_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, int m) {
  double best = INFINITY;
  for (int i = 0; i <= m; ++i)
    for (int j = 0; i + j <= m; ++j) {
      const double u = double(i) / m, v = double(j) / m;
      best = std::min(best, norm2(p - (a + u * (b - a) + v * (c - a))));
    }
  return std::sqrt(best);
}

TEST(Triangle, SevenRegionsAgainstDenseSampling) {
  const Vec3 a{0.1, -0.2, 0.05}, b{1.3, 0.1, -0.1}, c{0.4, 0.9, 0.3};
  const Vec3 n = (1.0 / norm(cross(b - a, c - a))) * cross(b - a, c - a);
  const Vec3 g = (1.0 / 3.0) * (a + b + c);
  const Vec3 v[3] = {a, b, c};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.05, 0.6);
  const int m = 400;  // sampling spacing ~ 1.3/400: a distance error < 4e-3
  auto check = [&](const Vec3& p, F expect) {
    const TrianglePoint r = closest_on_triangle(p, a, b, c);
    EXPECT_EQ(static_cast<int>(r.feature), static_cast<int>(expect));
    const double sampled = sampled_distance(p, a, b, c, m);
    EXPECT_LE(std::sqrt(r.distance2), sampled + 1e-12);  // never farther than a sample
    EXPECT_NEAR(std::sqrt(r.distance2), sampled, 4e-3);
    EXPECT_NEAR(norm2(p - r.point), r.distance2, 1e-12);
  };
  for (int rep = 0; rep < 20; ++rep) {
    const double h = u(rng);  // height above (or below) the plane
    // Face: an interior point lifted along the normal.
    double s = w(rng), t = w(rng) * (1 - s);
    check(a + s * (b - a) + t * (c - a) + h * n, F::face);
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = v[k], q = v[(k + 1) % 3];
      // Edge k: beyond the edge's midpoint region, outwards in the plane.
      const Vec3 e = (1.0 / norm(q - p)) * (q - p);
      const Vec3 out = cross(e, n);  // in-plane, away from the triangle (counter-clockwise)
      const double along = 0.2 + 0.6 * (0.5 + 0.5 * u(rng));
      check(p + along * (q - p) + w(rng) * out + h * n, static_cast<F>(1 + k));
      // Vertex k: away from the centroid, past both edges.
      check(p + w(rng) * (1.0 / norm(p - g)) * (p - g) + h * n, static_cast<F>(4 + k));
    }
  }
  // Random points anywhere: the distance never exceeds a sample's, and is within the spacing.
  for (int rep = 0; rep < 200; ++rep) {
    const Vec3 p = g + 2.0 * Vec3{u(rng), u(rng), u(rng)};
    const TrianglePoint r = closest_on_triangle(p, a, b, c);
    const double sampled = sampled_distance(p, a, b, c, m);
    EXPECT_LE(std::sqrt(r.distance2), sampled + 1e-12);
    EXPECT_NEAR(std::sqrt(r.distance2), sampled, 4e-3);
  }
}

TEST(Triangle, SliverIsExact) {
  // Height 1e-9 on a base of 1: the closest point still lies on the triangle.
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0.5, 1e-9, 0};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int rep = 0; rep < 1000; ++rep) {
    const Vec3 p{0.5 + u(rng), 1e-3 * u(rng), u(rng)};
    const TrianglePoint r = closest_on_triangle(p, a, b, c);
    // Distance to the base segment a-b is a bound within 1e-9 of the exact one.
    const double t = std::clamp(p.x, 0.0, 1.0);
    const double base = norm(p - Vec3{t, 0, 0});
    EXPECT_LE(std::sqrt(r.distance2), base + 1e-15);
    EXPECT_GE(std::sqrt(r.distance2), base - 1.1e-9);
    EXPECT_NEAR(norm2(p - r.point), r.distance2, 1e-15);
  }
}

TEST(Mesh, BoxAndCylinderAreClosedAndOneFaceLessIsNot) {
  for (int div : {1, 2, 5}) EXPECT_TRUE(make_box_mesh({1, 2, 3}, div).closed());
  const TriangleMesh cyl = make_cylinder_mesh(0.5, 2.0, 16);
  EXPECT_TRUE(cyl.closed());
  EXPECT_EQ(cyl.triangle_count(), 64u);
  const TriangleMesh box = make_box_mesh({1, 1, 1}, 3);
  EXPECT_EQ(box.triangle_count(), 6u * 2 * 9);
  auto faces = box.faces();
  faces.pop_back();
  EXPECT_FALSE(TriangleMesh::from_triangles(box.vertices(), faces).closed());
  // One face turned: every edge still has two faces, but not of opposite orientation.
  faces = box.faces();
  std::swap(faces[0][1], faces[0][2]);
  EXPECT_FALSE(TriangleMesh::from_triangles(box.vertices(), faces).closed());
}

TEST(Mesh, InwardMeshIsTurnedOutwards) {
  const TriangleMesh box = make_box_mesh({1, 1, 1}, 2);
  auto faces = box.faces();
  for (auto& f : faces) std::swap(f[1], f[2]);
  const TriangleMesh turned = TriangleMesh::from_triangles(box.vertices(), faces);
  EXPECT_NEAR(turned.mass_properties(1.0).volume, 8.0, 1e-12);
  const SurfacePoint s = turned.closest({0.2, 0.1, 1.5});
  EXPECT_NEAR(s.distance, 0.5, 1e-15);
  EXPECT_EQ(s.normal, (Vec3{0, 0, 1}));
}

TEST(Mesh, DegenerateTriangleAndBadIndexAreErrors) {
  const std::vector<Vec3> v{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}};
  try {
    TriangleMesh::from_triangles(v, {{0, 1, 2}, {0, 1, 3}}, "plate");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("plate: degenerate triangle 1"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("area 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(TriangleMesh::from_triangles(v, {{0, 1, 7}}), std::runtime_error);
  EXPECT_THROW(TriangleMesh::from_triangles(v, {}), std::runtime_error);
  EXPECT_THROW(TriangleMesh::from_triangles(v, {{0, 1, 2}}).mass_properties(1.0),
               std::runtime_error);
}

// The index gives exactly what trying every triangle gives, within reach and inside.
TEST(Mesh, IndexAgreesWithEveryTriangle) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const TriangleMesh& mesh0 :
       {make_box_mesh({0.025, 0.0025, 0.004}, 9), make_cylinder_mesh(0.02, 0.01, 40),
        TriangleMesh::from_triangles({{0, 0, 0}, {0.01, 0, 0}, {0.01, 0.01, 0.002}, {0, 0.01, 0}},
                                     {{0, 1, 2}, {0, 2, 3}})}) {
    TriangleMesh mesh = mesh0;
    const double reach = 0.003;
    mesh.prepare(reach);
    const MeshGridStats st = mesh.grid_stats();
    EXPECT_GT(st.seeded_cells, 0u);
    EXPECT_GT(st.tree_nodes, 0u);
    const Vec3 lo = mesh.lower(), hi = mesh.upper();
    int within = 0;
    for (int rep = 0; rep < 20000; ++rep) {
      const Vec3 f{0.5 + 0.6 * u(rng), 0.5 + 0.6 * u(rng), 0.5 + 0.6 * u(rng)};
      const Vec3 x = lo + Vec3{f.x * (hi.x - lo.x + 2 * reach) - reach,
                               f.y * (hi.y - lo.y + 2 * reach) - reach,
                               f.z * (hi.z - lo.z + 2 * reach) - reach};
      const SurfacePoint exact = mesh.closest_brute_force(x);
      const SurfacePoint got = mesh.closest(x);
      if (exact.distance <= reach) {
        ++within;
        EXPECT_EQ(got.distance, exact.distance);
        EXPECT_EQ(got.normal, exact.normal);
      } else {
        EXPECT_GT(got.distance, reach);
      }
    }
    EXPECT_GT(within, 2000);
  }
}

// The warm start is a cache: from any hint (none, out of range, a far triangle, the last
// query's) the query gives closest(x) bit for bit, and leaves the triangle found as the hint.
TEST(Mesh, WarmStartGivesTheSameResultFromAnyHint) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  TriangleMesh mesh = make_box_mesh({0.025, 0.0025, 0.004}, 9);
  const double reach = 0.003;
  mesh.prepare(reach);
  const Vec3 lo = mesh.lower(), hi = mesh.upper();
  std::uint32_t walking = TriangleMesh::kNoHint;  // follows the points like a grain's hint
  int hits = 0;
  for (int rep = 0; rep < 20000; ++rep) {
    const Vec3 f{0.5 + 0.6 * u(rng), 0.5 + 0.6 * u(rng), 0.5 + 0.6 * u(rng)};
    const Vec3 x =
        lo + Vec3{f.x * (hi.x - lo.x + 2 * reach) - reach, f.y * (hi.y - lo.y + 2 * reach) - reach,
                  f.z * (hi.z - lo.z + 2 * reach) - reach};
    const SurfacePoint want = mesh.closest(x);
    const std::uint32_t far = static_cast<std::uint32_t>(rep % mesh.triangle_count());
    for (std::uint32_t h :
         {TriangleMesh::kNoHint, static_cast<std::uint32_t>(mesh.triangle_count()), far, walking}) {
      std::uint32_t hint = h;
      const SurfacePoint got = mesh.closest(x, hint);
      EXPECT_EQ(got.distance, want.distance);
      EXPECT_EQ(got.normal, want.normal);
      if (std::isfinite(want.distance)) {
        EXPECT_LT(hint, mesh.triangle_count());
      } else {
        EXPECT_EQ(hint, h);
      }
      if (h == walking) walking = hint;
    }
    hits += std::isfinite(want.distance);
  }
  EXPECT_GT(hits, 2000);
}

TEST(Mesh, DeepInsideAClosedMeshIsExact) {
  TriangleMesh cyl = make_cylinder_mesh(0.05, 0.05, 32);  // far wider than the reach
  cyl.prepare(0.002);
  const Vec3 x{0.001, 0.003, -0.002};
  const SurfacePoint s = cyl.closest(x);
  const SurfacePoint b = cyl.closest_brute_force(x);
  EXPECT_LT(s.distance, -0.04);
  EXPECT_EQ(s.distance, b.distance);
  EXPECT_EQ(s.normal, b.normal);
  // Far outside, or off the grid: no contact.
  EXPECT_GT(cyl.closest({0.0, 0.0, 0.0535}).distance, 0.002);
  // Farther than reach + the cell's diagonal: no triangle listed, or off the grid.
  const double far = 0.05 + 0.002 + 1.01 * std::sqrt(3.0) * cyl.grid_stats().cell_size;
  EXPECT_EQ(cyl.closest({0.0, 0.0, far}).distance, INFINITY);
  EXPECT_EQ(cyl.closest({1.0, 0.0, 0.0}).distance, INFINITY);
}

void expect_inertia(const MeshMassProperties& mp, const double (&want)[3][3], double tol) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(mp.inertia[i][j], want[i][j], tol) << i << j;
}

TEST(Mesh, MassPropertiesOfABoxTranslatedBoxPrismAndTetrahedron) {
  const double rho = 2500.0;
  const Vec3 h{0.025, 0.0025, 0.004};
  const TriangleMesh box = make_box_mesh(h, 3);
  const MeshMassProperties mp = box.mass_properties(rho);
  const double a = 2 * h.x, b = 2 * h.y, c = 2 * h.z, m = rho * a * b * c;
  EXPECT_NEAR(mp.volume, a * b * c, 1e-18);
  EXPECT_NEAR(mp.mass, m, 1e-14);
  const double box_i[3][3] = {{m * (b * b + c * c) / 12, 0, 0},
                              {0, m * (a * a + c * c) / 12, 0},
                              {0, 0, m * (a * a + b * b) / 12}};
  expect_inertia(mp, box_i, 1e-12 * box_i[1][1]);
  // Moved by (1, -2, 0.5): the centre moves with it, the inertia about it does not change.
  std::vector<Vec3> moved = box.vertices();
  for (Vec3& v : moved) v += Vec3{1, -2, 0.5};
  const MeshMassProperties mq =
      TriangleMesh::from_triangles(moved, box.faces()).mass_properties(rho);
  EXPECT_NEAR(mq.center.x, 1.0, 1e-12);
  EXPECT_NEAR(mq.center.y, -2.0, 1e-12);
  EXPECT_NEAR(mq.center.z, 0.5, 1e-12);
  expect_inertia(mq, box_i, 1e-9 * box_i[1][1]);
  // A regular N-gon prism (the cylinder mesh): polar moment J = N R^4 sin(t) (2 + cos t) / 12.
  const int N = 24;
  const double R = 0.01, L = 0.06, t = 2 * std::acos(-1.0) / N;
  const MeshMassProperties mc = make_cylinder_mesh(R, L / 2, N).mass_properties(rho);
  const double area = 0.5 * N * R * R * std::sin(t),
               J = N * std::pow(R, 4) * std::sin(t) * (2 + std::cos(t)) / 12;
  const double mcyl = rho * area * L;
  EXPECT_NEAR(mc.mass, mcyl, 1e-12 * mcyl);
  const double cyl_i[3][3] = {{rho * L * J, 0, 0},
                              {0, rho * L * J / 2 + mcyl * L * L / 12, 0},
                              {0, 0, rho * L * J / 2 + mcyl * L * L / 12}};
  expect_inertia(mc, cyl_i, 1e-12 * cyl_i[1][1]);
  EXPECT_NEAR(norm(mc.center), 0.0, 1e-15);
  // Corner tetrahedron (0, a e_x, b e_y, c e_z): volume abc/6, centre (a, b, c)/4, inertia
  // about it I_xx = 3 m (b^2 + c^2) / 80, I_xy = m a b / 80.
  const double ta = 0.3, tb = 0.5, tc = 0.7;
  const MeshMassProperties mt =
      TriangleMesh::from_triangles({{0, 0, 0}, {ta, 0, 0}, {0, tb, 0}, {0, 0, tc}},
                                   {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}})
          .mass_properties(1.0);
  const double mt_m = ta * tb * tc / 6;
  EXPECT_NEAR(mt.volume, mt_m, 1e-15);
  EXPECT_NEAR(mt.center.x, ta / 4, 1e-15);
  EXPECT_NEAR(mt.center.y, tb / 4, 1e-15);
  EXPECT_NEAR(mt.center.z, tc / 4, 1e-15);
  const double tet_i[3][3] = {
      {3 * mt_m * (tb * tb + tc * tc) / 80, mt_m * ta * tb / 80, mt_m * ta * tc / 80},
      {mt_m * ta * tb / 80, 3 * mt_m * (ta * ta + tc * tc) / 80, mt_m * tb * tc / 80},
      {mt_m * ta * tc / 80, mt_m * tb * tc / 80, 3 * mt_m * (ta * ta + tb * tb) / 80}};
  expect_inertia(mt, tet_i, 1e-15);
}

class MeshFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("intrude_mesh_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  // The message of read()'s error, or "" when it reads.
  static std::string error_of(const std::string& file) {
    try {
      TriangleMesh::read(file);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path dir_;
};

TEST_F(MeshFiles, BinaryStlRoundTrip) {
  const TriangleMesh box = make_box_mesh({0.5, 0.25, 1.0}, 4);  // float-exact coordinates
  box.write_stl(path("box.stl"));
  const TriangleMesh back = TriangleMesh::read(path("box.stl"));
  ASSERT_EQ(back.triangle_count(), box.triangle_count());
  EXPECT_EQ(back.vertex_count(), box.vertex_count());  // welded: shared vertices again
  EXPECT_TRUE(back.closed());
  for (std::size_t k = 0; k < box.triangle_count(); ++k)
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(back.vertices()[back.faces()[k][i]], box.vertices()[box.faces()[k][i]]);
  const TriangleMesh scaled = TriangleMesh::read(path("box.stl"), 0.001);
  EXPECT_NEAR(scaled.upper().z, 0.001, 1e-18);
}

const char* kTetraVertices = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";

TEST_F(MeshFiles, AsciiStlAndObj) {
  std::string stl = "solid tetra\n";
  const char* tris[4][3] = {{"0 0 0", "0 1 0", "1 0 0"},
                            {"0 0 0", "1 0 0", "0 0 1"},
                            {"0 0 0", "0 0 1", "0 1 0"},
                            {"1 0 0", "0 1 0", "0 0 1"}};
  for (const auto& t : tris) {
    stl += "facet normal 0 0 0\n outer loop\n";
    for (const char* v : t) stl += std::string("  vertex ") + v + "\n";
    stl += " endloop\nendfacet\n";
  }
  stl += "endsolid tetra\n";
  const TriangleMesh a = TriangleMesh::read(write("tetra.stl", stl));
  EXPECT_EQ(a.triangle_count(), 4u);
  EXPECT_EQ(a.vertex_count(), 4u);
  EXPECT_TRUE(a.closed());
  EXPECT_NEAR(a.mass_properties(1.0).volume, 1.0 / 6, 1e-15);
  // OBJ: a unit cube of six quads (triangulated on reading), written inwards: turned outwards.
  std::string obj = "# cube\n";
  for (int i = 0; i < 8; ++i)
    obj += "v " + std::to_string(i & 1) + " " + std::to_string((i >> 1) & 1) + " " +
           std::to_string((i >> 2) & 1) + "\n";
  obj += "f 1 2 4 3\nf 5 7 8 6\nf 1 5 6 2\nf 3 4 8 7\nf 1 3 7 5\nf 2 6 8 4\n";
  const TriangleMesh cube = TriangleMesh::read(write("cube.obj", obj), 2.0);
  EXPECT_EQ(cube.triangle_count(), 12u);
  EXPECT_TRUE(cube.closed());
  EXPECT_NEAR(cube.mass_properties(1.0).volume, 8.0, 1e-12);
  (void)kTetraVertices;
}

TEST_F(MeshFiles, ErrorsNameTheFileAndTheReason) {
  auto expect = [](const std::string& message, const std::string& file, const std::string& why) {
    EXPECT_NE(message.find(file), std::string::npos) << message;
    EXPECT_NE(message.find(why), std::string::npos) << message;
  };
  expect(error_of(path("none.stl")), "none.stl", "not found");
  expect(error_of(write("empty.stl", "")), "empty.stl", "is empty");
  expect(error_of(write("garbage.stl", "\x01\x02 this is not a mesh at all\n")), "garbage.stl",
         "not a mesh");
  expect(error_of(dir_.string()), dir_.string(), "directory");
  const std::string degenerate =
      "solid d\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
      "endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
      "vertex 2 0 0\nendloop\nendfacet\nendsolid d\n";
  expect(error_of(write("flat.stl", degenerate)), "flat.stl", "degenerate triangle 1");
}

}  // namespace
}  // namespace intrude
