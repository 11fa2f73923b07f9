// Body motion beyond prescribed segments: motion tables read from CSV (and their errors), slerp
// and table poses, the mass properties of the primitives, principal axes, the checks a World
// makes of servos and free bodies, checkpoints that continue bit for bit and results identical
// on 1 and 2 threads with free and servo bodies.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "../support/bodies.hpp"

namespace intrude {
namespace {

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(MotionTable, ReadsPositionsAndRotationVectors) {
  const std::string path =
      write_file("table_rv.csv",
                 "t, x, y, z, rx, ry, rz\n0, 0, 0, 0.1, 0, 0, 0\n\n"
                 "0.5, 0.01, 0, 0.1, 0, 0, 1.5\n1, 0.02, 0, 0.05, 0, 0, 1.5\n");
  const MotionTable t = read_motion_table(path);
  ASSERT_EQ(t.time.size(), 3u);
  EXPECT_EQ(t.time[1], 0.5);
  EXPECT_EQ(t.position[2], (Vec3{0.02, 0, 0.05}));
  EXPECT_NEAR(norm(rotation_vector(t.orientation[1]) - Vec3{0, 0, 1.5}), 0.0, 1e-15);
  EXPECT_TRUE(t.orientation[0].is_identity());
}

TEST(MotionTable, ReadsQuaternionsInAnyColumnOrder) {
  const std::string path =
      write_file("table_q.csv", "qw,qx,qy,qz,t,x,y,z\n2,0,0,0,0,1,2,3\n0,0,0,3,1,1,2,3\n");
  const MotionTable t = read_motion_table(path);
  EXPECT_TRUE(t.orientation[0].is_identity());  // normalised
  EXPECT_EQ(t.orientation[1], (Quat{0, 0, 0, 1}));
  EXPECT_EQ(t.position[0], (Vec3{1, 2, 3}));
}

// Each error names the file, the line and the value, and says the rule.
TEST(MotionTable, ErrorsNameFileLineValueAndRule) {
  struct Case {
    const char* text;
    std::vector<std::string> said;
  };
  const Case cases[] = {
      {"t,x,y,z\n0,0,0,0\n0.1,0,0,0\n0.1,1,0,0\n", {":4:", "0.1", "increase strictly"}},
      {"t,x,y,z\n0,0,0,0\n0.2,0,0,0\n0.1,1,0,0\n", {":4:", "0.1", "0.2", "increase strictly"}},
      {"t,x,y,z\n0,0,0,0\n", {"at least two rows", "has 1"}},
      {"t,x,y,z,speed\n0,0,0,0,1\n1,0,0,0,1\n", {":1:", "unknown column 'speed'"}},
      {"t,x,y,z\n0,0,0,0\n1,abc,0,0\n", {":3:", "'abc'", "column 'x'", "finite"}},
      {"t,x,y,z\n0,0,0,0\n1,nan,0,0\n", {":3:", "'nan'", "finite"}},
      {"t,x,y,z\n0,0,0,0\n1,0,0\n", {":3:", "3 values", "4 columns"}},
      {"t,x,y\n0,0,0\n1,0,0\n", {":1:", "t, x, y and z"}},
      {"t,x,y,z,rx,ry\n0,0,0,0,0,0\n1,0,0,0,0,0\n", {":1:", "all of rx, ry, rz"}},
      {"t,x,y,z,rx,ry,rz,qw,qx,qy,qz\n", {":1:", "not both"}},
      {"t,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,0,0,0\n1,0,0,0,1,0,0,0\n", {":2:", "not a rotation"}},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string path = write_file("bad_table_" + std::to_string(k++) + ".csv", c.text);
    try {
      read_motion_table(path);
      ADD_FAILURE() << "no error for:\n" << c.text;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      for (const std::string& s : c.said) EXPECT_NE(what.find(s), std::string::npos) << what;
    }
  }
  EXPECT_THROW(read_motion_table(::testing::TempDir() + "no_such_table.csv"), std::runtime_error);
}

TEST(MotionTable, PoseAtInterpolatesAndHoldsTheEnds) {
  MotionTable t;
  t.time = {1.0, 2.0, 4.0};
  t.position = {{0, 0, 0}, {1, 0, 0}, {1, 2, 0}};
  t.orientation = {{}, from_axis_angle({0, 0, 1}, 1.0), from_axis_angle({1, 0, 0}, 1.0)};
  validate_table(t, "test");
  std::uint32_t row = 0;
  EXPECT_EQ(pose_at(t, 0.0, row).position, t.position[0]);
  EXPECT_EQ(pose_at(t, 9.0, row).position, t.position[2]);
  EXPECT_EQ(pose_at(t, 9.0, row).orientation, t.orientation[2]);
  const Pose p = pose_at(t, 1.25, row);  // the hint was past the time: searched again
  EXPECT_EQ(row, 0u);
  EXPECT_NEAR(norm(p.position - Vec3{0.25, 0, 0}), 0.0, 1e-15);
  EXPECT_NEAR(norm(rotation_vector(p.orientation) - Vec3{0, 0, 0.25}), 0.0, 1e-14);
  const Pose q = pose_at(t, 3.0, row);
  EXPECT_EQ(row, 1u);
  EXPECT_NEAR(norm(q.position - Vec3{1, 1, 0}), 0.0, 1e-15);
  // Slerp halfway: the relative rotation split into two equal turns.
  const Quat half = slerp(t.orientation[1], t.orientation[2], 0.5);
  const Vec3 a = rotation_vector(half * conjugate(t.orientation[1]));
  const Vec3 b = rotation_vector(t.orientation[2] * conjugate(half));
  EXPECT_NEAR(norm(a - b), 0.0, 1e-14);
  MotionTable bad = t;
  bad.time[2] = 2.0;
  EXPECT_THROW(validate_table(bad, "test"), std::invalid_argument);
  bad.time.resize(1);
  EXPECT_THROW(validate_table(bad, "test"), std::invalid_argument);
}

// Closed forms: box m/3 (b^2 + c^2) for half extents, cylinder m R^2/2 and m (3R^2 + L^2)/12,
// sphere 2/5 m R^2, cone 3/10 m R^2 and 3/20 m R^2 + 3/80 m H^2 about its centre of mass at
// H/4 from the base.
TEST(MassProperties, ClosedFormsOfThePrimitives) {
  const double rho = 1000.0;
  const MassProperties box = mass_properties(Prism{{1, 2, 3}, {0.1, 0.2, 0.3}}, rho);
  EXPECT_DOUBLE_EQ(box.mass, rho * 0.2 * 0.4 * 0.6);
  EXPECT_DOUBLE_EQ(box.inertia[0][0], box.mass * (0.4 * 0.4 + 0.6 * 0.6) / 12.0);
  EXPECT_DOUBLE_EQ(box.inertia[2][2], box.mass * (0.2 * 0.2 + 0.4 * 0.4) / 12.0);
  EXPECT_EQ(box.inertia[0][1], 0.0);
  EXPECT_EQ(box.center_offset, (Vec3{}));
  const MassProperties cyl = mass_properties(Cylinder{{}, 0.1, 0.5}, rho);
  EXPECT_DOUBLE_EQ(cyl.mass, rho * M_PI * 0.01 * 1.0);
  EXPECT_DOUBLE_EQ(cyl.inertia[0][0], 0.5 * cyl.mass * 0.01);
  EXPECT_DOUBLE_EQ(cyl.inertia[1][1], cyl.mass * (3 * 0.01 + 1.0) / 12.0);
  const MassProperties ball = mass_properties(Sphere{{}, 0.1}, rho);
  EXPECT_DOUBLE_EQ(ball.mass, rho * 4.0 / 3.0 * M_PI * 1e-3);
  EXPECT_DOUBLE_EQ(ball.inertia[1][1], 0.4 * ball.mass * 0.01);
  const MassProperties cone = mass_properties(Cone{{}, 0.1, 0.4}, rho);
  EXPECT_DOUBLE_EQ(cone.mass, rho * M_PI * 0.01 * 0.4 / 3.0);
  EXPECT_DOUBLE_EQ(cone.center_offset.x, 0.1);
  EXPECT_DOUBLE_EQ(cone.inertia[0][0], 0.3 * cone.mass * 0.01);
  EXPECT_DOUBLE_EQ(cone.inertia[2][2], cone.mass * (0.15 * 0.01 + 3.0 / 80.0 * 0.16));
  EXPECT_THROW(mass_properties(Plane{{}, {0, 0, 1}}, rho), std::invalid_argument);
  EXPECT_THROW(mass_properties(Sphere{{}, 0.1}, 0.0), std::invalid_argument);
}

// The cone's centre of mass by numerical integration over slices (a check on the closed form
// that a free cone's reference relies on).
TEST(MassProperties, ConeCentreOfMassByIntegration) {
  const double r = 0.1, h = 0.4;
  double m = 0.0, mx = 0.0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    const double x = (k + 0.5) * h / n, rr = r * (1.0 - x / h);
    m += rr * rr;
    mx += rr * rr * x;
  }
  EXPECT_NEAR(mx / m, mass_properties(Cone{{}, r, h}, 1.0).center_offset.x, 1e-9);
}

TEST(PrincipalAxes, DiagonalisesATurnedTensor) {
  const Quat turn = from_axis_angle({0.3, -1, 2}, 1.1);
  const double moments[3] = {1.0, 2.5, 4.0};
  Mat3 inertia{};
  const Vec3 e[3] = {rotate(turn, {1, 0, 0}), rotate(turn, {0, 1, 0}), rotate(turn, {0, 0, 1})};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) inertia[r][c] += moments[k] * e[k][r] * e[k][c];
  const PrincipalAxes pa = principal_axes(inertia);
  // I v_k = m_k v_k for the frame's axes v_k, and the frame is a proper rotation.
  for (int k = 0; k < 3; ++k) {
    const Vec3 axis = rotate(pa.frame, Vec3{k == 0 ? 1.0 : 0, k == 1 ? 1.0 : 0, k == 2 ? 1.0 : 0});
    EXPECT_NEAR(norm(inertia * axis - pa.moments[k] * axis), 0.0, 1e-12);
  }
  const PrincipalAxes diag = principal_axes(mass_properties(Prism{{}, {1, 2, 3}}, 1.0).inertia);
  EXPECT_TRUE(diag.frame.is_identity());
}

