// World-level invariants: identical results for 1 and 2 threads, checkpoints that continue bit
// for bit, and energy conservation at e = 1, mu = 0 (kinetic + gravitational + Hertz elastic).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "../support/tiny_bed.hpp"
#include "intrude/io/config.hpp"
#include "intrude/scene/bed.hpp"
#include "intrude/scene/intrusion.hpp"

namespace intrude {
namespace {

using testing::poured;
using testing::tiny_config;

// The same pour on one and on two OpenMP threads (held there: no adaptive team size).
std::pair<World, World> poured_on_one_and_two_threads(RunConfig cfg, int steps) {
  cfg.run.adapt_threads = false;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  World one = poured(cfg, steps);
  omp_set_num_threads(2);
  World two = poured(cfg, steps);
  omp_set_num_threads(saved);
  return {std::move(one), std::move(two)};
}

TEST(World, SameResultForOneAndTwoThreads) {
  const auto [one, two] = poured_on_one_and_two_threads(tiny_config(), 6000);
  EXPECT_GT(one.rebuilds(), 5u);
  EXPECT_GT(one.pair_list().pairs(), 100u);
  EXPECT_EQ(one.state_checksum(), two.state_checksum());
}

// Enough grains (about 2200) for several blocks of the contact loop and for both threads.
RunConfig medium_config() {
  return parse_run_config(
      "", "medium",
      {"particles.diameter=0.006", "container.size=[0.12, 0.10]", "container.fill_height=0.035",
       "intruders.depth=0.02", "bed.cache=false"});
}

TEST(World, SameResultForOneAndTwoThreadsOverSeveralBlocks) {
  const auto [one, two] = poured_on_one_and_two_threads(medium_config(), 10000);
  ASSERT_GT(one.particles.size(), 2048u);  // at least four blocks of 512
  EXPECT_GT(one.rebuilds(), 2u);
  EXPECT_EQ(one.state_checksum(), two.state_checksum());
}

// Which thread runs which blocks follows the threads' measured speed; the results must not
// depend on it. Two threads with the even split and with a lopsided one (thread 0 runs one
// block, thread 1 the rest): the same state bit for bit.
// The grains of `cfg` inserted and set up, on the team size of the caller (not adapted).
World inserted_on_fixed_team(RunConfig cfg) {
  cfg.run.adapt_threads = false;
  World w = make_container(cfg);
  insert_particles(w, cfg, particle_count_for(cfg));
  w.setup();
  return w;
}

TEST(World, SameResultForAnyBlockSplit) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  World even = inserted_on_fixed_team(medium_config());
  World lopsided = inserted_on_fixed_team(medium_config());
  const std::size_t nblocks = even.block_split().empty() ? 0 : even.block_split().back();
  ASSERT_GE(nblocks, 4u);
  even.set_block_split({0, nblocks / 2, nblocks});
  lopsided.set_block_split({0, 1, nblocks});
  even.run(3000);
  lopsided.run(3000);
  omp_set_num_threads(saved);
  EXPECT_GT(even.rebuilds(), 1u);
  EXPECT_EQ(even.state_checksum(), lopsided.state_checksum());
}

// The team size may change between any two steps (sim/thread_governor.hpp), also between an
// unfinished step and the next, which does its kick: the same state as on two threads
// throughout, bit for bit.
TEST(World, SameResultWhenTheTeamSizeChangesBetweenSteps) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  World fixed = inserted_on_fixed_team(medium_config());
  World changing = inserted_on_fixed_team(medium_config());
  constexpr int kSteps = 3000;
  fixed.run(kSteps);
  for (int s = 0; s < kSteps; ++s) {
    omp_set_num_threads((s / 7) % 2 ? 1 : 2);  // every rebuild period sees both sizes
    changing.step(s + 1 == kSteps);
  }
  omp_set_num_threads(saved);
  EXPECT_GT(fixed.rebuilds(), 1u);
  EXPECT_EQ(fixed.state_checksum(), changing.state_checksum());
}

// The contact batches filled eight pairs at a time from whole records (AVX2 or AVX-512, the
// widest this CPU has) or pair by pair: the same state bit for bit, over a pour with rebuilds,
// re-sorts and several blocks.
TEST(World, VectorGatherGivesTheSameState) {
  if (!batch_gather8_available()) GTEST_SKIP() << "this CPU (or build) has no vector gather";
  const RunConfig cfg = medium_config();
  World vector = make_container(cfg), scalar = make_container(cfg);
  insert_particles(vector, cfg, particle_count_for(cfg));
  insert_particles(scalar, cfg, particle_count_for(cfg));
  scalar.settings.vector_gather = false;
  vector.setup();
  scalar.setup();
  vector.run(6000);
  scalar.run(6000);
  EXPECT_GT(vector.rebuilds(), 2u);
  EXPECT_GT(vector.pair_list().pairs(), 2000u);
  EXPECT_EQ(vector.state_checksum(), scalar.state_checksum());
}

