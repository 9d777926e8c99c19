#include "cloud/normals.hpp"

#include <algorithm>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace binlight::cloud {

void smallest_eigenvector(const Eigen::Matrix3d& c, Eigen::Vector3d& vector, double& value) {
    const double trace = c.trace();
    const double minors = c(0, 0) * c(1, 1) - c(0, 1) * c(0, 1) + c(0, 0) * c(2, 2) - c(0, 2) * c(0, 2) +
                          c(1, 1) * c(2, 2) - c(1, 2) * c(1, 2);
    const double det = c.determinant();
    // det(C - l I) = -l^3 + trace l^2 - minors l + det: positive, decreasing
    // and convex from 0 to the smallest root. Near a repeated root Newton
    // slows to halving steps and does not converge in the few iterations
    // allowed: the closed form takes those.
    double lambda = 0.0;
    bool converged = false;
    for (int iteration = 0; iteration < 8 && !converged; ++iteration) {
        const double f = ((-lambda + trace) * lambda - minors) * lambda + det;
        const double slope = (-3.0 * lambda + 2.0 * trace) * lambda - minors;
        if (!(slope < 0.0)) {
            break;
        }
        const double step = f / slope;
        lambda -= step;
        converged = std::abs(step) <= 1e-9 * trace;  // the next step would be ~1e-18
    }
    const Eigen::Matrix3d m = c - lambda * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d a = m.row(0).cross(m.row(1));
    const Eigen::Vector3d b = m.row(0).cross(m.row(2));
    const Eigen::Vector3d d = m.row(1).cross(m.row(2));
    const double na = a.squaredNorm();
    const double nb = b.squaredNorm();
    const double nd = d.squaredNorm();
    const double largest = std::max({na, nb, nd});
    // Rows of rank 2 give a cross product of the order of the other two
    // eigenvalues' product; much less means they are nearly equal to lambda.
    if (converged && largest > 1e-6 * minors * minors && lambda >= 0.0) {
        vector = (largest == na ? a : largest == nb ? b : d) / std::sqrt(largest);
        value = lambda;
        return;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    solver.computeDirect(c);
    vector = solver.eigenvectors().col(0);
    value = solver.eigenvalues()[0];
}

void estimate_normals(const OrganisedCloud& cloud, const NormalParams& params, std::span<SurfaceNormal> normals,
                      std::span<const std::uint8_t> mask) {
    if (normals.size() != cloud.points.size() || (!mask.empty() && mask.size() != cloud.points.size())) {
        throw std::invalid_argument("estimate_normals: the output holds " + std::to_string(normals.size()) +
                                    " normals and the mask " + std::to_string(mask.size()) + " entries for " +
                                    std::to_string(cloud.points.size()) + " points");
    }
    if (params.radius_px < 1 || params.radius_px > 15 || !(params.max_distance_mm > 0.0f) || params.min_points < 3) {
        throw std::invalid_argument(
            "estimate_normals: radius_px 1..15, max_distance_mm above 0 and min_points 3 or more");
    }
    const int r = params.radius_px;
    const float reach2 = params.max_distance_mm * params.max_distance_mm;
    for (int row = 0; row < cloud.height; ++row) {
        for (int col = 0; col < cloud.width; ++col) {
            const std::size_t i = static_cast<std::size_t>(row) * cloud.width + col;
            SurfaceNormal& out = normals[i];
            out = SurfaceNormal{};
            const Point3f& centre = cloud.points[i];
            if (!centre.valid() || (!mask.empty() && mask[i] == 0)) {
                continue;
            }
            // Moments about the centre point: small numbers, no cancellation.
            Eigen::Vector3d sum = Eigen::Vector3d::Zero();
            Eigen::Matrix3d products = Eigen::Matrix3d::Zero();
            int count = 0;
            for (int dr = std::max(-r, -row); dr <= std::min(r, cloud.height - 1 - row); ++dr) {
                const Point3f* line = &cloud.points[static_cast<std::size_t>(row + dr) * cloud.width];
                for (int dc = std::max(-r, -col); dc <= std::min(r, cloud.width - 1 - col); ++dc) {
                    const Point3f& p = line[col + dc];
                    const float dx = p.x - centre.x;
                    const float dy = p.y - centre.y;
                    const float dz = p.z - centre.z;
                    // False for NaN points as for points on another surface.
                    if (!(dx * dx + dy * dy + dz * dz <= reach2)) {
                        continue;
                    }
                    const Eigen::Vector3d d(dx, dy, dz);
                    sum += d;
                    products.noalias() += d * d.transpose();
                    ++count;
                }
            }
            if (count < params.min_points) {
                continue;
            }
            const Eigen::Vector3d mean = sum / count;
            const Eigen::Matrix3d covariance = products / count - mean * mean.transpose();
            Eigen::Vector3d normal;
            double smallest = 0.0;
            smallest_eigenvector(covariance, normal, smallest);
            const Eigen::Vector3d to_viewpoint =
                params.viewpoint.cast<double>() - Eigen::Vector3d(centre.x, centre.y, centre.z);
            if (normal.dot(to_viewpoint) < 0.0) {
                normal = -normal;
            }
            const double total = covariance.trace();
            out.x = static_cast<float>(normal.x());
            out.y = static_cast<float>(normal.y());
            out.z = static_cast<float>(normal.z());
            out.curvature = total > 0.0 ? static_cast<float>(std::max(0.0, smallest) / total) : 0.0f;
        }
    }
}

}  // namespace binlight::cloud
