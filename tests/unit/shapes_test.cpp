// Closest-point queries of the rod shapes: faces, edges, corners, end caps, rims, inside points.
#include "intrude/boundary/shapes.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "intrude/boundary/body.hpp"

namespace intrude {
namespace {

void expect_vec(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

const Prism kPrism{{0.1, 0.2, 0.3}, {0.025, 0.0025, 0.0025}};  // 5 cm x 5 mm x 5 mm

TEST(Prism, FaceContactHasFaceNormal) {
  const SurfacePoint s = kPrism.closest({0.11, 0.2, 0.3 - 0.0025 - 0.0007});  // below the bottom
  EXPECT_NEAR(s.distance, 0.0007, 1e-12);
  expect_vec(s.normal, {0, 0, -1});
}

TEST(Prism, EdgeContactPointsAwayFromTheEdge) {
  // Diagonally below the bottom edge at y = +half: normal at 45 degrees in the y-z plane.
  const double a = 0.0005;
  const SurfacePoint s = kPrism.closest({0.1, 0.2 + 0.0025 + a, 0.3 - 0.0025 - a});
  EXPECT_NEAR(s.distance, a * std::sqrt(2.0), 1e-12);
  expect_vec(s.normal, {0, std::sqrt(0.5), -std::sqrt(0.5)});
}

TEST(Prism, CornerContactIsRadialFromTheCorner) {
  const double a = 0.0004;
  const SurfacePoint s = kPrism.closest({0.1 + 0.025 + a, 0.2 - 0.0025 - a, 0.3 - 0.0025 - a});
  EXPECT_NEAR(s.distance, a * std::sqrt(3.0), 1e-12);
  const double c = 1.0 / std::sqrt(3.0);
  expect_vec(s.normal, {c, -c, -c});
}

TEST(Prism, EndFaceContact) {
  const SurfacePoint s = kPrism.closest({0.1 - 0.025 - 0.001, 0.2001, 0.3});
  EXPECT_NEAR(s.distance, 0.001, 1e-12);
  expect_vec(s.normal, {-1, 0, 0});
}

TEST(Prism, InsidePointLeavesThroughNearestFace) {
  const SurfacePoint s = kPrism.closest({0.1, 0.2 + 0.002, 0.3});  // 0.5 mm from the +y face
  EXPECT_NEAR(s.distance, -0.0005, 1e-12);
  expect_vec(s.normal, {0, 1, 0});
}

const Cylinder kCyl{{0.0, 0.0, 0.0}, 0.0025, 0.025};

TEST(Cylinder, MantleContactIsRadial) {
  const SurfacePoint s = kCyl.closest({0.01, 0.003 * std::sqrt(0.5), -0.003 * std::sqrt(0.5)});
  EXPECT_NEAR(s.distance, 0.0005, 1e-12);
  expect_vec(s.normal, {0, std::sqrt(0.5), -std::sqrt(0.5)});
}

TEST(Cylinder, EndCapContactIsAxial) {
  const SurfacePoint s = kCyl.closest({0.026, 0.001, -0.001});
  EXPECT_NEAR(s.distance, 0.001, 1e-12);
  expect_vec(s.normal, {1, 0, 0});
}

TEST(Cylinder, RimContactPointsFromTheRimCircle) {
  const double a = 0.0003, b = 0.0004;  // beyond the cap by a, outside the mantle by b
  const SurfacePoint s = kCyl.closest({-0.025 - a, 0.0, -(0.0025 + b)});
  EXPECT_NEAR(s.distance, std::hypot(a, b), 1e-12);
  expect_vec(s.normal, {-a / std::hypot(a, b), 0, -b / std::hypot(a, b)});
}

TEST(Cylinder, InsidePointsChooseTheNearerSurface) {
  const SurfacePoint near_mantle = kCyl.closest({0.0, 0.0, -0.002});
  EXPECT_NEAR(near_mantle.distance, -0.0005, 1e-12);
  expect_vec(near_mantle.normal, {0, 0, -1});
  const SurfacePoint near_cap = kCyl.closest({0.0249, 0.0, 0.0});
  EXPECT_NEAR(near_cap.distance, -0.0001, 1e-12);
  expect_vec(near_cap.normal, {1, 0, 0});
}

TEST(Cylinder, DistanceIsContinuousAcrossTheRim) {
  // Approaching the rim from the cap side and from the mantle side gives the same distance.
  const double eps = 1e-9;
  const SurfacePoint cap = kCyl.closest({0.025 + 0.001, 0.0, 0.0025 - eps});
  const SurfacePoint rim = kCyl.closest({0.025 + 0.001, 0.0, 0.0025 + eps});
  EXPECT_NEAR(cap.distance, rim.distance, 1e-8);
}

TEST(Shapes, TranslateMovesEveryKind) {
  Shape s = kCyl;
  translate(s, {0, 0, -0.01});
  EXPECT_NEAR(closest_point(s, {0, 0, -0.01 - 0.003}).distance, 0.0005, 1e-12);
}

// The body interface the step uses: surface_at gives the shape's closest point with the
// body's velocity, advance moves shape and reference together and counts the distance.
TEST(Body, SurfaceAtAndAdvanceMoveTogether) {
  Body b;
  b.shape = kPrism;
  b.reference = kPrism.center;
  b.velocity = {0.0, 0.0, -1.0};
  const Vec3 x{0.11, 0.2, 0.3 - 0.0025 - 0.0007};
  SurfaceContact c = b.surface_at(x);
  EXPECT_NEAR(c.distance, 0.0007, 1e-12);
  expect_vec(c.normal, {0, 0, -1});
  expect_vec(c.velocity, b.velocity, 0.0);
  b.advance(2e-4);  // 0.2 mm down, towards x
  c = b.surface_at(x);
  EXPECT_NEAR(c.distance, 0.0005, 1e-12);
  expect_vec(b.reference, {0.1, 0.2, 0.3 - 2e-4});
  EXPECT_NEAR(b.moved_since_build, 2e-4, 1e-15);
  Body still;
  still.shape = Plane{{0, 0, 0}, {0, 0, 1}};
  still.advance(1.0);
  EXPECT_EQ(still.moved_since_build, 0.0);
  EXPECT_EQ(still.surface_at({0, 0, 0.25}).distance, 0.25);
}

}  // namespace
}  // namespace intrude