// Steps that leave their second half kick to the next step (World::run does, but for the last)
// give the state of finished steps bit for bit; the state is refused while a kick is pending.
TEST(World, UnfinishedStepsGiveTheSameState) {
  const RunConfig cfg = tiny_config();
  World fused = make_container(cfg), plain = make_container(cfg);
  insert_particles(fused, cfg, particle_count_for(cfg));
  insert_particles(plain, cfg, particle_count_for(cfg));
  fused.setup();
  plain.setup();
  fused.run(6000);
  for (int s = 0; s < 6000; ++s) plain.step();
  EXPECT_GT(plain.rebuilds(), 2u);
  EXPECT_EQ(fused.state_checksum(), plain.state_checksum());
  fused.step(false);
  EXPECT_TRUE(fused.kick_pending());
  EXPECT_THROW(fused.kinetic_energy(), std::logic_error);
  EXPECT_THROW(fused.state_checksum(), std::logic_error);
  std::ostringstream out;
  EXPECT_THROW(fused.save(out), std::logic_error);
  fused.finish_step();
  plain.step();
  EXPECT_EQ(fused.state_checksum(), plain.state_checksum());
}

// Newton's third law over the whole system: the contact forces on the grains (total minus
// gravity) and the reactions on the walls sum to zero, so no pair is lost or counted twice
// between the blocks of the contact loop and the reverse-list pass.
TEST(World, ContactForcesBalance) {
  const RunConfig cfg = medium_config();
  World w = poured(cfg, 10000);
  Vec3 sum{}, abs_sum{};
  std::size_t loaded = 0;
  for (std::size_t i = 0; i < w.particles.size(); ++i) {
    const Vec3 c = w.particles.force[i] - w.particles.mass[i] * w.settings.gravity;
    sum += c;
    abs_sum += Vec3{std::fabs(c.x), std::fabs(c.y), std::fabs(c.z)};
    loaded += norm(c) > 0.0;
  }
  for (const Body& b : w.bodies) sum += b.force;
  EXPECT_GT(loaded, w.particles.size() / 5);  // the first grains have landed and touch
  EXPECT_LT(std::fabs(sum.x), 1e-12 * abs_sum.x + 1e-15);
  EXPECT_LT(std::fabs(sum.y), 1e-12 * abs_sum.y + 1e-15);
  EXPECT_LT(std::fabs(sum.z), 1e-12 * abs_sum.z + 1e-15);
}

// The compacted column: no overlaps left (brute force over all pairs), every grain inside the
// container, the column shortened to about the insertion/target ratio, the same on every call.
TEST(Bed, CompactColumnRemovesOverlaps) {
  const RunConfig cfg = tiny_config();
  auto compacted = [&](double phi, int& sweeps) {
    World w = make_container(cfg);
    insert_particles(w, cfg, particle_count_for(cfg));
    sweeps = compact_column(w, cfg, phi);
    return w;
  };
  World loose = make_container(cfg);
  insert_particles(loose, cfg, particle_count_for(cfg));
  double top0 = 0.0;
  for (const Vec3& x : loose.particles.position) top0 = std::max(top0, x.z);
  int sweeps = 0;
  const World w = compacted(0.55, sweeps);
  const Particles& p = w.particles;
  const double d = cfg.particles.diameter, r = 0.5 * d;
  EXPECT_GT(sweeps, 0);  // the scaled column had overlaps to resolve
  double worst = 0.0, top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    top = std::max(top, p.position[i].z);
    EXPECT_GE(p.position[i].x, r);
    EXPECT_LE(p.position[i].x, cfg.container.size_x - r);
    EXPECT_GE(p.position[i].y, r);
    EXPECT_LE(p.position[i].y, cfg.container.size_y - r);
    EXPECT_GE(p.position[i].z, r);
    for (std::size_t j = i + 1; j < p.size(); ++j)
      worst = std::max(worst, 2.0 * r - norm(p.position[i] - p.position[j]));
  }
  EXPECT_LE(worst, 1e-6 * d);
  const double expected = r + (top0 - r) * cfg.bed.insertion_packing_fraction / 0.55;
  EXPECT_NEAR(top, expected, 0.1 * expected);
  int again = 0;
  EXPECT_EQ(compacted(0.55, again).particles.position, p.position);
  EXPECT_EQ(again, sweeps);
}

