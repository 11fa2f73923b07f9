// Eight lanes of a HertzBatch from whole records: each record is loaded as one vector and the
// records are transposed in registers (eight at a time with AVX-512, four with AVX2), so that
// each lane array gets one vector store instead of eight scalar ones. Measured against the
// scalar gather in World's contact loop (docs/performance.md, "The contact pass").
#include "intrude/contact/batch_gather.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <type_traits>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define INTRUDE_GATHER_SIMD 1
// GCC 12's AVX-512 headers initialise their undefined vectors from themselves.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#endif

namespace intrude {

static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>);
static_assert(sizeof(GrainShape) == 32 && sizeof(GrainMotion) == 64);
static_assert(offsetof(GrainMotion, angular_velocity) == 24 && offsetof(GrainMotion, mass) == 48);

namespace {

// The scalar version of the same lanes (CPUs without AVX-512, sanitizer builds).
void gather8_scalar(HertzBatch& b, std::size_t s, const std::uint32_t* pair,
                    const std::uint32_t* owner, const std::uint32_t* partner,
                    const GrainShape* shape, const GrainMotion* motion, const Vec3* spring) {
  for (std::size_t q = 0; q < 8; ++q)
    batch_gather1(b, s + q, pair[q], owner, partner, shape, motion, spring);
}

// One candidate of split_candidates.
[[gnu::always_inline]] inline void split_one(
    std::uint32_t k, std::uint32_t ahead, std::uint32_t k_last, const std::uint32_t* owner,
    const std::uint32_t* partner, const GrainShape* shape, const GrainMotion* motion,
    const Vec3* spring, std::uint8_t* touched, std::uint32_t* touching, std::uint32_t& nt,
    std::uint32_t* apart, std::uint32_t& na, std::uint32_t* separated, std::uint32_t& ns) {
  // The partner records a chunk ahead are fetched now: close in memory but spread over more
  // streams than the hardware prefetcher follows.
  const std::uint32_t k_ahead = std::min(k + ahead, k_last);
  const std::uint32_t j_ahead = partner[k_ahead];
  __builtin_prefetch(&shape[j_ahead]);
  __builtin_prefetch(&motion[j_ahead]);
  __builtin_prefetch(&spring[k_ahead]);
  const GrainShape& gi = shape[owner[k]];
  const GrainShape& gj = shape[partner[k]];
  const double rsum = gi.r + gj.r;
  const bool touch = norm2(Vec3{gi.x, gi.y, gi.z} - Vec3{gj.x, gj.y, gj.z}) < rsum * rsum;
  const bool was = touched[k] != 0;
  touched[k] = touch;
  // Written unconditionally and kept by advancing a count: whether a pair touches is close to
  // random, and a branch on it costs a misprediction about every other pair.
  touching[nt] = k;
  apart[na] = k;
  separated[ns] = k;
  nt += touch;
  na += !touch;
  ns += was & !touch;
}

// Byte q of kMaskBytes[m] is bit q of m: eight touched flags from a comparison mask.
constexpr auto kMaskBytes = [] {
  std::array<std::uint64_t, 256> t{};
  for (unsigned m = 0; m < 256; ++m)
    for (unsigned q = 0; q < 8; ++q) t[m] |= static_cast<std::uint64_t>((m >> q) & 1u) << (8 * q);
  return t;
}();

// Bit q of the result is byte q of x (bytes 0 or 1): each byte's bit lands in the top byte once.
inline unsigned bytes_to_mask(std::uint64_t x) {
  return static_cast<unsigned>((x * 0x0102040810204080ULL) >> 56);
}

// The vector splits' prefetch for pairs [k, k + 8): the partner records `ahead` pairs later
// (clamped to k_last) and their springs, as split_one does pair by pair.
[[gnu::always_inline]] inline void prefetch_ahead8(std::uint32_t k, std::uint32_t ahead,
                                                   std::uint32_t k_last,
                                                   const std::uint32_t* partner,
                                                   const GrainShape* shape,
                                                   const GrainMotion* motion, const Vec3* spring) {
  for (std::uint32_t q = 0; q < 8; ++q) {
    const std::uint32_t j_ahead = partner[std::min(k + q + ahead, k_last)];
    __builtin_prefetch(&shape[j_ahead]);
    __builtin_prefetch(&motion[j_ahead]);
  }
  const Vec3* s_ahead = &spring[std::min(k + ahead, k_last)];
  __builtin_prefetch(s_ahead);
  __builtin_prefetch(reinterpret_cast<const char*>(s_ahead) + 64);
  __builtin_prefetch(reinterpret_cast<const char*>(s_ahead) + 128);
}

// The touched flags of pairs [k, k + 8) from the comparison mask `touch` (bit q: pair k + q
// touches), as one 8-byte word, and the pairs that touched before and not now appended to
// `separated` (rare).
[[gnu::always_inline]] inline void store_flags8(std::uint32_t k, unsigned touch,
                                                std::uint8_t* touched, std::uint32_t* separated,
                                                std::uint32_t& ns) {
  std::uint64_t was;
  std::memcpy(&was, touched + k, sizeof was);
  std::memcpy(touched + k, &kMaskBytes[touch & 0xFFu], sizeof was);
  for (unsigned sep = bytes_to_mask(was) & ~touch & 0xFFu; sep; sep &= sep - 1)
    separated[ns++] = k + static_cast<std::uint32_t>(__builtin_ctz(sep));
}

#ifdef INTRUDE_GATHER_SIMD
#define INTRUDE_AVX512 __attribute__((target("avx512f,avx512vl")))
// (AVX-512 F includes AVX2: the AVX-512 functions inline the AVX2 helpers below.)
#define INTRUDE_AVX2 __attribute__((target("avx2")))

// Rows r[0..8) of eight doubles become columns c[0..8) (c[m][q] = r[q][m]): 24 shuffles.
INTRUDE_AVX512 inline void transpose8(const __m512d r[8], __m512d c[8]) {
  __m512d t[8], v[8];
  for (int p = 0; p < 4; ++p) {
    t[2 * p] = _mm512_unpacklo_pd(r[2 * p], r[2 * p + 1]);      // even columns of rows 2p, 2p+1
    t[2 * p + 1] = _mm512_unpackhi_pd(r[2 * p], r[2 * p + 1]);  // odd columns
  }
  // v[0] = [r0_0 r1_0 | r0_4 r1_4 | r2_0 r3_0 | r2_4 r3_4], v[1] the same for columns 2 and 6,
  // v[2], v[3] for rows 4-7; v[4..8) likewise for the odd columns.
  for (int h = 0; h < 2; ++h) {
    v[4 * h + 0] = _mm512_shuffle_f64x2(t[h], t[2 + h], 0x88);
    v[4 * h + 1] = _mm512_shuffle_f64x2(t[h], t[2 + h], 0xDD);
    v[4 * h + 2] = _mm512_shuffle_f64x2(t[4 + h], t[6 + h], 0x88);
    v[4 * h + 3] = _mm512_shuffle_f64x2(t[4 + h], t[6 + h], 0xDD);
  }
  c[0] = _mm512_shuffle_f64x2(v[0], v[2], 0x88);
  c[4] = _mm512_shuffle_f64x2(v[0], v[2], 0xDD);
  c[2] = _mm512_shuffle_f64x2(v[1], v[3], 0x88);
  c[6] = _mm512_shuffle_f64x2(v[1], v[3], 0xDD);
  c[1] = _mm512_shuffle_f64x2(v[4], v[6], 0x88);
  c[5] = _mm512_shuffle_f64x2(v[4], v[6], 0xDD);
  c[3] = _mm512_shuffle_f64x2(v[5], v[7], 0x88);
  c[7] = _mm512_shuffle_f64x2(v[5], v[7], 0xDD);
}

// Columns x_i, y_i, z_i, r_i, x_j, y_j, z_j, r_j of the eight pairs (i[q], j[q]): row q is
// [x y z r of i | x y z r of j], transposed.
INTRUDE_AVX512 inline void shape_columns(const GrainShape* shape, const std::uint32_t* i,
                                         const std::uint32_t* j, __m512d cols[8]) {
  __m512d rows[8];
  for (int q = 0; q < 8; ++q)
    rows[q] = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(&shape[i[q]].x)),
                                 _mm256_load_pd(&shape[j[q]].x), 1);
  transpose8(rows, cols);
}

