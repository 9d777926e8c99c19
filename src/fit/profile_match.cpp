#include "fit/profile_match.hpp"

#include <cmath>
#include <limits>

namespace binlight::fit {

double section_radius(std::span<const ProfileSection> part, double z) {
    double start = 0.0;
    for (const ProfileSection& section : part) {
        if (z >= start && z <= start + section.length_mm) {
            return section.radius_mm;
        }
        start += section.length_mm;
    }
    return 0.0;
}

ProfileMatch match_profile(std::span<const ProfileSlice> measured, std::span<const ProfileSection> part,
                           const ProfileMatchParams& params) {
    ProfileMatch best;
    double length = 0.0;
    for (const ProfileSection& section : part) {
        if (!(section.length_mm > 0.0) || !(section.radius_mm >= 0.0)) {
            best.status = FitStatus::invalid_input;
            return best;
        }
        length += section.length_mm;
    }
    if (part.empty() || !(params.step_mm > 0.0) || !(params.min_covered > 0.0) || params.min_covered > 1.0) {
        best.status = FitStatus::invalid_input;
        return best;
    }
    if (measured.empty()) {
        best.status = FitStatus::too_few_points;
        return best;
    }
    double first = measured.front().position_mm;
    double last = first;
    for (const ProfileSlice& slice : measured) {
        first = std::min(first, slice.position_mm);
        last = std::max(last, slice.position_mm);
    }
    const auto needed = static_cast<int>(std::ceil(params.min_covered * static_cast<double>(measured.size())));
    double best_score = std::numeric_limits<double>::infinity();
    double direction_best[2] = {best_score, best_score};
    for (const bool flipped : {false, true}) {
        // Not flipped: z = position - offset, offsets from first - length to
        // last. Flipped: z = offset - position, offsets from first to last +
        // length.
        const double from = flipped ? first : first - length;
        const auto steps = static_cast<int>(std::floor((last - first + length) / params.step_mm)) + 1;
        for (int k = 0; k < steps; ++k) {
            const double offset = from + k * params.step_mm;
            int covered = 0;
            double sum = 0.0;
            for (const ProfileSlice& slice : measured) {
                const double z = flipped ? offset - slice.position_mm : slice.position_mm - offset;
                if (z < 0.0 || z > length) {
                    continue;
                }
                sum += std::abs(slice.radius_mm - section_radius(part, z));
                ++covered;
            }
            if (covered < needed || covered == 0) {
                continue;
            }
            const double score = sum / covered;
            direction_best[flipped ? 1 : 0] = std::min(direction_best[flipped ? 1 : 0], score);
            if (score < best_score) {
                best_score = score;
                best = {.status = FitStatus::ok,
                        .offset_mm = offset,
                        .flipped = flipped,
                        .score_mm = score,
                        .covered = covered};
            }
        }
    }
    best.reversed_score_mm = direction_best[best.flipped ? 0 : 1];
    return best;
}

}  // namespace binlight::fit
