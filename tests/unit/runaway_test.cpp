// Runaway states: a grain or body that is not finite or has left its container stops the run
// (intrusion and bodies every checkpoint_every steps, `intrude simulate` at its output rows)
// with an error naming the time, the step and the first grain by id.
#include "intrude/scene/runaway.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "intrude/io/config.hpp"
#include "intrude/io/scene_file.hpp"
#include "intrude/scene/bed.hpp"
#include "intrude/scene/bodies.hpp"
#include "intrude/scene/intrusion.hpp"

namespace intrude {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

const char* kTiny =
    "[particles]\ndiameter = 0.006\n[container]\nsize = [0.06, 0.05]\nfill_height = 0.045\n"
    "[intruders]\ndepth = 0.025\ngap_over_d = 1\n";

// A container of `cfg` with a layer of grains at rest on its floor, ready to step.
World layer(const RunConfig& cfg) {
  World w = make_container(cfg);
  const double r = 0.5 * cfg.particles.diameter;
  for (double x = 2 * r; x < cfg.container.size_x - 2 * r; x += 2.5 * r)
    for (double y = 2 * r; y < cfg.container.size_y - 2 * r; y += 2.5 * r)
      w.particles.add({x, y, r}, {}, {}, r, cfg.particles.density, 0);
  w.setup();
  return w;
}

// The slot of the grain with id `id`.
std::size_t slot_of(const World& w, std::uint32_t id) {
  for (std::size_t k = 0; k < w.particles.size(); ++k)
    if (w.particles.id[k] == id) return k;
  return w.particles.size();
}

std::string message_of(const std::function<void()>& run) {
  try {
    run();
  } catch (const RunawayError& e) {
    return e.what();
  }
  return "no RunawayError";
}

TEST(Runaway, NamesTheFirstGrainById) {
  Particles p;
  for (int i = 0; i < 5; ++i) p.add({0.01 * i, 0.0, 0.0}, {}, {}, 1e-3, 1000.0, 0);
  EXPECT_EQ(runaway_grain(p), "");
  p.permute({4, 3, 2, 1, 0});  // slot 0 holds id 4
  p.velocity[0].y = kNan;      // id 4
  p.position[3].z = -kNan;     // id 1
  const std::string what = runaway_grain(p);
  EXPECT_NE(what.find("grain 1 at"), std::string::npos) << what;
  // Outside the bounds, finite: said so.
  Particles q;
  q.add({0.5, 0.0, 0.0}, {}, {}, 1e-3, 1000.0, 0);
  GrainBounds box;
  box.hi.x = 0.1;
  const std::string out = runaway_grain(q, box);
  EXPECT_NE(out.find("grain 0 at (0.5, 0, 0) m"), std::string::npos) << out;
  EXPECT_NE(out.find("outside the container"), std::string::npos) << out;
  // A velocity alone is not looked at (the next drift makes the position so).
  q.velocity[0].x = std::numeric_limits<double>::infinity();
  EXPECT_EQ(runaway_grain(q), "");
  q.position[0].y = kNan;
  EXPECT_NE(runaway_grain(q).find("moving at (inf, 0, 0) m/s"), std::string::npos);
}

TEST(Runaway, IntrusionStopsAtTheFirstCheckAndNamesTimeStepAndGrain) {
  const RunConfig cfg = parse_run_config(kTiny, "tiny");
  World w = layer(cfg);
  const Rods rods = add_rods(w, cfg);
  w.particles.velocity[slot_of(w, 7)] = {0.0, kNan, 0.0};
  const std::string msg = message_of([&] { run_intrusion(w, cfg, rods, 0.006, {}, {}, 10); });
  EXPECT_NE(msg.find("the intrusion ran away at t = 5e-05 s (step 10): grain 7 at"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("intrusion.checkpoint"), std::string::npos) << msg;
  EXPECT_NE(msg.find("resumes from it"), std::string::npos) << msg;
  // A grain put beyond a wall (and shot off by it) is a runaway too.
  World w2 = layer(cfg);
  const Rods rods2 = add_rods(w2, cfg);
  w2.particles.position[slot_of(w2, 3)].x = 1.0;
  const std::string out = message_of([&] { run_intrusion(w2, cfg, rods2, 0.006, {}, {}, 10); });
  EXPECT_NE(out.find("grain 3 at ("), std::string::npos) << out;
  EXPECT_NE(out.find("(outside the container)"), std::string::npos) << out;
}

TEST(Runaway, BodiesStopAndNameTheGrain) {
  const RunConfig cfg = parse_run_config(
      std::string(kTiny).substr(0, std::string(kTiny).find("[intruders]")) +
          "[run]\nduration = 1e-3\n[[intruders]]\nshape = \"sphere\"\nradius = 0.005\n"
          "position = [0.03, 0.025, 0.01]\nvelocity = [0, 0, -1]\n",
      "tiny");
  World w = layer(cfg);
  const PlacedBodies placed = add_bodies(w, cfg, 0.006);
  w.particles.position[slot_of(w, 2)].z = kNan;
  const std::string msg = message_of([&] { run_bodies(w, cfg, placed, 0.006, {}, {}, {}, 10); });
  EXPECT_NE(msg.find("the run of the bodies ran away at t = 5e-05 s (step 10): grain 2 at"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("bodies.checkpoint"), std::string::npos) << msg;
}

TEST(Runaway, BedPreparationStopsAtASettlingCheck) {
  const RunConfig cfg = parse_run_config(kTiny, "tiny");
  World w = layer(cfg);  // as if loaded from a bed checkpoint, in the pour
  w.particles.position[slot_of(w, 5)].z = kNan;
  BedResume resume;
  bool checkpointed = false;
  const std::string msg = message_of([&] {
    prepare_bed(
        w, cfg, {}, [&](const World&, const BedResume&) { checkpointed = true; }, &resume);
  });
  EXPECT_NE(msg.find("the bed preparation (phase pour) ran away at t = 0.002 s (step 400): "
                     "grain 5 at"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("resumes from it"), std::string::npos) << msg;
  EXPECT_FALSE(checkpointed);  // the state that failed is not checkpointed
}

TEST(Runaway, SceneStopsAtAnOutputRow) {
  Scene sc = load_scene(INTRUDE_SOURCE_DIR "/examples/verify/head_on_particles.toml");
  sc.world.particles.velocity[1].x = kNan;
  std::ostringstream out;
  const std::string msg = message_of([&] { run_scene(sc, out); });
  EXPECT_NE(msg.find("the scene ran away at t = 2.5e-06 s (step 25): grain 1 at"),
            std::string::npos)
      << msg;
}

}  // namespace
}  // namespace intrude