// The owners i[q] and partners j[q] of the pairs pair[0..8).
[[gnu::always_inline]] inline void pair_ends8(const std::uint32_t* pair, const std::uint32_t* owner,
                                              const std::uint32_t* partner, std::uint32_t* i,
                                              std::uint32_t* j) {
  for (int q = 0; q < 8; ++q) {
    i[q] = owner[pair[q]];
    j[q] = partner[pair[q]];
  }
}

// The bookkeeping lanes [s, s + 8): pair, owner and partner indices.
INTRUDE_AVX2 inline void store_indices8(HertzBatch& b, std::size_t s, const std::uint32_t* pair,
                                        const std::uint32_t* i, const std::uint32_t* j) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(b.pair + s),
                      _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pair)));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(b.owner + s),
                      _mm256_loadu_si256(reinterpret_cast<const __m256i*>(i)));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(b.partner + s),
                      _mm256_loadu_si256(reinterpret_cast<const __m256i*>(j)));
}

// [spring a, 0 | spring c, 0]: three doubles each (nothing is read past the end of the array).
INTRUDE_AVX2 inline __m256d one_spring(const Vec3* spring, std::uint32_t a) {
  // x, y as one 16-byte load and z as one 8-byte load: loads that cover exactly the spring, so
  // that they are forwarded from the stores of the last flush like the scalar loads were.
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&spring[a].x)),
                              _mm_load_sd(&spring[a].z), 1);
}
INTRUDE_AVX512 inline __m512d two_springs(const Vec3* spring, std::uint32_t a, std::uint32_t c) {
  return _mm512_insertf64x4(_mm512_castpd256_pd512(one_spring(spring, a)), one_spring(spring, c),
                            1);
}

