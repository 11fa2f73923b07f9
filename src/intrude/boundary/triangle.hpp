// Closest point of a point to a triangle by its Voronoi regions: the face interior, the three
// edges and the three vertices (Ericson, Real-Time Collision Detection, 2005, Sec. 5.1.5).
// Edge k joins vertex k and vertex (k + 1) % 3.
#pragma once

#include <cstdint>

#include "intrude/core/vec3.hpp"

namespace intrude {

enum class TriangleFeature : std::uint8_t { face, edge0, edge1, edge2, vertex0, vertex1, vertex2 };

inline bool is_edge(TriangleFeature f) {
  return f == TriangleFeature::edge0 || f == TriangleFeature::edge1 || f == TriangleFeature::edge2;
}
inline bool is_vertex(TriangleFeature f) {
  return f == TriangleFeature::vertex0 || f == TriangleFeature::vertex1 ||
         f == TriangleFeature::vertex2;
}
// Index 0..2 of the edge or vertex a feature names.
inline int feature_index(TriangleFeature f) {
  const int i = static_cast<int>(f);
  return i >= 4 ? i - 4 : i - 1;
}

struct TrianglePoint {
  Vec3 point;               // closest point on the triangle
  double distance2;         // squared distance from the query point to `point`
  TriangleFeature feature;  // the region the closest point lies in
};

// Closest point to p on the segment a-b, as a triangle feature (an end when clamped).
inline TrianglePoint closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b,
                                        TriangleFeature edge, TriangleFeature va,
                                        TriangleFeature vb) {
  const Vec3 ab = b - a;
  const double len2 = norm2(ab);
  const double t = len2 > 0.0 ? dot(p - a, ab) / len2 : 0.0;
  if (t <= 0.0) return {a, norm2(p - a), va};
  if (t >= 1.0) return {b, norm2(p - b), vb};
  const Vec3 q = a + t * ab;
  return {q, norm2(p - q), edge};
}

// The closest point of triangle (a, b, c) to p. The region tests use only dot products of edge
// vectors with p - vertex (the height of p above the plane cancels out). An accepted triangle
// can still be a sliver whose face test rounds to a zero or negative area: then the closest of
// the three edges (all three tried) is the answer, which is exact for a triangle of no area.
inline TrianglePoint closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                         const Vec3& c) {
  using F = TriangleFeature;
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, norm2(ap), F::vertex0};
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, norm2(bp), F::vertex1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const Vec3 q = a + (d1 / (d1 - d3)) * ab;
    return {q, norm2(p - q), F::edge0};
  }
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, norm2(cp), F::vertex2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const Vec3 q = a + (d2 / (d2 - d6)) * ac;
    return {q, norm2(p - q), F::edge2};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const Vec3 q = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    return {q, norm2(p - q), F::edge1};
  }
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) {
    // Rounding left no face region (a sliver): the nearest edge.
    TrianglePoint best = closest_on_segment(p, a, b, F::edge0, F::vertex0, F::vertex1);
    const TrianglePoint e1 = closest_on_segment(p, b, c, F::edge1, F::vertex1, F::vertex2);
    if (e1.distance2 < best.distance2) best = e1;
    const TrianglePoint e2 = closest_on_segment(p, c, a, F::edge2, F::vertex2, F::vertex0);
    if (e2.distance2 < best.distance2) best = e2;
    return best;
  }
  const double v = vb / sum, w = vc / sum;
  const Vec3 q = a + v * ab + w * ac;
  return {q, norm2(p - q), F::face};
}

}  // namespace intrude
