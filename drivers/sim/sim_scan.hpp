#pragma once
// A whole simulated scan in memory: every pattern of a set rendered through
// the world and decoded as the cell decodes it (stripes, then the phase
// where the set has one), triangulated into the camera-frame cloud. For
// tests and evaluation tools that need many scans and no files.

#include <cstdint>
#include <vector>

#include "cloud/organised_cloud.hpp"
#include "drivers/sim/world.hpp"
#include "light/pattern.hpp"

namespace binlight::sim {

struct SimScan {
    cloud::OrganisedCloud camera_cloud;  // camera frame, mm
    std::vector<float> white;            // the white reference frame, 0..1 of full scale
    int valid_points = 0;
};

// The pattern set the cell measures parts with: the 10-bit Gray code under a
// 4-step phase shift of 6-pixel fringes (docs/decoding.md).
light::PatternSetSpec precise_pattern_set();

// Throws std::runtime_error if the burst does not decode.
SimScan scan_simulated(const SimWorld& world, const light::PatternSetSpec& set);

}  // namespace binlight::sim
