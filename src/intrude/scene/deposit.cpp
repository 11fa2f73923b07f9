// Sequential deposition: each grain falls, rolls over fixed supports and stops where it is stable.
//
// A grain's centre moves on piecewise exact curves: a vertical line (no contact), a great circle
// of the sphere of centres touching one support (rolling over one grain), or the circle of
// centres touching two supports (two grains, or a grain and a side wall). Along each curve the
// first new contact is found in closed form (the gap is a + b cos t + c sin t along a circle), and
// so is the point where a support's normal force, from the quasi-static balance of the weight,
// drops to zero. The grain stops on the floor, in a pocket of three supports whose forces are all
// non-negative, or at the lowest point of a two-support circle.
#include "intrude/scene/deposit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "intrude/core/constants.hpp"
#include "intrude/neighbor/cell_grid.hpp"
#include "intrude/neighbor/pair_list.hpp"
#include "intrude/scene/bed.hpp"

namespace intrude {
namespace {

constexpr std::uint32_t kPlane = 0xFFFFFFF0u;  // ids kPlane + 0..4: floor, x0, x1, y0, y1
constexpr std::uint32_t kFloor = kPlane;
constexpr std::uint32_t kNone = 0xFFFFFFFFu;
constexpr int kMaxEvents = 200;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Settlement of the deposited packing under its weight over the affine (calibrated) estimate.
constexpr double kNonAffineSettlement = 1.5;

struct Support {
  std::uint32_t id = kNone;
  Vec3 c;          // grain: its centre; plane: unit normal into the container
  double rho = 0;  // grain: centre distance at contact (r + r_j); plane: k of n.x >= k
  bool plane() const { return id >= kPlane && id != kNone; }
};

Vec3 unit(const Vec3& v) { return (1.0 / norm(v)) * v; }

double wrap(double t) {
  t = std::fmod(t, kTwoPi);
  return t < 0.0 ? t + kTwoPi : t;
}

// Smallest t in [0, end] where g(t) = s0 + p cos t + q sin t falls to zero (g(0) >= 0 up to tol),
// or -1. Entering roots are t = phi + acos(-s0 / A) with A cos(t - phi) = p cos t + q sin t.
// A support just left (`left`) touches at t = 0 and is moving away (up to rounding): only a later
// return to it counts.
double first_touch(double s0, double p, double q, double end, double tol, bool left) {
  if (!left && s0 + p <= tol && q < 0.0) return 0.0;  // touching already and approaching
  const double a = std::hypot(p, q);
  if (a <= 0.0) return -1.0;
  const double c = -s0 / a;
  if (c <= -1.0 || c >= 1.0) return -1.0;
  const double t = wrap(std::atan2(q, p) + std::acos(c));
  if (left && t < 1e-7) return -1.0;
  return t <= end ? t : -1.0;
}

class Depositor {
 public:
  Depositor(const RunConfig& cfg, std::uint64_t count)
      : lx_(cfg.container.size_x),
        ly_(cfg.container.size_y),
        rmax_(0.5 * cfg.particles.largest_diameter()),
        h_(2.0 * rmax_),
        tol_(1e-9 * cfg.particles.smallest_diameter()) {
    nx_ = std::max<long>(1, static_cast<long>(std::ceil(lx_ / h_)));
    ny_ = std::max<long>(1, static_cast<long>(std::ceil(ly_ / h_)));
    nz_ = std::max<long>(4, static_cast<long>(std::ceil(1.5 * cfg.container.fill_height / h_)));
    cells_.resize(static_cast<std::size_t>(nx_ * ny_ * nz_));
    pos_.reserve(count);
    rad_.reserve(count);
  }

  std::vector<Vec3>& positions() { return pos_; }
  const std::vector<double>& radii() const { return rad_; }
  DepositStats stats() const { return stats_; }

  void deposit(double x, double y, double r) {
    r_ = r;
    Vec3 p{x, y, top_ + 2.0 * rmax_ + r};
    std::vector<Support>& act = active_;
    act.clear();
    std::uint32_t skip = kNone;  // the support just left: touching, but moving away from it
    bool stable = false;
    int events = 0;
    for (; events < kMaxEvents && !stable; ++events) {
      if (std::any_of(act.begin(), act.end(), [](const Support& s) { return s.id == kFloor; })) {
        stable = true;
      } else if (act.empty()) {
        act.push_back(fall(p, skip));
        skip = kNone;
      } else if (act.size() == 1) {
        stable = roll_one(p, skip);
      } else if (act.size() == 2) {
        stable = roll_two(p, skip);
      } else {
        stable = check_three(p, skip);
      }
    }
    stats_.events += static_cast<std::uint64_t>(events);
    if (!stable) ++stats_.unresolved;
    add(p, r);
  }

