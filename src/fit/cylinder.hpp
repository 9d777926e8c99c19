#pragma once
// Cylinder model: a point on the axis, the unit axis, the radius. A minimal
// sample is two points with normals: the axis runs along n1 x n2, and in the
// plane normal to it the two normal lines meet on the axis.

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "fit/point_span.hpp"

namespace binlight::fit {

struct Cylinder {
    // On the axis; after a fit, halfway along the inliers' extent.
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, either sign
    double radius = 0.0;                              // mm
    double length = 0.0;                              // the inliers' extent along the axis (mm); 0 from a sample
};

struct CylinderModel {
    using Shape = Cylinder;
    static constexpr int kSampleSize = 2;

    double min_radius_mm = 1.0;
    double max_radius_mm = 200.0;
    // Two normals closer than this to parallel (degrees) leave the axis
    // direction undetermined.
    double min_normal_angle_deg = 3.0;
    // The two points' distances to the sampled axis agree within this
    // fraction of the radius.
    double sample_tolerance = 0.25;

    bool from_sample(PointSpan points, NormalSpan normals, const std::array<std::uint32_t, kSampleSize>& sample,
                     Cylinder& cylinder) const;
    // Distance of p from the axis, and the unit direction from the axis to p.
    static double radial(const Cylinder& c, const Eigen::Vector3d& p, Eigen::Vector3d& outward) {
        const Eigen::Vector3d q = p - c.point;
        const Eigen::Vector3d w = q - c.axis * c.axis.dot(q);
        const double rho = w.norm();
        outward = w / rho;
        return rho;
    }
    double distance(const Cylinder& c, const Eigen::Vector3d& p) const {
        Eigen::Vector3d outward;
        return std::abs(radial(c, p, outward) - c.radius);
    }
    Eigen::Vector3d normal(const Cylinder& c, const Eigen::Vector3d& p) const {
        Eigen::Vector3d outward;
        radial(c, p, outward);
        return outward;
    }
    bool within_limits(const Cylinder& c) const {
        return is_finite(c.point) && is_finite(c.axis) && c.radius >= min_radius_mm && c.radius <= max_radius_mm;
    }
};

}  // namespace binlight::fit
