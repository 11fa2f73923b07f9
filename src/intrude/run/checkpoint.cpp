// The bed and intrusion checkpoint formats of `intrude run`.
#include "intrude/run/checkpoint.hpp"

#include <cmath>
#include <istream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <stdexcept>

#include "intrude/core/binary_io.hpp"
#include "intrude/io/config.hpp"
#include "intrude/run/outputs.hpp"

namespace intrude {

using binary::get;
using binary::get_string;
using binary::get_vec;
using binary::put;
using binary::put_string;
using binary::put_vec;

namespace {

// The header every checkpoint starts with; false when it is of another kind or config.
bool header_matches(std::istream& in, std::uint64_t magic, const std::string& fingerprint) {
  std::uint64_t m = 0;
  get(in, m);
  return m == magic && get_string(in) == fingerprint;
}

[[noreturn]] void corrupt(const std::string& what) {
  throw std::runtime_error("checkpoint is corrupt (" + what + ")");
}

bool finite(double v) { return std::isfinite(v); }
bool finite(const Vec3& v) { return finite(v.x) && finite(v.y) && finite(v.z); }
bool finite(const Quat& q) { return finite(q.w) && finite(q.x) && finite(q.y) && finite(q.z); }
bool finite(const ForceSample& f) {
  return finite(f.time) && finite(f.depth) && finite(f.fz_total) && finite(f.rod[0]) &&
         finite(f.rod[1]);
}
bool finite(const BodySample& b) {
  return finite(b.time) && finite(b.position) && finite(b.orientation) && finite(b.velocity) &&
         finite(b.angular_velocity) && finite(b.force) && finite(b.torque) && finite(b.depth) &&
         finite(b.work);
}

// The bed record of a checkpoint, checked against the world it belongs to.
CheckpointedBed read_bed_record(std::istream& in) {
  const nlohmann::json record = nlohmann::json::parse(get_string(in, 1u << 20));
  CheckpointedBed b{bed_stats_from_json(record), record.value("cached", false)};
  const BedStats& s = b.stats;
  if (!finite(s.simulated_time) || !finite(s.wall_time) || !finite(s.energy_ratio) ||
      !finite(s.packing_fraction) || !finite(s.surface_height))
    corrupt("bed record");
  return b;
}

}  // namespace

void check_grains(const World& world, const RunConfig& cfg, std::size_t recorded) {
  const Particles& p = world.particles;
  if (recorded != p.size())
    throw std::runtime_error("the bed record has " + std::to_string(recorded) +
                             " grains, the state " + std::to_string(p.size()));
  const ParticleSpec& ps = cfg.particles;
  const double r_min = 0.5 * ps.smallest_diameter() * (1.0 - 1e-9);
  const double r_max = 0.5 * ps.largest_diameter() * (1.0 + 1e-9);
  const double reach = ps.largest_diameter();  // how far a centre may lie outside a wall
  for (std::size_t k = 0; k < p.size(); ++k) {
    const auto grain = [&] { return "grain " + std::to_string(p.id[k]); };
    if (p.material[k] != kParticleMaterial)
      throw std::runtime_error(grain() + " has material " + std::to_string(p.material[k]));
    const double r = p.radius[k];
    if (r < r_min || r > r_max)
      throw std::runtime_error(grain() + " has radius " + std::to_string(r) +
                               " m, outside the config's " + std::to_string(r_min) + " .. " +
                               std::to_string(r_max) + " m");
    const double mass = ps.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    if (std::fabs(p.mass[k] - mass) > 1e-9 * mass)
      throw std::runtime_error(grain() + " has the mass of another density");
    const Vec3& x = p.position[k];
    if (x.x < -reach || x.x > cfg.container.size_x + reach || x.y < -reach ||
        x.y > cfg.container.size_y + reach || x.z < -reach)
      throw std::runtime_error(grain() + " lies outside the container");
  }
}

std::string run_fingerprint(const RunConfig& cfg) {
  nlohmann::json j = without_run_environment(config_to_json(cfg));
  j.erase("output");  // what is written, not what is simulated
  j.erase("rft");     // read by `intrude rft` only
  return j.dump();
}

void write_bed_checkpoint(std::ostream& out, const std::string& fingerprint, const World& world,
                          const BedResume& resume) {
  put(out, kBedCheckpointMagic);
  put_string(out, fingerprint);
  put(out, resume);
  world.save(out);
}

bool read_bed_checkpoint(std::istream& in, const std::string& fingerprint, World& world,
                         BedResume& resume, int last_phase) {
  if (!header_matches(in, kBedCheckpointMagic, fingerprint)) return false;
  BedResume r;
  get(in, r);
  if (r.phase < 0 || r.phase > last_phase || !finite(r.phase_start_time) || !finite(r.fall_time) ||
      !finite(r.wall_time_before) || !finite(r.patch_time))
    corrupt("where the preparation stood");
  world.load(in);
  resume = r;
  return true;
}

void write_intrusion_checkpoint(std::ostream& out, const std::string& fingerprint,
                                const World& world, const IntrusionState& state,
                                const std::vector<ForceSample>& samples,
                                const CheckpointedBed& bed) {
  nlohmann::json record = bed_stats_json(bed.stats);
  record["cached"] = bed.cached;
  put(out, kIntrusionCheckpointMagic);
  put_string(out, fingerprint);
  put(out, state);
  put_vec(out, samples);
  put_string(out, record.dump());
  world.save(out);
}

bool read_intrusion_checkpoint(std::istream& in, const std::string& fingerprint, World& world,
                               IntrusionResume& resume, CheckpointedBed& bed) {
  if (!header_matches(in, kIntrusionCheckpointMagic, fingerprint)) return false;
  IntrusionResume r;
  get(in, r.state);
  const IntrusionState& st = r.state;
  if (st.step > st.steps || !finite(st.depth0) || !finite(st.start_bottom_z) || !finite(st.work) ||
      !finite(st.work_above_surface) || !finite(st.peak_force) || !finite(st.wall_time_before) ||
      !finite(st.prev))
    corrupt("where the intrusion stood");
  get_vec(in, r.samples);
  for (const ForceSample& f : r.samples)
    if (!finite(f)) corrupt("a force sample is not finite");
  const CheckpointedBed b = read_bed_record(in);
  world.load(in);
  resume = std::move(r);
  bed = b;
  return true;
}

void write_bodies_checkpoint(std::ostream& out, const std::string& fingerprint, const World& world,
                             const BodiesResume& r, const CheckpointedBed& bed) {
  nlohmann::json record = bed_stats_json(bed.stats);
  record["cached"] = bed.cached;
  put(out, kBodiesCheckpointMagic);
  put_string(out, fingerprint);
  put(out, r.state);
  put(out, static_cast<std::uint64_t>(r.bodies.size()));
  for (std::size_t k = 0; k < r.bodies.size(); ++k) {
    const BodyRecord& b = r.bodies[k];
    put_string(out, b.name);
    put(out, b.peak_force);
    put(out, b.max_depth);
    put(out, r.prev[k]);
    put(out, r.placed.start_reference[k]);
    put_vec(out, b.samples);
  }
  put_string(out, record.dump());
  world.save(out);
}

bool read_bodies_checkpoint(std::istream& in, const std::string& fingerprint, BodiesResume& resume,
                            CheckpointedBed& bed) {
  if (!header_matches(in, kBodiesCheckpointMagic, fingerprint)) return false;
  BodiesResume r;
  get(in, r.state);
  if (!finite(r.state.start_time) || !finite(r.state.wall_time_before))
    corrupt("where the bodies stood");
  std::uint64_t n = 0;
  get(in, n);
  if (n > 100000) throw std::runtime_error("checkpoint is corrupt (body count)");
  r.bodies.resize(n);
  r.prev.resize(n);
  r.placed.start_reference.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    BodyRecord& b = r.bodies[k];
    b.name = get_string(in, 4096);
    get(in, b.peak_force);
    get(in, b.max_depth);
    get(in, r.prev[k]);
    get(in, r.placed.start_reference[k]);
    get_vec(in, b.samples);
    bool ok = finite(b.peak_force) && finite(b.max_depth) && finite(r.prev[k]) &&
              finite(r.placed.start_reference[k]);
    for (const BodySample& x : b.samples) ok = ok && finite(x);
    if (!ok) corrupt("the record of body '" + b.name + "' is not finite");
  }
  bed = read_bed_record(in);
  resume = std::move(r);
  return true;
}

}  // namespace intrude
