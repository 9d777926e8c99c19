#pragma once
// The inputs every fit takes and the small vector helpers the models share.
// A segment is points with unit surface normals (float, mm), in the camera
// or the robot base frame; the models work in double.

#include <cmath>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace binlight::fit {

using PointSpan = std::span<const Eigen::Vector3f>;
using NormalSpan = std::span<const Eigen::Vector3f>;

inline bool is_finite(const Eigen::Vector3f& v) {
    return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

inline bool is_finite(const Eigen::Vector3d& v) {
    return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

inline Eigen::Vector3d to_double(const Eigen::Vector3f& v) {
    return v.cast<double>();
}

// Two unit vectors orthogonal to unit `u` and to each other, chosen from u
// alone so the same axis always gives the same frame.
inline void orthonormal_basis(const Eigen::Vector3d& u, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
    const Eigen::Vector3d helper = std::abs(u.x()) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    e1 = (helper - u * u.dot(helper)).normalized();
    e2 = u.cross(e1);
}

}  // namespace binlight::fit
