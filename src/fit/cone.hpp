#pragma once
// Cone model: apex, unit axis from the apex into the cone (towards its
// base), half-angle. A minimal sample is three points with normals: their
// tangent planes meet at the apex, and every normal makes the same angle
// with the axis, so the axis is normal to the normals' differences.

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "fit/point_span.hpp"

namespace binlight::fit {

struct Cone {
    Eigen::Vector3d apex = Eigen::Vector3d::Zero();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, from the apex towards the base
    double half_angle_rad = 0.0;
    // The inliers' extent along the axis, measured from the apex (mm); 0
    // from a sample.
    double near_mm = 0.0;
    double far_mm = 0.0;
};

struct ConeModel {
    using Shape = Cone;
    static constexpr int kSampleSize = 3;

    double min_half_angle_deg = 3.0;
    double max_half_angle_deg = 80.0;
    // The apex may lie at most this far from the sampled points (mm): a
    // nearly cylindrical sample puts it near infinity.
    double max_apex_distance_mm = 500.0;
    // The three points' half-angles agree within this (degrees).
    double sample_tolerance_deg = 5.0;

    bool from_sample(PointSpan points, NormalSpan normals, const std::array<std::uint32_t, kSampleSize>& sample,
                     Cone& cone) const;
    // In the half-plane through the axis and p, at axial height h and radial
    // distance rho, the cone is the ray at half_angle from the axis: the
    // signed distance to its line is rho cos - h sin (positive outside);
    // behind the apex the nearest surface point is the apex itself.
    double distance(const Cone& c, const Eigen::Vector3d& p) const {
        const Eigen::Vector3d q = p - c.apex;
        const double h = c.axis.dot(q);
        const double rho = (q - c.axis * h).norm();
        const double cs = std::cos(c.half_angle_rad);
        const double sn = std::sin(c.half_angle_rad);
        if (h * cs + rho * sn < 0.0) {
            return q.norm();
        }
        return std::abs(rho * cs - h * sn);
    }
    Eigen::Vector3d normal(const Cone& c, const Eigen::Vector3d& p) const {
        const Eigen::Vector3d q = p - c.apex;
        const Eigen::Vector3d outward = (q - c.axis * c.axis.dot(q)).normalized();
        return outward * std::cos(c.half_angle_rad) - c.axis * std::sin(c.half_angle_rad);
    }
    bool within_limits(const Cone& c) const {
        constexpr double kDeg = M_PI / 180.0;
        return is_finite(c.apex) && is_finite(c.axis) && c.half_angle_rad >= min_half_angle_deg * kDeg &&
               c.half_angle_rad <= max_half_angle_deg * kDeg;
    }
};

}  // namespace binlight::fit
