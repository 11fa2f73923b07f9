// Lane-wise hertz_history. Each statement mirrors one line of hertz_history.hpp with the same
// operand order (the build has -ffp-contract=off: no fused multiply-adds), so each lane gives the
// scalar kernel's result to the last bit. Built for AVX-512, AVX2 and baseline x86-64; the loader
// picks the widest the CPU has (GCC function multi-versioning).
#include "intrude/contact/hertz_batch.hpp"

#include <cmath>

#include "intrude/contact/hertz_history.hpp"

namespace intrude {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define INTRUDE_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define INTRUDE_SIMD_CLONES
#endif

INTRUDE_SIMD_CLONES
void hertz_history_batch(HertzBatch& b, double dt) {
  const std::size_t n = b.size;
  constexpr double kFourThirds = 4.0 / 3.0;
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) {
    // Geometry (World::compute_forces builds ContactGeometry the same way).
    const double dx = b.dx[q], dy = b.dy[q], dz = b.dz[q];
    const double ri = b.ri[q], rj = b.rj[q];
    const double rsum = ri + rj;
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double rinv = 1.0 / r;
    const double nx = rinv * dx, ny = rinv * dy, nz = rinv * dz;
    const double overlap = rsum - r;
    const double reff = ri * rj / rsum;
    const double meff = b.mi[q] * b.mj[q] / (b.mi[q] + b.mj[q]);
    const double lever_i = ri - 0.5 * overlap;
    const double lever_j = rj - 0.5 * overlap;

    // Stiffness and damping (Eqs. A1-A6).
    const double sqrt_rd = std::sqrt(reff * overlap);
    const double kn = kFourThirds * b.youngs[q] * sqrt_rd;
    const double sn = 2.0 * b.youngs[q] * sqrt_rd;
    const double st = 8.0 * b.shear[q] * sqrt_rd;
    const double gamma_n = -kDampingPrefactor * b.beta[q] * std::sqrt(sn * meff);
    const double gamma_t = -kDampingPrefactor * b.beta[q] * std::sqrt(st * meff);

    const double rvx = b.rvx[q], rvy = b.rvy[q], rvz = b.rvz[q];
    const double vn = rvx * nx + rvy * ny + rvz * nz;
    const double vtx = rvx - vn * nx, vty = rvy - vn * ny, vtz = rvz - vn * nz;
    const double fn = kn * overlap - gamma_n * vn;

    const double wrx = lever_i * b.wix[q] + lever_j * b.wjx[q];
    const double wry = lever_i * b.wiy[q] + lever_j * b.wjy[q];
    const double wrz = lever_i * b.wiz[q] + lever_j * b.wjz[q];
    const double vtrx = vtx - (wry * nz - wrz * ny);
    const double vtry = vty - (wrz * nx - wrx * nz);
    const double vtrz = vtz - (wrx * ny - wry * nx);

    double sx = b.sx[q] + dt * vtrx, sy = b.sy[q] + dt * vtry, sz = b.sz[q] + dt * vtrz;
    const double sn_dot = sx * nx + sy * ny + sz * nz;
    sx = sx - sn_dot * nx;
    sy = sy - sn_dot * ny;
    sz = sz - sn_dot * nz;
    const double spring_len = std::sqrt(sx * sx + sy * sy + sz * sz);
    const double minus_st = -st;
    double ftx = minus_st * sx, fty = minus_st * sy, ftz = minus_st * sz;
    const double ft_spring = st * spring_len;
    const double ft_coulomb = b.friction[q] * std::fabs(fn);

    // The Coulomb cap as selects: sliding with a spring scales F_t and the spring, sliding
    // without one zeroes F_t, sticking adds the tangential damping.
    const bool slide = ft_spring > ft_coulomb;
    const bool has_spring = spring_len != 0.0;
    const double scale = ft_coulomb / (slide ? ft_spring : 1.0);
    const double inv_minus_st = -1.0 / (slide ? st : 1.0);
    const double cftx = ftx * scale, cfty = fty * scale, cftz = ftz * scale;
    const double dftx = ftx - gamma_t * vtrx, dfty = fty - gamma_t * vtry,
                 dftz = ftz - gamma_t * vtrz;
    ftx = slide ? (has_spring ? cftx : 0.0) : dftx;
    fty = slide ? (has_spring ? cfty : 0.0) : dfty;
    ftz = slide ? (has_spring ? cftz : 0.0) : dftz;
    const bool rescale = slide && has_spring;
    b.sx[q] = rescale ? inv_minus_st * ftx : sx;
    b.sy[q] = rescale ? inv_minus_st * fty : sy;
    b.sz[q] = rescale ? inv_minus_st * ftz : sz;

    b.fx[q] = fn * nx + ftx;
    b.fy[q] = fn * ny + fty;
    b.fz[q] = fn * nz + ftz;
    const double cx = ny * ftz - nz * fty;
    const double cy = nz * ftx - nx * ftz;
    const double cz = nx * fty - ny * ftx;
    const double minus_li = -lever_i, minus_lj = -lever_j;
    b.tix[q] = minus_li * cx;
    b.tiy[q] = minus_li * cy;
    b.tiz[q] = minus_li * cz;
    b.tjx[q] = minus_lj * cx;
    b.tjy[q] = minus_lj * cy;
    b.tjz[q] = minus_lj * cz;
  }
}

}  // namespace intrude