 private:
  long cell_coord(double v, long n) const {
    return std::clamp(static_cast<long>(std::floor(v / h_)), 0L, n - 1);
  }

  void add(const Vec3& p, double r) {
    const long cz = std::max(0L, static_cast<long>(std::floor(p.z / h_)));
    if (cz >= nz_) {
      nz_ = cz + 4;
      cells_.resize(static_cast<std::size_t>(nx_ * ny_ * nz_));
    }
    cells_[static_cast<std::size_t>((cz * ny_ + cell_coord(p.y, ny_)) * nx_ + cell_coord(p.x, nx_))]
        .push_back(static_cast<std::uint32_t>(pos_.size()));
    pos_.push_back(p);
    rad_.push_back(r);
    top_ = std::max(top_, p.z);
  }

  // Calls f(j) for every placed grain whose cell overlaps the box lo..hi.
  template <class F>
  void for_grains_in(const Vec3& lo, const Vec3& hi, F&& f) const {
    const long x0 = cell_coord(lo.x, nx_), x1 = cell_coord(hi.x, nx_);
    const long y0 = cell_coord(lo.y, ny_), y1 = cell_coord(hi.y, ny_);
    const long z0 = cell_coord(lo.z, nz_), z1 = cell_coord(hi.z, nz_);
    for (long cz = z0; cz <= z1; ++cz)
      for (long cy = y0; cy <= y1; ++cy)
        for (long cx = x0; cx <= x1; ++cx)
          for (std::uint32_t j : cells_[static_cast<std::size_t>((cz * ny_ + cy) * nx_ + cx)]) f(j);
  }

  Support grain(std::uint32_t j) const { return {j, pos_[j], r_ + rad_[j]}; }
  Support plane(int k) const {
    switch (k) {
      case 0:
        return {kPlane + 0, {0, 0, 1}, r_};
      case 1:
        return {kPlane + 1, {1, 0, 0}, r_};
      case 2:
        return {kPlane + 2, {-1, 0, 0}, -(lx_ - r_)};
      case 3:
        return {kPlane + 3, {0, 1, 0}, r_};
      default:
        return {kPlane + 4, {0, -1, 0}, -(ly_ - r_)};
    }
  }
  bool is_active(std::uint32_t id) const {
    return std::any_of(active_.begin(), active_.end(),
                       [id](const Support& s) { return s.id == id; });
  }

  // Straight down until the first grain or the floor.
  Support fall(Vec3& p, std::uint32_t skip) {
    double best = p.z - r_;  // the floor
    Support hit = plane(0);
    const double reach = r_ + rmax_;
    for_grains_in({p.x - reach, p.y - reach, 0.0}, {p.x + reach, p.y + reach, p.z + reach},
                  [&](std::uint32_t j) {
                    const Vec3 c = pos_[j];
                    const double rho = r_ + rad_[j];
                    const double h2 = (p.x - c.x) * (p.x - c.x) + (p.y - c.y) * (p.y - c.y);
                    if (h2 >= rho * rho) return;
                    const double t = (p.z - c.z) - std::sqrt(rho * rho - h2);
                    if (t < -tol_ || t >= best || (j == skip && t < tol_)) return;
                    best = std::max(t, 0.0);
                    hit = grain(j);
                  });
    p.z -= std::max(best, 0.0);
    return hit;
  }

