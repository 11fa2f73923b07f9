// Closest-point queries of the rod shapes: faces, edges, corners, end caps, rims, inside points.
#include "intrude/boundary/shapes.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "intrude/boundary/body.hpp"
#include "intrude/boundary/tessellate.hpp"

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
  b.advance(2e-4, 0.0);  // 0.2 mm down, towards x
  c = b.surface_at(x);
  EXPECT_NEAR(c.distance, 0.0005, 1e-12);
  expect_vec(b.reference, {0.1, 0.2, 0.3 - 2e-4});
  EXPECT_NEAR(b.moved_since_build, 2e-4, 1e-15);
  Body still;
  still.shape = Plane{{0, 0, 0}, {0, 0, 1}};
  still.advance(1.0, 0.0);
  EXPECT_EQ(still.moved_since_build, 0.0);
  EXPECT_EQ(still.surface_at({0, 0, 0.25}).distance, 0.25);
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

TEST(Quat, RotatesLikeTheRotationMatrix) {
  const Quat q = from_axis_angle({0, 0, 2}, 0.5 * M_PI);  // a quarter turn about z
  expect_vec(rotate(q, {1, 0, 0}), {0, 1, 0}, 1e-15);
  expect_vec(rotate_inverse(q, {0, 1, 0}), {1, 0, 0}, 1e-15);
  const Quat r = from_axis_angle({1, 1, 1}, 2.0 * M_PI / 3.0);  // cycles the axes
  expect_vec(rotate(r, {1, 0, 0}), {0, 1, 0}, 1e-15);
  expect_vec(rotate(r * r, {1, 0, 0}), {0, 0, 1}, 1e-15);
  expect_vec(rotation_vector(r), (2.0 * M_PI / 3.0 / std::sqrt(3.0)) * Vec3{1, 1, 1}, 1e-14);
  const Vec3 a = (1.0 / std::sqrt(14.0)) * Vec3{1, -2, 3};
  expect_vec(rotate(rotation_between({1, 0, 0}, a), {1, 0, 0}), a, 1e-15);
  expect_vec(rotate(rotation_between({1, 0, 0}, {-1, 0, 0}), {1, 0, 0}), {-1, 0, 0}, 1e-15);
  // Turning at w for dt, n times, is the turn by n w dt.
  Quat t;
  for (int i = 0; i < 1000; ++i) t = advance(t, {0, 0, 3.0}, 1e-3);
  expect_vec(rotate(t, {1, 0, 0}), {std::cos(3.0), std::sin(3.0), 0}, 1e-12);
}

TEST(Quat, InverseOfAnInertiaTensor) {
  const Mat3 m{{{4, 1, 0.5}, {1, 3, 0.2}, {0.5, 0.2, 2}}};
  const Mat3 inv = inverse(m);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += m[i][k] * inv[k][j];
      EXPECT_NEAR(s, i == j ? 1.0 : 0.0, 1e-14);
    }
  EXPECT_NEAR(determinant(m), 4 * (6 - 0.04) - 1 * (2 - 0.1) + 0.5 * (0.2 - 1.5), 1e-13);
}

TEST(Sphere, DistanceAndNormalFromTheCentre) {
  const Sphere s{{0.1, 0.2, 0.3}, 0.01};
  const SurfacePoint p = s.closest({0.1, 0.2 + 0.013, 0.3 + 0.004});
  EXPECT_NEAR(p.distance, std::hypot(0.013, 0.004) - 0.01, 1e-15);
  expect_vec(p.normal, (1.0 / std::hypot(0.013, 0.004)) * Vec3{0, 0.013, 0.004});
  EXPECT_NEAR(s.closest({0.1, 0.2, 0.305}).distance, -0.005, 1e-15);  // inside
}

