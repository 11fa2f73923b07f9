// The contact geometry a grain sees of a triangle mesh against the analytic shape it stands for:
// a mesh box against the analytic Prism (faces, shared edges and vertices of the split faces,
// convex edges, corners, inside), a point sliding across the shared edge of two coplanar
// triangles against the plane, a mesh cylinder against the analytic Cylinder (within the
// sagitta, converging with the facets), and an open mesh (unsigned distance on both sides).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "intrude/boundary/mesh.hpp"
#include "intrude/boundary/shapes.hpp"

namespace intrude {
namespace {

// Tolerances of "the same to round-off": distances within 1e-12 of the rod's half width,
// normals within 1e-12 per component.
constexpr double kHalfWidth = 0.0025;
constexpr double kDistTol = 1e-12 * kHalfWidth;
constexpr double kNormalTol = 1e-12;

void expect_same(const SurfacePoint& got, const SurfacePoint& want, const Vec3& x) {
  EXPECT_NEAR(got.distance, want.distance, kDistTol) << x.x << " " << x.y << " " << x.z;
  EXPECT_NEAR(got.normal.x, want.normal.x, kNormalTol) << x.x << " " << x.y << " " << x.z;
  EXPECT_NEAR(got.normal.y, want.normal.y, kNormalTol) << x.x << " " << x.y << " " << x.z;
  EXPECT_NEAR(got.normal.z, want.normal.z, kNormalTol) << x.x << " " << x.y << " " << x.z;
}

TEST(MeshContact, BoxMatchesThePrism) {
  const Vec3 half{0.025, kHalfWidth, kHalfWidth};
  const Prism prism{{0, 0, 0}, half};
  const double reach = 0.0035;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), h(1e-5, 0.003);
  for (const int div : {1, 2, 3, 8}) {
    TriangleMesh mesh = make_box_mesh(half, div);
    mesh.prepare(reach);
    int checked = 0;
    auto check = [&](const Vec3& x) {
      ++checked;
      expect_same(mesh.closest(x), prism.closest(x), x);
    };
    // Over each face: at the lattice of the split (shared vertices), on the shared edges
    // between them (lines and diagonals), and anywhere.
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      for (const double side : {-1.0, 1.0})
        for (int i = 0; i <= 2 * div; ++i)
          for (int j = 0; j <= 2 * div; ++j) {
            Vec3 x;
            double* q[3] = {&x.x, &x.y, &x.z};
            *q[a] = side * (half[a] + h(rng));
            // Half-lattice steps: vertices, edge midpoints and quad centres (on the diagonal).
            *q[b] = half[b] * (double(i) / div - 1.0);
            *q[c] = half[c] * (double(j) / div - 1.0);
            check(x);
            *q[b] = half[b] * u(rng);
            *q[c] = half[c] * u(rng);
            check(x);
          }
    }
    // Off the box's edges and corners (outside more than one face), anywhere in reach.
    for (int rep = 0; rep < 3000; ++rep) {
      Vec3 x;
      double* q[3] = {&x.x, &x.y, &x.z};
      for (int a = 0; a < 3; ++a) {
        const int region = static_cast<int>(3 * (0.5 + 0.5 * u(rng)));  // below, within, above
        *q[a] = region == 1 ? half[a] * u(rng) : (region == 0 ? -1 : 1) * (half[a] + h(rng));
      }
      if (prism.closest(x).distance <= reach) check(x);
    }
    // Inside: the nearest face unique (the Prism breaks ties in its own order).
    for (int rep = 0; rep < 3000; ++rep) {
      const Vec3 x{half.x * u(rng), half.y * u(rng), half.z * u(rng)};
      double g[3];
      for (int a = 0; a < 3; ++a) g[a] = half[a] - std::fabs(x[a]);
      std::sort(g, g + 3);
      if (g[1] - g[0] > 1e-9) check(x);
    }
    // A point exactly over a shared vertex of the split top face: exact.
    const Vec3 top{0.0, 0.0, half.z + 0.001};
    EXPECT_EQ(mesh.closest(top).distance, prism.closest(top).distance);
    EXPECT_EQ(mesh.closest(top).normal, (Vec3{0, 0, 1}));
    EXPECT_GT(checked, 3000);
  }
}

