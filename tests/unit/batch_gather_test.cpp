// The eight-lane batch gather (whole records transposed in registers) against the scalar
// gather it replaces, bit for bit: random records, owners that repeat as in a half list,
// partners that repeat within a group, and pairs at the very end of the spring array (the
// masked loads must not read past it; ASan builds take the scalar path).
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

TEST(BatchGather, LanesEqualTheScalarGather) {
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

  HertzBatch b;
  for (std::size_t g = 0; g < pair.size(); g += 8) {
    const std::size_t s = 3 + g % 40;  // lanes not aligned to the vector width
    batch_gather8(b, s, pair.data() + g, owner.data(), partner.data(), shape.data(), motion.data(),
                  spring.data());
    for (std::size_t q = 0; q < 8; ++q) {
      const std::uint32_t k = pair[g + q], i = owner[k], j = partner[k];
      const std::size_t l = s + q;
      SCOPED_TRACE(testing::Message() << "pair " << k << " lane " << l);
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
  std::vector<std::uint32_t> t_vec(pairs + 16), a_vec(pairs + 16), t_ref(pairs + 16),
      a_ref(pairs + 16), s_vec(pairs + 16), s_ref(pairs + 16);
  // The flags of the last split: random, so that about a quarter of the pairs separate now.
  std::vector<std::uint8_t> was(pairs);
  for (auto& f : was) f = u(rng) < 0.5;
  std::vector<std::uint8_t> f_vec = was, f_ref = was;
  std::uint32_t nt_vec = 0, na_vec = 0, nt_ref = 0, na_ref = 0, ns_vec = 0, ns_ref = 0;
  for (std::uint32_t kb = 0; kb < pairs; kb += 64) {
    const std::uint32_t ke = std::min<std::uint32_t>(kb + 64, pairs);
    std::uint32_t ns = 0;  // per chunk, as World uses it
    split_candidates(true, kb, ke, 64, pairs - 1, owner.data(), partner.data(), shape.data(),
                     motion.data(), spring.data(), f_vec.data(), t_vec.data(), nt_vec, a_vec.data(),
                     na_vec, s_vec.data() + ns_vec, ns);
    ns_vec += ns;
    ns = 0;
    split_candidates(false, kb, ke, 64, pairs - 1, owner.data(), partner.data(), shape.data(),
                     motion.data(), spring.data(), f_ref.data(), t_ref.data(), nt_ref, a_ref.data(),
                     na_ref, s_ref.data() + ns_ref, ns);
    ns_ref += ns;
  }
  ASSERT_EQ(nt_vec + na_vec, pairs);
  EXPECT_GT(nt_ref, pairs / 10);
  EXPECT_GT(na_ref, pairs / 10);
  EXPECT_GT(ns_ref, pairs / 10);
  ASSERT_EQ(nt_vec, nt_ref);
  ASSERT_EQ(na_vec, na_ref);
  ASSERT_EQ(ns_vec, ns_ref);
  t_vec.resize(nt_vec), t_ref.resize(nt_ref), a_vec.resize(na_vec), a_ref.resize(na_ref);
  s_vec.resize(ns_vec), s_ref.resize(ns_ref);
  EXPECT_EQ(t_vec, t_ref);
  EXPECT_EQ(a_vec, a_ref);
  EXPECT_EQ(s_vec, s_ref);
  EXPECT_EQ(f_vec, f_ref);
  // After the split the flags say whether each pair touches; separated are the pairs that
  // touched at the last split and are apart at this one.
  std::vector<std::uint8_t> flags(pairs, 0);
  for (std::uint32_t k : t_ref) flags[k] = 1;
  EXPECT_EQ(f_ref, flags);
  std::vector<std::uint32_t> gone;
  for (std::uint32_t k : a_ref)
    if (was[k]) gone.push_back(k);
  EXPECT_EQ(s_ref, gone);
  // The reference split is the definition: touching iff norm2(x_i - x_j) < (r_i + r_j)^2.
  for (std::uint32_t k : t_ref) {
    const GrainShape &a = shape[owner[k]], &b = shape[partner[k]];
    const double rs = a.r + b.r;
    EXPECT_LT(norm2(Vec3{a.x - b.x, a.y - b.y, a.z - b.z}), rs * rs);
  }
}

}  // namespace
}  // namespace intrude
