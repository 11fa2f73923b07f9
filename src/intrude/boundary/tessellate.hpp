// A body's surface as triangles in world coordinates, for pictures (ParaView snapshots): boxes
// by their 12 triangles, cylinders and cones by `sides` facets around the axis, spheres by
// latitude and longitude bands, meshes by their own triangles; planes have none.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "intrude/boundary/body.hpp"

namespace intrude {

struct SurfaceTriangles {
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside
};

// Appends the surface of `b` at its current pose to `out`.
void tessellate(const Body& b, SurfaceTriangles& out, int sides = 32);

}  // namespace intrude
