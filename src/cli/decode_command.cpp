#include "cli/decode_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/capture.hpp"
#include "capture/ply.hpp"
#include "cli/line_decode_command.hpp"
#include "cli/stripe_scan.hpp"
#include "cloud/organised_cloud.hpp"

namespace binlight::cli {

namespace fs = std::filesystem;

namespace {

const char* status_name(int status) {
    static const char* names[] = {"valid", "shadow", "ambiguous", "saturated", "no_code"};
    return names[status];
}

}  // namespace

int run_decode(const DecodeCommandOptions& options, std::ostream& out, std::ostream& err) {
    try {
        const fs::path manifest_file = manifest_of(options.capture);
        const capture::Manifest manifest = capture::read_manifest(manifest_file);
        const std::vector<light::PatternSpec> sequence = capture::pattern_sequence(manifest);
        // Laser-line scans have a decoder and outputs of their own.
        if (is_line_sequence(sequence)) {
            return run_line_decode(options, manifest_file, manifest, sequence, out);
        }
        StripeScanOptions scan_options;
        scan_options.method = options.method;
        scan_options.thresholds = options.thresholds;
        scan_options.min_modulation = options.min_modulation;
        StripeScan scan = decode_stripe_capture(manifest_file, manifest, sequence, scan_options);
        const int width = manifest.camera_width;
        const int height = manifest.camera_height;
        const std::size_t pixels = static_cast<std::size_t>(width) * height;
        const std::optional<geom::RigCalibration>& rig = scan.rig;
        std::vector<float>& projector_x = scan.projector_x;
        std::vector<float>& projector_y = scan.projector_y;
        const std::vector<light::PixelStatus>& status = scan.status;
        std::vector<float>& depth = scan.depth;
        const double fold_ms = scan.fold_ms;
        const double fold_max = scan.fold_max_ms;
        const double finish_ms = scan.finish_ms;
        const double triangulate_ms = scan.triangulate_ms;
        const double total_ms = fold_ms + finish_ms + triangulate_ms;

        fs::create_directories(options.out);
        capture::write_float_tiff(options.out / "projector_x.tiff", cv::Mat(height, width, CV_32F, projector_x.data()));
        capture::write_float_tiff(options.out / "projector_y.tiff", cv::Mat(height, width, CV_32F, projector_y.data()));
        cv::Mat mask(height, width, CV_8U);
        int counts[5] = {};
        for (std::size_t i = 0; i < pixels; ++i) {
            const int s = static_cast<int>(status[i]);
            ++counts[s];
            mask.data[i] = s == 0 ? 255 : 0;
        }
        cv::imwrite((options.out / "mask.png").string(), mask);
        std::size_t points = 0;
        if (rig) {
            cv::Mat depth_image(height, width, CV_32F, depth.data());
            capture::write_float_tiff(options.out / "depth.tiff", depth_image);
            capture::write_depth_preview(options.out / "depth.png", depth_image);
            std::vector<std::uint8_t> grey;
            for (const float value : scan.white) {
                grey.push_back(static_cast<std::uint8_t>(std::clamp(std::lround(value * 255.0f), 0L, 255L)));
            }
            points = capture::write_ply(options.out / "cloud.ply", scan.camera_cloud, grey);
        }

        const double fold_per_frame = scan.frames == 0 ? 0.0 : fold_ms / static_cast<double>(scan.frames);
        char line[512];
        std::snprintf(line, sizeof line,
                      "decoded %s: %zu frames %dx%d, %d valid pixels (%.1f%%), %zu points; fold %.2f ms/frame, "
                      "finish %.2f ms, triangulate %.2f ms, total %.2f ms; wrote %s",
                      manifest_file.string().c_str(), scan.frames, width, height, counts[0],
                      100.0 * counts[0] / static_cast<double>(pixels), points, fold_per_frame, finish_ms,
                      triangulate_ms, total_ms, options.out.string().c_str());
        if (options.json) {
            nlohmann::json document;
            document["capture"] = manifest_file.string();
            document["frames"] = scan.frames;
            document["width"] = width;
            document["height"] = height;
            document["valid_pixels"] = counts[0];
            document["points"] = points;
            for (int s = 1; s < 5; ++s) {
                document["rejected"][status_name(s)] = counts[s];
            }
            document["timing_ms"] = {
                {"fold_per_frame", fold_per_frame}, {"fold_max", fold_max}, {"fold", fold_ms}, {"finish", finish_ms},
                {"triangulate", triangulate_ms},    {"total", total_ms}};
            document["triangulated"] = rig.has_value();
            out << document.dump(1) << "\n";
        } else {
            out << line << "\n";
            if (!rig) {
                out << "no calibration in the manifest: projector coordinates only, no depth or cloud\n";
            }
        }
        return 0;
    } catch (const std::exception& error) {
        err << "binlight decode: " << error.what() << "\n";
        return 2;
    }
}

}  // namespace binlight::cli
