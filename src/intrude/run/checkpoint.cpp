// The bed and intrusion checkpoint formats of `intrude run`.
#include "intrude/run/checkpoint.hpp"

#include <istream>
#include <nlohmann/json.hpp>
#include <ostream>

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

}  // namespace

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
                         BedResume& resume) {
  if (!header_matches(in, kBedCheckpointMagic, fingerprint)) return false;
  BedResume r;
  get(in, r);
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
  get_vec(in, r.samples);
  const nlohmann::json record = nlohmann::json::parse(get_string(in));
  CheckpointedBed b{bed_stats_from_json(record), record.value("cached", false)};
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
  std::uint64_t n = 0;
  get(in, n);
  if (n > 100000) throw std::runtime_error("checkpoint is corrupt (body count)");
  r.bodies.resize(n);
  r.prev.resize(n);
  r.placed.start_reference.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    BodyRecord& b = r.bodies[k];
    b.name = get_string(in);
    get(in, b.peak_force);
    get(in, b.max_depth);
    get(in, r.prev[k]);
    get(in, r.placed.start_reference[k]);
    get_vec(in, b.samples);
  }
  const nlohmann::json record = nlohmann::json::parse(get_string(in));
  bed = {bed_stats_from_json(record), record.value("cached", false)};
  resume = std::move(r);
  return true;
}

}  // namespace intrude
