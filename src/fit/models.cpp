// Minimal samples of the plane, sphere, cylinder and cone models.

#include <algorithm>

#include <Eigen/LU>

#include "fit/cone.hpp"
#include "fit/cylinder.hpp"
#include "fit/plane.hpp"
#include "fit/sphere.hpp"

namespace binlight::fit {

namespace {

template <std::size_t N>
bool sample_is_finite(PointSpan points, NormalSpan normals, const std::array<std::uint32_t, N>& sample) {
    for (const std::uint32_t i : sample) {
        if (!is_finite(points[i]) || !is_finite(normals[i])) {
            return false;
        }
    }
    return true;
}

}  // namespace

bool PlaneModel::from_sample(PointSpan points, NormalSpan normals, const std::array<std::uint32_t, kSampleSize>& sample,
                             Plane& plane) const {
    if (!sample_is_finite(points, normals, sample)) {
        return false;
    }
    const Eigen::Vector3d p0 = to_double(points[sample[0]]);
    const Eigen::Vector3d a = to_double(points[sample[1]]) - p0;
    const Eigen::Vector3d b = to_double(points[sample[2]]) - p0;
    const Eigen::Vector3d n = a.cross(b);
    const double scale = a.norm() * b.norm();
    if (!(n.norm() > min_sample_sine * scale) || scale == 0.0) {
        return false;
    }
    plane.normal = n.normalized();
    // Face the way the points' normals do (towards the camera).
    if (plane.normal.dot(to_double(normals[sample[0]])) < 0.0) {
        plane.normal = -plane.normal;
    }
    plane.d = plane.normal.dot(p0);
    return true;
}

bool SphereModel::from_sample(PointSpan points, NormalSpan normals,
                              const std::array<std::uint32_t, kSampleSize>& sample, Sphere& sphere) const {
    if (!sample_is_finite(points, normals, sample)) {
        return false;
    }
    const Eigen::Vector3d p1 = to_double(points[sample[0]]);
    const Eigen::Vector3d p2 = to_double(points[sample[1]]);
    const Eigen::Vector3d n1 = to_double(normals[sample[0]]).normalized();
    const Eigen::Vector3d n2 = to_double(normals[sample[1]]).normalized();
    // Closest points p1 + t n1 and p2 + s n2 of the two normal lines.
    const Eigen::Vector3d w = p1 - p2;
    const double b = n1.dot(n2);
    const double denom = 1.0 - b * b;
    if (!(denom > 1e-6)) {
        return false;
    }
    const double d1 = n1.dot(w);
    const double d2 = n2.dot(w);
    const double t = (b * d2 - d1) / denom;
    const double s = (d2 - b * d1) / denom;
    const Eigen::Vector3d c1 = p1 + t * n1;
    const Eigen::Vector3d c2 = p2 + s * n2;
    sphere.centre = 0.5 * (c1 + c2);
    const double r1 = (p1 - sphere.centre).norm();
    const double r2 = (p2 - sphere.centre).norm();
    sphere.radius = 0.5 * (r1 + r2);
    const double tolerance = sample_tolerance * sphere.radius;
    return (c1 - c2).norm() <= tolerance && std::abs(r1 - r2) <= tolerance && within_limits(sphere);
}

bool CylinderModel::from_sample(PointSpan points, NormalSpan normals,
                                const std::array<std::uint32_t, kSampleSize>& sample, Cylinder& cylinder) const {
    if (!sample_is_finite(points, normals, sample)) {
        return false;
    }
    const Eigen::Vector3d p1 = to_double(points[sample[0]]);
    const Eigen::Vector3d p2 = to_double(points[sample[1]]);
    const Eigen::Vector3d n1 = to_double(normals[sample[0]]).normalized();
    const Eigen::Vector3d n2 = to_double(normals[sample[1]]).normalized();
    const Eigen::Vector3d axis = n1.cross(n2);
    if (!(axis.norm() > std::sin(min_normal_angle_deg * M_PI / 180.0))) {
        return false;
    }
    const Eigen::Vector3d u = axis.normalized();
    Eigen::Vector3d e1;
    Eigen::Vector3d e2;
    orthonormal_basis(u, e1, e2);
    // In the plane normal to the axis: P1 + t N1 = P2 + s N2.
    const Eigen::Vector2d q1(e1.dot(p1), e2.dot(p1));
    const Eigen::Vector2d q2(e1.dot(p2), e2.dot(p2));
    const Eigen::Vector2d m1 = Eigen::Vector2d(e1.dot(n1), e2.dot(n1)).normalized();
    const Eigen::Vector2d m2 = Eigen::Vector2d(e1.dot(n2), e2.dot(n2)).normalized();
    const double det = m2.x() * m1.y() - m1.x() * m2.y();
    if (!(std::abs(det) > 1e-6)) {
        return false;
    }
    const Eigen::Vector2d rhs = q2 - q1;
    const double t = (m2.x() * rhs.y() - m2.y() * rhs.x()) / det;
    const double s = (m1.x() * rhs.y() - m1.y() * rhs.x()) / det;
    const Eigen::Vector2d centre = q1 + t * m1;
    cylinder.axis = u;
    cylinder.point = centre.x() * e1 + centre.y() * e2 + u * u.dot(p1);
    cylinder.radius = 0.5 * (std::abs(t) + std::abs(s));
    cylinder.length = 0.0;
    return std::abs(std::abs(t) - std::abs(s)) <= sample_tolerance * cylinder.radius && within_limits(cylinder);
}

bool ConeModel::from_sample(PointSpan points, NormalSpan normals, const std::array<std::uint32_t, kSampleSize>& sample,
                            Cone& cone) const {
    if (!sample_is_finite(points, normals, sample)) {
        return false;
    }
    Eigen::Matrix3d n;
    Eigen::Vector3d rhs;
    std::array<Eigen::Vector3d, kSampleSize> p;
    for (int i = 0; i < kSampleSize; ++i) {
        p[i] = to_double(points[sample[i]]);
        n.row(i) = to_double(normals[sample[i]]).normalized().transpose();
        rhs(i) = n.row(i).dot(p[i]);
    }
    // The tangent planes n_i . x = n_i . p_i meet at the apex.
    if (!(std::abs(n.determinant()) > 1e-4)) {
        return false;
    }
    cone.apex = n.partialPivLu().solve(rhs);
    const Eigen::Vector3d axis = (n.row(0) - n.row(1)).transpose().cross((n.row(0) - n.row(2)).transpose());
    if (!(axis.norm() > 1e-6)) {
        return false;
    }
    cone.axis = axis.normalized();
    const Eigen::Vector3d towards = (p[0] + p[1] + p[2]) / 3.0 - cone.apex;
    if (cone.axis.dot(towards) < 0.0) {
        cone.axis = -cone.axis;
    }
    double lowest = M_PI;
    double highest = 0.0;
    double sum = 0.0;
    for (const Eigen::Vector3d& pi : p) {
        const Eigen::Vector3d q = pi - cone.apex;
        const double qn = q.norm();
        if (!(qn > 0.0) || qn > max_apex_distance_mm) {
            return false;
        }
        const double angle = std::acos(std::clamp(cone.axis.dot(q) / qn, -1.0, 1.0));
        lowest = std::min(lowest, angle);
        highest = std::max(highest, angle);
        sum += angle;
    }
    cone.half_angle_rad = sum / kSampleSize;
    cone.near_mm = 0.0;
    cone.far_mm = 0.0;
    return highest - lowest <= sample_tolerance_deg * M_PI / 180.0 && within_limits(cone);
}

}  // namespace binlight::fit
