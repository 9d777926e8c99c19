#include "cloud/bin_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace binlight::cloud {
namespace {

constexpr double kBinStepMm = 0.5;
constexpr int kMaxBins = 1024;

struct PlaneFit {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    double rms = 0.0;
    int count = 0;
};

class PriorFrame {
public:
    explicit PriorFrame(const BinGeometry& prior)
        : rotation_(prior.T_base_bin.linear().transpose()), origin_(prior.T_base_bin.translation()) {}

    bool get(const Point3f& p, const SurfaceNormal& n, BinPoint& out) const {
        if (!p.valid() || !n.valid()) {
            return false;
        }
        out.q = rotation_ * (Eigen::Vector3d(p.x, p.y, p.z) - origin_);
        out.m = rotation_ * Eigen::Vector3d(n.x, n.y, n.z);
        return true;
    }

private:
    Eigen::Matrix3d rotation_;
    Eigen::Vector3d origin_;
};

// The first histogram bin, counted from `from_low` end, whose three-bin
// window holds at least `min_points`; -1 if none.
int first_supported_bin(const std::array<int, kMaxBins>& histogram, int bins, int min_points, bool from_low) {
    for (int k = 0; k < bins; ++k) {
        const int b = from_low ? k : bins - 1 - k;
        const int window = histogram[b] + (b > 0 ? histogram[b - 1] : 0) + (b + 1 < bins ? histogram[b + 1] : 0);
        if (window >= min_points) {
            // The peak of the window, so the refinement starts on the surface.
            int best = b;
            for (int c = std::max(0, b - 1); c <= std::min(bins - 1, b + 1); ++c) {
                best = histogram[c] > histogram[best] ? c : best;
            }
            return best;
        }
    }
    return -1;
}

}  // namespace

