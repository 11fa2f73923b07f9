// The checkpoints of `intrude run`: a bed preparation (bed.partial, or <key>.partial in the bed
// cache) and an intrusion (intrusion.checkpoint). Each file is a magic number, the fingerprint
// of the config it belongs to, the scene's own state record, and World::save. A file of another
// config is not resumed; a truncated or corrupt one is an error (std::runtime_error): the
// readers check what World::load does not (every state value finite, the bed record's).
// On disk each is sealed by a checksum (core/atomic_file.hpp: write_sealed, read_sealed).
//
// Layout (native byte order, strings as a uint64 length then the bytes):
//   bed:       u64 "BPARTL02" | string fingerprint | BedResume (raw) | World
//   intrusion: u64 "ITNRCK01" | string fingerprint | IntrusionState (raw) |
//              u64 n | n ForceSample (raw) | string bed record (JSON, bed_stats_json + "cached") |
//              World (with the two rods)
//   bodies:    u64 "ITBDCK01" | string fingerprint | BodiesState (raw) | u64 n, then per body:
//              string name | peak force, max depth (f64) | last sample (raw) | start reference |
//              u64 m | m BodySample (raw); then string bed record (JSON) | World
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "intrude/scene/bed.hpp"
#include "intrude/scene/bodies.hpp"
#include "intrude/scene/intrusion.hpp"

namespace intrude {

inline constexpr std::uint64_t kBedCheckpointMagic = 0x32304c5452415042ull;        // "BPARTL02"
inline constexpr std::uint64_t kIntrusionCheckpointMagic = 0x31304b43524e5449ull;  // "ITNRCK01"
inline constexpr std::uint64_t kBodiesCheckpointMagic = 0x31304b4344425449ull;     // "ITBDCK01"

// The grains of a world read back (bed cache, checkpoints) are those the config makes: the
// particle material, radii within its diameters, masses of its density, centres in the
// container (within a diameter of the walls); and `recorded` of them, as the bed record says.
// Throws std::runtime_error naming the first grain that is not.
void check_grains(const World& world, const RunConfig& cfg, std::size_t recorded);

// What a checkpoint must match to be resumed: the resolved config, except what cannot change
// results (run environment and outputs).
std::string run_fingerprint(const RunConfig& cfg);

void write_bed_checkpoint(std::ostream& out, const std::string& fingerprint, const World& world,
                          const BedResume& resume);
// Reads a bed checkpoint into `world` (a fresh container) and `resume`. False, with nothing
// read into them, when the file is not a bed checkpoint or belongs to another fingerprint.
// A phase past `last_phase` (bed_phase_count(cfg) - 1, scene/bed.hpp) is corrupt.
bool read_bed_checkpoint(std::istream& in, const std::string& fingerprint, World& world,
                         BedResume& resume, int last_phase);

// The settled bed an intrusion started from, as its checkpoint records it.
struct CheckpointedBed {
  BedStats stats;
  bool cached = false;  // came from the bed cache
};

void write_intrusion_checkpoint(std::ostream& out, const std::string& fingerprint,
                                const World& world, const IntrusionState& state,
                                const std::vector<ForceSample>& samples,
                                const CheckpointedBed& bed);
// Reads an intrusion checkpoint. `world` must be a fresh container with placeholder rods
// (add_rods), which World::load overwrites. False, with nothing read into world, resume and
// bed, when the file is not an intrusion checkpoint or belongs to another fingerprint.
bool read_intrusion_checkpoint(std::istream& in, const std::string& fingerprint, World& world,
                               IntrusionResume& resume, CheckpointedBed& bed);

void write_bodies_checkpoint(std::ostream& out, const std::string& fingerprint, const World& world,
                             const BodiesResume& state, const CheckpointedBed& bed);
// Reads the records of a bodies checkpoint, not the world: `resume.placed.start_reference` says
// where to put the placeholder bodies (add_bodies); World::load then reads the rest of the
// stream. False when the file is not a bodies checkpoint or belongs to another fingerprint.
bool read_bodies_checkpoint(std::istream& in, const std::string& fingerprint, BodiesResume& resume,
                            CheckpointedBed& bed);

}  // namespace intrude
