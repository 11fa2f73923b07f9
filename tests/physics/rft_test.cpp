// Resistive force theory (rft/rft.hpp) against values worked out by hand from the published
// coefficients, the exact integral of zeta |z| over flat faces, the analytic torque on a
// turning paddle, and the mesh box against the analytic box.
#include "intrude/rft/rft.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "intrude/boundary/mesh.hpp"
#include "intrude/io/config.hpp"
#include "intrude/rft/predict.hpp"

using namespace intrude;
using namespace intrude::rft;
constexpr double kPi = std::numbers::pi;

namespace {

Medium medium(Model model, double scale, double surface = 0.1) {
  return {.model = model, .scale = scale, .surface_friction = 0.5, .surface_height = surface};
}

Body box(const Vec3& centre, const Vec3& half, const Vec3& velocity) {
  Body b;
  b.name = "box";
  b.shape = Prism{centre, half};
  b.reference = centre;
  b.velocity = velocity;
  return b;
}

}  // namespace

// Li et al. 2013: alpha_z = A00 + A10 cos 2b + B11 sin(2b + g) + B01 sin g + B-11 sin(-2b + g),
// alpha_x = C11 cos(2b + g) + C01 cos g + C-11 cos(-2b + g) + D10 sin 2b.
TEST(Rft, Li2013GenericAtHandWorkedPoints) {
  // (0, pi/2): A00 + A10 + B11 + B01 + B-11 = 0.206 + 0.169 + 0.212 + 0.358 + 0.055 = 1.
  Alpha2 a = li2013_generic(0.0, kPi / 2);
  EXPECT_NEAR(a.z, 1.0, 1e-15);
  EXPECT_NEAR(a.x, 0.0, 1e-15);
  // (pi/4, 0): A00 + B11 - B-11 = 0.363; C01 + D10 = 0.341.
  a = li2013_generic(kPi / 4, 0.0);
  EXPECT_NEAR(a.z, 0.363, 1e-15);
  EXPECT_NEAR(a.x, 0.341, 1e-15);
  // (pi/2, 0): A00 - A10 = 0.037; -C11 + C01 - C-11 = 0.370.
  a = li2013_generic(kPi / 2, 0.0);
  EXPECT_NEAR(a.z, 0.037, 1e-15);
  EXPECT_NEAR(a.x, 0.370, 1e-15);
  // (0, 0): A00 + A10 = 0.375; C11 + C01 + C-11 = 0.136.
  a = li2013_generic(0.0, 0.0);
  EXPECT_NEAR(a.z, 0.375, 1e-15);
  EXPECT_NEAR(a.x, 0.136, 1e-15);
  // (-pi/4, pi/2): A00 + B01 = 0.564; C11 - C-11 - D10 = -0.219.
  a = li2013_generic(-kPi / 4, kPi / 2);
  EXPECT_NEAR(a.z, 0.564, 1e-15);
  EXPECT_NEAR(a.x, -0.219, 1e-15);
}

// Agarwal et al. 2023: f_i = sum_k c_i^k T_k(x1, x2, x3), alpha = f1 n + f2 v - f3 z.
TEST(Rft, Agarwal2023GenericAtHandWorkedPoints) {
  // A horizontal plate pushed straight down: x1 = x2 = x3 = 1, every term 1, f_i = sum_k c_i^k:
  // -0.27614, -0.31492, -0.28468; alpha = (-f1 - f2 - f3) z = 0.87574 z.
  const Vec3 down{0.0, 0.0, -1.0};
  Vec3 a = agarwal2023_generic(down, down);
  EXPECT_NEAR(a.z, 0.87574, 1e-12);
  EXPECT_EQ(a.x, 0.0);
  EXPECT_EQ(a.y, 0.0);
  // Dragged along x: x1 = 0, x2 = 1, x3 = 0; the terms 1, x2, x2^2, x2^3 remain:
  // f1 = 0.00212 - 0.20890 + 0.48872 - 0.45961 = -0.17767,
  // f2 = -0.06796 + 0.04725 - 0.65880 + 0.63758 = -0.04193,
  // f3 = -0.02634 + 0.45256 - 1.31290 + 0.95406 = 0.06738;
  // alpha = f1 (-z) + f2 x - f3 z = (-0.04193, 0, 0.17767 - 0.06738 = 0.11029).
  a = agarwal2023_generic(down, {1.0, 0.0, 0.0});
  EXPECT_NEAR(a.x, -0.04193, 1e-12);
  EXPECT_NEAR(a.y, 0.0, 1e-15);
  EXPECT_NEAR(a.z, 0.11029, 1e-12);
  // xi_n = rho_c g (894 mu^3 - 386 mu^2 + 89 mu): mu = 0.5: 111.75 - 96.5 + 44.5 = 59.75.
  EXPECT_NEAR(agarwal2023_xi_n(0.5, 1500.0, 9.81), 1500.0 * 9.81 * 59.75, 1e-9);
}

