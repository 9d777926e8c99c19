#pragma once
// Matching a measured radius profile against a part's: the part is a list
// of sections (radius, length) along its own z from one end, like a shaft
// or a bolt. Slide it along the measured axis and flip it end for end;
// score each placement by the mean absolute radius difference over the
// measured slices it covers (the primitive-model literature's profile
// match). The best placement says where the part's z = 0 lies along the
// axis and which way it faces, so a bolt's head end can be told from its
// tip.

#include <span>

#include "fit/fit_result.hpp"
#include "fit/rotational.hpp"

namespace binlight::fit {

struct ProfileSection {
    double radius_mm = 0.0;
    double length_mm = 0.0;
};

struct ProfileMatchParams {
    double step_mm = 0.25;  // offsets tried
    // A placement must cover at least this fraction of the measured slices.
    double min_covered = 0.9;
};

struct ProfileMatch {
    FitStatus status = FitStatus::no_consensus;
    // Position along the measured axis (as the slices' position_mm) of the
    // part's z = 0.
    double offset_mm = 0.0;
    // false: the part's z runs along +axis; true: along -axis.
    bool flipped = false;
    double score_mm = 0.0;  // mean |measured - part radius| over the covered slices
    int covered = 0;
    // The best score facing the other way (infinity when none covers
    // enough): how surely the profile says which end is which.
    double reversed_score_mm = 0.0;
};

// The part's radius at z (mm from its first end); 0 outside it.
double section_radius(std::span<const ProfileSection> part, double z);

// invalid_input: no sections, a section with a length <= 0, bad params;
// too_few_points: no slices; no_consensus: no placement covers enough.
ProfileMatch match_profile(std::span<const ProfileSlice> measured, std::span<const ProfileSection> part,
                           const ProfileMatchParams& params);

}  // namespace binlight::fit
