// ParaView-readable output of snapshots: VTK XML UnstructuredGrid files (.vtu, zlib-compressed
// appended binary) for particles, contacts and rod surfaces, and .pvd collections over time.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "intrude/analysis/snapshot.hpp"
#include "intrude/boundary/tessellate.hpp"

namespace intrude {

// All writers are atomic (path.tmp, then rename) and throw std::runtime_error on I/O errors
// and std::invalid_argument on an inconsistent snapshot. Every .vtu file also carries the
// snapshot's time as the field array TimeValue.

// One VTK_VERTEX per particle, in snapshot order. Point data: id (UInt32), radius, diameter,
// velocity (3), angular_velocity (3), speed (|velocity|), all Float64 except id.
void write_particles_vtu(const std::string& path, const Snapshot& s);

// One VTK_LINE per contact, in snapshot order: particle–particle from the centre of a to the
// centre of b, particle–body from the centre of a to the contact point. Points: the centres of
// the particles that touch anything (shared by their lines, in snapshot order), then one
// contact point per particle–body contact. Cell data: normal_force (Float64),
// tangential_force (Float64 x3), kind (Int32: 0 particle–particle, 1 wall, 2 rod; a body is a
// rod when its name starts with "rod").
void write_contacts_vtu(const std::string& path, const Snapshot& s);

// The rods' closed surfaces, outward-oriented: a square prism as 6 VTK_QUADs, a cylinder (axis
// x) as 48 side VTK_QUADs and two 48-gon VTK_POLYGON end caps. Cell data: rod (Int32, index
// into s.rods).
void write_rods_vtu(const std::string& path, const Snapshot& s);

// Body surfaces (boundary/tessellate.hpp) as VTK_TRIANGLEs at `time`. Cell data: body (Int32,
// the index into the run's list of bodies each triangle belongs to).
void write_surfaces_vtu(const std::string& path, double time, const SurfaceTriangles& surfaces,
                        const std::vector<std::int32_t>& body_of_triangle);

// ParaView collection: one DataSet per (timestep, file name relative to the .pvd) entry,
// part 0. Write one collection per kind of file (particles, contacts, rods).
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries);

}  // namespace intrude
