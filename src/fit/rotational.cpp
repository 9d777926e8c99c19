#include "fit/rotational.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "fit/random.hpp"

namespace binlight::fit {

namespace {

// The principal direction of weighted points through their weighted
// centroid; false when they do not spread along one direction (the largest
// eigenvalue not clearly above the next).
bool principal_line(std::span<const Eigen::Vector3d> points, std::span<const double> weights, Eigen::Vector3d& centre,
                    Eigen::Vector3d& direction) {
    double total = 0.0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < points.size(); ++i) {
        const double w = weights.empty() ? 1.0 : weights[i];
        sum += w * points[i];
        total += w;
    }
    if (!(total > 0.0)) {
        return false;
    }
    centre = sum / total;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < points.size(); ++i) {
        const double w = weights.empty() ? 1.0 : weights[i];
        const Eigen::Vector3d d = points[i] - centre;
        scatter.noalias() += w * d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
    if (eigen.info() != Eigen::Success) {
        return false;
    }
    direction = eigen.eigenvectors().col(2);
    return eigen.eigenvalues()(2) > 4.0 * eigen.eigenvalues()(1) && is_finite(direction);
}

double line_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& centre, const Eigen::Vector3d& direction) {
    const Eigen::Vector3d q = p - centre;
    return (q - direction * direction.dot(q)).norm();
}

struct Circle {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double radius = 0.0;
    double rms = 0.0;
};

// Least-squares circle through 2-D points: the algebraic (Kasa) fit
// x^2 + y^2 + D x + E y + F = 0 as a start, then Gauss-Newton on the
// orthogonal distances |p - c| - r (the algebraic fit alone is biased on a
// partial arc). All 3x3, on the stack.
template <typename Point2>
bool fit_circle(int n, Point2 point, Circle& circle) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int i = 0; i < n; ++i) {
        mean += point(i);
    }
    mean /= n;
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d p = point(i) - mean;
        const Eigen::Vector3d row(p.x(), p.y(), 1.0);
        normal.noalias() += row * row.transpose();
        rhs -= row * p.squaredNorm();
    }
    const Eigen::Vector3d def = normal.ldlt().solve(rhs);
    Eigen::Vector2d c(-0.5 * def(0), -0.5 * def(1));
    double r = std::sqrt(std::max(0.0, c.squaredNorm() - def(2)));
    if (!std::isfinite(r) || r == 0.0) {
        return false;
    }
    for (int iteration = 0; iteration < 10; ++iteration) {
        Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
        Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
        for (int i = 0; i < n; ++i) {
            const Eigen::Vector2d d = point(i) - mean - c;
            const double rho = d.norm();
            if (rho == 0.0) {
                continue;
            }
            const Eigen::Vector3d j(-d.x() / rho, -d.y() / rho, -1.0);
            jtj.noalias() += j * j.transpose();
            jtr += j * (rho - r);
        }
        const Eigen::Vector3d step = jtj.ldlt().solve(-jtr);
        if (!is_finite(step)) {
            return false;
        }
        c += step.head<2>();
        r += step(2);
        if (step.norm() < 1e-9) {
            break;
        }
    }
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        const double e = (point(i) - mean - c).norm() - r;
        sum += e * e;
    }
    circle.centre = c + mean;
    circle.radius = r;
    circle.rms = std::sqrt(sum / n);
    return r > 0.0 && std::isfinite(r);
}

// How much of the circle around `centre` the points cover: 360 degrees
// less the largest run of empty 10-degree bins.
template <typename Point2>
double arc_degrees(int n, Point2 point, const Eigen::Vector2d& centre) {
    constexpr int kBins = 36;
    std::array<bool, kBins> filled{};
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d d = point(i) - centre;
        const double angle = std::atan2(d.y(), d.x()) + M_PI;  // 0..2 pi
        filled[std::min(kBins - 1, static_cast<int>(angle / (2.0 * M_PI) * kBins))] = true;
    }
    int longest = 0;
    int run = 0;
    for (int k = 0; k < 2 * kBins; ++k) {  // twice round: a run may wrap
        run = filled[k % kBins] ? 0 : run + 1;
        longest = std::max(longest, std::min(run, kBins));
    }
    return 360.0 * (kBins - longest) / kBins;
}

}  // namespace

RotationalFitter::RotationalFitter(std::size_t max_points, std::size_t max_axis_points, std::size_t max_slices)
    : axis_points_(max_axis_points),
      distances_(std::max(max_axis_points, max_slices)),
      order_(max_points),
      slice_start_(max_slices + 1),
      centres_(max_slices) {}

