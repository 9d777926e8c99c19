#include "fit/fitter.hpp"

namespace binlight::fit {

Fitter::Fitter(std::size_t max_refine_points) : indices_(max_refine_points), heights_(max_refine_points) {}

std::span<const std::uint32_t> Fitter::choose(std::span<const std::uint8_t> flags, int count) {
    const std::size_t capacity = indices_.size();
    const auto total = static_cast<std::size_t>(count);
    std::size_t taken = 0;
    // Bresenham over the flagged points: exactly min(count, capacity) of
    // them, evenly spread.
    std::size_t credit = 0;
    for (std::size_t i = 0; i < flags.size() && taken < capacity; ++i) {
        if (flags[i] == 0) {
            continue;
        }
        credit += capacity;
        if (credit >= total) {
            credit -= total;
            indices_[taken++] = static_cast<std::uint32_t>(i);
        }
    }
    return {indices_.data(), taken};
}

}  // namespace binlight::fit
