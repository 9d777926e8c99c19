#pragma once
// One segment (points with unit normals) to one shape: RANSAC with the
// model's minimal sample (fit/ransac.hpp), refinement on the inliers
// (fit/refiner.hpp), inliers taken again with the refined shape, then the
// RMS orthogonal residual and the model's limits. Sized once at
// construction; a fit allocates nothing.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fit/extent.hpp"
#include "fit/fit_result.hpp"
#include "fit/ransac.hpp"
#include "fit/refiner.hpp"

namespace binlight::fit {

struct FitParams {
    RansacParams ransac{};
    bool refine = true;
    // Rounds of refine-then-retake-inliers; a round that leaves the inlier
    // count unchanged ends them.
    int refine_rounds = 2;
    // Levenberg-Marquardt residual evaluations per round.
    int max_evaluations = 200;
    // Cylinder and cone extent: the inliers' run along the axis without a
    // gap wider than this (mm), see fit/extent.hpp.
    double extent_gap_mm = 1.0;
};

class Fitter {
public:
    // Refinement uses at most `max_refine_points` inliers: beyond that an
    // evenly spread subset (every k-th, deterministic). RANSAC and the
    // inlier count always see every point.
    explicit Fitter(std::size_t max_refine_points);

    // `inlier_flags` holds at least one byte per point and comes back with
    // the final inliers flagged.
    template <SampleModel Model>
    FitResult<typename Model::Shape> fit(const Model& model, PointSpan points, NormalSpan normals,
                                         const FitParams& params, std::span<std::uint8_t> inlier_flags);

    std::size_t max_refine_points() const { return indices_.size(); }

private:
    // Indices of up to max_refine_points() of the `count` flagged points.
    std::span<const std::uint32_t> choose(std::span<const std::uint8_t> flags, int count);

    std::vector<std::uint32_t> indices_;
    std::vector<double> heights_;  // extent scratch, one per index
    Refiner refiner_;
};

template <SampleModel Model>
FitResult<typename Model::Shape> Fitter::fit(const Model& model, PointSpan points, NormalSpan normals,
                                             const FitParams& params, std::span<std::uint8_t> inlier_flags) {
    FitResult<typename Model::Shape> out;
    const auto found = ransac(model, points, normals, params.ransac, inlier_flags);
    out.status = found.status;
    out.ransac_iterations = found.iterations;
    if (found.status != FitStatus::ok) {
        return out;
    }
    const std::span<std::uint8_t> flags = inlier_flags.first(points.size());
    auto shape = found.shape;
    int count = found.inliers;
    for (int round = 0; params.refine && round < params.refine_rounds; ++round) {
        auto refined = shape;
        const RefineReport report =
            refiner_.refine(model, points, choose(flags, count), refined, params.max_evaluations);
        out.refine_iterations += report.iterations;
        if (!report.ok) {
            break;
        }
        shape = refined;
        const int recount = mark_inliers(model, shape, points, normals, params.ransac.distance_threshold_mm,
                                         params.ransac.normal_threshold_deg, flags);
        const bool settled = recount == count;
        count = recount;
        if (settled) {
            break;
        }
    }
    measure_extent(shape, points, choose(flags, count), heights_, params.extent_gap_mm);
    double sum = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (flags[i] != 0) {
            const double d = model.distance(shape, to_double(points[i]));
            sum += d * d;
        }
    }
    out.shape = shape;
    out.inliers = count;
    out.rms_mm = count > 0 ? std::sqrt(sum / count) : std::nan("");
    if (count < params.ransac.min_inliers) {
        out.status = FitStatus::no_consensus;
    } else if (!model.within_limits(shape)) {
        out.status = FitStatus::out_of_limits;
    } else {
        out.status = FitStatus::ok;
    }
    return out;
}

}  // namespace binlight::fit