// The cone against its closed-form geometry: base, slant, rim, tip, inside.
TEST(Cone, BaseSlantRimTipAndInside) {
  const double R = 0.01, H = 0.02;
  const Cone c{{0, 0, 0}, R, H};
  const double l = std::hypot(R, H);
  const Vec3 slant_normal_z{R / l, 0, H / l};  // outward normal of the slant in the x-z plane
  // Below the base: the base's normal.
  SurfacePoint p = c.closest({-0.003, 0.002, 0.001});
  EXPECT_NEAR(p.distance, 0.003, 1e-15);
  expect_vec(p.normal, {-1, 0, 0});
  // Off the slant's middle, along its normal.
  const Vec3 mid{0.5 * H, 0, 0.5 * R};
  p = c.closest(mid + 0.002 * slant_normal_z);
  EXPECT_NEAR(p.distance, 0.002, 1e-15);
  expect_vec(p.normal, slant_normal_z);
  // Beyond the tip along the axis: the tip is the closest point.
  p = c.closest({H + 0.004, 0, 0});
  EXPECT_NEAR(p.distance, 0.004, 1e-15);
  expect_vec(p.normal, {1, 0, 0});
  // Outside the rim, below the base plane: radial-axial diagonal from the rim.
  p = c.closest({-0.001, 0, R + 0.001});
  EXPECT_NEAR(p.distance, std::sqrt(2.0) * 0.001, 1e-15);
  expect_vec(p.normal, {-std::sqrt(0.5), 0, std::sqrt(0.5)});
  // Inside, nearer the base than the slant.
  p = c.closest({0.001, 0.0, 0.001});
  EXPECT_NEAR(p.distance, -0.001, 1e-15);
  expect_vec(p.normal, {-1, 0, 0});
  // Inside near the slant: negative distance along the slant's normal.
  p = c.closest(mid - 0.0005 * slant_normal_z);
  EXPECT_NEAR(p.distance, -0.0005, 1e-15);
  expect_vec(p.normal, slant_normal_z);
  // Any azimuth gives the same answer turned.
  p = c.closest(mid.x * Vec3{1, 0, 0} + (0.5 * R + 0.002 * H / l) * Vec3{0, -1, 0} +
                0.002 * R / l * Vec3{1, 0, 0});
  EXPECT_NEAR(p.distance, 0.002, 1e-15);
  expect_vec(p.normal, {R / l, -H / l, 0});
}

// A turned body answers as its turned shape: a prism 5 x 1 x 1 along x turned a quarter about z
// is the prism 1 x 5 x 1 along y.
TEST(Body, TurnedShapeIsTheShapeTurned) {
  Body b;
  b.shape = Prism{{0.1, 0.2, 0.3}, {0.025, 0.005, 0.005}};
  b.reference = {0.1, 0.2, 0.3};
  b.orientation = from_axis_angle({0, 0, 1}, 0.5 * M_PI);
  const Prism along_y{{0.1, 0.2, 0.3}, {0.005, 0.025, 0.005}};
  for (const Vec3& x : {Vec3{0.1, 0.23, 0.3}, Vec3{0.107, 0.21, 0.301}, Vec3{0.11, 0.23, 0.31},
                        Vec3{0.1, 0.2, 0.2996}}) {
    const SurfaceContact c = b.surface_at(x);
    const SurfacePoint e = along_y.closest(x);
    EXPECT_NEAR(c.distance, e.distance, 1e-15);
    expect_vec(c.normal, e.normal, 1e-14);
  }
}

// A spinning body's surface moves at v + w x r at the contact point.
TEST(Body, SurfaceVelocityOfASpinningBody) {
  Body b;
  b.shape = Cylinder{{0, 0, 0}, 0.01, 0.05};
  b.velocity = {0.3, 0, 0};
  b.angular_velocity = {2.0, 0, 0};  // spinning about its own axis
  const SurfaceContact c = b.surface_at({0.0, 0.0, 0.012});
  // Contact point (0, 0, 0.01): w x r = (2, 0, 0) x (0, 0, 0.01) = (0, -0.02, 0).
  expect_vec(c.velocity, {0.3, -0.02, 0}, 1e-15);
}

