#pragma once
// What every fit returns: a status the caller must look at, the shape, and
// how well the points support it.

#include <limits>

namespace binlight::fit {

enum class [[nodiscard]] FitStatus{
    ok,
    too_few_points,  // fewer finite points (with finite normals) than a fit needs
    no_consensus,    // no hypothesis gathered the minimum number of inliers
    out_of_limits,   // the refined shape lies outside the model's limits (radius range, ...)
    invalid_input,   // spans of different sizes, an inlier buffer too short, parameters out of range
};

template <typename Shape>
struct FitResult {
    FitStatus status = FitStatus::no_consensus;
    Shape shape{};
    int inliers = 0;
    // Root mean square orthogonal distance of the inliers to the shape (mm).
    double rms_mm = std::numeric_limits<double>::quiet_NaN();
    int ransac_iterations = 0;
    int refine_iterations = 0;
};

}  // namespace binlight::fit