// An element whose normal lies in the vertical plane of its motion (psi = 0): the 3D-RFT
// stress stays in that plane, and its shape is that of the 2D generic fit to within the two
// fits' agreement, stated here: over a 37 x 37 grid of (beta, gamma) in [-pi/2, pi/2]^2, each
// normalised by its horizontal plate pushed down, RMS 0.141 (alpha_z) and 0.081 (alpha_x),
// the largest differences 0.42 and 0.17 (docs/rft.md).
TEST(Rft, Agarwal2023InThePlaneOfMotionIsTwoDimensionalRft) {
  const double norm3 = agarwal2023_generic({0, 0, -1}, {0, 0, -1}).z;
  double sum_z = 0.0, sum_x = 0.0, max_z = 0.0, max_x = 0.0;
  int n = 0;
  for (int i = 0; i <= 36; ++i)
    for (int j = 0; j <= 36; ++j) {
      const double beta = -kPi / 2 + kPi * i / 36, gamma = -kPi / 2 + kPi * j / 36;
      // Motion in the x-z plane along +x and down by gamma; the plate turned about y by beta.
      const Vec3 v{std::cos(gamma), 0.0, -std::sin(gamma)};
      const Vec3 nd{std::sin(beta), 0.0, -std::cos(beta)};
      const Vec3 a3 = agarwal2023_generic(nd, v);
      EXPECT_NEAR(a3.y, 0.0, 1e-15);
      const Alpha2 a2 = li2013_generic(beta, gamma);
      const double dz = a3.z / norm3 - a2.z, dx = -a3.x / norm3 - a2.x;
      sum_z += dz * dz;
      sum_x += dx * dx;
      max_z = std::max(max_z, std::fabs(dz));
      max_x = std::max(max_x, std::fabs(dx));
      ++n;
    }
  EXPECT_LT(std::sqrt(sum_z / n), 0.142);
  EXPECT_LT(std::sqrt(sum_x / n), 0.082);
  EXPECT_LT(max_z, 0.43);
  EXPECT_LT(max_x, 0.18);
}

// The part of a triangle below the surface, and the integral of the depth over it, exact:
// a right triangle with legs 2 (along x) and 1 (along z), its base at depth 1 below z = 0.5.
TEST(Rft, SubmergedPartsIntegrateTheDepthExactly) {
  std::vector<Element> e;
  const Vec3 a{0, 0, -0.5}, b{2, 0, -0.5}, c{0, 0, 0.5};  // vertical, normal along -y
  submerged_elements(a, b, c, 0.0, 1e9, e);
  double area = 0.0, moment = 0.0;
  for (const Element& el : e) {
    area += el.area;
    moment += el.area * (0.0 - el.centre.z);
    EXPECT_NEAR(el.normal.y, -1.0, 1e-15);
  }
  // Below z = 0: the trapezoid between z = -0.5 (width 2) and z = 0 (width 1): area 0.75;
  // integral of -z dA = int_{-0.5}^{0} (-z) (1 - 2z) dz = 0.125 + 2/24 = 0.208333...
  EXPECT_NEAR(area, 0.75, 1e-15);
  EXPECT_NEAR(moment, 0.125 + 1.0 / 12.0, 1e-15);
  // Split into small pieces: the same sums.
  std::vector<Element> fine;
  submerged_elements(a, b, c, 0.0, 0.05, fine);
  EXPECT_GT(fine.size(), 100u);
  double area_f = 0.0, moment_f = 0.0;
  for (const Element& el : fine) {
    area_f += el.area;
    moment_f += el.area * (0.0 - el.centre.z);
  }
  EXPECT_NEAR(area_f, 0.75, 1e-13);
  EXPECT_NEAR(moment_f, 0.125 + 1.0 / 12.0, 1e-13);
  // Wholly above: nothing.
  std::vector<Element> none;
  submerged_elements(a, b, c, -0.6, 1e9, none);
  EXPECT_TRUE(none.empty());
}

