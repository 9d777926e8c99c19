#pragma once
// The cloud the part-finding stages work on: the camera's organised cloud
// sampled every `stride` pixels and moved into the robot base frame (z up),
// so that the bin, gravity and the approach directions are simple there.
// Sampling keeps the image grid, so neighbours are still found by index;
// the fits go back to the full-resolution points of each segment.

#include <Eigen/Geometry>

#include "cloud/organised_cloud.hpp"

namespace binlight::cloud {

// Fills `out` (sized to ceil(width / stride) x ceil(height / stride) by the
// caller) with T_out_in * in(stride c + stride / 2, stride r + stride / 2),
// clamped to the image; NaN stays NaN. Throws std::invalid_argument for a
// stride below 1 or a wrongly sized output.
void sample_into_frame(const OrganisedCloud& in, const Eigen::Isometry3d& T_out_in, int stride, OrganisedCloud& out);

// The full-resolution pixel that working-grid cell (col, row) sampled.
inline int sampled_pixel(int cell, int stride, int extent) {
    const int pixel = cell * stride + stride / 2;
    return pixel < extent ? pixel : extent - 1;
}

inline int sampled_extent(int extent, int stride) {
    return (extent + stride - 1) / stride;
}

}  // namespace binlight::cloud
