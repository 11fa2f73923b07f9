// The whole bed preparation with bed.method = "deposit" against a pour of the same container:
// the same criterion is reached in fewer steps, at the same packing fraction. (An integration
// test of prepare_bed: the pour takes ~50 000 steps, so it is not run again under the sanitizers.)
#include <gtest/gtest.h>

#include "../support/deposit_box.hpp"
#include "intrude/io/config.hpp"
#include "intrude/scene/bed.hpp"

namespace intrude {
namespace {

using testing::deposit_box;

// The whole preparation: deposited, compressed and settled by the same criterion as a pour,
// in fewer steps, to a bed of the same packing fraction.
TEST(Deposit, PreparedBedSettlesLikeAPour) {
  const RunConfig deposit = deposit_box(14, 8);
  const RunConfig pour =
      deposit_box(14, 8, {"bed.method=pour", "bed.compact_packing_fraction=0.55"});
  World a = make_container(deposit), b = make_container(pour);
  const BedStats da = prepare_bed(a, deposit, {});
  const BedStats db = prepare_bed(b, pour, {});
  EXPECT_LT(da.energy_ratio, deposit.bed.settle_energy_ratio);
  EXPECT_LT(da.steps, db.steps);
  EXPECT_NEAR(da.packing_fraction, db.packing_fraction, 0.015);
}

}  // namespace
}  // namespace intrude
