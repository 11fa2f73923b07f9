// Mesh bodies in the step: a grain bouncing off a mesh box (a face, an edge, a corner; faces
// split into many triangles) has the rebound of the analytic box (the DEM-Engine issue where the
// two differ), and a grain sliding across a mesh face keeps one contact and its tangential
// spring from triangle to triangle, as on the analytic face.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>

#include "../support/scenes.hpp"
#include "intrude/sim/world.hpp"

namespace intrude {
namespace {

constexpr double kR = 1e-3;
const Vec3 kHalf{0.01, 0.006, 0.004};
const Vec3 kCentre{0.1, 0.2, 0.3};

struct Outcome {
  Vec3 x, v, w;
  double max_contacts = 0;  // largest number of boundary contacts the grain had at once
};

// One grain and the box (analytic or a mesh of 4 x 4 divisions per face).
World grain_world(bool mesh, const Vec3& start, const Vec3& velocity, const Vec3& spin,
                  double friction, const Vec3& gravity) {
  World w = testing::two_material_world(2500.0, 5e6, 0.3, 0.5, friction);
  w.settings.timestep = 1e-6;
  w.settings.gravity = gravity;
  Body b;
  b.material = 1;
  b.reference = kCentre;
  if (mesh)
    b.shape = MeshShape{kCentre, std::make_shared<TriangleMesh>(make_box_mesh(kHalf, 4))};
  else
    b.shape = Prism{kCentre, kHalf};
  w.bodies.push_back(b);
  w.particles.add(start, velocity, spin, kR, 2500.0, 0);
  return w;
}

// The same, stepped for `time`.
Outcome run_grain(bool mesh, const Vec3& start, const Vec3& velocity, const Vec3& spin,
                  double friction, const Vec3& gravity, double time) {
  World w = grain_world(mesh, start, velocity, spin, friction, gravity);
  Outcome o;
  const auto steps = static_cast<std::uint64_t>(std::llround(time / w.settings.timestep));
  for (std::uint64_t s = 0; s < steps; ++s) {
    w.step();
    double n = 0;
    for (const Vec3& f : w.boundary_forces()) n += norm2(f) > 0.0;
    o.max_contacts = std::max(o.max_contacts, n);
  }
  o.x = w.particles.position[0];
  o.v = w.particles.velocity[0];
  o.w = w.particles.angular_velocity[0];
  return o;
}

Outcome bounce(bool mesh, const Vec3& start, const Vec3& velocity, double friction, double time,
               const Vec3& spin = {}) {
  return run_grain(mesh, start, velocity, spin, friction, {}, time);
}

void expect_same(const Outcome& a, const Outcome& b, double tol) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a.x[k], b.x[k], tol * 1e-3) << k;
    EXPECT_NEAR(a.v[k], b.v[k], tol) << k;
    EXPECT_NEAR(a.w[k], b.w[k], tol * 1e3) << k;
  }
  EXPECT_EQ(a.max_contacts, 1);
  EXPECT_EQ(b.max_contacts, 1);
}

// Oblique hits with friction on a face (over a vertex shared by split triangles), on an edge
// and on a corner: the rebound of the mesh box equals the analytic one to round-off.
TEST(MeshBody, ReboundOffAMeshBoxIsTheAnalyticBoxs) {
  const Vec3 top = kCentre + Vec3{0.0025, 0.0015, kHalf.z + kR + 2e-4};  // over a shared vertex
  const Vec3 edge = kCentre + Vec3{0.003, kHalf.y + 0.7e-3 + 1e-4, kHalf.z + 0.7e-3 + 1e-4};
  const Vec3 corner = kCentre + kHalf + Vec3{0.6e-3, 0.6e-3, 0.6e-3};
  struct Case {
    Vec3 x, v;
  } cases[] = {{top, {0.3, -0.2, -1.0}}, {edge, {0.2, -0.6, -0.6}}, {corner, {-0.5, -0.5, -0.5}}};
  for (const Case& c : cases) {
    const Outcome analytic = bounce(false, c.x, c.v, 0.5, 2e-3, {5, 0, 0});
    const Outcome meshed = bounce(true, c.x, c.v, 0.5, 2e-3, {5, 0, 0});
    EXPECT_GT(norm(analytic.v - c.v), 0.1);  // it did bounce
    expect_same(analytic, meshed, 1e-9);
  }
}

// Sliding along the top face across many triangles (4 x 4 divisions: 8 triangle edges crossed)
// under gravity: one contact throughout, and the friction (spring carried over the edges) gives
// the analytic face's motion.
const Vec3 kSlideStart = kCentre + Vec3{-0.008, -0.001, kHalf.z + kR - 1e-6};

// A grain set sliding along the top face of the box (mesh or analytic) under gravity.
World slide_world(bool mesh) {
  return grain_world(mesh, kSlideStart, {0.4, 0.1, 0.0}, {}, 0.3, {0, 0, -9.81});
}

TEST(MeshBody, SlidingAcrossTrianglesKeepsOneContactAndItsSpring) {
  const Vec3 start = kSlideStart;
  const auto slide = [&](bool mesh) {
    return run_grain(mesh, start, {0.4, 0.1, 0.0}, {}, 0.3, {0, 0, -9.81}, 0.03);
  };
  const Outcome analytic = slide(false), meshed = slide(true);
  EXPECT_GT(analytic.x.x - start.x, 0.01);  // crossed at least four triangle columns
  expect_same(analytic, meshed, 1e-9);
}

// The warm-start hints are not checkpointed: a run restored mid-slide (its grain on the mesh,
// its list without hints) continues bit for bit as the run that did not stop.
TEST(MeshBody, CheckpointedSlideContinuesBitForBit) {
  const auto world = [] { return slide_world(true); };
  World straight = world();
  for (int s = 0; s < 6000; ++s) straight.step();
  World first = world();
  for (int s = 0; s < 3000; ++s) first.step();
  std::stringstream file;
  first.save(file);
  World resumed = world();
  resumed.load(file);
  for (int s = 0; s < 3000; ++s) resumed.step();
  EXPECT_EQ(resumed.state_checksum(), straight.state_checksum());
  EXPECT_GT(norm2(resumed.bodies[0].force), 0.0);  // still in contact
}

}  // namespace
}  // namespace intrude
