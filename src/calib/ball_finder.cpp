#include "calib/ball_finder.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "cloud/normals.hpp"
#include "fit/least_squares.hpp"
#include "fit/random.hpp"

namespace binlight::calib {

namespace {

// Scored over at most this many candidates per hypothesis (a stride over
// them); the chosen centre is then refined on all.
constexpr std::size_t kScoredPoints = 20000;

Eigen::Vector3d point_at(const cloud::OrganisedCloud& cloud, std::uint32_t pixel) {
    const cloud::Point3f& p = cloud.points[pixel];
    return {p.x, p.y, p.z};
}

// The surface normal at one pixel from its 5 x 5 neighbours on the same
// surface, turned towards the camera; false where there are too few.
bool normal_at(const cloud::OrganisedCloud& cloud, std::uint32_t pixel, Eigen::Vector3d& normal) {
    constexpr int kRadius = 2;
    constexpr double kSameSurfaceMm = 4.0;
    const int col = static_cast<int>(pixel % static_cast<std::uint32_t>(cloud.width));
    const int row = static_cast<int>(pixel / static_cast<std::uint32_t>(cloud.width));
    const Eigen::Vector3d centre = point_at(cloud, pixel);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d products = Eigen::Matrix3d::Zero();
    int n = 0;
    for (int r = std::max(0, row - kRadius); r <= std::min(cloud.height - 1, row + kRadius); ++r) {
        for (int c = std::max(0, col - kRadius); c <= std::min(cloud.width - 1, col + kRadius); ++c) {
            const cloud::Point3f& q = cloud.at(c, r);
            const Eigen::Vector3d d = Eigen::Vector3d(q.x, q.y, q.z) - centre;
            if (q.valid() && d.squaredNorm() <= kSameSurfaceMm * kSameSurfaceMm) {
                sum += d;
                products += d * d.transpose();
                ++n;
            }
        }
    }
    if (n < 6) {
        return false;
    }
    const Eigen::Vector3d mean = sum / n;
    const Eigen::Matrix3d covariance = products / n - mean * mean.transpose();
    double value = 0.0;
    cloud::smallest_eigenvector(covariance, normal, value);
    if (!normal.allFinite() || normal.squaredNorm() < 0.5) {
        return false;
    }
    if (normal.dot(centre) > 0.0) {  // the camera is at the origin
        normal = -normal;
    }
    return true;
}

// Whether p, on the sphere of this centre and radius, faces the camera (at
// the origin) as a point of a real ball must to be seen: its outward
// direction u meets the line of sight within the silhouette, u . (-c)/|c|
// > r/|c|, less a margin for noise. What lies on the far side belongs to
// something else (the floor around a small part, say).
bool seen_side(const Eigen::Vector3d& p, const Eigen::Vector3d& centre, double radius) {
    const double distance = centre.norm();
    const Eigen::Vector3d u = (p - centre) / radius;
    return -u.dot(centre) / distance >= radius / distance - 0.05;
}

// x = centre offset; r_i = |p_i - c| - radius, the radius held.
struct FixedRadiusBall {
    const std::vector<Eigen::Vector3f>& points;
    std::size_t count = 0;
    Eigen::Vector3d centre0;
    double radius = 0.0;

    static constexpr int kParams = 3;
    using Vector = Eigen::Matrix<double, kParams, 1>;
    using Row = Eigen::Matrix<double, 1, kParams>;

