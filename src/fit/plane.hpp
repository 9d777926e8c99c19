#pragma once
// Plane model: normal . x = d. A minimal sample is three points; the
// refinement (fit/refiner.hpp) is total least squares, the exact solution
// for a plane.

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "fit/point_span.hpp"

namespace binlight::fit {

struct Plane {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit
    double d = 0.0;                                     // normal . x = d on the plane (mm)
};

struct PlaneModel {
    using Shape = Plane;
    static constexpr int kSampleSize = 3;

    // Three points closer to a line than this (sine of the smallest angle of
    // the triangle they span, roughly) give no usable normal.
    double min_sample_sine = 1e-3;

    bool from_sample(PointSpan points, NormalSpan normals, const std::array<std::uint32_t, kSampleSize>& sample,
                     Plane& plane) const;
    double distance(const Plane& plane, const Eigen::Vector3d& p) const {
        return std::abs(plane.normal.dot(p) - plane.d);
    }
    Eigen::Vector3d normal(const Plane& plane, const Eigen::Vector3d&) const { return plane.normal; }
    bool within_limits(const Plane& plane) const { return is_finite(plane.normal) && std::isfinite(plane.d); }
};

}  // namespace binlight::fit