FitStatus RotationalFitter::find_axis(PointSpan points, NormalSpan normals, const SymmetryAxisParams& params,
                                      SymmetryAxis& axis) {
    if (normals.size() != points.size() || points.size() > order_.size() || params.pairs < 1 ||
        !(params.max_line_gap_mm > 0.0) || !(params.radius_tolerance_mm > 0.0) || params.min_axis_points < 2 ||
        !(params.trim_factor > 0.0)) {
        return FitStatus::invalid_input;
    }
    // Only usable points are drawn: their indices go first into order_.
    std::size_t usable = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (is_finite(points[i]) && is_finite(normals[i])) {
            order_[usable++] = static_cast<std::uint32_t>(i);
        }
    }
    if (usable < 2) {
        return FitStatus::too_few_points;
    }
    const double min_sine = std::sin(params.min_normal_angle_deg * M_PI / 180.0);
    SplitMix64 random(params.seed);
    std::size_t kept = 0;
    for (int pair = 0; pair < params.pairs && kept < axis_points_.size(); ++pair) {
        const std::uint32_t a = order_[random.below(static_cast<std::uint32_t>(usable))];
        const std::uint32_t b = order_[random.below(static_cast<std::uint32_t>(usable))];
        const Eigen::Vector3d p1 = to_double(points[a]);
        const Eigen::Vector3d p2 = to_double(points[b]);
        const Eigen::Vector3d n1 = to_double(normals[a]).normalized();
        const Eigen::Vector3d n2 = to_double(normals[b]).normalized();
        const double cosine = n1.dot(n2);
        const double denom = 1.0 - cosine * cosine;
        if (!(denom > min_sine * min_sine)) {
            continue;
        }
        // Closest points p1 + t n1, p2 + s n2 of the normal lines.
        const Eigen::Vector3d w = p1 - p2;
        const double d1 = n1.dot(w);
        const double d2 = n2.dot(w);
        const Eigen::Vector3d c1 = p1 + n1 * ((cosine * d2 - d1) / denom);
        const Eigen::Vector3d c2 = p2 + n2 * ((d2 - cosine * d1) / denom);
        if (!((c1 - c2).norm() <= params.max_line_gap_mm)) {
            continue;
        }
        const Eigen::Vector3d middle = 0.5 * (c1 + c2);
        if (!(std::abs((p1 - middle).norm() - (p2 - middle).norm()) <= params.radius_tolerance_mm)) {
            continue;
        }
        axis_points_[kept++] = middle;
    }
    if (kept < static_cast<std::size_t>(params.min_axis_points)) {
        return FitStatus::too_few_points;
    }
    std::span<Eigen::Vector3d> found(axis_points_.data(), kept);
    Eigen::Vector3d centre;
    Eigen::Vector3d direction;
    if (!principal_line(found, {}, centre, direction)) {
        return FitStatus::no_consensus;
    }
    for (int round = 0; round < 2; ++round) {
        for (std::size_t i = 0; i < found.size(); ++i) {
            distances_[i] = line_distance(found[i], centre, direction);
        }
        const std::span<double> d(distances_.data(), found.size());
        std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
        const double limit = params.trim_factor * d[d.size() / 2];
        std::size_t keep = 0;
        for (const Eigen::Vector3d& p : found) {
            if (line_distance(p, centre, direction) <= limit) {
                found[keep++] = p;
            }
        }
        found = found.first(keep);
        if (found.size() < static_cast<std::size_t>(params.min_axis_points)) {
            return FitStatus::too_few_points;
        }
        if (!principal_line(found, {}, centre, direction)) {
            return FitStatus::no_consensus;
        }
    }
    axis.point = centre;
    axis.axis = direction;
    axis.axis_points = static_cast<int>(found.size());
    return FitStatus::ok;
}

