#include "fit/extent.hpp"

#include <algorithm>

namespace binlight::fit {

namespace {

// The connected run of heights axis . (p - origin) around their median, less
// `trim` of its points at either end.
bool axial_run(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis, PointSpan points,
               std::span<const std::uint32_t> indices, std::span<double> scratch, double max_gap_mm, double trim,
               double& lowest, double& highest) {
    const std::size_t n = std::min(indices.size(), scratch.size());
    if (n == 0) {
        return false;
    }
    for (std::size_t k = 0; k < n; ++k) {
        scratch[k] = axis.dot(to_double(points[indices[k]]) - origin);
    }
    const std::span<double> h = scratch.first(n);
    std::sort(h.begin(), h.end());
    std::size_t top = n / 2;
    while (top + 1 < n && h[top + 1] - h[top] <= max_gap_mm) {
        ++top;
    }
    std::size_t bottom = n / 2;
    while (bottom > 0 && h[bottom] - h[bottom - 1] <= max_gap_mm) {
        --bottom;
    }
    const auto trimmed = static_cast<std::size_t>(static_cast<double>(top - bottom + 1) * trim);
    lowest = h[bottom + trimmed];
    highest = h[top - trimmed];
    return true;
}

}  // namespace

void measure_extent(Cylinder& shape, PointSpan points, std::span<const std::uint32_t> indices,
                    std::span<double> scratch, double max_gap_mm, double trim) {
    double lowest = 0.0;
    double highest = 0.0;
    if (axial_run(shape.point, shape.axis, points, indices, scratch, max_gap_mm, trim, lowest, highest)) {
        shape.point += shape.axis * (0.5 * (lowest + highest));
        shape.length = highest - lowest;
    }
}

void measure_extent(Cone& shape, PointSpan points, std::span<const std::uint32_t> indices, std::span<double> scratch,
                    double max_gap_mm) {
    double lowest = 0.0;
    double highest = 0.0;
    if (axial_run(shape.apex, shape.axis, points, indices, scratch, max_gap_mm, 0.0, lowest, highest)) {
        shape.near_mm = lowest;
        shape.far_mm = highest;
    }
}

}  // namespace binlight::fit
