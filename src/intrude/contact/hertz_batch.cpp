// The force law of hertz_history.hpp in SIMD lanes: each lane builds the contact's geometry from
// the batch, as a scalar caller would, and calls hertz_history (inlined and branch-free, so the
// loop vectorises; the build has -ffp-contract=off, so each lane gives the scalar call's result
// to the last bit). Vector width, gathers and scatters stay here and in the caller, never in the
// law. Built for AVX-512, AVX2 and baseline x86-64; the loader picks the widest the CPU has (GCC
// function multi-versioning).
#include "intrude/contact/hertz_batch.hpp"

#include <cmath>

#include "intrude/contact/hertz_history.hpp"

namespace intrude {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define INTRUDE_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define INTRUDE_SIMD_CLONES
#endif

namespace {

// The law on lane q of either batch, for the geometry and kinematics its caller built: the pair
// parameters and the spring from the lanes, the spring and the force on i back to them.
template <class Batch>
[[gnu::always_inline]] inline ContactForce law_on_lane(Batch& b, std::size_t q,
                                                       const ContactGeometry& g,
                                                       const ContactKinematics& k, double dt) {
  const PairParams p{b.youngs[q], b.shear[q], b.beta[q], b.friction[q]};
  Vec3 spring{b.sx[q], b.sy[q], b.sz[q]};
  const ContactForce f = hertz_history(p, g, k, spring, dt);
  b.sx[q] = spring.x, b.sy[q] = spring.y, b.sz[q] = spring.z;
  b.fx[q] = f.force_i.x, b.fy[q] = f.force_i.y, b.fz[q] = f.force_i.z;
  return f;
}

// One lane of each kernel: the contact's geometry from the batch, the law, the results back.
// These are functions of their own, not the loop bodies, so that their structs are ordinary
// locals the compiler splits into registers: a struct whose address is taken inside an
// `omp simd` loop body becomes an array with one element per lane, which GCC 12 does not
// vectorise.
[[gnu::always_inline]] inline void pair_lane(HertzBatch& b, std::size_t q, double dt) {
  // Geometry of a grain pair (docs/physics.md Sec. 2.1; Eqs. A10, A11).
  const Vec3 d{b.dx[q], b.dy[q], b.dz[q]};
  const double ri = b.ri[q], rj = b.rj[q];
  const double rsum = ri + rj;
  const double r = std::sqrt(norm2(d));
  ContactGeometry g;
  g.normal = (1.0 / r) * d;
  g.overlap = rsum - r;
  g.effective_radius = ri * rj / rsum;
  g.effective_mass = b.mi[q] * b.mj[q] / (b.mi[q] + b.mj[q]);
  g.lever_i = ri - 0.5 * g.overlap;
  g.lever_j = rj - 0.5 * g.overlap;
  const ContactKinematics k{{b.rvx[q], b.rvy[q], b.rvz[q]},
                            {b.wix[q], b.wiy[q], b.wiz[q]},
                            {b.wjx[q], b.wjy[q], b.wjz[q]}};
  const ContactForce f = law_on_lane(b, q, g, k, dt);
  b.tix[q] = f.torque_i.x, b.tiy[q] = f.torque_i.y, b.tiz[q] = f.torque_i.z;
  b.tjx[q] = f.torque_j.x, b.tjy[q] = f.torque_j.y, b.tjz[q] = f.torque_j.z;
}

[[gnu::always_inline]] inline void wall_lane(WallBatch& b, std::size_t q, double dt) {
  // Geometry of a grain on a body of infinite radius and mass that does not rotate: R* = R_i,
  // m* = m_i, no lever and no angular velocity on the body's side.
  const double ri = b.radius[q];
  ContactGeometry g;
  g.normal = {b.nx[q], b.ny[q], b.nz[q]};
  g.overlap = ri - b.distance[q];
  g.effective_radius = ri;
  g.effective_mass = b.mass[q];
  g.lever_i = ri - 0.5 * g.overlap;
  g.lever_j = 0.0;
  const ContactKinematics k{{b.rvx[q], b.rvy[q], b.rvz[q]}, {b.wx[q], b.wy[q], b.wz[q]}, {}};
  const ContactForce f = law_on_lane(b, q, g, k, dt);
  b.tx[q] = f.torque_i.x, b.ty[q] = f.torque_i.y, b.tz[q] = f.torque_i.z;
}

}  // namespace

INTRUDE_SIMD_CLONES
void hertz_history_batch(HertzBatch& b, double dt) {
  const std::size_t n = b.size;
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) pair_lane(b, q, dt);
}

INTRUDE_SIMD_CLONES
void hertz_wall_batch(WallBatch& b, double dt) {
  const std::size_t n = b.size;
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) wall_lane(b, q, dt);
}

}  // namespace intrude
