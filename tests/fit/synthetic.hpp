#pragma once
// Segments sampled from analytic shapes as the camera (at the origin) sees
// them: only the surface facing it (within 75 degrees of incidence), depth noise along the viewing ray,
// normals a little off, and optionally stray points with random normals.

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fit/point_span.hpp"
#include "fit/random.hpp"

namespace binlight::fit::testing {

struct Segment {
    std::vector<Eigen::Vector3f> points;
    std::vector<Eigen::Vector3f> normals;

    std::size_t size() const { return points.size(); }
};

struct Noise {
    double depth_mm = 0.05;   // Gaussian, along the viewing ray
    double normal_deg = 1.0;  // Gaussian tilt of each normal (per axis)
};

inline double gaussian(SplitMix64& random) {
    // Box-Muller; 1 - uniform() is in (0, 1].
    const double u1 = 1.0 - random.uniform();
    const double u2 = random.uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// One draw after the other: the order in which a function's arguments are
// evaluated is unspecified, and the data must not depend on the compiler.
inline Eigen::Vector3d gaussian3(SplitMix64& random) {
    Eigen::Vector3d v;
    v.x() = gaussian(random);
    v.y() = gaussian(random);
    v.z() = gaussian(random);
    return v;
}

inline Eigen::Vector3d uniform3(SplitMix64& random) {
    Eigen::Vector3d v;
    v.x() = random.uniform();
    v.y() = random.uniform();
    v.z() = random.uniform();
    return v;
}

inline Eigen::Vector3d random_unit(SplitMix64& random) {
    return gaussian3(random).normalized();
}

// A random unit axis at least `min_angle_deg` away from the line of sight
// through `centre` (a cylinder seen end-on shows only a disc).
inline Eigen::Vector3d random_axis(SplitMix64& random, const Eigen::Vector3d& centre, double min_angle_deg) {
    const Eigen::Vector3d view = centre.normalized();
    while (true) {
        const Eigen::Vector3d u = random_unit(random);
        if (std::abs(u.dot(view)) <= std::cos(min_angle_deg * M_PI / 180.0)) {
            return u;
        }
    }
}

// A random cone axis that shows the camera a good part of the cone: the
// steepest outward normal, at angle alpha - half_angle from the direction to
// the camera (alpha between the axis and that direction), stays within 60
// degrees of it. Closer to alpha = half_angle the camera sees the cone
// edge-on.
inline Eigen::Vector3d random_cone_axis(SplitMix64& random, const Eigen::Vector3d& apex, double half_angle_rad) {
    const Eigen::Vector3d to_camera = -apex.normalized();
    while (true) {
        const Eigen::Vector3d u = random_unit(random);
        const double alpha = std::acos(u.dot(to_camera));
        if (std::sin(alpha - half_angle_rad) >= 0.5) {
            return u;
        }
    }
}

inline double degrees_between_axes(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / M_PI;
}

inline double distance_to_line(const Eigen::Vector3d& p, const Eigen::Vector3d& point, const Eigen::Vector3d& axis) {
    const Eigen::Vector3d q = p - point;
    return (q - axis * axis.dot(q)).norm();
}

// Adds p (true surface point) with its true normal, noise applied.
inline void add_point(Segment& s, const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Noise& noise,
                      SplitMix64& random) {
    const Eigen::Vector3d ray = p.normalized();
    const Eigen::Vector3d measured = p + ray * (noise.depth_mm * gaussian(random));
    const double tilt = noise.normal_deg * M_PI / 180.0;
    const Eigen::Vector3d jitter = gaussian3(random);
    Eigen::Vector3d normal = n + tilt * (jitter - n * n.dot(jitter));
    normal.normalize();
    // Normals face the camera, as estimated normals do.
    if (normal.dot(-p) < 0.0) {
        normal = -normal;
    }
    s.points.push_back(measured.cast<float>());
    s.normals.push_back(normal.cast<float>());
}

// Structured light measures no surface seen more obliquely than about 75
// degrees; such grazing points would also carry their depth noise almost
// along the surface.
inline bool faces_camera(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    return n.dot(-p.normalized()) > std::cos(75.0 * M_PI / 180.0);
}

inline Segment plane_patch(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double half_size, int count,
                           const Noise& noise, SplitMix64& random) {
    Eigen::Vector3d e1;
    Eigen::Vector3d e2;
    orthonormal_basis(normal, e1, e2);
    Segment s;
    for (int i = 0; i < count; ++i) {
        const double a = 2.0 * random.uniform() - 1.0;
        const double b = 2.0 * random.uniform() - 1.0;
        const Eigen::Vector3d p = centre + e1 * half_size * a + e2 * half_size * b;
        add_point(s, p, normal, noise, random);
    }
    return s;
}

// Uniform over the part of the sphere that faces the camera.
inline Segment sphere_view(const Eigen::Vector3d& centre, double radius, int count, const Noise& noise,
                           SplitMix64& random) {
    Segment s;
    while (static_cast<int>(s.size()) < count) {
        const Eigen::Vector3d n = random_unit(random);
        const Eigen::Vector3d p = centre + radius * n;
        if (faces_camera(p, n)) {
            add_point(s, p, n, noise, random);
        }
    }
    return s;
}

// Uniform over the part of the cylinder facing the camera, limited to the
// arc within `half_arc_deg` of the direction towards it (90: the whole
// visible half).
inline Segment cylinder_view(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double radius, double length,
                             double half_arc_deg, int count, const Noise& noise, SplitMix64& random) {
    Eigen::Vector3d e1;
    Eigen::Vector3d e2;
    orthonormal_basis(axis, e1, e2);
    const Eigen::Vector3d towards = (-centre - axis * axis.dot(-centre)).normalized();
    const double min_cos = std::cos(half_arc_deg * M_PI / 180.0);
    Segment s;
    while (static_cast<int>(s.size()) < count) {
        const double phi = 2.0 * M_PI * random.uniform();
        const Eigen::Vector3d n = std::cos(phi) * e1 + std::sin(phi) * e2;
        const double along = length * (random.uniform() - 0.5);
        const Eigen::Vector3d p = centre + axis * along + radius * n;
        if (faces_camera(p, n) && n.dot(towards) >= min_cos) {
            add_point(s, p, n, noise, random);
        }
    }
    return s;
}

// Uniform by area between heights near and far from the apex.
inline Segment cone_view(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double half_angle_rad,
                         double near_mm, double far_mm, int count, const Noise& noise, SplitMix64& random) {
    Eigen::Vector3d e1;
    Eigen::Vector3d e2;
    orthonormal_basis(axis, e1, e2);
    Segment s;
    while (static_cast<int>(s.size()) < count) {
        const double h = std::sqrt(near_mm * near_mm + (far_mm * far_mm - near_mm * near_mm) * random.uniform());
        const double phi = 2.0 * M_PI * random.uniform();
        const Eigen::Vector3d out = std::cos(phi) * e1 + std::sin(phi) * e2;
        const Eigen::Vector3d p = apex + axis * h + out * (h * std::tan(half_angle_rad));
        const Eigen::Vector3d n = out * std::cos(half_angle_rad) - axis * std::sin(half_angle_rad);
        if (faces_camera(p, n)) {
            add_point(s, p, n, noise, random);
        }
    }
    return s;
}

// Adds `fraction` of the segment's size again as points spread uniformly
// over its bounding box grown by `margin_mm`, with random normals.
inline void add_outliers(Segment& s, double fraction, double margin_mm, SplitMix64& random) {
    Eigen::Vector3f lo = s.points.front();
    Eigen::Vector3f hi = s.points.front();
    for (const Eigen::Vector3f& p : s.points) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const Eigen::Vector3d low = lo.cast<double>() - Eigen::Vector3d::Constant(margin_mm);
    const Eigen::Vector3d span = (hi - lo).cast<double>() + Eigen::Vector3d::Constant(2.0 * margin_mm);
    const auto extra = static_cast<int>(fraction * static_cast<double>(s.size()));
    for (int i = 0; i < extra; ++i) {
        const Eigen::Vector3d p = low + span.cwiseProduct(uniform3(random));
        s.points.push_back(p.cast<float>());
        s.normals.push_back(random_unit(random).cast<float>());
    }
}

}  // namespace binlight::fit::testing