// A horizontal plate pushed straight down to depth h: F = zeta A h up, exactly, and no sideways
// force, in both models (3D-RFT scaled by zeta / alpha_z(0, pi/2)).
TEST(Rft, HorizontalPlatePushedDownFeelsZetaAreaDepth) {
  const double zeta = 2.5e5, surface = 0.1, h = 0.03;
  const Vec3 half{0.02, 0.015, 0.001};
  const Body b = box({0.1, 0.1, surface - h + half.z}, half, {0.0, 0.0, -1.0});
  const double area = 4.0 * half.x * half.y;
  for (Model model : {Model::kLi2013, Model::kAgarwal2023}) {
    const double scale =
        model == Model::kLi2013 ? zeta : zeta / agarwal2023_generic({0, 0, -1}, {0, 0, -1}).z;
    const Wrench w = body_wrench(medium(model, scale, surface), b, 1e-3);
    EXPECT_NEAR(w.force.z, zeta * area * h, 1e-12 * zeta * area * h) << model_name(model);
    EXPECT_NEAR(w.force.x, 0.0, 1e-15 * w.force.z);
    EXPECT_NEAR(w.force.y, 0.0, 1e-15 * w.force.z);
    // The bottom face's centroid is under the reference point: no torque.
    EXPECT_NEAR(norm(w.torque), 0.0, 1e-15 * w.force.z);
  }
  // Pulled up, the bottom face trails and the top face leads: Li's alpha_z(0, -pi/2) =
  // A00 + A10 - B11 - B01 - B-11 = -0.25, at the top face's depth h - 2 half.z.
  Body up = b;
  up.velocity = {0.0, 0.0, 1.0};
  const Wrench w = body_wrench(medium(Model::kLi2013, zeta, surface), up, 1e-3);
  EXPECT_NEAR(w.force.z, -0.25 * zeta * area * (h - 2 * half.z), 1e-12 * zeta * area * h);
}

// The surface velocity v + w x r enters each element: a vertical paddle of half-width R and
// height H, fully buried, turning about the vertical axis through its middle at w. Each half
// leads with its own face; Li's alpha for a vertical plate moving horizontally is
// (alpha_x, alpha_z) = (0.370, 0.037), so the torque is -zeta 0.370 * 2 int_0^R r dr
// int depth dz = -zeta 0.370 R^2 H (d_top + H/2), the lift 0.037 zeta 2 R H (d_top + H/2).
TEST(Rft, TurningPaddleTorque) {
  const double zeta = 1e5, surface = 0.2, R = 0.03, H = 0.02, d_top = 0.01;
  // Thin (half-thickness R / 30000): near the axis the faces move in their own plane over a
  // width of the order of the thickness, where the stress falls off.
  Body b = box({0.1, 0.1, surface - d_top - H / 2}, {R, 1e-6, H / 2}, {});
  b.angular_velocity = {0.0, 0.0, 2.0};
  const Wrench w = body_wrench(medium(Model::kLi2013, zeta, surface), b, R / 200);
  // The centroid rule is exact for the depth but not for r times the depth: errors of order
  // (element size / R)^2 = 2.5e-5, bounded here by 2e-4 of the force on one half.
  const double mean_depth = d_top + H / 2, half_force = zeta * 0.370 * R * H * mean_depth;
  EXPECT_NEAR(w.torque.z, -zeta * 0.370 * R * R * H * mean_depth, 2e-4 * half_force * R);
  EXPECT_NEAR(w.force.z, 0.037 * zeta * 2 * R * H * mean_depth, 2e-4 * half_force);
  EXPECT_NEAR(w.force.x, 0.0, 2e-4 * half_force);  // the halves' forces cancel
  EXPECT_NEAR(w.force.y, 0.0, 2e-4 * half_force);
}