  // Along x(t) = m + R (cos t e1 + sin t e2), t in [0, end]: the first support not active
  // that the grain touches (`skip`: the one just left). Returns t (or -1) and sets `hit`.
  double first_contact(const Vec3& m, double R, const Vec3& e1, const Vec3& e2, double end,
                       std::uint32_t skip, Support& hit) const {
    double best = -1.0;
    auto consider = [&](const Support& s, double s0, double p, double q, double tol) {
      const double t = first_touch(s0, p, q, end, tol, s.id == skip);
      if (t >= 0.0 && (best < 0.0 || t < best)) {
        best = t;
        hit = s;
      }
    };
    for (int k = 0; k < 5; ++k) {
      const Support s = plane(k);
      if (is_active(s.id)) continue;
      consider(s, dot(s.c, m) - s.rho, R * dot(s.c, e1), R * dot(s.c, e2), tol_);
    }
    const double reach = R + r_ + rmax_;
    const Vec3 span{reach, reach, reach};
    for_grains_in(m - span, m + span, [&](std::uint32_t j) {
      if (is_active(j)) return;
      const Support s = grain(j);
      const Vec3 mc = m - s.c;
      consider(s, norm2(mc) + R * R - s.rho * s.rho, 2.0 * R * dot(e1, mc), 2.0 * R * dot(e2, mc),
               2.0 * s.rho * tol_);
    });
    return best;
  }

  static Vec3 at(const Vec3& m, double R, const Vec3& e1, const Vec3& e2, double t) {
    return m + R * (std::cos(t) * e1 + std::sin(t) * e2);
  }

  // Rolling over one grain along the great circle of steepest descent, until a new contact or
  // the equator (where its normal force vanishes and the grain falls off). A side wall alone
  // carries nothing: the grain falls along it.
  bool roll_one(Vec3& p, std::uint32_t& skip) {
    const Support s = active_[0];
    if (s.plane()) {
      active_.clear();
      skip = s.id;
      return false;
    }
    const Vec3 off = p - s.c;
    const double R = norm(off);
    const Vec3 e1 = (1.0 / R) * off;
    if (e1.z <= 1e-12) {  // at or below the equator: falls
      active_.clear();
      skip = s.id;
      return false;
    }
    Vec3 down = Vec3{0, 0, -1} + e1.z * e1;
    if (norm2(down) < 1e-24) down = Vec3{1, 0, 0} - e1.x * e1;  // balanced on the very top
    const Vec3 e2 = unit(down);
    const double end = wrap(std::atan2(e2.z, e1.z) + 0.5 * std::numbers::pi);  // equator
    Support hit;
    const double t = first_contact(s.c, R, e1, e2, end, skip, hit);
    p = at(s.c, R, e1, e2, t >= 0.0 ? t : end);
    skip = kNone;
    if (t >= 0.0) {
      active_.push_back(hit);
    } else {
      active_.clear();
      skip = s.id;
    }
    return false;
  }

  // Rolling on two supports along the circle of centres touching both.
  bool roll_two(Vec3& p, std::uint32_t& skip) {
    Support a = active_[0], b = active_[1];
    if (a.plane() && b.plane()) {  // two side walls: nothing holds the grain up
      active_.clear();
      return false;
    }
    if (a.plane()) std::swap(a, b);  // a is a grain
    const Vec3 u = b.plane() ? b.c : unit(b.c - a.c);
    const Vec3 m = a.c + dot(p - a.c, u) * u;
    const double R = norm(p - m);
    if (R < 1e-12 * rmax_) {  // centres in a line: cannot carry the weight
      drop(a.id, skip);
      return false;
    }
    const Vec3 e1 = (1.0 / R) * (p - m);
    // Normals n_k = c_k u + d_k w along the circle (w the unit radius): constants c_k, d_k.
    auto coeffs = [&](const Support& s, double& c, double& d) {
      if (s.plane()) {
        c = 1.0;
        d = 0.0;
      } else {
        c = dot(m - s.c, u) / s.rho;
        d = R / s.rho;
      }
    };
    double ca, da, cb, db;
    coeffs(a, ca, da);
    coeffs(b, cb, db);
    const double det = ca * db - cb * da;
    if (std::fabs(det) < 1e-12) {
      drop(b.id, skip);
      return false;
    }
    // Balance of the weight in the plane of u and w: N_a n_a + N_b n_b = alpha u + beta w.
    const double alpha = u.z;
    auto force_a = [&](double beta) { return (alpha * db - cb * beta) / det; };
    auto force_b = [&](double beta) { return (ca * beta - alpha * da) / det; };
    const double na = force_a(e1.z), nb = force_b(e1.z);
    if (na < -1e-12 || nb < -1e-12) {  // the weight pulls off one of them
      drop(na < nb ? a.id : b.id, skip);
      return false;
    }
    Vec3 tangent = cross(u, e1);
    if (std::fabs(tangent.z) < 1e-12) return true;  // lowest point of the circle
    const Vec3 e2 = tangent.z < 0.0 ? tangent : -tangent;
    const double phi = std::atan2(e2.z, e1.z), amp = std::hypot(e1.z, e2.z);
    double end = wrap(phi + std::numbers::pi);  // lowest point
    std::uint32_t lost = kNone;
    // beta = amp cos(t - phi) falls monotonically from e1.z to -amp over [0, end].
    auto loss = [&](double beta_zero, std::uint32_t id) {
      if (!(beta_zero < e1.z && beta_zero > -amp)) return;
      const double t = std::acos(beta_zero / amp) + phi;
      if (t > 0.0 && t < end) {
        end = t;
        lost = id;
      }
    };
    if (cb != 0.0) loss(alpha * db / cb, a.id);
    if (ca != 0.0) loss(alpha * da / ca, b.id);
    Support hit;
    const double t = first_contact(m, R, e1, e2, end, skip, hit);
    p = at(m, R, e1, e2, t >= 0.0 ? t : end);
    skip = kNone;
    if (t >= 0.0) {
      active_.push_back(hit);
      return false;
    }
    if (lost != kNone) {
      drop(lost, skip);
      return false;
    }
    return true;  // came to rest at the lowest point with both forces >= 0
  }

