#pragma once
// Pinhole lens with OpenCV's radial/tangential distortion (k1, k2, p1, p2, k3),
// used for cameras and, mirrored, for projectors. Pixel coordinates follow
// OpenCV: integer values at pixel centres, (0, 0) the centre of the top-left
// pixel.

#include <optional>

#include <Eigen/Core>

namespace binlight::geom {

struct LensModel {
    int width = 0;
    int height = 0;
    double fx = 0.0;
    double fy = 0.0;
    double cx = 0.0;
    double cy = 0.0;
    double k1 = 0.0;
    double k2 = 0.0;
    double p1 = 0.0;
    double p2 = 0.0;
    double k3 = 0.0;

    bool operator==(const LensModel&) const = default;

    bool has_distortion() const { return k1 != 0.0 || k2 != 0.0 || p1 != 0.0 || p2 != 0.0 || k3 != 0.0; }

    // Ideal normalised image coordinates (x/z, y/z) to distorted ones.
    Eigen::Vector2d distort(const Eigen::Vector2d& ideal) const;
    // Inverse of distort by Newton iterations; converges to < 1e-12 inside
    // the image for any calibration whose distortion is monotonic there.
    Eigen::Vector2d undistort(const Eigen::Vector2d& distorted) const;

    // A point in the lens frame to its pixel; nullopt behind the lens.
    std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point) const;
    // The viewing ray of a pixel, as a direction with z = 1.
    Eigen::Vector3d ray(const Eigen::Vector2d& pixel) const;

    bool contains(const Eigen::Vector2d& pixel) const {
        return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < width - 0.5 && pixel.y() < height - 0.5;
    }
};

}  // namespace binlight::geom
