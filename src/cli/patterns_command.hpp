#pragma once
// `binlight patterns CONFIG --out DIR [--width W --height H] [--set ...]`:
// the images to flash into a DLP projector that stores its pattern
// sequence (projector.driver = "gpiod", docs/hardware.md): the cell's
// [patterns] sequence rendered for the projector, exactly as binlightd
// renders it, one 8-bit PNG per pattern numbered in display order
// (pattern_000.png, ...), and patterns.toml listing them with the pattern
// set, the projector size and the count to write as
// projector.stored_patterns.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace binlight::cli {

struct PatternsCommandOptions {
    std::filesystem::path config;  // the cell configuration
    std::vector<std::string> overrides;
    std::filesystem::path out;
    // The projector's resolution; 0: the projector of camera.calibration.
    int width = 0;
    int height = 0;
};

// 0 written, 1 the files could not be written, 2 bad input (the message
// says which file and why).
int run_patterns(const PatternsCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace binlight::cli
