#pragma once
// One stripe or phase capture decoded offline, as `binlight decode` and
// `binlight process` both need it: the manifest and calibration checked,
// the frames read, folded and finished, and, with a calibration, the
// camera-frame cloud. Timings cover the decoding only, not the file reads.

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "capture/capture.hpp"
#include "cloud/organised_cloud.hpp"
#include "geom/rig.hpp"
#include "light/pattern.hpp"
#include "light/stripe_decoder.hpp"

namespace binlight::cli {

struct StripeScanOptions {
    std::string method = "auto";  // auto | column | row | both | linear
    light::DecodeThresholds thresholds;
    double min_modulation = 3.0;
};

struct StripeScan {
    std::filesystem::path manifest_file;
    capture::Manifest manifest;
    std::optional<geom::RigCalibration> rig;
    std::size_t frames = 0;
    std::vector<float> projector_x;
    std::vector<float> projector_y;
    std::vector<light::PixelStatus> status;
    cloud::OrganisedCloud camera_cloud;  // all NaN without a calibration
    std::vector<float> depth;            // camera-frame z, NaN where invalid
    std::vector<float> white;            // the white reference, 0..1; empty without one
    double fold_ms = 0.0;
    double fold_max_ms = 0.0;
    double finish_ms = 0.0;
    double triangulate_ms = 0.0;
};

// The manifest file of a capture folder or manifest path; throws
// capture::CaptureError when there is none.
std::filesystem::path manifest_of(const std::filesystem::path& capture);

// Decodes a stripe or phase capture (not a laser-line sweep). Throws
// capture::CaptureError or std::invalid_argument with the reason.
StripeScan decode_stripe_capture(const std::filesystem::path& manifest_file, const capture::Manifest& manifest,
                                 const std::vector<light::PatternSpec>& sequence, const StripeScanOptions& options);

// What `binlight decode` writes of a decoded capture into `out` (created if
// need be): projector_x.tiff, projector_y.tiff and mask.png, and with a
// calibration depth.tiff, depth.png and cloud.ply. Throws
// capture::CaptureError when a file cannot be written.
struct DecodedProducts {
    std::array<int, 5> status_counts{};  // pixels per light::PixelStatus
    std::size_t points = 0;              // in cloud.ply
};
DecodedProducts write_decoded_products(const StripeScan& scan, const std::filesystem::path& out);

}  // namespace binlight::cli