TEST(MeshContact, SlidingAcrossASharedEdgeIsThePlane) {
  // A square of two triangles in a tilted plane, and a point sliding across their diagonal at a
  // fixed height: distance and normal are the plane's, with no jump at the edge.
  const Vec3 o{0.1, 0.2, 0.3};
  const Vec3 e1 = (1.0 / std::sqrt(2.0)) * Vec3{1, 0, 1}, e2{0, 1, 0};
  const double s = 0.01;
  const TriangleMesh plate = TriangleMesh::from_triangles(
      {o, o + s * e1, o + s * e1 + s * e2, o + s * e2}, {{0, 1, 2}, {0, 2, 3}});
  EXPECT_FALSE(plate.closed());
  const Vec3 n = cross(e1, e2);
  const Plane plane{o, n};
  const double height = 0.002;
  SurfacePoint prev{};
  for (int k = 0; k <= 1000; ++k) {
    // From the middle of triangle 1 to the middle of triangle 0, across the diagonal at k=500.
    const double t = k / 1000.0;
    const Vec3 p = o + s * ((0.25 + 0.5 * t) * e1 + (0.75 - 0.5 * t) * e2) + height * n;
    const SurfacePoint got = plate.closest(p);
    expect_same(got, plane.closest(p), p);
    if (k > 0) {
      EXPECT_NEAR(got.distance, prev.distance, 1e-15);
      EXPECT_NEAR(norm(got.normal - prev.normal), 0.0, 1e-15);
    }
    prev = got;
  }
  // In the plane z = 0, exactly over the diagonal: exactly the plane's.
  const TriangleMesh flat = TriangleMesh::from_triangles(
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
  for (const double t : {0.1, 0.5, 0.73}) {
    const SurfacePoint got = flat.closest({t, t, 0.25});
    EXPECT_EQ(got.distance, 0.25);
    EXPECT_EQ(got.normal, (Vec3{0, 0, 1}));
  }
}

TEST(MeshContact, CylinderWithinTheSagittaAndConverging) {
  const double R = kHalfWidth, H = 0.025, reach = 0.0035;
  const Cylinder cyl{{0, 0, 0}, R, H};
  const double pi = std::acos(-1.0);
  double previous = 0.0;
  for (const int N : {8, 16, 32, 64, 128}) {
    TriangleMesh mesh = make_cylinder_mesh(R, H, N);
    mesh.prepare(reach);
    const double sagitta = R * (1.0 - std::cos(pi / N));
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double worst = 0.0;
    int mantle = 0;
    for (int rep = 0; rep < 20000; ++rep) {
      const Vec3 x{(H + reach) * u(rng), (R + reach) * u(rng), (R + reach) * u(rng)};
      const SurfacePoint want = cyl.closest(x);
      if (want.distance > reach) continue;
      const SurfacePoint got = mesh.closest(x);
      const double diff = std::fabs(got.distance - want.distance);
      EXPECT_LE(diff, sagitta * (1 + 1e-9) + 1e-16) << N << " " << x.x << " " << x.y << " " << x.z;
      worst = std::max(worst, diff);
      // Over the mantle, away from the rims: the facet's normal, within pi/N of the radial.
      if (std::fabs(x.x) < H - reach && want.distance > -0.5 * R) {
        ++mantle;
        EXPECT_GE(dot(got.normal, want.normal), std::cos(pi / N) - 1e-12);
      }
    }
    EXPECT_GT(worst, 0.5 * sagitta);  // the bound is nearly reached
    if (previous > 0.0) {
      EXPECT_LT(worst, 0.3 * previous);  // second order in 1/N
    }
    previous = worst;
    EXPECT_GT(mantle, 1000);
  }
}

TEST(MeshContact, OpenMeshIsUnsignedFromBothSides) {
  TriangleMesh square = TriangleMesh::from_triangles(
      {{-0.01, -0.01, 0}, {0.01, -0.01, 0}, {0.01, 0.01, 0}, {-0.01, 0.01, 0}},
      {{0, 1, 2}, {0, 2, 3}});
  square.prepare(0.003);
  for (const double z : {0.002, -0.002, 1e-6, -1e-6}) {
    const SurfacePoint s = square.closest({0.003, -0.004, z});
    EXPECT_EQ(s.distance, std::fabs(z));
    EXPECT_EQ(s.normal, (Vec3{0, 0, z > 0 ? 1.0 : -1.0}));
  }
  // Beyond the border edge x = 0.01, below the plate: from the edge towards the point.
  const SurfacePoint e = square.closest({0.011, 0.002, -0.001});
  EXPECT_NEAR(e.distance, std::sqrt(2.0) * 0.001, 1e-15);
  EXPECT_NEAR(e.normal.x, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(e.normal.y, 0.0, 1e-12);
  EXPECT_NEAR(e.normal.z, -std::sqrt(0.5), 1e-12);
  // Beyond a corner.
  const SurfacePoint c = square.closest({-0.011, 0.011, 0.001});
  EXPECT_NEAR(c.distance, std::sqrt(3.0) * 0.001, 1e-15);
  EXPECT_NEAR(c.normal.x, -1.0 / std::sqrt(3.0), 1e-12);
}

}  // namespace
}  // namespace intrude
