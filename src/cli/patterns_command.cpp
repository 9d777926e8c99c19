#include "cli/patterns_command.hpp"

#include <cstdio>
#include <fstream>
#include <ostream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/capture.hpp"
#include "cell/cell_config.hpp"
#include "cli/daemon_client.hpp"
#include "light/code_table.hpp"
#include "light/pattern.hpp"
#include "util/config_reader.hpp"
#include "util/toml_writer.hpp"

namespace binlight::cli {

namespace fs = std::filesystem;

namespace {

std::string image_name(std::size_t k) {
    char name[40];
    std::snprintf(name, sizeof name, "pattern_%03zu.png", k);
    return name;
}

}  // namespace

int run_patterns(const PatternsCommandOptions& options, std::ostream& out, std::ostream& err) {
    cell::CellConfig config;
    geom::LensModel projector;
    try {
        config = cell::load_cell_config(options.config, options.overrides);
        if (options.width > 0 && options.height > 0) {
            // An ideal lens of that size: no pre-distortion of line patterns.
            projector.width = options.width;
            projector.height = options.height;
            projector.fx = projector.fy = static_cast<double>(options.width);
            projector.cx = (options.width - 1) / 2.0;
            projector.cy = (options.height - 1) / 2.0;
        } else if (!config.camera.calibration.empty()) {
            projector = capture::read_calibration(config.camera.calibration).projector;
        } else {
            err << "binlight: " << config.file
                << ": camera.calibration is not set: give the projector's --width and --height\n";
            return kExitUsage;
        }
    } catch (const ConfigError& e) {
        for (const std::string& error : e.errors()) {
            err << "binlight: " << error << '\n';
        }
        return kExitUsage;
    } catch (const std::exception& e) {
        err << "binlight: " << e.what() << '\n';
        return kExitUsage;
    }

    const std::vector<light::PatternSpec> sequence =
        light::build_sequence(config.patterns, projector.width, projector.height);
    std::error_code error;
    fs::create_directories(options.out, error);
    if (error) {
        err << "binlight: " << options.out.string() << ": " << error.message() << '\n';
        return kExitError;
    }
    // What binlightd loads into the projector (daemon::load_pattern_sequence).
    const light::PatternRenderer renderer(projector);
    cv::Mat image(projector.height, projector.width, CV_8UC1);
    const std::span<std::uint8_t> pixels(image.data, image.total());
    for (std::size_t k = 0; k < sequence.size(); ++k) {
        renderer.render(sequence[k], pixels);
        const fs::path file = options.out / image_name(k);
        if (!cv::imwrite(file.string(), image)) {
            err << "binlight: " << file.string() << ": cannot write\n";
            return kExitError;
        }
    }

    const light::PatternSetSpec& p = config.patterns;
    TomlWriter toml;
    toml.comment("binlight projector patterns: flash these images into the projector as one sequence, in this");
    toml.comment("order (docs/hardware.md), and set projector.stored_patterns to count.");
    toml.key("format", "binlight-patterns");
    toml.key("version", 1);
    toml.key("config", config.file);
    toml.key("width", projector.width);
    toml.key("height", projector.height);
    toml.key("bit_depth", 8);
    toml.key("count", static_cast<std::int64_t>(sequence.size()));
    capture::write_pattern_set(toml, p);
    for (std::size_t k = 0; k < sequence.size(); ++k) {
        toml.array_table("patterns");
        toml.key("index", static_cast<std::int64_t>(k));
        toml.key("file", image_name(k));
        toml.key("pattern", light::describe(sequence[k]));
    }
    const fs::path manifest = options.out / "patterns.toml";
    std::ofstream file(manifest);
    file << toml.str();
    if (!file) {
        err << "binlight: " << manifest.string() << ": cannot write\n";
        return kExitError;
    }
    out << "wrote " << sequence.size() << " patterns " << projector.width << "x" << projector.height << " to "
        << options.out.string() << "; set projector.stored_patterns = " << sequence.size() << '\n';
    return kExitOk;
}

}  // namespace binlight::cli
