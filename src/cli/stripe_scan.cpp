#include "cli/stripe_scan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/ply.hpp"
#include "light/phase_decoder.hpp"
#include "light/triangulator.hpp"

namespace binlight::cli {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double milliseconds_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

light::TriangulationMethod choose_method(const std::string& method, bool columns, bool rows) {
    if (method == "column" || (method == "auto" && columns && !rows)) {
        if (!columns) {
            throw std::invalid_argument("--method column: the capture codes no projector columns");
        }
        return light::TriangulationMethod::column;
    }
    if (method == "row" || (method == "auto" && rows && !columns)) {
        if (!rows) {
            throw std::invalid_argument("--method row: the capture codes no projector rows");
        }
        return light::TriangulationMethod::row;
    }
    if (!columns || !rows) {
        throw std::invalid_argument("--method " + (method == "auto" ? std::string("both") : method) +
                                    ": the capture must code columns and rows");
    }
    return method == "linear" ? light::TriangulationMethod::linear : light::TriangulationMethod::both;
}

}  // namespace

fs::path manifest_of(const fs::path& capture) {
    if (!fs::exists(capture)) {
        throw capture::CaptureError(capture.string() + ": no such capture folder or manifest");
    }
    const fs::path manifest_file = fs::is_directory(capture) ? capture / "manifest.toml" : capture;
    if (!fs::exists(manifest_file)) {
        throw capture::CaptureError(capture.string() + ": not a capture (no manifest.toml in it)");
    }
    return manifest_file;
}

StripeScan decode_stripe_capture(const fs::path& manifest_file, const capture::Manifest& manifest,
                                 const std::vector<light::PatternSpec>& sequence, const StripeScanOptions& options) {
    StripeScan scan;
    scan.manifest_file = manifest_file;
    scan.manifest = manifest;
    const int width = manifest.camera_width;
    const int height = manifest.camera_height;
    light::StripeDecoder stripes(sequence, width, height, manifest.bit_depth, options.thresholds,
                                 {manifest.projector_width, manifest.projector_height});
    light::PhaseDecoder phase(sequence, width, height, manifest.bit_depth, options.min_modulation);

    // Calibration first: a capture whose calibration does not fit is
    // refused before any work.
    if (!manifest.calibration.empty()) {
        scan.rig = capture::load_calibration(manifest_file, manifest);
    }

    // Frames are read from disk first, then folded: the timings are the
    // decoder's, not the file system's.
    const std::vector<cv::Mat> frames = capture::read_frames(manifest_file, manifest);
    scan.frames = frames.size();
    // Output buffers, like the decoders' own, exist before the scan.
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    scan.projector_x.resize(pixels);
    scan.projector_y.resize(pixels);
    scan.status.resize(pixels);
    const Clock::time_point start = Clock::now();
    stripes.begin();
    phase.begin();
    for (std::size_t k = 0; k < frames.size(); ++k) {
        const Clock::time_point fold_start = Clock::now();
        const cv::Mat& image = frames[k];
        const std::size_t count = image.total();
        bool folded = false;
        if (image.depth() == CV_8U) {
            const std::span<const std::uint8_t> data(image.ptr<std::uint8_t>(), count);
            folded = stripes.fold(static_cast<int>(k), data) && phase.fold(static_cast<int>(k), data);
        } else {
            const std::span<const std::uint16_t> data(image.ptr<std::uint16_t>(), count);
            folded = stripes.fold(static_cast<int>(k), data) && phase.fold(static_cast<int>(k), data);
        }
        if (!folded) {
            throw capture::CaptureError(manifest.frames[k].file + ": frame could not be folded");
        }
        scan.fold_max_ms = std::max(scan.fold_max_ms, milliseconds_since(fold_start));
    }
    scan.fold_ms = milliseconds_since(start);
    const Clock::time_point finish_start = Clock::now();
    if (!stripes.finish() || !phase.finish(stripes, scan.projector_x, scan.projector_y, scan.status)) {
        throw capture::CaptureError("decoding could not finish");
    }
    scan.finish_ms = milliseconds_since(finish_start);

    scan.camera_cloud = cloud::OrganisedCloud(width, height);
    scan.depth.assign(pixels, std::numeric_limits<float>::quiet_NaN());
    if (scan.rig) {
        const light::TriangulationMethod method =
            choose_method(options.method, stripes.decodes(light::Axis::x), stripes.decodes(light::Axis::y));
        // Ray tables are set up once per cell; they are not part of a scan.
        const light::Triangulator triangulator(*scan.rig);
        const Clock::time_point triangulate_start = Clock::now();
        triangulator.triangulate(scan.projector_x, scan.projector_y, method, scan.camera_cloud);
        light::Triangulator::depth(scan.camera_cloud, scan.depth);
        scan.triangulate_ms = milliseconds_since(triangulate_start);
    }
    if (!stripes.white().empty()) {
        const float scale = 1.0f / static_cast<float>((1 << manifest.bit_depth) - 1);
        scan.white.reserve(pixels);
        for (const std::uint16_t value : stripes.white()) {
            scan.white.push_back(value * scale);
        }
    }
    return scan;
}

DecodedProducts write_decoded_products(const StripeScan& scan, const fs::path& out) {
    const int width = scan.manifest.camera_width;
    const int height = scan.manifest.camera_height;
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    // OpenCV's headers take non-const data; nothing below writes to it.
    const auto image = [&](const std::vector<float>& values) {
        return cv::Mat(height, width, CV_32F, const_cast<float*>(values.data()));
    };
    DecodedProducts products;
    fs::create_directories(out);
    capture::write_float_tiff(out / "projector_x.tiff", image(scan.projector_x));
    capture::write_float_tiff(out / "projector_y.tiff", image(scan.projector_y));
    cv::Mat mask(height, width, CV_8U);
    for (std::size_t i = 0; i < pixels; ++i) {
        const int s = static_cast<int>(scan.status[i]);
        ++products.status_counts[static_cast<std::size_t>(s)];
        mask.data[i] = s == 0 ? 255 : 0;
    }
    if (!cv::imwrite((out / "mask.png").string(), mask)) {
        throw capture::CaptureError((out / "mask.png").string() + ": cannot write");
    }
    if (scan.rig) {
        capture::write_float_tiff(out / "depth.tiff", image(scan.depth));
        capture::write_depth_preview(out / "depth.png", image(scan.depth));
        std::vector<std::uint8_t> grey;
        grey.reserve(scan.white.size());
        for (const float value : scan.white) {
            grey.push_back(static_cast<std::uint8_t>(std::clamp(std::lround(value * 255.0f), 0L, 255L)));
        }
        products.points = capture::write_ply(out / "cloud.ply", scan.camera_cloud, grey);
    }
    return products;
}

}  // namespace binlight::cli