  // Three supports: stable if the weight is carried with non-negative forces.
  bool check_three(const Vec3& p, std::uint32_t& skip) {
    Vec3 n[3];
    for (int k = 0; k < 3; ++k) n[k] = active_[k].plane() ? active_[k].c : unit(p - active_[k].c);
    const double det = dot(n[0], cross(n[1], n[2]));
    if (std::fabs(det) < 1e-12) {  // coplanar normals: keep the older two
      drop(active_[2].id, skip);
      return false;
    }
    const Vec3 z{0, 0, 1};
    // Cramer's rule for N0 n0 + N1 n1 + N2 n2 = z.
    const double f[3] = {dot(z, cross(n[1], n[2])) / det, dot(n[0], cross(z, n[2])) / det,
                         dot(n[0], cross(n[1], z)) / det};
    const int worst = static_cast<int>(std::min_element(f, f + 3) - f);
    if (f[worst] >= -1e-12) return true;
    drop(active_[static_cast<std::size_t>(worst)].id, skip);
    return false;
  }

  void drop(std::uint32_t id, std::uint32_t& skip) {
    active_.erase(std::remove_if(active_.begin(), active_.end(),
                                 [id](const Support& s) { return s.id == id; }),
                  active_.end());
    skip = id;
  }

  double lx_, ly_, rmax_, h_, tol_;
  long nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<std::vector<std::uint32_t>> cells_;
  std::vector<Vec3> pos_;
  std::vector<double> rad_;
  std::vector<Support> active_;
  double r_ = 0.0, top_ = 0.0;
  DepositStats stats_;
};

// The packing compressed as it will be under its own weight, geometrically, so that the dynamics
// starts near its static state instead of sinking as a whole (a column-scale wave that shakes
// the surface grains out of their pockets). Hertzian grains under a vertical stress p strain as
// p^(2/3); with p(z) = rho_b g (H - z) (hydrostatic, H the top, rho_b the bulk density) the
// heights become z - U(z), U(z) = A (3/5) [H^(5/3) - (H - z)^(5/3)]. The one constant A is
// calibrated so that the Hertz forces of the compressed packing (Eq. A1, 4/3 Y* sqrt(R*)
// delta^(3/2)) carry, across horizontal planes at H/4, H/2 and 3H/4, the weight above them.
// Returns the largest settlement, m.
double compress_under_weight(std::vector<Vec3>& pos, const std::vector<double>& rad,
                             const World& world, double density, double area) {
  const std::size_t n = pos.size();
  if (n == 0) return 0.0;
  constexpr double g = kGravity;
  const auto ball = [](double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; };
  double top = 0.0, volume = 0.0, rmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    top = std::max(top, pos[i].z + rad[i]);
    volume += ball(rad[i]);
    rmax = std::max(rmax, rad[i]);
  }
  const double bulk = density * volume / (area * top);
  const double y_pp = world.materials.pair(kParticleMaterial, kParticleMaterial).effective_youngs;
  const std::vector<Vec3> start = pos;
  auto shape = [&](double z) {  // U(z) / A
    const double depth = std::max(top - z, 0.0);
    return std::pow(bulk * g, 2.0 / 3.0) * 0.6 *
           (std::pow(top, 5.0 / 3.0) - std::pow(depth, 5.0 / 3.0));
  };
  const double planes[3] = {0.25 * top, 0.5 * top, 0.75 * top};
  double weight_above = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (double zc : planes)
      if (start[i].z > zc) weight_above += density * ball(rad[i]) * g;
  // First guess: a mean overlap from the mean contact force of an isotropic packing with six
  // contacts per grain at phi = 0.58, <f> = pi d^2 p / (phi Z), strain = delta / d.
  const double d = 2.0 * rmax;
  const double kn = 4.0 / 3.0 * y_pp * std::sqrt(0.25 * d);
  double a = std::pow(std::numbers::pi * d * d / (0.58 * 6.0) / kn, 2.0 / 3.0) / d;
  CellGrid grid;
  PairList list;
  for (int iter = 0; iter < 4; ++iter) {
    for (std::size_t i = 0; i < n; ++i) pos[i] = start[i] - Vec3{0.0, 0.0, a * shape(start[i].z)};
    grid.build(pos, 2.0 * rmax + 0.1 * d);
    build_pair_list(grid, pos, rad, 0.1 * d, list);
    double carried = 0.0;
    for_each_overlap(
        list, pos, rad,
        [&](std::size_t i, std::uint32_t j, std::uint32_t, const Vec3& dx, double dist,
            double overlap) {
          const double r_star = rad[i] * rad[j] / (rad[i] + rad[j]);
          const double f = 4.0 / 3.0 * y_pp * std::sqrt(r_star) * std::pow(overlap, 1.5);
          const double lo = std::min(pos[i].z, pos[j].z), hi = std::max(pos[i].z, pos[j].z);
          for (double zc : planes)
            if (lo < zc && hi >= zc) carried += f * std::fabs(dx.z) / dist;
        });
    if (!(carried > 0.0)) break;
    a *= std::pow(weight_above / carried, 2.0 / 3.0);
  }
  // The affine estimate is too stiff: real packings also relax non-affinely under load and sink
  // further (effective-medium theory overestimates granular moduli, Makse et al., PRE 70, 061302,
  // 2004). The factor is measured: the bed rings least and settles first with it (quick: 33 200
  // steps with 1, 8400 with 1.4-1.6; large: 7200 with 1.5; docs/physics.md Sec. 7.2a).
  a *= kNonAffineSettlement;
  double settlement = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    pos[i] = start[i] - Vec3{0.0, 0.0, a * shape(start[i].z)};
    settlement = std::max(settlement, a * shape(start[i].z));
  }
  return settlement;
}

}  // namespace