// Prescribed segments: a quarter turn about a pivot, then a straight move; the reference follows
// the circle exactly, the orientation turns with it, and the velocity is that of the reference.
TEST(Body, SegmentsTurnAboutAPivotThenMoveStraight) {
  Body b;
  b.shape = Sphere{{0.1, 0.0, 0.0}, 0.01};
  b.reference = {0.1, 0.0, 0.0};
  b.extent = extent_about(b.shape, b.reference);
  const double w = 0.5 * M_PI;  // a quarter turn in 1 s about z through the origin
  MotionSegment turn;
  turn.end_time = 1.0;
  turn.angular_velocity = {0, 0, w};
  turn.has_pivot = true;
  turn.pivot = {0, 0, 0};
  MotionSegment straight;
  straight.velocity = {0, 0, -0.2};
  b.motion.segments = {turn, straight};
  const double dt = 1e-3;
  for (int s = 0; s < 1000; ++s) {
    b.advance(dt, s * dt);
    EXPECT_NEAR(norm(b.reference), 0.1, 1e-14);
  }
  expect_vec(b.reference, {0.0, 0.1, 0.0}, 1e-13);
  expect_vec(b.velocity, {-w * 0.1, 0.0, 0.0}, 1e-13);
  expect_vec(rotate(b.orientation, {1, 0, 0}), {0, 1, 0}, 1e-13);
  // Counted per step: the chord the reference moves plus the turn times the extent.
  EXPECT_NEAR(b.moved_since_build, 1000 * (0.2 * std::sin(0.5 * w * dt) + w * dt * 0.01), 1e-12);
  for (int s = 1000; s < 1500; ++s) b.advance(dt, s * dt);
  expect_vec(b.reference, {0.0, 0.1, -0.1}, 1e-13);
  expect_vec(b.velocity, {0, 0, -0.2}, 0.0);
  EXPECT_EQ(b.angular_velocity, Vec3{});
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

// Volume enclosed by outward triangles (divergence theorem) and their summed area vectors.
std::pair<double, Vec3> enclosed(const SurfaceTriangles& s) {
  double v = 0.0;
  Vec3 area{};
  for (const auto& t : s.triangles) {
    const Vec3 &a = s.points[t[0]], &b = s.points[t[1]], &c = s.points[t[2]];
    v += dot(a, cross(b, c)) / 6.0;
    area += 0.5 * cross(b - a, c - a);
  }
  return {v, area};
}

// Pictures of bodies are closed, outward surfaces of the right volume at the body's pose.
TEST(Tessellate, ClosedOutwardSurfacesOfTheRightVolume) {
  const int n = 32;
  const double polygon = 0.5 * n * std::sin(2 * M_PI / n);  // area of the n-gon of radius 1
  Body b;
  b.reference = {0.1, 0.2, 0.3};
  b.orientation = from_axis_angle({1, 2, 3}, 0.7);
  const struct {
    Shape shape;
    double volume;
  } cases[] = {
      {Prism{{0.1, 0.2, 0.3}, {0.02, 0.01, 0.005}}, 8 * 0.02 * 0.01 * 0.005},
      {Cylinder{{0.1, 0.2, 0.3}, 0.01, 0.03}, polygon * 1e-4 * 0.06},
      {Cone{{0.1, 0.2, 0.3}, 0.01, 0.02}, polygon * 1e-4 * 0.02 / 3},
  };
  for (const auto& c : cases) {
    b.shape = c.shape;
    SurfaceTriangles s;
    tessellate(b, s, n);
    const auto [v, area] = enclosed(s);
    EXPECT_NEAR(v, c.volume, 1e-6 * c.volume);
    EXPECT_NEAR(norm(area), 0.0, 1e-15);
  }
  b.shape = Sphere{{0.1, 0.2, 0.3}, 0.01};
  SurfaceTriangles s;
  tessellate(b, s, 64);
  const double sphere = 4.0 / 3.0 * M_PI * 1e-6;
  EXPECT_NEAR(enclosed(s).first, sphere, 0.01 * sphere);  // inscribed: a little less
  EXPECT_LT(enclosed(s).first, sphere);
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

// Support points (what places a body by its lowest point) against the shapes' geometry.
TEST(Support, FarthestPointsOfTheShapes) {
  const Cone cone{{0.1, 0.2, 0.3}, 0.01, 0.04};
  expect_vec(support(cone, {1, 0, 0}), {0.14, 0.2, 0.3}, 0.0);   // the tip
  expect_vec(support(cone, {0, 0, -1}), {0.1, 0.2, 0.29}, 0.0);  // the base rim, lowest
  expect_vec(support(cone, {-1, 0, 0}), {0.1, 0.2, 0.31}, 0.0);  // a base point (any of the disc)
  const Prism box{{0, 0, 0}, {1, 2, 3}};
  expect_vec(support(box, {0.2, -0.5, 0.1}), {1, -2, 3}, 0.0);
  const Cylinder cyl{{0, 0, 0}, 0.5, 2};
  expect_vec(support(cyl, {0, 0.6, -0.8}), {2, 0.3, -0.4}, 1e-15);
  expect_vec(support(Sphere{{1, 1, 1}, 2}, {0, 0, -1}), {1, 1, -1}, 0.0);
}

}  // namespace
}  // namespace intrude