// The mesh box (examples/intruders/meshes/square_rod.stl, the paper's rod) and the analytic
// box of the same size and place get the same RFT force to round-off, moving in any direction.
TEST(Rft, MeshBoxEqualsAnalyticBox) {
  const std::string path =
      std::string(INTRUDE_SOURCE_DIR) + "/examples/intruders/meshes/square_rod.stl";
  auto mesh = std::make_shared<TriangleMesh>(TriangleMesh::read(path));
  const Vec3 lo = mesh->lower(), hi = mesh->upper();
  const Vec3 half = 0.5 * (hi - lo), centre = 0.5 * (hi + lo);
  const double surface = centre.z + 0.6 * half.z;  // cuts the side faces
  for (const Vec3& v : {Vec3{0, 0, -1}, Vec3{0.3, -0.2, -1}, Vec3{1, 0.5, 0.2}}) {
    Body a = box(centre, half, v);
    Body m = a;
    m.shape = MeshShape{{0, 0, 0}, mesh};
    for (Model model : {Model::kLi2013, Model::kAgarwal2023}) {
      const Wrench wa = body_wrench(medium(model, 1e5, surface), a, 1e-3);
      const Wrench wm = body_wrench(medium(model, 1e5, surface), m, 1e-3);
      const double scale = norm(wa.force);
      ASSERT_GT(scale, 0.0);
      EXPECT_NEAR(norm(wm.force - wa.force), 0.0, 1e-12 * scale) << model_name(model);
      EXPECT_NEAR(norm(wm.torque - wa.torque), 0.0, 1e-12 * scale * norm(half));
    }
  }
}

// Along a trajectory: a plate (2 x 3 cm) started at the surface and pushed down at 0.5 m/s to
// 2 cm; F = zeta A d grows linearly, so the trapezoid rule is exact: W = zeta A D^2 / 2.
// Also the paper's rods (no [[intruders]]): each gets zeta A D^2 / 2 with A its bottom face.
TEST(Rft, PredictionWorkOfAPlatePushedDown) {
  const RunConfig c = parse_run_config(R"(
[particles]
diameter = 0.006
[container]
size = [0.12, 0.10]
fill_height = 0.08
[rft]
zeta = 2e5
timestep = 1e-4
[[intruders]]
name = "plate"
shape = "plate"
size = [0.02, 0.03]
thickness = 0.002
position = [0.06, 0.05, 0.0]
velocity = [0, 0, -0.5]
depth = 0.02
)",
                                       "t");
  const double surface = 0.07;
  RftBodies rb = rft_bodies(c, surface);
  const Prediction p = predict(c, rb, surface);
  ASSERT_EQ(p.bodies.size(), 1u);
  const BodySample& last = p.bodies[0].samples.back();
  EXPECT_EQ(p.stopped_by, "depth of plate");
  // The run stops at the first step at or past the depth (as a DEM run does).
  const double d = last.depth, a = 0.02 * 0.03;
  EXPECT_GE(d, 0.02);
  EXPECT_LT(d, 0.02 + 0.5 * 1e-4 + 1e-12);
  EXPECT_NEAR(last.force.z, 2e5 * a * d, 1e-12);
  EXPECT_NEAR(last.work, 2e5 * a * d * d / 2, 1e-14);

  RunConfig rods = c;
  rods.bodies.clear();
  rods.intruders.depth = 0.02;
  rods.intruders.start_clearance = 0.0;
  rods.intruders.speed = 0.5;
  RftBodies rr = rft_bodies(rods, surface);
  const Prediction q = predict(rods, rr, surface);
  ASSERT_EQ(q.bodies.size(), 2u);
  const double rod_area = rods.intruders.width * rods.intruders.length;
  for (const BodyRecord& r : q.bodies) {
    const double dr = r.samples.back().depth;
    EXPECT_NEAR(r.samples.back().work, 2e5 * rod_area * dr * dr / 2, 1e-14) << r.name;
  }
}

// Motions RFT cannot follow are refused, naming the body's key.
TEST(Rft, ServoAndFreeBodiesAreRefused) {
  RunConfig c = parse_run_config(R"(
[particles]
diameter = 0.006
[container]
size = [0.12, 0.10]
fill_height = 0.08
[[intruders]]
name = "ball"
shape = "sphere"
radius = 0.01
position = [0.06, 0.05, 0.01]
motion = "free"
density = 1000
[run]
duration = 0.1
)",
                                 "t");
  try {
    rft_bodies(c, 0.07);
    FAIL() << "a free body was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("intruders[0].motion = \"free\""), std::string::npos)
        << e.what();
  }
}