INTRUDE_AVX512 void gather8_avx512(HertzBatch& b, std::size_t s, const std::uint32_t* pair,
                                   const std::uint32_t* owner, const std::uint32_t* partner,
                                   const GrainShape* shape, const GrainMotion* motion,
                                   const Vec3* spring) {
  std::uint32_t i[8], j[8];
  pair_ends8(pair, owner, partner, i, j);
  __m512d rows[8], cols[8];
  shape_columns(shape, i, j, cols);
  _mm512_storeu_pd(b.dx + s, _mm512_sub_pd(cols[0], cols[4]));
  _mm512_storeu_pd(b.dy + s, _mm512_sub_pd(cols[1], cols[5]));
  _mm512_storeu_pd(b.dz + s, _mm512_sub_pd(cols[2], cols[6]));
  _mm512_storeu_pd(b.ri + s, cols[3]);
  _mm512_storeu_pd(b.rj + s, cols[7]);
  // Motion of i: row q = [v w m material] (the material lane is not used).
  __m512d ci[8];
  for (int q = 0; q < 8; ++q) rows[q] = _mm512_load_pd(&motion[i[q]].velocity.x);
  transpose8(rows, ci);
  for (int q = 0; q < 8; ++q) rows[q] = _mm512_load_pd(&motion[j[q]].velocity.x);
  transpose8(rows, cols);
  _mm512_storeu_pd(b.rvx + s, _mm512_sub_pd(ci[0], cols[0]));
  _mm512_storeu_pd(b.rvy + s, _mm512_sub_pd(ci[1], cols[1]));
  _mm512_storeu_pd(b.rvz + s, _mm512_sub_pd(ci[2], cols[2]));
  _mm512_storeu_pd(b.wix + s, ci[3]);
  _mm512_storeu_pd(b.wiy + s, ci[4]);
  _mm512_storeu_pd(b.wiz + s, ci[5]);
  _mm512_storeu_pd(b.mi + s, ci[6]);
  _mm512_storeu_pd(b.wjx + s, cols[3]);
  _mm512_storeu_pd(b.wjy + s, cols[4]);
  _mm512_storeu_pd(b.wjz + s, cols[5]);
  _mm512_storeu_pd(b.mj + s, cols[6]);
  // Springs: rows R0 = [s0 | s2], R1 = [s1 | s3], R2 = [s4 | s6], R3 = [s5 | s7].
  const __m512d r0 = two_springs(spring, pair[0], pair[2]);
  const __m512d r1 = two_springs(spring, pair[1], pair[3]);
  const __m512d r2 = two_springs(spring, pair[4], pair[6]);
  const __m512d r3 = two_springs(spring, pair[5], pair[7]);
  const __m512d lo01 = _mm512_unpacklo_pd(r0, r1), lo23 = _mm512_unpacklo_pd(r2, r3);
  const __m512d hi01 = _mm512_unpackhi_pd(r0, r1), hi23 = _mm512_unpackhi_pd(r2, r3);
  _mm512_storeu_pd(b.sx + s, _mm512_shuffle_f64x2(lo01, lo23, 0x88));
  _mm512_storeu_pd(b.sz + s, _mm512_shuffle_f64x2(lo01, lo23, 0xDD));
  _mm512_storeu_pd(b.sy + s, _mm512_shuffle_f64x2(hi01, hi23, 0x88));
  store_indices8(b, s, pair, i, j);
}