// What setting up w throws (std::invalid_argument), or "" if it starts.
std::string setup_error(World w) {
  try {
    w.setup();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& what, const std::string& s) {
  return what.find(s) != std::string::npos;
}

// The World checks motions at setup: each error names the body, the value and the rule.
TEST(MotionChecks, ServoAndFreeBodyErrors) {
  // The cap: 2e-6 s steps, skin 0.25 d = 0.5 mm: v_max <= 125 m/s.
  EXPECT_EQ(setup_error(testing::servo_plate_on_grains(0.5, 120.0, 1.0, 0.0)), "");
  std::string what = setup_error(testing::servo_plate_on_grains(0.5, 130.0, 1.0, 0.0));
  EXPECT_TRUE(has(what, "body 'plate'") && has(what, "130") && has(what, "skin / (2 dt) = 125"))
      << what;
  what = setup_error(testing::servo_plate_on_grains(0.5, 0.0, 1.0, 0.0));
  EXPECT_TRUE(has(what, "body 'plate'") && has(what, "cap > 0")) << what;
  what = setup_error(testing::servo_plate_on_grains(-1.0, 0.05, 1.0, 0.0));
  EXPECT_TRUE(has(what, "target force -1") && has(what, "> 0")) << what;
  World w = testing::servo_plate_on_grains(0.5, 0.05, 1.0, 0.0);
  w.bodies[1].motion.servo.axis = {0, 0, -2};
  what = setup_error(w);
  EXPECT_TRUE(has(what, "unit vector")) << what;

  World f = testing::free_ball_in_cloud(2, 0.5, 0.5);
  f.bodies[0].motion.free.mass = 0.0;
  what = setup_error(f);
  EXPECT_TRUE(has(what, "body 'ball'") && has(what, "mass 0 kg") && has(what, "> 0")) << what;
  World g = testing::free_ball_in_cloud(2, 0.5, 0.5);
  g.bodies[0].motion.free.inertia[0][0] = -1.0;
  what = setup_error(g);
  EXPECT_TRUE(has(what, "positive definite")) << what;
  World h = testing::free_ball_in_cloud(2, 0.5, 0.5);
  h.bodies[0].motion.kind = MotionKind::kTable;  // without rows
  what = setup_error(h);
  EXPECT_TRUE(has(what, "body 'ball'") && has(what, "at least two rows")) << what;
}

// A motion table moves its body at most half the skin per step, as a prescribed velocity: the
// fastest pair of rows (its move plus its turn times the body's extent, over their time apart)
// is checked at setup, and the error names the body, the rows, the move and the rule.
TEST(MotionChecks, TableFasterThanTheSkinAllows) {
  // 2e-6 s steps, skin 0.5 mm: at most 125 m/s; the plate's extent is 8.5 mm.
  const auto error_of = [](const std::vector<double>& time, const std::vector<Vec3>& position,
                           const std::vector<double>& turn_about_z) -> std::string {
    World w = testing::servo_plate_on_grains(0.5, 0.05, 1.0, 0.0);
    Body& b = w.bodies[1];
    b.motion.kind = MotionKind::kTable;
    for (std::size_t k = 0; k < time.size(); ++k) {
      b.motion.table.time.push_back(time[k]);
      b.motion.table.position.push_back(b.reference + position[k]);
      b.motion.table.orientation.push_back(from_axis_angle({0, 0, 1}, turn_about_z[k]));
    }
    return setup_error(w);
  };
  EXPECT_EQ(error_of({0, 1e-3}, {{}, {0, 0, -0.1}}, {0, 0}), "");  // 100 m/s
  std::string what = error_of({0, 1e-3, 2e-3}, {{}, {0, 0, -0.1}, {0, 0, -0.3}}, {0, 0, 0});
  EXPECT_TRUE(has(what, "body 'plate'") && has(what, "rows 2 and 3") &&
              has(what, " m in 0.001 s") && has(what, "moves up to 0.000399") &&
              has(what, "skin / (2 dt) = 125"))
      << what;
  // The trials' table: 2 cm in 10 microseconds.
  what = error_of({0, 1e-5}, {{}, {0, 0, -0.02}}, {0, 0});
  EXPECT_TRUE(has(what, "rows 1 and 2") && has(what, "m in 1e-05 s")) << what;
  // Turns: 0.5 rad in 0.1 ms moves the corners 8.5e-5 m per step, 2 rad 3.4e-4 m.
  EXPECT_EQ(error_of({0, 1e-4}, {{}, {}}, {0, 0.5}), "");
  what = error_of({0, 1e-4, 2e-4}, {{}, {}, {}}, {0, 0.5, 2.5});
  EXPECT_TRUE(has(what, "rows 2 and 3") && has(what, "(0 m in 1e-04 s)") &&
              has(what, "skin / (2 dt) = 125"))
      << what;
}

// Save at step N, load into a fresh world of the same bodies, continue: the same state as the
// run that did not stop (free body with grains; servo plate with grains).
TEST(MotionCheckpoint, FreeAndServoBodiesContinueBitForBit) {
  const auto check = [](auto make) {
    World a = make();
    a.run(3000);
    std::stringstream buf;
    a.save(buf);
    World b = make();
    b.load(buf);
    EXPECT_EQ(a.state_checksum(), b.state_checksum());
    a.run(3000);
    b.run(3000);
    EXPECT_EQ(a.state_checksum(), b.state_checksum());
    for (std::size_t k = 0; k < a.bodies.size(); ++k) {
      EXPECT_EQ(a.bodies[k].reference, b.bodies[k].reference);
      EXPECT_EQ(a.bodies[k].motion.angular_momentum, b.bodies[k].motion.angular_momentum);
      EXPECT_EQ(a.bodies[k].motion.error_integral, b.bodies[k].motion.error_integral);
    }
  };
  check([] { return testing::free_ball_in_cloud(4, 0.5, 0.5); });
  check([] { return testing::servo_plate_on_grains(0.5, 0.05, 1.0, 100.0); });
  // A free cone: its reference (centre of mass) is apart from the shape's anchor (the base).
  check([] {
    World w = testing::free_ball_in_cloud(3, 0.5, 0.5);
    Body& b = w.bodies[0];
    const Cone cone{b.reference - Vec3{1e-3, 0, 0}, 4e-3, 8e-3};
    const MassProperties m = mass_properties(cone, testing::kDensity);
    b.shape = cone;
    b.reference = cone.center + m.center_offset;
    b.motion.free = free_body(m);
    b.extent = extent_about(b.shape, b.reference);
    return w;
  });
}

// A free ball in a cloud of 729 grains (more than the World's threshold for threads) and a
// servo plate: the same state on 1 and 2 threads.
TEST(MotionThreads, SameResultsOnOneAndTwoThreads) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  World one = testing::free_ball_in_cloud(9, 0.5, 0.5);
  one.run(3000);
  World servo_one = testing::servo_plate_on_grains(0.5, 0.05, 1.0, 0.0);
  servo_one.run(2000);
  omp_set_num_threads(2);
  World two = testing::free_ball_in_cloud(9, 0.5, 0.5);
  two.run(3000);
  World servo_two = testing::servo_plate_on_grains(0.5, 0.05, 1.0, 0.0);
  servo_two.run(2000);
  omp_set_num_threads(saved);
  EXPECT_LT(one.bodies[0].velocity.x, 0.99);  // the ball hit grains
  EXPECT_EQ(one.state_checksum(), two.state_checksum());
  EXPECT_EQ(servo_one.state_checksum(), servo_two.state_checksum());
}

}  // namespace
}  // namespace intrude