BinModel find_bin(const OrganisedCloud& cloud, std::span<const SurfaceNormal> normals, const BinGeometry& prior,
                  const BinSearchParams& params, std::span<BinPoint> scratch) {
    if (normals.size() != cloud.points.size()) {
        throw std::invalid_argument("find_bin: " + std::to_string(normals.size()) + " normals for " +
                                    std::to_string(cloud.points.size()) + " points");
    }
    BinModel model;
    model.geometry = prior;
    const PriorFrame frame(prior);
    const double cos_limit = std::cos(params.normal_angle_deg * M_PI / 180.0);
    const int bins = std::min(kMaxBins, static_cast<int>(std::ceil(2.0 * params.search_mm / kBinStepMm)));
    const auto bin_of = [&](double offset) {
        return static_cast<int>(std::floor((offset + params.search_mm) / kBinStepMm));
    };
    // Every point with a normal, once, in the prior's frame.
    std::size_t with_normal = 0;
    for (std::size_t i = 0; i < cloud.points.size() && with_normal < scratch.size(); ++i) {
        with_normal += frame.get(cloud.points[i], normals[i], scratch[with_normal]) ? 1 : 0;
    }
    const std::span<const BinPoint> samples = scratch.first(with_normal);
    // A least-squares plane through the candidates near a plane, in two
    // passes over the cloud (centroid, then scatter), so nothing is stored.
    const auto refine = [&](auto&& is_candidate, auto&& distance) {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        Eigen::Matrix3d products = Eigen::Matrix3d::Zero();
        int count = 0;
        for (const BinPoint& bp : samples) {
            if (!is_candidate(bp) || std::abs(distance(bp.q)) > params.inlier_mm) {
                continue;
            }
            sum += bp.q;
            ++count;
        }
        PlaneFit fit;
        fit.count = count;
        if (count < 3) {
            return fit;
        }
        fit.centroid = sum / count;
        for (const BinPoint& again : samples) {
            if (!is_candidate(again) || std::abs(distance(again.q)) > params.inlier_mm) {
                continue;
            }
            const Eigen::Vector3d d = again.q - fit.centroid;
            products.noalias() += d * d.transpose();
        }
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
        solver.computeDirect(products / count);
        fit.normal = solver.eigenvectors().col(0);
        fit.rms = std::sqrt(std::max(0.0, solver.eigenvalues()[0]));
        return fit;
    };

    // Floor: horizontal surfaces inside the walls, the lowest well supported.
    std::array<int, kMaxBins> histogram{};
    const double floor_x = 0.5 * prior.inner_x - params.wall_clearance_mm;
    const double floor_y = 0.5 * prior.inner_y - params.wall_clearance_mm;
    const auto floor_candidate = [&](const BinPoint& bp) {
        return std::abs(bp.q.x()) < floor_x && std::abs(bp.q.y()) < floor_y && bp.m.z() > cos_limit;
    };
    for (const BinPoint& bp : samples) {
        if (floor_candidate(bp)) {
            const int b = bin_of(bp.q.z());
            if (b >= 0 && b < bins) {
                ++histogram[b];
            }
        }
    }
    Eigen::Vector3d floor_normal = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d floor_point = Eigen::Vector3d::Zero();
    if (const int peak = first_supported_bin(histogram, bins, params.min_points, true); peak >= 0) {
        double height = -params.search_mm + (peak + 0.5) * kBinStepMm;
        Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
        PlaneFit fit;
        // Twice: the second pass measures distances to the tilted plane.
        for (int pass = 0; pass < 2; ++pass) {
            const Eigen::Vector3d plane_normal = normal;
            const double plane_height = height;
            fit = refine(floor_candidate, [&](const Eigen::Vector3d& q) {
                return plane_normal.dot(q) - plane_height * plane_normal.z();
            });
            if (fit.count < params.min_points) {
                break;
            }
            normal = fit.normal.z() < 0.0 ? Eigen::Vector3d(-fit.normal) : fit.normal;
            height = normal.dot(fit.centroid) / normal.z();
        }
        if (fit.count >= params.min_points) {
            model.floor_seen = true;
            model.floor_points = fit.count;
            model.floor_rms_mm = fit.rms;
            floor_normal = normal;
            floor_point = Eigen::Vector3d(0.0, 0.0, height);
        }
    }

    // Walls: inward-facing vertical surfaces near each expected wall, the
    // outermost well supported (parts' faces near a wall lie inside it).
    std::array<double, 4> wall_position{-0.5 * prior.inner_x, 0.5 * prior.inner_x, -0.5 * prior.inner_y,
                                        0.5 * prior.inner_y};
    std::array<Eigen::Vector3d, 4> wall_normal{Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                               Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY()};
    for (int wall = 0; wall < 4; ++wall) {
        const int axis = wall / 2;
        const double sign = wall % 2 == 0 ? -1.0 : 1.0;      // where the wall lies along its axis
        const double expected = sign * wall_position[wall];  // positive: half the inner size
        const Eigen::Vector3d inward = wall_normal[wall];
        const auto wall_candidate = [&](const BinPoint& p) {
            const double over_floor = p.q.z() - floor_point.z();
            return p.m.dot(inward) > cos_limit && over_floor > 5.0 && over_floor < prior.wall_height - 2.0;
        };
        histogram.fill(0);
        for (const BinPoint& bp : samples) {
            if (wall_candidate(bp)) {
                const int b = bin_of(sign * bp.q[axis] - expected);
                if (b >= 0 && b < bins) {
                    ++histogram[b];
                }
            }
        }
        const int peak = first_supported_bin(histogram, bins, params.min_points, false);
        if (peak < 0) {
            continue;
        }
        double offset = -params.search_mm + (peak + 0.5) * kBinStepMm + expected;
        Eigen::Vector3d outward = -inward;
        PlaneFit fit;
        for (int pass = 0; pass < 2; ++pass) {
            const Eigen::Vector3d plane_normal = outward;
            const double plane_offset = offset;
            fit = refine(wall_candidate, [&](const Eigen::Vector3d& q) { return plane_normal.dot(q) - plane_offset; });
            if (fit.count < params.min_points) {
                break;
            }
            outward = fit.normal.dot(-inward) < 0.0 ? Eigen::Vector3d(-fit.normal) : fit.normal;
            offset = outward.dot(fit.centroid);
        }
        if (fit.count >= params.min_points) {
            model.walls_seen[wall] = true;
            // Where the wall crosses its axis through the bin's centre line.
            wall_position[wall] = sign * offset / std::abs(outward[axis]);
            wall_normal[wall] = -outward;
        }
    }

    // The refined frame, in the prior's coordinates: z the floor's normal, x
    // from the x walls where seen, origin centred between the walls on the
    // floor.
    Eigen::Vector3d x_hint = Eigen::Vector3d::UnitX();
    if (model.walls_seen[0] || model.walls_seen[1]) {
        x_hint = (model.walls_seen[0] ? wall_normal[0] : Eigen::Vector3d::Zero()) -
                 (model.walls_seen[1] ? wall_normal[1] : Eigen::Vector3d::Zero());
    }
    const Eigen::Vector3d z_axis = floor_normal.normalized();
    Eigen::Vector3d x_axis = (x_hint - x_hint.dot(z_axis) * z_axis).normalized();
    const Eigen::Vector3d y_axis = z_axis.cross(x_axis);
    const auto centre_and_size = [&](int low, int high, double prior_size, double& size) {
        if (model.walls_seen[low] && model.walls_seen[high]) {
            size = wall_position[high] - wall_position[low];
            return 0.5 * (wall_position[low] + wall_position[high]);
        }
        size = prior_size;
        if (model.walls_seen[low]) {
            return wall_position[low] + 0.5 * prior_size;
        }
        if (model.walls_seen[high]) {
            return wall_position[high] - 0.5 * prior_size;
        }
        return 0.0;
    };
    double inner_x = prior.inner_x;
    double inner_y = prior.inner_y;
    const double centre_x = centre_and_size(0, 1, prior.inner_x, inner_x);
    const double centre_y = centre_and_size(2, 3, prior.inner_y, inner_y);
    Eigen::Vector3d origin(centre_x, centre_y, 0.0);
    // Onto the floor plane along z.
    origin.z() = floor_point.z() - (z_axis.x() * centre_x + z_axis.y() * centre_y) / z_axis.z();
    Eigen::Isometry3d T_prior_bin = Eigen::Isometry3d::Identity();
    T_prior_bin.linear().col(0) = x_axis;
    T_prior_bin.linear().col(1) = y_axis;
    T_prior_bin.linear().col(2) = z_axis;
    T_prior_bin.translation() = origin;
    model.geometry.T_base_bin = prior.T_base_bin * T_prior_bin;
    model.geometry.inner_x = inner_x;
    model.geometry.inner_y = inner_y;
    return model;
}

