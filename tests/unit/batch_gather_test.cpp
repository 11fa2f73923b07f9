// The eight-lane batch gather and the split (whole records transposed in registers), with each
// vector code this CPU runs (AVX2, AVX-512), against the scalar code they replace, bit for bit:
// random records, owners that repeat as in a half list, partners that repeat within a group,
// and pairs at the very end of the spring array (the partial loads must not read past it; ASan
// builds have the scalar code only, and these tests then skip).
#include "intrude/contact/batch_gather.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <vector>

namespace intrude {
namespace {

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// The vector codes this CPU (and build) runs, narrowest first.
std::vector<GatherIsa> vector_isas() {
  std::vector<GatherIsa> v;
  const GatherIsa best = batch_gather_isa();
  if (best == GatherIsa::kAvx2 || best == GatherIsa::kAvx512) v.push_back(GatherIsa::kAvx2);
  if (best == GatherIsa::kAvx512) v.push_back(GatherIsa::kAvx512);
  return v;
}

const char* isa_name(GatherIsa isa) { return isa == GatherIsa::kAvx512 ? "AVX-512" : "AVX2"; }

TEST(BatchGather, LanesEqualTheScalarGather) {
  if (vector_isas().empty()) GTEST_SKIP() << "this CPU (or build) has no vector gather";
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = 37, pairs = 61;
  std::vector<GrainShape> shape(n);
  std::vector<GrainMotion> motion(n);
  for (std::size_t i = 0; i < n; ++i) {
    shape[i] = {u(rng), u(rng), u(rng), 1.0 + u(rng)};
    motion[i] = {{u(rng), u(rng), u(rng)},
                 {u(rng), u(rng), u(rng)},
                 2.0 + u(rng),
                 static_cast<std::uint32_t>(i % 3)};
  }
  std::vector<std::uint32_t> owner(pairs), partner(pairs);
  std::vector<Vec3> spring(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    owner[k] = static_cast<std::uint32_t>(k / 3);  // owners ascend, ~3 pairs each
    partner[k] = static_cast<std::uint32_t>((k * 7) % 5 + owner[k] + 1);  // partners repeat
    spring[k] = {u(rng), u(rng), u(rng)};
  }
  // Groups of eight pairs in list order, the last one ending at the last pair.
  std::vector<std::uint32_t> pair;
  for (std::uint32_t k = 0; k < 48; k += 2) pair.push_back(k);
  for (std::uint32_t k = pairs - 16; k < pairs; ++k) pair.push_back(k);
  ASSERT_EQ(pair.size() % 8, 0u);
  ASSERT_EQ(pair.back(), pairs - 1);

  for (GatherIsa isa : vector_isas()) {
    HertzBatch b;
    for (std::size_t g = 0; g < pair.size(); g += 8) {
      const std::size_t s = 3 + g % 40;  // lanes not aligned to the vector width
      batch_gather8(b, s, pair.data() + g, owner.data(), partner.data(), shape.data(),
                    motion.data(), spring.data(), isa);
      for (std::size_t q = 0; q < 8; ++q) {
        const std::uint32_t k = pair[g + q], i = owner[k], j = partner[k];
        const std::size_t l = s + q;
        SCOPED_TRACE(testing::Message() << isa_name(isa) << " pair " << k << " lane " << l);
        EXPECT_EQ(b.pair[l], k);
        EXPECT_EQ(b.owner[l], i);
        EXPECT_EQ(b.partner[l], j);
        EXPECT_TRUE(same_bits(b.dx[l], shape[i].x - shape[j].x));
        EXPECT_TRUE(same_bits(b.dy[l], shape[i].y - shape[j].y));
        EXPECT_TRUE(same_bits(b.dz[l], shape[i].z - shape[j].z));
        EXPECT_TRUE(same_bits(b.ri[l], shape[i].r));
        EXPECT_TRUE(same_bits(b.rj[l], shape[j].r));
        EXPECT_TRUE(same_bits(b.mi[l], motion[i].mass));
        EXPECT_TRUE(same_bits(b.mj[l], motion[j].mass));
        EXPECT_TRUE(same_bits(b.rvx[l], motion[i].velocity.x - motion[j].velocity.x));
        EXPECT_TRUE(same_bits(b.rvy[l], motion[i].velocity.y - motion[j].velocity.y));
        EXPECT_TRUE(same_bits(b.rvz[l], motion[i].velocity.z - motion[j].velocity.z));
        EXPECT_TRUE(same_bits(b.wix[l], motion[i].angular_velocity.x));
        EXPECT_TRUE(same_bits(b.wiy[l], motion[i].angular_velocity.y));
        EXPECT_TRUE(same_bits(b.wiz[l], motion[i].angular_velocity.z));
        EXPECT_TRUE(same_bits(b.wjx[l], motion[j].angular_velocity.x));
        EXPECT_TRUE(same_bits(b.wjy[l], motion[j].angular_velocity.y));
        EXPECT_TRUE(same_bits(b.wjz[l], motion[j].angular_velocity.z));
        EXPECT_TRUE(same_bits(b.sx[l], spring[k].x));
        EXPECT_TRUE(same_bits(b.sy[l], spring[k].y));
        EXPECT_TRUE(same_bits(b.sz[l], spring[k].z));
      }
    }
  }
}

// The candidate split, eight pairs at a time, against the pair-by-pair split: the same touching
// and apart lists in the same order, for random distances around r_i + r_j (some exactly at it)
// and a range that is not a multiple of eight.
TEST(BatchGather, SplitEqualsThePairByPairSplit) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t n = 200, pairs = 1003;
  std::vector<GrainShape> shape(n);
  std::vector<GrainMotion> motion(n);
  // Centres in a 3 mm cube, radii 0.5-1 mm: about half of the pairs touch.
  for (std::size_t i = 0; i < n; ++i)
    shape[i] = {3e-3 * u(rng), 3e-3 * u(rng), 3e-3 * u(rng), 0.5e-3 + 0.5e-3 * u(rng)};
  std::vector<std::uint32_t> owner(pairs), partner(pairs);
  std::vector<Vec3> spring(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    owner[k] = static_cast<std::uint32_t>(k / 6);
    partner[k] = static_cast<std::uint32_t>(owner[k] + 1 + k % 7);
  }
  // Some partners exactly r_i + r_j away along x (in or out by the last bit, both splits alike).
  for (std::size_t k = 0; k < pairs; k += 42) {
    const std::uint32_t i = owner[k], j = partner[k];
    shape[j] = {shape[i].x + shape[i].r + shape[j].r, shape[i].y, shape[i].z, shape[j].r};
  }
  // The flags of the last split: random, so that about a quarter of the pairs separate now.
  std::vector<std::uint8_t> was(pairs);
  for (auto& f : was) f = u(rng) < 0.5;
  struct Split {
    std::vector<std::uint32_t> touching, apart, separated;
    std::vector<std::uint8_t> flags;
  };
  const auto split = [&](GatherIsa isa) {
    Split r{std::vector<std::uint32_t>(pairs + 16), std::vector<std::uint32_t>(pairs + 16),
            std::vector<std::uint32_t>(pairs + 16), was};
    std::uint32_t nt = 0, na = 0, ns_all = 0;
    for (std::uint32_t kb = 0; kb < pairs; kb += 64) {
      const std::uint32_t ke = std::min<std::uint32_t>(kb + 64, pairs);
      std::uint32_t ns = 0;  // per chunk, as World uses it
      split_candidates(isa, kb, ke, 64, pairs - 1, owner.data(), partner.data(), shape.data(),
                       motion.data(), spring.data(), r.flags.data(), r.touching.data(), nt,
                       r.apart.data(), na, r.separated.data() + ns_all, ns);
      ns_all += ns;
    }
    r.touching.resize(nt), r.apart.resize(na), r.separated.resize(ns_all);
    return r;
  };
  const Split ref = split(GatherIsa::kScalar);
  ASSERT_EQ(ref.touching.size() + ref.apart.size(), pairs);
  EXPECT_GT(ref.touching.size(), pairs / 10);
  EXPECT_GT(ref.apart.size(), pairs / 10);
  EXPECT_GT(ref.separated.size(), pairs / 10);
  for (GatherIsa isa : vector_isas()) {
    SCOPED_TRACE(isa_name(isa));
    const Split v = split(isa);
    EXPECT_EQ(v.touching, ref.touching);
    EXPECT_EQ(v.apart, ref.apart);
    EXPECT_EQ(v.separated, ref.separated);
    EXPECT_EQ(v.flags, ref.flags);
  }
  // After the split the flags say whether each pair touches; separated are the pairs that
  // touched at the last split and are apart at this one.
  std::vector<std::uint8_t> flags(pairs, 0);
  for (std::uint32_t k : ref.touching) flags[k] = 1;
  EXPECT_EQ(ref.flags, flags);
  std::vector<std::uint32_t> gone;
  for (std::uint32_t k : ref.apart)
    if (was[k]) gone.push_back(k);
  EXPECT_EQ(ref.separated, gone);
  // The reference split is the definition: touching iff norm2(x_i - x_j) < (r_i + r_j)^2.
  for (std::uint32_t k : ref.touching) {
    const GrainShape &a = shape[owner[k]], &b = shape[partner[k]];
    const double rs = a.r + b.r;
    EXPECT_LT(norm2(Vec3{a.x - b.x, a.y - b.y, a.z - b.z}), rs * rs);
  }
}

}  // namespace
}  // namespace intrude
