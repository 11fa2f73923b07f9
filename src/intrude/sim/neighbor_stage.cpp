// Stage 3 of the step: the neighbour rebuild (cell grid, pair list with skin, boundary
// candidates), with the contact history carried over by matching pairs, and the spatial sort of
// the particle slots every settings.sort_every_rebuilds rebuilds.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "intrude/sim/stage_clock.hpp"
#include "intrude/sim/world.hpp"

namespace intrude {

namespace {

// The spatial sort orders the particles in columns of kSortTile x kSortTile cells
// (CellGrid::tiled_order). With the plain cell order a grain's partners one layer up are a whole
// layer of the container ahead in memory, and that window outgrows the caches as the container
// widens. In columns, 6 mm grains on 1 thread take 104 ns per particle-step against 109 in
// plain order at 33 k grains, 117 against 129 at 133 k, 102 against 127 at 530 k (medians of 3,
// docs/performance.md); columns of 8 cells take about the same as 16.
constexpr int kSortTile = 16;

}  // namespace

void World::rebuild() {
  const auto t0 = Clock::now();
  records_current_ = false;  // slots may be permuted
  double rmax = 0.0;
  for (double r : particles.radius) rmax = std::max(rmax, r);
  const double cell = 2.0 * rmax + settings.skin;
  const bool periodic = is_periodic(settings.period);
  if (periodic) {
    const double per[3] = {settings.period.x, settings.period.y, settings.period.z};
    for (int a = 0; a < 3; ++a)
      if (per[a] > 0.0 && per[a] <= 2.0 * cell)
        throw std::invalid_argument(
            "world period along " + std::string(1, "xyz"[a]) + " = " + std::to_string(per[a]) +
            " m: must exceed twice the interaction range 2 r_max + skin = " + std::to_string(cell) +
            " m");
    wrap_positions(particles.position, settings.period);
  }
  grid_.build(particles.position, cell);

  std::vector<std::uint32_t> old_of_new;
  const bool sort_now = settings.sort_every_rebuilds > 0 &&
                        rebuilds_ % static_cast<std::uint64_t>(settings.sort_every_rebuilds) == 0;
  if (sort_now) {
    old_of_new = grid_.tiled_order(kSortTile);  // neighbours close in memory
    particles.permute(old_of_new);
    grid_.build(particles.position, cell);
  }

  // Into the buffers of the list before last (kept with 25 % slack by build_pair_list): a fresh
  // page costs 10-20 us on this VM, and glibc serves arrays above 32 MB with new pages every
  // time. At 959 k grains (2 threads) the zeroing of the springs alone takes 0.3-0.6 s per
  // rebuild in new vectors, 8-19 ms in reused ones (docs/performance.md). The spare doubles the
  // list's memory between rebuilds, not its peak: old and new list coexist during every rebuild.
  PairList fresh = std::move(spare_pairs_);
  if (periodic) {
    // The grains, then their images near the faces: one grid and one list over both.
    PeriodicImages fresh_images;
    build_periodic_pair_list(particles.position, particles.radius, settings.period, cell,
                             settings.skin, grid_, fresh_images, position_images_, radius_images_,
                             fresh, pair_scratch_);
    transfer_springs(pairs_, old_of_new, fresh, &images_, &fresh_images);
    images_ = std::move(fresh_images);
  } else {
    build_pair_list(grid_, particles.position, particles.radius, settings.skin, fresh,
                    pair_scratch_);
    transfer_springs(pairs_, old_of_new, fresh);
  }
  spare_pairs_ = std::move(pairs_);
  pairs_ = std::move(fresh);

  BoundaryList fresh_boundary;
  build_boundary_list(fresh_boundary);
  for (std::size_t e = 0; e < fresh_boundary.size(); ++e) {
    const std::uint32_t p = fresh_boundary.particle[e];
    const std::uint32_t op = old_of_new.empty() ? p : old_of_new[p];
    const long k = boundary_.find(op, fresh_boundary.body[e]);
    if (k < 0) continue;
    fresh_boundary.spring[e] = boundary_.spring[static_cast<std::size_t>(k)];
    if (static_cast<std::size_t>(k) < boundary_.hint.size())
      fresh_boundary.hint[e] = boundary_.hint[static_cast<std::size_t>(k)];
  }
  boundary_ = std::move(fresh_boundary);
  index_lists();

  position_at_build_ = particles.position;
  for (Body& b : bodies) b.moved_since_build = 0.0;
  // Not cleared: with every pair marked as touched, the next pass writes or clears the entry of
  // every pair that pass 2 reads, and a recording pass writes or clears every per-pair force.
  // Grown with 25 % slack: reallocating them at every rebuild (fresh pages from the system)
  // costs about half of the rebuild time from 0.4 M grains on.
  const auto size_to = [](std::vector<Vec3>& a, std::size_t size) {
    if (size > a.capacity()) a.reserve(size + size / 4);
    a.resize(size);
  };
  size_to(contact_force_, pairs_.pairs());
  size_to(cross_force_, pairs_.pairs());
  size_to(cross_torque_j_, pairs_.pairs());
  touched_.assign(pairs_.pairs(), 1);  // the first pass clears the springs of pairs now apart
  boundary_force_.assign(boundary_.size(), Vec3{});
  boundary_torque_.assign(boundary_.size(), Vec3{});
  boundary_body_torque_.assign(boundary_.size(), Vec3{});
  ++rebuilds_;
  times_.neighbor += seconds_since(t0);
}

void World::index_lists() {
  const std::size_t n = particles.size();
  boundary_offset_.assign(n + 1, 0);
  for (std::uint32_t p : boundary_.particle) ++boundary_offset_[p + 1];
  for (std::size_t i = 0; i < n; ++i) boundary_offset_[i + 1] += boundary_offset_[i];
  pair_owner_.resize(pairs_.pairs());
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i)
    std::fill(pair_owner_.begin() + pairs_.offset[i], pair_owner_.begin() + pairs_.offset[i + 1],
              static_cast<std::uint32_t>(i));
  const auto& mat = particles.material;
  single_material_ =
      std::all_of(mat.begin(), mat.end(), [&](std::uint32_t m) { return m == mat.front(); });
}

void World::build_boundary_list(BoundaryList& out) const {
  const std::size_t n = particles.size();
  const std::size_t nb = bodies.size();
  // Per particle, the bodies within reach; particles ascend, so the list is sorted.
  std::vector<std::uint8_t>& flags = boundary_flags_;
  flags.resize(n * nb);
  std::vector<std::uint8_t> plain(nb);  // the shape's own distance will do (body.hpp)
  for (std::size_t b = 0; b < nb; ++b) plain[b] = bodies[b].translates_only();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    const double reach = particles.radius[i] + settings.skin;
    const Vec3& x = particles.position[i];
    for (std::size_t b = 0; b < nb; ++b)
      flags[i * nb + b] = (plain[b] ? closest_point(bodies[b].shape, x).distance
                                    : bodies[b].surface_at(x).distance) < reach;
  }
  out = {};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t b = 0; b < nb; ++b)
      if (flags[i * nb + b]) {
        out.particle.push_back(static_cast<std::uint32_t>(i));
        out.body.push_back(static_cast<std::uint32_t>(b));
      }
  out.spring.assign(out.particle.size(), Vec3{});
  out.hint.assign(out.particle.size(), TriangleMesh::kNoHint);
}

}  // namespace intrude
