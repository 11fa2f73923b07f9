// The whole bed preparation with bed.method = "deposit" against a pour of the same container:
// the same criterion is reached in fewer steps, at the same packing fraction. (An integration
// test of prepare_bed: the pour takes ~50 000 steps, so it is not run again under the sanitizers.)
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "intrude/io/config.hpp"
#include "intrude/scene/bed.hpp"

namespace intrude {
namespace {

RunConfig box_config(double size_over_d, double fill_over_d,
                     const std::vector<std::string>& extra = {}) {
  const double d = 0.006;
  std::vector<std::string> o{"particles.diameter=0.006",
                             "container.size=[" + std::to_string(size_over_d * d) + "," +
                                 std::to_string(size_over_d * d) + "]",
                             "container.fill_height=" + std::to_string(fill_over_d * d),
                             "intruders.depth=" + std::to_string(0.5 * fill_over_d * d),
                             "intruders.gap_over_d=1", "bed.method=deposit", "bed.cache=false"};
  o.insert(o.end(), extra.begin(), extra.end());
  return parse_run_config("", "deposit", o);
}

// The whole preparation: deposited, compressed and settled by the same criterion as a pour,
// in fewer steps, to a bed of the same packing fraction.
TEST(Deposit, PreparedBedSettlesLikeAPour) {
  const RunConfig deposit = box_config(14, 8);
  const RunConfig pour = box_config(14, 8, {"bed.method=pour", "bed.compact_packing_fraction=0.55"});
  World a = make_container(deposit), b = make_container(pour);
  const BedStats da = prepare_bed(a, deposit, {});
  const BedStats db = prepare_bed(b, pour, {});
  EXPECT_LT(da.energy_ratio, deposit.bed.settle_energy_ratio);
  EXPECT_LT(da.steps, db.steps);
  EXPECT_NEAR(da.packing_fraction, db.packing_fraction, 0.015);
}

}  // namespace
}  // namespace intrude
