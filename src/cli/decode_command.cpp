#include "cli/decode_command.hpp"

#include <cstdio>
#include <ostream>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/capture.hpp"
#include "cli/line_decode_command.hpp"
#include "cli/stripe_scan.hpp"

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
        const StripeScan scan = decode_stripe_capture(manifest_file, manifest, sequence, scan_options);
        const int width = manifest.camera_width;
        const int height = manifest.camera_height;
        const std::size_t pixels = static_cast<std::size_t>(width) * height;
        const std::optional<geom::RigCalibration>& rig = scan.rig;
        const double fold_ms = scan.fold_ms;
        const double fold_max = scan.fold_max_ms;
        const double finish_ms = scan.finish_ms;
        const double triangulate_ms = scan.triangulate_ms;
        const double total_ms = fold_ms + finish_ms + triangulate_ms;

        const DecodedProducts products = write_decoded_products(scan, options.out);
        const int* counts = products.status_counts.data();
        const std::size_t points = products.points;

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