INTRUDE_AVX512 void split_avx512(std::uint32_t kb, std::uint32_t ke, std::uint32_t ahead,
                                 std::uint32_t k_last, const std::uint32_t* owner,
                                 const std::uint32_t* partner, const GrainShape* shape,
                                 const GrainMotion* motion, const Vec3* spring,
                                 std::uint8_t* touched, std::uint32_t* touching, std::uint32_t& nt,
                                 std::uint32_t* apart, std::uint32_t& na, std::uint32_t* separated,
                                 std::uint32_t& ns) {
  std::uint32_t k = kb;
  for (; k + 8 <= ke; k += 8) {
    prefetch_ahead8(k, ahead, k_last, partner, shape, motion, spring);
    __m512d cols[8];
    shape_columns(shape, owner + k, partner + k, cols);
    const __m512d dx = _mm512_sub_pd(cols[0], cols[4]);
    const __m512d dy = _mm512_sub_pd(cols[1], cols[5]);
    const __m512d dz = _mm512_sub_pd(cols[2], cols[6]);
    const __m512d rsum = _mm512_add_pd(cols[3], cols[7]);
    // (dx dx + dy dy) + dz dz, as norm2, against rsum rsum; no fused multiply-adds.
    const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                     _mm512_mul_pd(dz, dz));
    const __mmask8 touch = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(rsum, rsum), _CMP_LT_OQ);
    const __m256i ks = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)),
                                        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(touching + nt),
                        _mm256_maskz_compress_epi32(touch, ks));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(apart + na),
                        _mm256_maskz_compress_epi32(static_cast<__mmask8>(~touch), ks));
    const auto t = static_cast<std::uint32_t>(__builtin_popcount(touch));
    nt += t;
    na += 8 - t;
    store_flags8(k, touch, touched, separated, ns);
  }
  for (; k < ke; ++k)
    split_one(k, ahead, k_last, owner, partner, shape, motion, spring, touched, touching, nt, apart,
              na, separated, ns);
}

