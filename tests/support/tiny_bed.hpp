// A small `intrude run` config (about 300 grains of 6 mm in a 6 x 5 cm box, no bed cache) and
// a world poured from it, for tests that need a real bed without preparing one.
#pragma once

#include <string>
#include <vector>

#include "intrude/io/config.hpp"
#include "intrude/scene/bed.hpp"

namespace intrude::testing {

inline RunConfig tiny_config(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> o{"particles.diameter=0.006",   "container.size=[0.06, 0.05]",
                             "container.fill_height=0.04", "intruders.depth=0.02",
                             "intruders.gap_over_d=1",     "bed.cache=false"};
  o.insert(o.end(), extra.begin(), extra.end());
  return parse_run_config("", "tiny", o);
}

// Inserted and poured for `steps` steps (not settled).
inline World poured(const RunConfig& cfg, int steps) {
  World w = make_container(cfg);
  insert_particles(w, cfg, particle_count_for(cfg));
  w.setup();
  w.run(steps);
  return w;
}

}  // namespace intrude::testing