DepositStats deposit_particles(World& world, const RunConfig& cfg, std::uint64_t count,
                               bool compress) {
  const ParticleSpec& ps = cfg.particles;
  const double lx = cfg.container.size_x, ly = cfg.container.size_y;
  std::mt19937_64 rng(cfg.bed.seed);
  Depositor dep(cfg, count);
  for (std::uint64_t k = 0; k < count; ++k) {
    const double r = draw_radius(ps, rng);
    // Released uniformly over the whole cross-section, as grains rain into a container; a grain
    // released closer than r to a side wall starts touching it. (Releasing only over
    // [r, L - r] starves the strips along the walls: 30 % fewer grains in the first 1 cm of a
    // 12 cm box, a surface ~11 mm lower at the walls than at the centre.)
    const double x = std::clamp(lx * uniform01(rng), r, lx - r);
    const double y = std::clamp(ly * uniform01(rng), r, ly - r);
    dep.deposit(x, y, r);
  }
  DepositStats s = dep.stats();
  if (compress)
    s.settlement = compress_under_weight(dep.positions(), dep.radii(), world, ps.density, lx * ly);
  for (std::size_t k = 0; k < dep.positions().size(); ++k) {
    world.particles.add(dep.positions()[k], {}, {}, dep.radii()[k], ps.density, kParticleMaterial);
    s.top = std::max(s.top, dep.positions()[k].z);
  }
  return s;
}

}  // namespace intrude
