// A square container of 6 mm grains with bed.method = "deposit", for the deposition tests.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "intrude/io/config.hpp"

namespace intrude::testing {

// Side size_over_d d, filled to fill_over_d d; `extra` overrides (a particles.diameter_min/max
// range replaces the single diameter).
inline RunConfig deposit_box(double size_over_d, double fill_over_d,
                             const std::vector<std::string>& extra = {}) {
  const double d = 0.006;
  std::vector<std::string> o{"particles.diameter=0.006",
                             "container.size=[" + std::to_string(size_over_d * d) + "," +
                                 std::to_string(size_over_d * d) + "]",
                             "container.fill_height=" + std::to_string(fill_over_d * d),
                             "intruders.depth=" + std::to_string(0.5 * fill_over_d * d),
                             "intruders.gap_over_d=1",
                             "bed.method=deposit",
                             "bed.cache=false"};
  o.insert(o.end(), extra.begin(), extra.end());
  if (std::any_of(extra.begin(), extra.end(),
                  [](const std::string& e) { return e.starts_with("particles.diameter_min"); }))
    o.erase(o.begin());
  return parse_run_config("", "deposit", o);
}

}  // namespace intrude::testing
