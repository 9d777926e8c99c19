#pragma once
// Where along its axis a fitted cylinder or cone was seen. A stray point
// can lie on the surface's continuation beyond the part and still count as
// an inlier, so the extent is the run of inliers around their median height
// without a gap wider than `max_gap_mm`, not their minimum and maximum.

#include <cstdint>
#include <span>

#include "fit/cone.hpp"
#include "fit/cylinder.hpp"
#include "fit/plane.hpp"
#include "fit/point_span.hpp"
#include "fit/sphere.hpp"

namespace binlight::fit {

// `scratch` holds one double per index. The cylinder's point moves to the
// middle of the extent and gets its length; the cone gets its near and far
// ends (from the apex). Planes and spheres have no axis: nothing changes.
// `trim` (under 0.5) leaves that share of the run's points out at either
// end (mixed pixels beyond an end lie on the surface's continuation).
void measure_extent(Cylinder& shape, PointSpan points, std::span<const std::uint32_t> indices,
                    std::span<double> scratch, double max_gap_mm, double trim = 0.0);
void measure_extent(Cone& shape, PointSpan points, std::span<const std::uint32_t> indices, std::span<double> scratch,
                    double max_gap_mm);
inline void measure_extent(Plane&, PointSpan, std::span<const std::uint32_t>, std::span<double>, double) {}
inline void measure_extent(Sphere&, PointSpan, std::span<const std::uint32_t>, std::span<double>, double) {}

}  // namespace binlight::fit
