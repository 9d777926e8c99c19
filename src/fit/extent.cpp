#include "fit/extent.hpp"

#include <algorithm>
#include <array>

namespace binlight::fit {

namespace {

// Heights are binned finer than the gap, so no gap wider than it lies inside
// one bin, and each bin keeps its lowest and highest: the gaps between
// neighbouring bins are then exact, with no sort.
struct HeightBin {
    std::size_t count;
    double lowest;
    double highest;
};
constexpr std::size_t kMaxBins = 2048;
constexpr double kBinsPerGap = 4.0;

// The connected run of heights in `h` around their median: its lowest and
// highest height and how many heights it holds.
bool run_by_bins(std::span<const double> h, double max_gap_mm, double& lowest, double& highest, std::size_t& count) {
    const auto [min_it, max_it] = std::minmax_element(h.begin(), h.end());
    const double width = max_gap_mm / kBinsPerGap;
    const double span = *max_it - *min_it;
    if (!(width > 0.0) || span / width >= static_cast<double>(kMaxBins)) {
        return false;
    }
    const auto bins = static_cast<std::size_t>(span / width) + 1;
    std::array<HeightBin, kMaxBins> bin;  // only the first `bins` are used: only they are cleared
    std::fill_n(bin.begin(), bins, HeightBin{0, 0.0, 0.0});
    for (const double v : h) {
        HeightBin& b = bin[std::min(bins - 1, static_cast<std::size_t>((v - *min_it) / width))];
        b.lowest = b.count == 0 ? v : std::min(b.lowest, v);
        b.highest = b.count == 0 ? v : std::max(b.highest, v);
        ++b.count;
    }
    std::size_t median = 0;
    for (std::size_t below = 0; below + bin[median].count <= h.size() / 2; ++median) {
        below += bin[median].count;
    }
    std::size_t top = median;
    count = bin[median].count;
    for (std::size_t next = top + 1; next < bins; ++next) {
        if (bin[next].count == 0) {
            continue;
        }
        if (bin[next].lowest - bin[top].highest > max_gap_mm) {
            break;
        }
        top = next;
        count += bin[next].count;
    }
    std::size_t bottom = median;
    for (std::size_t next = bottom; next-- > 0;) {
        if (bin[next].count == 0) {
            continue;
        }
        if (bin[bottom].lowest - bin[next].highest > max_gap_mm) {
            break;
        }
        bottom = next;
        count += bin[next].count;
    }
    lowest = bin[bottom].lowest;
    highest = bin[top].highest;
    return true;
}

// The same run from the sorted heights, for heights spread too far to bin.
void run_by_sorting(std::span<double> h, double max_gap_mm, double& lowest, double& highest, std::size_t& count) {
    std::sort(h.begin(), h.end());
    const std::size_t n = h.size();
    std::size_t top = n / 2;
    while (top + 1 < n && h[top + 1] - h[top] <= max_gap_mm) {
        ++top;
    }
    std::size_t bottom = n / 2;
    while (bottom > 0 && h[bottom] - h[bottom - 1] <= max_gap_mm) {
        --bottom;
    }
    lowest = h[bottom];
    highest = h[top];
    count = top - bottom + 1;
}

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
    std::size_t count = 0;
    if (!run_by_bins(h, max_gap_mm, lowest, highest, count)) {
        run_by_sorting(h, max_gap_mm, lowest, highest, count);
    }
    const auto trimmed = static_cast<std::size_t>(static_cast<double>(count) * trim);
    if (trimmed == 0) {
        return true;
    }
    // The run's heights to the front, then its order statistics.
    const auto run_end = std::partition(h.begin(), h.end(), [&](double v) { return v >= lowest && v <= highest; });
    const auto low = h.begin() + static_cast<std::ptrdiff_t>(trimmed);
    const auto high = h.begin() + static_cast<std::ptrdiff_t>(count - 1 - trimmed);
    std::nth_element(h.begin(), low, run_end);
    lowest = *low;
    std::nth_element(h.begin(), high, run_end);
    highest = *high;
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