FitStatus RotationalFitter::cut_slices(PointSpan points, NormalSpan normals, const ProfileParams& params,
                                       const SymmetryAxis& axis, std::span<ProfileSlice> slices, int& count) {
    count = 0;
    const double max_axial = std::sin(params.max_normal_tilt_deg * M_PI / 180.0);
    const auto on_side = [&](std::size_t i) {
        return is_finite(points[i]) && is_finite(normals[i]) &&
               std::abs(axis.axis.dot(to_double(normals[i]).normalized())) <= max_axial;
    };
    double lowest = std::numeric_limits<double>::infinity();
    double highest = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (on_side(i)) {
            const double h = axis.axis.dot(to_double(points[i]) - axis.point);
            lowest = std::min(lowest, h);
            highest = std::max(highest, h);
        }
    }
    if (!(lowest <= highest)) {
        return FitStatus::too_few_points;
    }
    const double span = std::floor((highest - lowest) / params.slice_mm) + 1.0;
    const std::size_t max_slices = std::min(slice_start_.size() - 1, slices.size());
    if (span > static_cast<double>(max_slices)) {
        return FitStatus::invalid_input;
    }
    const auto n_slices = static_cast<std::size_t>(span);
    // Counting sort of the point indices by slice.
    const auto slice_of = [&](const Eigen::Vector3f& p) {
        const double h = axis.axis.dot(to_double(p) - axis.point);
        return std::min(n_slices - 1, static_cast<std::size_t>((h - lowest) / params.slice_mm));
    };
    std::fill(slice_start_.begin(), slice_start_.begin() + static_cast<std::ptrdiff_t>(n_slices + 1), 0u);
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (on_side(i)) {
            ++slice_start_[slice_of(points[i]) + 1];
        }
    }
    for (std::size_t s = 0; s < n_slices; ++s) {
        slice_start_[s + 1] += slice_start_[s];
    }
    // slice_start_[s] is now where slice s begins; used as a cursor it
    // ends where slice s ends, and shifting by one restores it.
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (on_side(i)) {
            order_[slice_start_[slice_of(points[i])]++] = static_cast<std::uint32_t>(i);
        }
    }
    for (std::size_t s = n_slices; s > 0; --s) {
        slice_start_[s] = slice_start_[s - 1];
    }
    slice_start_[0] = 0;
    Eigen::Vector3d e1;
    Eigen::Vector3d e2;
    orthonormal_basis(axis.axis, e1, e2);
    for (std::size_t s = 0; s < n_slices; ++s) {
        const std::size_t begin = slice_start_[s];
        const std::size_t end = slice_start_[s + 1];
        const int n = static_cast<int>(end - begin);
        if (n < params.min_points) {
            continue;
        }
        const auto point2 = [&](int k) {
            const Eigen::Vector3d q = to_double(points[order_[begin + static_cast<std::size_t>(k)]]) - axis.point;
            return Eigen::Vector2d(q.dot(e1), q.dot(e2));
        };
        Circle circle;
        if (!fit_circle(n, point2, circle) || arc_degrees(n, point2, circle.centre) < params.min_arc_deg) {
            continue;
        }
        const double position = lowest + (static_cast<double>(s) + 0.5) * params.slice_mm;
        slices[static_cast<std::size_t>(count)] = {
            .position_mm = position, .radius_mm = circle.radius, .points = n, .rms_mm = circle.rms};
        centres_[static_cast<std::size_t>(count)] =
            axis.point + axis.axis * position + e1 * circle.centre.x() + e2 * circle.centre.y();
        ++count;
    }
    return count > 0 ? FitStatus::ok : FitStatus::no_consensus;
}

FitStatus RotationalFitter::radius_profile(PointSpan points, NormalSpan normals, const ProfileParams& params,
                                           SymmetryAxis& axis, std::span<ProfileSlice> slices, int& count) {
    count = 0;
    if (normals.size() != points.size() || points.size() > order_.size() || !(params.slice_mm > 0.0) ||
        params.min_points < 3 || !(params.max_normal_tilt_deg > 0.0) || !is_finite(axis.point) ||
        !is_finite(axis.axis) || !(axis.axis.norm() > 0.0)) {
        return FitStatus::invalid_input;
    }
    axis.axis.normalize();
    FitStatus status = cut_slices(points, normals, params, axis, slices, count);
    if (status != FitStatus::ok || !params.refine_axis || count < 2) {
        return status;
    }
    // The circles' centres, weighted by their points, lie on the axis.
    for (int s = 0; s < count; ++s) {
        distances_[static_cast<std::size_t>(s)] = slices[static_cast<std::size_t>(s)].points;
    }
    Eigen::Vector3d centre;
    Eigen::Vector3d direction;
    if (principal_line(std::span<const Eigen::Vector3d>(centres_.data(), static_cast<std::size_t>(count)),
                       std::span<const double>(distances_.data(), static_cast<std::size_t>(count)), centre,
                       direction)) {
        if (direction.dot(axis.axis) < 0.0) {
            direction = -direction;
        }
        // Keep positions counted from (nearly) the same place.
        axis.point = centre + direction * direction.dot(axis.point - centre);
        axis.axis = direction;
        status = cut_slices(points, normals, params, axis, slices, count);
    }
    return status;
}

}  // namespace binlight::fit