std::size_t classify_bin_points(const OrganisedCloud& cloud, const BinGeometry& bin, const ContentParams& params,
                                std::span<BinRole> roles) {
    if (roles.size() != cloud.points.size()) {
        throw std::invalid_argument("classify_bin_points: " + std::to_string(roles.size()) + " roles for " +
                                    std::to_string(cloud.points.size()) + " points");
    }
    const Eigen::Matrix3f rotation = bin.T_base_bin.linear().transpose().cast<float>();
    const Eigen::Vector3f origin = bin.T_base_bin.translation().cast<float>();
    const float half_x = static_cast<float>(0.5 * bin.inner_x);
    const float half_y = static_cast<float>(0.5 * bin.inner_y);
    const float wall_margin = static_cast<float>(params.off_walls_mm);
    const float floor_margin = static_cast<float>(params.above_floor_mm);
    const float top = static_cast<float>(bin.wall_height + params.above_walls_mm);
    std::size_t content = 0;
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
        const Point3f& p = cloud.points[i];
        if (!p.valid()) {
            roles[i] = BinRole::none;
            continue;
        }
        const Eigen::Vector3f q = rotation * (Eigen::Vector3f(p.x, p.y, p.z) - origin);
        const float inside_x = half_x - std::abs(q.x());
        const float inside_y = half_y - std::abs(q.y());
        BinRole role = BinRole::content;
        if (inside_x < -wall_margin || inside_y < -wall_margin || q.z() > top || q.z() < -floor_margin - 50.0f) {
            role = BinRole::outside;
        } else if (inside_x < wall_margin || inside_y < wall_margin) {
            role = BinRole::wall;
        } else if (q.z() < floor_margin) {
            role = BinRole::floor;
        }
        roles[i] = role;
        content += role == BinRole::content ? 1 : 0;
    }
    return content;
}

}  // namespace binlight::cloud
