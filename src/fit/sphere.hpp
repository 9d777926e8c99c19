#pragma once
// Sphere model: centre c, radius r. A minimal sample is two points with
// normals: the centre is where the two normal lines come closest.

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "fit/point_span.hpp"

namespace binlight::fit {

struct Sphere {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius = 0.0;  // mm
};

struct SphereModel {
    using Shape = Sphere;
    static constexpr int kSampleSize = 2;

    double min_radius_mm = 1.0;
    double max_radius_mm = 200.0;
    // A sample is kept only if its normal lines pass within this fraction of
    // the radius of each other and the two points' distances to the centre
    // agree as closely; normals a few degrees off stay well inside it.
    double sample_tolerance = 0.25;

    bool from_sample(PointSpan points, NormalSpan normals, const std::array<std::uint32_t, kSampleSize>& sample,
                     Sphere& sphere) const;
    double distance(const Sphere& s, const Eigen::Vector3d& p) const {
        return std::abs((p - s.centre).norm() - s.radius);
    }
    Eigen::Vector3d normal(const Sphere& s, const Eigen::Vector3d& p) const { return (p - s.centre).normalized(); }
    bool within_limits(const Sphere& s) const {
        return is_finite(s.centre) && s.radius >= min_radius_mm && s.radius <= max_radius_mm;
    }
};

}  // namespace binlight::fit
