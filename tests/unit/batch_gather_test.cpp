// The eight-lane batch gather (whole records transposed in registers) against the scalar
// gather it replaces, bit for bit: random records, owners that repeat as in a half list,
// partners that repeat within a group, and pairs at the very end of the spring array (the
// masked loads must not read past it; ASan builds take the scalar path).
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>
#include <vector>

#include "intrude/contact/batch_gather.hpp"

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
    motion[i] = {{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, 2.0 + u(rng),
                 static_cast<std::uint32_t>(i % 3)};
  }
  std::vector<std::uint32_t> owner(pairs), partner(pairs);
  std::vector<Vec3> spring(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    owner[k] = static_cast<std::uint32_t>(k / 3);           // owners ascend, ~3 pairs each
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
    batch_gather8(b, s, pair.data() + g, owner.data(), partner.data(), shape.data(),
                  motion.data(), spring.data());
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

}  // namespace
}  // namespace intrude