// Rows r[0..4) of four doubles become columns c[0..4) (c[m][q] = r[q][m]): 8 shuffles.
INTRUDE_AVX2 inline void transpose4(const __m256d r[4], __m256d c[4]) {
  const __m256d t0 = _mm256_unpacklo_pd(r[0], r[1]);  // r0_0 r1_0 r0_2 r1_2
  const __m256d t1 = _mm256_unpackhi_pd(r[0], r[1]);  // r0_1 r1_1 r0_3 r1_3
  const __m256d t2 = _mm256_unpacklo_pd(r[2], r[3]);
  const __m256d t3 = _mm256_unpackhi_pd(r[2], r[3]);
  c[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
  c[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  c[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
  c[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// Columns x, y, z, r of the four grains idx[0..4).
INTRUDE_AVX2 inline void shape_columns4(const GrainShape* shape, const std::uint32_t* idx,
                                        __m256d c[4]) {
  __m256d rows[4];
  for (int q = 0; q < 4; ++q) rows[q] = _mm256_load_pd(&shape[idx[q]].x);
  transpose4(rows, c);
}

// Columns of half `half` (0: v, w.x; 1: w.y, w.z, m, material) of the four records idx[0..4).
INTRUDE_AVX2 inline void motion_columns4(const GrainMotion* motion, const std::uint32_t* idx,
                                         int half, __m256d c[4]) {
  __m256d rows[4];
  for (int q = 0; q < 4; ++q)
    rows[q] = _mm256_load_pd(reinterpret_cast<const double*>(&motion[idx[q]]) + 4 * half);
  transpose4(rows, c);
}

// x[0..4), y[0..4), z[0..4) = the first three columns of ci minus those of cj (d = x_i - x_j,
// rv = v_i - v_j, lane by lane).
INTRUDE_AVX2 inline void store_differences(double* x, double* y, double* z, const __m256d ci[4],
                                           const __m256d cj[4]) {
  _mm256_storeu_pd(x, _mm256_sub_pd(ci[0], cj[0]));
  _mm256_storeu_pd(y, _mm256_sub_pd(ci[1], cj[1]));
  _mm256_storeu_pd(z, _mm256_sub_pd(ci[2], cj[2]));
}

INTRUDE_AVX2 void gather8_avx2(HertzBatch& b, std::size_t s, const std::uint32_t* pair,
                               const std::uint32_t* owner, const std::uint32_t* partner,
                               const GrainShape* shape, const GrainMotion* motion,
                               const Vec3* spring) {
  std::uint32_t i[8], j[8];
  pair_ends8(pair, owner, partner, i, j);
  for (int h = 0; h < 8; h += 4) {
    const std::size_t l = s + static_cast<std::size_t>(h);
    __m256d ci[4], cj[4], rows[4];
    shape_columns4(shape, i + h, ci);
    shape_columns4(shape, j + h, cj);
    store_differences(b.dx + l, b.dy + l, b.dz + l, ci, cj);
    _mm256_storeu_pd(b.ri + l, ci[3]);
    _mm256_storeu_pd(b.rj + l, cj[3]);
    // Motion records as two rows each: [v, w.x] and [w.y, w.z, m, material] (the material
    // column is not used).
    motion_columns4(motion, i + h, 0, ci);
    motion_columns4(motion, j + h, 0, cj);
    store_differences(b.rvx + l, b.rvy + l, b.rvz + l, ci, cj);
    _mm256_storeu_pd(b.wix + l, ci[3]);
    _mm256_storeu_pd(b.wjx + l, cj[3]);
    motion_columns4(motion, i + h, 1, ci);
    motion_columns4(motion, j + h, 1, cj);
    _mm256_storeu_pd(b.wiy + l, ci[0]);
    _mm256_storeu_pd(b.wiz + l, ci[1]);
    _mm256_storeu_pd(b.mi + l, ci[2]);
    _mm256_storeu_pd(b.wjy + l, cj[0]);
    _mm256_storeu_pd(b.wjz + l, cj[1]);
    _mm256_storeu_pd(b.mj + l, cj[2]);
    for (int q = 0; q < 4; ++q) rows[q] = one_spring(spring, pair[h + q]);
    transpose4(rows, ci);
    _mm256_storeu_pd(b.sx + l, ci[0]);
    _mm256_storeu_pd(b.sy + l, ci[1]);
    _mm256_storeu_pd(b.sz + l, ci[2]);
  }
  store_indices8(b, s, pair, i, j);
}

// kCompress[m] lists the positions of the set bits of m in ascending order (the rest zero):
// AVX2 has no compress store, so the touching and apart indices of eight pairs are k plus
// the entries of kCompress[mask] and kCompress[~mask].
alignas(32) constexpr auto kCompress = [] {
  std::array<std::array<std::uint32_t, 8>, 256> t{};
  for (unsigned m = 0; m < 256; ++m) {
    unsigned c = 0;
    for (unsigned q = 0; q < 8; ++q)
      if ((m >> q) & 1u) t[m][c++] = q;
  }
  return t;
}();

INTRUDE_AVX2 void split_avx2(std::uint32_t kb, std::uint32_t ke, std::uint32_t ahead,
                             std::uint32_t k_last, const std::uint32_t* owner,
                             const std::uint32_t* partner, const GrainShape* shape,
                             const GrainMotion* motion, const Vec3* spring, std::uint8_t* touched,
                             std::uint32_t* touching, std::uint32_t& nt, std::uint32_t* apart,
                             std::uint32_t& na, std::uint32_t* separated, std::uint32_t& ns) {
  std::uint32_t k = kb;
  for (; k + 8 <= ke; k += 8) {
    prefetch_ahead8(k, ahead, k_last, partner, shape, motion, spring);
    unsigned touch = 0;
    for (std::uint32_t h = 0; h < 8; h += 4) {
      __m256d ci[4], cj[4];
      shape_columns4(shape, owner + k + h, ci);
      shape_columns4(shape, partner + k + h, cj);
      const __m256d dx = _mm256_sub_pd(ci[0], cj[0]);
      const __m256d dy = _mm256_sub_pd(ci[1], cj[1]);
      const __m256d dz = _mm256_sub_pd(ci[2], cj[2]);
      const __m256d rsum = _mm256_add_pd(ci[3], cj[3]);
      // (dx dx + dy dy) + dz dz, as norm2, against rsum rsum; no fused multiply-adds.
      const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                       _mm256_mul_pd(dz, dz));
      const __m256d lt = _mm256_cmp_pd(d2, _mm256_mul_pd(rsum, rsum), _CMP_LT_OQ);
      touch |= static_cast<unsigned>(_mm256_movemask_pd(lt)) << h;
    }
    const unsigned away = ~touch & 0xFFu;
    const __m256i kk = _mm256_set1_epi32(static_cast<int>(k));
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(touching + nt),
        _mm256_add_epi32(kk,
                         _mm256_load_si256(reinterpret_cast<const __m256i*>(&kCompress[touch]))));
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(apart + na),
        _mm256_add_epi32(kk,
                         _mm256_load_si256(reinterpret_cast<const __m256i*>(&kCompress[away]))));
    const auto t = static_cast<std::uint32_t>(__builtin_popcount(touch));
    nt += t;
    na += 8 - t;
    store_flags8(k, touch, touched, separated, ns);
  }
  for (; k < ke; ++k)
    split_one(k, ahead, k_last, owner, partner, shape, motion, spring, touched, touching, nt, apart,
              na, separated, ns);
}
#endif

}  // namespace

#ifdef INTRUDE_GATHER_SIMD
#pragma GCC diagnostic pop
#endif

void split_candidates(GatherIsa isa, std::uint32_t kb, std::uint32_t ke, std::uint32_t ahead,
                      std::uint32_t k_last, const std::uint32_t* owner,
                      const std::uint32_t* partner, const GrainShape* shape,
                      const GrainMotion* motion, const Vec3* spring, std::uint8_t* touched,
                      std::uint32_t* touching, std::uint32_t& nt, std::uint32_t* apart,
                      std::uint32_t& na, std::uint32_t* separated, std::uint32_t& ns) {
#ifdef INTRUDE_GATHER_SIMD
  if (isa == GatherIsa::kAvx512) {
    split_avx512(kb, ke, ahead, k_last, owner, partner, shape, motion, spring, touched, touching,
                 nt, apart, na, separated, ns);
    return;
  }
  if (isa == GatherIsa::kAvx2) {
    split_avx2(kb, ke, ahead, k_last, owner, partner, shape, motion, spring, touched, touching, nt,
               apart, na, separated, ns);
    return;
  }
#else
  (void)isa;
#endif
  for (std::uint32_t k = kb; k < ke; ++k)
    split_one(k, ahead, k_last, owner, partner, shape, motion, spring, touched, touching, nt, apart,
              na, separated, ns);
}

GatherIsa batch_gather_isa() {
#ifdef INTRUDE_GATHER_SIMD
  static const GatherIsa isa = [] {
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl"))
      return GatherIsa::kAvx512;
    if (__builtin_cpu_supports("avx2")) return GatherIsa::kAvx2;
    return GatherIsa::kScalar;
  }();
  return isa;
#else
  return GatherIsa::kScalar;
#endif
}

bool batch_gather8_available() { return batch_gather_isa() != GatherIsa::kScalar; }

void batch_gather8(HertzBatch& b, std::size_t s, const std::uint32_t* pair,
                   const std::uint32_t* owner, const std::uint32_t* partner,
                   const GrainShape* shape, const GrainMotion* motion, const Vec3* spring,
                   GatherIsa isa) {
#ifdef INTRUDE_GATHER_SIMD
  if (isa == GatherIsa::kAvx512) {
    gather8_avx512(b, s, pair, owner, partner, shape, motion, spring);
    return;
  }
  if (isa == GatherIsa::kAvx2) {
    gather8_avx2(b, s, pair, owner, partner, shape, motion, spring);
    return;
  }
#else
  (void)isa;
#endif
  gather8_scalar(b, s, pair, owner, partner, shape, motion, spring);
}

}  // namespace intrude
