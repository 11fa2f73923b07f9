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

namespace {

// One contact of the force law, from the stiffness on; what both kernels share. Inputs and
// outputs as in hertz_history; the spring (sx, sy, sz) is advanced in place.
struct LaneResult {
  double fx, fy, fz, cx, cy, cz;  // force on i; n x F_t (torques are -lever times it)
};
[[gnu::always_inline]] inline LaneResult force_law(double nx, double ny, double nz,
                                                   double overlap, double reff, double meff,
                                                   double lever_i, double lever_j, double youngs,
                                                   double shear, double beta, double friction,
                                                   double rvx, double rvy, double rvz,
                                                   double wix, double wiy, double wiz,
                                                   double wjx, double wjy, double wjz,
                                                   double& sx, double& sy, double& sz,
                                                   double dt) {
  constexpr double kFourThirds = 4.0 / 3.0;
  // Stiffness and damping (Eqs. A1-A6).
  const double sqrt_rd = std::sqrt(reff * overlap);
  const double kn = kFourThirds * youngs * sqrt_rd;
  const double sn = 2.0 * youngs * sqrt_rd;
  const double st = 8.0 * shear * sqrt_rd;
  const double gamma_n = -kDampingPrefactor * beta * std::sqrt(sn * meff);
  const double gamma_t = -kDampingPrefactor * beta * std::sqrt(st * meff);

  const double vn = rvx * nx + rvy * ny + rvz * nz;
  const double vtx = rvx - vn * nx, vty = rvy - vn * ny, vtz = rvz - vn * nz;
  const double fn = kn * overlap - gamma_n * vn;

  const double wrx = lever_i * wix + lever_j * wjx;
  const double wry = lever_i * wiy + lever_j * wjy;
  const double wrz = lever_i * wiz + lever_j * wjz;
  const double vtrx = vtx - (wry * nz - wrz * ny);
  const double vtry = vty - (wrz * nx - wrx * nz);
  const double vtrz = vtz - (wrx * ny - wry * nx);

  sx = sx + dt * vtrx, sy = sy + dt * vtry, sz = sz + dt * vtrz;
  const double sn_dot = sx * nx + sy * ny + sz * nz;
  sx = sx - sn_dot * nx;
  sy = sy - sn_dot * ny;
  sz = sz - sn_dot * nz;
  const double spring_len = std::sqrt(sx * sx + sy * sy + sz * sz);
  const double minus_st = -st;
  double ftx = minus_st * sx, fty = minus_st * sy, ftz = minus_st * sz;
  const double ft_spring = st * spring_len;
  const double ft_coulomb = friction * std::fabs(fn);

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
  sx = rescale ? inv_minus_st * ftx : sx;
  sy = rescale ? inv_minus_st * fty : sy;
  sz = rescale ? inv_minus_st * ftz : sz;

  return {fn * nx + ftx, fn * ny + fty, fn * nz + ftz,
          ny * ftz - nz * fty, nz * ftx - nx * ftz, nx * fty - ny * ftx};
}

}  // namespace

INTRUDE_SIMD_CLONES
void hertz_history_batch(HertzBatch& b, double dt) {
  const std::size_t n = b.size;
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
    double sx = b.sx[q], sy = b.sy[q], sz = b.sz[q];
    const LaneResult f =
        force_law(nx, ny, nz, overlap, reff, meff, lever_i, lever_j, b.youngs[q], b.shear[q],
                  b.beta[q], b.friction[q], b.rvx[q], b.rvy[q], b.rvz[q], b.wix[q], b.wiy[q],
                  b.wiz[q], b.wjx[q], b.wjy[q], b.wjz[q], sx, sy, sz, dt);
    b.sx[q] = sx, b.sy[q] = sy, b.sz[q] = sz;
    b.fx[q] = f.fx, b.fy[q] = f.fy, b.fz[q] = f.fz;
    const double minus_li = -lever_i, minus_lj = -lever_j;
    b.tix[q] = minus_li * f.cx;
    b.tiy[q] = minus_li * f.cy;
    b.tiz[q] = minus_li * f.cz;
    b.tjx[q] = minus_lj * f.cx;
    b.tjy[q] = minus_lj * f.cy;
    b.tjz[q] = minus_lj * f.cz;
  }
}

INTRUDE_SIMD_CLONES
void hertz_wall_batch(WallBatch& b, double dt) {
  const std::size_t n = b.size;
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) {
    // Geometry as World::compute_forces builds it for a body.
    const double ri = b.radius[q];
    const double overlap = ri - b.distance[q];
    const double lever_i = ri - 0.5 * overlap;
    double sx = b.sx[q], sy = b.sy[q], sz = b.sz[q];
    // The body's lever and angular velocity are zero (added as hertz_history adds them).
    const LaneResult f =
        force_law(b.nx[q], b.ny[q], b.nz[q], overlap, ri, b.mass[q], lever_i, 0.0, b.youngs[q],
                  b.shear[q], b.beta[q], b.friction[q], b.rvx[q], b.rvy[q], b.rvz[q], b.wx[q],
                  b.wy[q], b.wz[q], 0.0, 0.0, 0.0, sx, sy, sz, dt);
    b.sx[q] = sx, b.sy[q] = sy, b.sz[q] = sz;
    b.fx[q] = f.fx, b.fy[q] = f.fy, b.fz[q] = f.fz;
    const double minus_li = -lever_i;
    b.tx[q] = minus_li * f.cx;
    b.ty[q] = minus_li * f.cy;
    b.tz[q] = minus_li * f.cz;
  }
}

}  // namespace intrude
