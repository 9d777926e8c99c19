#pragma once
// Surface normals of an organised cloud from each point's image
// neighbourhood: the covariance of the neighbours on the same surface, its
// eigenvector of the smallest eigenvalue by the closed-form 3x3 solver, turned
// towards the viewpoint. No search structure is needed: the image grid is
// the neighbourhood. Writes into a buffer the caller sized once; allocates
// nothing.

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include <Eigen/Core>

#include "cloud/organised_cloud.hpp"

namespace binlight::cloud {

struct SurfaceNormal {
    float x = std::numeric_limits<float>::quiet_NaN();
    float y = std::numeric_limits<float>::quiet_NaN();
    float z = std::numeric_limits<float>::quiet_NaN();
    // Surface variation, smallest eigenvalue over their sum: 0 on a plane,
    // up to 1/3 for isotropic scatter; NaN where there is no normal.
    float curvature = std::numeric_limits<float>::quiet_NaN();

    bool valid() const { return !std::isnan(z); }
};

struct NormalParams {
    // The window is (2 radius_px + 1)^2 pixels around each point.
    int radius_px = 2;
    // A neighbour further than this from the centre point (mm) lies on
    // another surface (a depth edge) and is left out.
    float max_distance_mm = 4.0f;
    // Fewer neighbours on the surface than this (the point itself included):
    // no normal.
    int min_points = 6;
    // Normals point towards it: the camera's centre, in the cloud's frame.
    Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();
};

// One normal per point of `cloud` into `normals` (cloud.points.size()
// entries); with a `mask` (one byte per point), only where it is non-zero,
// the rest left without a normal. Throws std::invalid_argument for a wrong
// output or mask size or parameters out of range (radius 1..15,
// distance > 0, 3 <= min_points).
void estimate_normals(const OrganisedCloud& cloud, const NormalParams& params, std::span<SurfaceNormal> normals,
                      std::span<const std::uint8_t> mask = {});

// The unit eigenvector of the smallest eigenvalue of a symmetric 3x3
// matrix, and that eigenvalue. Newton's method on the characteristic
// polynomial from 0 (it converges from below, quickly when the smallest
// eigenvalue stands apart, as a surface patch's does), the vector from the
// rows of C - lambda I; the trigonometric closed form where the two
// smallest come too close for that.
void smallest_eigenvector(const Eigen::Matrix3d& c, Eigen::Vector3d& vector, double& value);

}  // namespace binlight::cloud
