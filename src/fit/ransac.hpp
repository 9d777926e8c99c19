#pragma once
// Generic RANSAC over any model that knows its own geometry (PCL's sample
// consensus split): the model makes a hypothesis from a minimal sample and
// measures a point against it; this loop knows nothing of shapes. A point
// is an inlier when it lies within the distance threshold and its normal
// agrees (either sign) with the model's normal there. Samples are drawn from
// the seed alone, so the same input and seed give the same result. Writes
// only the caller's inlier flags; allocates nothing.

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <span>

#include <Eigen/Core>

#include "fit/fit_result.hpp"
#include "fit/point_span.hpp"
#include "fit/random.hpp"

namespace binlight::fit {

template <typename M>
concept SampleModel = requires(const M& model, const typename M::Shape& shape, PointSpan points, NormalSpan normals,
                               const std::array<std::uint32_t, M::kSampleSize>& sample, typename M::Shape& out,
                               const Eigen::Vector3d& p) {
    { model.from_sample(points, normals, sample, out) } -> std::same_as<bool>;
    { model.distance(shape, p) } -> std::convertible_to<double>;
    { model.normal(shape, p) } -> std::convertible_to<Eigen::Vector3d>;
    { model.within_limits(shape) } -> std::same_as<bool>;
};

struct RansacParams {
    int max_iterations = 1000;
    // Orthogonal distance (mm) and normal angle (degrees) within which a
    // point supports a hypothesis.
    double distance_threshold_mm = 0.5;
    double normal_threshold_deg = 20.0;
    // Stop once the chance of never having drawn an all-inlier sample, at
    // the best inlier ratio so far, is below 1 - confidence.
    double confidence = 0.999;
    int min_inliers = 30;
    std::uint64_t seed = 1;
};

template <typename Shape>
struct RansacResult {
    FitStatus status = FitStatus::no_consensus;
    Shape shape{};
    int inliers = 0;
    int iterations = 0;
};

// A point that is finite and has a finite normal; the only ones a fit uses.
inline bool usable(PointSpan points, NormalSpan normals, std::size_t i) {
    return is_finite(points[i]) && is_finite(normals[i]);
}

template <SampleModel Model>
bool is_inlier(const Model& model, const typename Model::Shape& shape, const Eigen::Vector3f& point,
               const Eigen::Vector3f& normal, double distance_threshold, double min_cosine) {
    const Eigen::Vector3d p = to_double(point);
    if (!(model.distance(shape, p) <= distance_threshold)) {
        return false;  // NaN fails here too
    }
    return std::abs(model.normal(shape, p).dot(to_double(normal))) >= min_cosine;
}

// Flags every inlier of `shape` (1, else 0) and returns how many there are.
template <SampleModel Model>
int mark_inliers(const Model& model, const typename Model::Shape& shape, PointSpan points, NormalSpan normals,
                 double distance_threshold, double normal_threshold_deg, std::span<std::uint8_t> flags) {
    const double min_cosine = std::cos(normal_threshold_deg * M_PI / 180.0);
    int count = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const bool in = is_inlier(model, shape, points[i], normals[i], distance_threshold, min_cosine);
        flags[i] = in ? 1 : 0;
        count += in ? 1 : 0;
    }
    return count;
}

inline bool ransac_params_valid(const RansacParams& p) {
    return p.max_iterations > 0 && p.distance_threshold_mm > 0.0 && p.normal_threshold_deg > 0.0 &&
           p.normal_threshold_deg <= 90.0 && p.confidence > 0.0 && p.confidence < 1.0 && p.min_inliers >= 1;
}

// `inlier_flags` holds one byte per point; on return it flags the best
// hypothesis's inliers (all 0 unless the status is ok).
template <SampleModel Model>
RansacResult<typename Model::Shape> ransac(const Model& model, PointSpan points, NormalSpan normals,
                                           const RansacParams& params, std::span<std::uint8_t> inlier_flags) {
    using Shape = typename Model::Shape;
    constexpr int kSample = Model::kSampleSize;
    RansacResult<Shape> result;
    if (normals.size() != points.size() || inlier_flags.size() < points.size() || !ransac_params_valid(params) ||
        points.size() > std::numeric_limits<std::uint32_t>::max()) {
        result.status = FitStatus::invalid_input;
        return result;
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
        inlier_flags[i] = 0;
    }
    std::size_t usable_count = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        usable_count += usable(points, normals, i) ? 1 : 0;
    }
    if (usable_count < static_cast<std::size_t>(std::max(kSample, params.min_inliers))) {
        result.status = FitStatus::too_few_points;
        return result;
    }

    const double min_cosine = std::cos(params.normal_threshold_deg * M_PI / 180.0);
    const auto n = static_cast<std::uint32_t>(points.size());
    SplitMix64 random(params.seed);
    double needed = params.max_iterations;
    int best = 0;
    double best_spread = std::numeric_limits<double>::infinity();
    Shape hypothesis{};
    for (int iteration = 0; iteration < params.max_iterations && iteration < needed; ++iteration) {
        result.iterations = iteration + 1;
        std::array<std::uint32_t, kSample> sample{};
        for (int k = 0; k < kSample; ++k) {
            bool repeated = true;
            while (repeated) {
                sample[k] = random.below(n);
                repeated = false;
                for (int j = 0; j < k; ++j) {
                    repeated = repeated || sample[j] == sample[k];
                }
            }
        }
        if (!model.from_sample(points, normals, sample, hypothesis) || !model.within_limits(hypothesis)) {
            continue;
        }
        // Score: inliers first; among equal counts, the smaller summed
        // distance (MSAC's tie-break).
        int count = 0;
        double spread = 0.0;
        for (std::uint32_t i = 0; i < n; ++i) {
            const Eigen::Vector3d p = to_double(points[i]);
            const double d = model.distance(hypothesis, p);
            if (!(d <= params.distance_threshold_mm)) {
                continue;
            }
            if (std::abs(model.normal(hypothesis, p).dot(to_double(normals[i]))) >= min_cosine) {
                ++count;
                spread += d;
            }
        }
        if (count > best || (count == best && count > 0 && spread < best_spread)) {
            best = count;
            best_spread = spread;
            result.shape = hypothesis;
            const double ratio = static_cast<double>(count) / static_cast<double>(usable_count);
            const double all_in = std::pow(ratio, kSample);
            if (all_in >= 1.0) {
                needed = 0.0;
            } else if (all_in > 0.0) {
                needed = std::log(1.0 - params.confidence) / std::log1p(-all_in);
            }
        }
    }
    if (best < params.min_inliers) {
        result.status = FitStatus::no_consensus;
        return result;
    }
    result.inliers = mark_inliers(model, result.shape, points, normals, params.distance_threshold_mm,
                                  params.normal_threshold_deg, inlier_flags);
    result.status = FitStatus::ok;
    return result;
}

}  // namespace binlight::fit
