// Snapshots of a run at chosen depths: particles (id, position, velocity, angular velocity,
// radius), contacts (the two bodies, contact point, normal force magnitude, tangential force)
// and the rods' geometry; a compact binary form with a reader, for analysis.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "intrude/core/vec3.hpp"

namespace intrude {

class World;

struct ContactRecord {
  std::uint32_t a = 0;      // particle id
  std::int64_t b = 0;       // particle id if >= 0; otherwise -(body index + 1): wall or rod
  Vec3 point;               // contact point, m
  double normal_force = 0;  // |F_n|, N (the normal component of the contact force)
  Vec3 tangential_force;    // N, on particle a
};

struct RodGeometry {
  bool square = true;  // square prism, else cylinder (axis along x)
  Vec3 center;         // m
  double width = 0;    // side or diameter, m
  double length = 0;   // along x, m
};

struct Snapshot {
  double time = 0.0;   // s (simulated)
  double depth = 0.0;  // m, rods' bottom below the free surface (0 for the bed at rest)
  std::string label;   // e.g. "rest", "z=4cm"
  std::vector<std::uint32_t> id;
  std::vector<Vec3> position, velocity, angular_velocity;
  std::vector<double> radius;
  std::vector<ContactRecord> contacts;
  std::vector<RodGeometry> rods;
  std::vector<std::string> body_names;  // index -> name ("floor", "wall_x0", ..., "rod0", "rod1")
};

// Everything in contact now (overlap > 0), particles sorted by id. `rods` describes the bodies
// named rod0/rod1 (empty for the bed at rest).
Snapshot capture_snapshot(const World& world, double depth, const std::string& label,
                          const std::vector<RodGeometry>& rods);

// Binary snapshot (little-endian doubles, versioned header "ITRSNP02", sealed by a checksum:
// core/atomic_file.hpp); write is atomic. read_snapshot checks the seal, every index (ids in
// order, contacts' particles and bodies) and that every value is finite, and throws BadFile
// naming the file and what is wrong (a snapshot of format 01, without a seal, too).
void write_snapshot(const std::string& path, const Snapshot& s);
Snapshot read_snapshot(const std::string& path);

}  // namespace intrude
