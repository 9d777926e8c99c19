#pragma once
// The convex hull of points in the plane (Andrew's monotone chain): the
// extremes of any linear function over a point set lie on its hull, so a
// search over orientations (a face's smallest bounding box) needs only
// the hull's few vertices.

#include <cstddef>
#include <span>

#include <Eigen/Core>

namespace binlight::geom {

// Sorts `points` and writes the hull's vertices, counter-clockwise without
// repeats or collinear points, into `hull` (which must hold
// points.size() + 1); returns how many. Fewer than three distinct points
// come back as they are (one or two vertices).
std::size_t convex_hull(std::span<Eigen::Vector2d> points, std::span<Eigen::Vector2d> hull);

}  // namespace binlight::geom
