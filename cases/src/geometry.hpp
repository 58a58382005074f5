#pragma once
// Geometry builders: boundary particles along polylines and on/in polygons.
#include <cstddef>
#include <vector>

namespace sph::geometry {

struct Vec2 {
    double x, y;
};

/// Particles along the polyline at (close to) `spacing`: each segment is split into a whole
/// number of equal parts, so every vertex gets a particle and corners are shared.
void appendPolyline(std::vector<Vec2>& out, const std::vector<Vec2>& pts, double spacing);

/// A closed polygon's outline; with `filled`, also a square lattice of the same spacing inside
/// it, keeping at least half a spacing from the outline (a solid body fluid cannot enter).
void appendPolygon(std::vector<Vec2>& out, const std::vector<Vec2>& verts, double spacing,
                   bool filled);

/// Removes later points closer than `tol` to an earlier one (shared corners of walls); returns
/// the original indices of the points kept.
std::vector<std::size_t> removeDuplicates(std::vector<Vec2>& pts, double tol);

/// The polyline moved sideways by `offset` to the right of its direction of travel (mitred
/// corners, the miter capped at 2 offset). Walls are given with the fluid on their left, so this
/// places the particle line outside the fluid.
std::vector<Vec2> offsetPolyline(const std::vector<Vec2>& pts, double offset);

/// The closed polygon grown outward by `offset` (either vertex order), same corner rule.
std::vector<Vec2> offsetPolygon(const std::vector<Vec2>& verts, double offset);

bool pointInPolygon(const Vec2& p, const std::vector<Vec2>& poly);
double distanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b);

} // namespace sph::geometry