    template <typename Sink>
    void residuals(const Vector& x, Sink&& sink) const {
        const Eigen::Vector3d c = centre0 + x;
        for (std::size_t i = 0; i < count; ++i) {
            sink((points[i].cast<double>() - c).norm() - radius);
        }
    }
    template <typename Sink>
    void jacobian(const Vector& x, Sink&& sink) const {
        const Eigen::Vector3d c = centre0 + x;
        for (std::size_t i = 0; i < count; ++i) {
            const Eigen::Vector3d w = points[i].cast<double>() - c;
            const double length = w.norm();
            const Eigen::Vector3d dir = length > 0.0 ? Eigen::Vector3d(w / length) : Eigen::Vector3d::Zero();
            sink(length - radius, Row(-dir.x(), -dir.y(), -dir.z()));
        }
    }
};

}  // namespace

BallFinder::BallFinder(int width, int height)
    : width_(width), height_(height), refiner_(std::make_unique<fit::Refiner>()) {
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    const std::size_t capacity = std::min(pixels, kMaxCandidates);
    candidates_.assign(capacity, 0);
    inliers_.assign(capacity, 0);
    std::iota(inliers_.begin(), inliers_.end(), 0U);
    inlier_points_.assign(capacity, Eigen::Vector3f::Zero());
}

BallFinder::~BallFinder() = default;

int BallFinder::support(const cloud::OrganisedCloud& cloud, const Eigen::Vector3d& centre, double radius, double band,
                        std::size_t stride) const {
    int n = 0;
    for (std::size_t i = 0; i < count_; i += stride) {
        const Eigen::Vector3d p = point_at(cloud, candidates_[i]);
        n += std::abs((p - centre).norm() - radius) <= band && seen_side(p, centre, radius) ? 1 : 0;
    }
    return n;
}

void BallFinder::collect(const cloud::OrganisedCloud& cloud, const Eigen::Vector3d& centre, double radius,
                         double band) {
    inlier_count_ = 0;
    for (std::size_t i = 0; i < count_; ++i) {
        const Eigen::Vector3d p = point_at(cloud, candidates_[i]);
        if (std::abs((p - centre).norm() - radius) <= band && seen_side(p, centre, radius)) {
            inlier_points_[inlier_count_] = p.cast<float>();
            ++inlier_count_;
        }
    }
}

double BallFinder::spread_of(const Eigen::Vector3d& centre) const {
    const Eigen::Vector3d towards_camera = -centre.normalized();
    Eigen::Vector3d e1;
    Eigen::Vector3d e2;
    fit::orthonormal_basis(towards_camera, e1, e2);
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    Eigen::Matrix2d products = Eigen::Matrix2d::Zero();
    for (std::size_t i = 0; i < inlier_count_; ++i) {
        const Eigen::Vector3d u = (inlier_points_[i].cast<double>() - centre).normalized();
        const Eigen::Vector2d across(u.dot(e1), u.dot(e2));
        sum += across;
        products += across * across.transpose();
    }
    if (inlier_count_ == 0) {
        return 0.0;
    }
    const Eigen::Vector2d mean = sum / static_cast<double>(inlier_count_);
    const Eigen::Matrix2d covariance = products / static_cast<double>(inlier_count_) - mean * mean.transpose();
    // The smaller eigenvalue of a symmetric 2 x 2.
    const double half_trace = 0.5 * covariance.trace();
    const double gap = std::hypot(0.5 * (covariance(0, 0) - covariance(1, 1)), covariance(0, 1));
    return std::sqrt(std::max(0.0, half_trace - gap));
}

BallMeasurement BallFinder::find(const cloud::OrganisedCloud& cloud, const BallSearch& search,
                                 const BallParams& params) {
    if (cloud.width != width_ || cloud.height != height_) {
        throw std::invalid_argument("BallFinder: the cloud is not of the size the finder was made for");
    }
    BallMeasurement measurement;
    const double radius = search.radius_mm;
    const double reach = search.search_radius_mm + radius;
    const auto near = [&](const cloud::Point3f& p) {
        return p.valid() && (Eigen::Vector3d(p.x, p.y, p.z) - search.predicted_centre).squaredNorm() <= reach * reach;
    };
    std::size_t near_count = 0;
    for (const cloud::Point3f& p : cloud.points) {
        near_count += near(p) ? 1 : 0;
    }
    // Evenly thinned when there are more than the buffers hold.
    const std::size_t keep_every = (near_count + candidates_.size() - 1) / std::max<std::size_t>(1, candidates_.size());
    count_ = 0;
    std::size_t seen = 0;
    for (std::size_t i = 0; i < cloud.points.size() && count_ < candidates_.size(); ++i) {
        if (near(cloud.points[i]) && seen++ % std::max<std::size_t>(1, keep_every) == 0) {
            candidates_[count_++] = static_cast<std::uint32_t>(i);
        }
    }
    if (count_ < static_cast<std::size_t>(params.min_points)) {
        return measurement;
    }

    // Each hypothesis: one point and its normal, which faces the camera as
    // the ball's outside does.
    const std::size_t stride = std::max<std::size_t>(1, count_ / kScoredPoints);
    fit::SplitMix64 random(params.seed);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    int best = 0;
    for (int h = 0; h < params.hypotheses; ++h) {
        const std::uint32_t pixel = candidates_[random.below(static_cast<std::uint32_t>(count_))];
        Eigen::Vector3d normal;
        if (!normal_at(cloud, pixel, normal)) {
            continue;
        }
        const Eigen::Vector3d c = point_at(cloud, pixel) - radius * normal;
        if ((c - search.predicted_centre).norm() > search.search_radius_mm) {
            continue;
        }
        const int n = support(cloud, c, radius, 2.0 * params.inlier_mm, stride);
        if (n > best) {
            best = n;
            centre = c;
        }
    }
    if (best == 0) {
        return measurement;
    }

    // Refined twice, the second time on the points of the first fit only.
    for (const double band : {3.0 * params.inlier_mm, params.inlier_mm}) {
        collect(cloud, centre, radius, band);
        if (inlier_count_ < 4) {
            return measurement;
        }
        const FixedRadiusBall problem{inlier_points_, inlier_count_, centre, radius};
        FixedRadiusBall::Vector offset = FixedRadiusBall::Vector::Zero();
        if (!fit::solve_least_squares(problem, offset, {.max_evaluations = 50}).ok) {
            return measurement;
        }
        centre += offset;
    }
    collect(cloud, centre, radius, params.inlier_mm);
    double sum = 0.0;
    for (std::size_t i = 0; i < inlier_count_; ++i) {
        const double e = (inlier_points_[i].cast<double>() - centre).norm() - radius;
        sum += e * e;
    }
    measurement.centre = centre;
    measurement.points = static_cast<int>(inlier_count_);
    measurement.rms_mm = inlier_count_ > 0 ? std::sqrt(sum / static_cast<double>(inlier_count_)) : 0.0;
    measurement.spread = spread_of(centre);
    const double image_radius_px = search.focal_px * radius / centre.norm();
    measurement.coverage = static_cast<double>(inlier_count_) / (M_PI * image_radius_px * image_radius_px);

    fit::Sphere free{centre, radius};
    const bool fitted = refiner_
                            ->refine(fit::SphereModel{}, fit::PointSpan(inlier_points_.data(), inlier_count_),
                                     std::span<const std::uint32_t>(inliers_.data(), inlier_count_), free, 50)
                            .ok;
    measurement.fitted_radius_mm = fitted ? free.radius : 0.0;
    measurement.found = fitted && measurement.points >= params.min_points && measurement.spread >= params.min_spread &&
                        measurement.coverage >= params.min_coverage &&
                        std::abs(free.radius - radius) <= params.radius_tolerance * radius &&
                        (centre - search.predicted_centre).norm() <= search.search_radius_mm;
    return measurement;
}

}  // namespace binlight::calib