// Recording the per-pair forces only on the last step changes nothing in the dynamics, and the
// recorded forces of the touching pairs are those of a world that recorded them every step.
TEST(World, PairForcesRecordedOnDemand) {
  const RunConfig cfg = tiny_config();
  World always = poured(cfg, 1);
  World on_demand = poured(cfg, 1);
  on_demand.record_pair_forces = false;
  always.run(11999);
  on_demand.run(11998);
  on_demand.record_pair_forces = true;
  on_demand.run(1);
  EXPECT_EQ(always.state_checksum(), on_demand.state_checksum());
  std::size_t touching = 0;
  for_each_overlap(always.pair_list(), always.particles.position, always.particles.radius,
                   [&](std::size_t, std::uint32_t, std::uint32_t k, const Vec3&, double, double) {
                     ++touching;
                     EXPECT_EQ(always.pair_force(k), on_demand.pair_force(k));
                     EXPECT_GT(norm(always.pair_force(k)), 0.0);
                   });
  EXPECT_GT(touching, 50u);
}

TEST(World, CheckpointContinuesBitForBit) {
  const RunConfig cfg = tiny_config();
  World a = poured(cfg, 3000);
  std::stringstream buf;
  a.save(buf);
  World b = make_container(cfg);
  b.load(buf);
  EXPECT_EQ(a.state_checksum(), b.state_checksum());
  a.run(2000);
  b.run(2000);
  EXPECT_EQ(a.state_checksum(), b.state_checksum());
  // And with rods added to both (the intrusion starts from a loaded bed this way).
  add_rods(a, cfg);
  add_rods(b, cfg);
  a.run(500);
  b.run(500);
  EXPECT_EQ(a.state_checksum(), b.state_checksum());
}

TEST(World, TruncatedCheckpointIsAnError) {
  const RunConfig cfg = tiny_config();
  World a = poured(cfg, 10);
  std::stringstream buf;
  a.save(buf);
  std::string s = buf.str();
  std::stringstream cut(s.substr(0, s.size() / 2));
  World b = make_container(cfg);
  EXPECT_THROW(b.load(cut), std::runtime_error);
}

// Total energy: kinetic (translation + rotation) + m g z + elastic 8/15 Y* sqrt(R*) delta^(5/2)
// per contact (the Hertz potential), for particles and walls.
double total_energy(const World& w) {
  double e = w.kinetic_energy();
  const Particles& p = w.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    e -= p.mass[i] * dot(w.settings.gravity, p.position[i]);
  const PairList& l = w.pair_list();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
      const std::uint32_t j = l.partner[k];
      const double overlap = p.radius[i] + p.radius[j] - norm(p.position[i] - p.position[j]);
      if (overlap <= 0) continue;
      const double reff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
      e += 8.0 / 15.0 * w.materials.pair(0, 0).effective_youngs * std::sqrt(reff) *
           std::pow(overlap, 2.5);
    }
  for (const Body& b : w.bodies)
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double overlap = p.radius[i] - closest_point(b.shape, p.position[i]).distance;
      if (overlap > 0)
        e += 8.0 / 15.0 * w.materials.pair(0, 1).effective_youngs * std::sqrt(p.radius[i]) *
             std::pow(overlap, 2.5);
    }
  return e;
}

TEST(World, EnergyIsConservedWhenElasticAndFrictionless) {
  RunConfig cfg = tiny_config({"particles.restitution=1", "particles.friction=0"});
  World w = make_container(cfg);
  insert_particles(w, cfg, 300);
  // Random initial velocities so that many collisions happen quickly.
  for (std::size_t i = 0; i < w.particles.size(); ++i)
    w.particles.velocity[i] = {0.3 * std::sin(1.7 * i), 0.3 * std::cos(2.3 * i), -0.2};
  w.settings.timestep = 1e-6;
  w.setup();
  const double e0 = total_energy(w);
  const double ke0 = w.kinetic_energy();
  w.run(40000);
  const double e1 = total_energy(w);
  // Many particle and wall collisions happened (kinetic energy was redistributed) ...
  EXPECT_GT(w.rebuilds(), 10u);
  EXPECT_NE(w.kinetic_energy(), ke0);
  // ... and the total is conserved to the integrator accuracy at dt = T_Rayleigh/240 (seen: below
  // 1e-6).
  RecordProperty("relative_energy_change", std::to_string(e1 / e0 - 1.0));
  EXPECT_NEAR(e1 / e0, 1.0, 1e-4);
}

TEST(World, DissipativeBedLosesEnergy) {
  const RunConfig cfg = tiny_config();
  World w = make_container(cfg);
  insert_particles(w, cfg, 300);
  w.setup();
  const double e0 = total_energy(w);
  w.run(20000);
  EXPECT_LT(total_energy(w), e0);
}

}  // namespace
}  // namespace intrude
