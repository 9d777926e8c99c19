#pragma once
// A DLP projector (a TI DLPC-based light engine, for instance) whose pattern
// sequence is stored in its own flash and stepped from the cell PC by a GPIO
// line: each pulse on the advance line (wired to the controller's trigger
// input) displays the next stored pattern, wrapping after the last.
//
// What the projector must be set up for, once, with its vendor's tool: the
// images `binlight patterns` writes, flashed in their numbered order as one
// pattern sequence, in the controller's externally triggered pattern mode
// (one pattern per input trigger, 8-bit, no repeat of its own), started so
// that the first trigger shows pattern 0. Nothing here speaks the
// controller's I2C/USB command set; the cell PC only pulses lines and, if
// wired, reads the controller's ready output.
//
// The driver counts pulses to know which pattern is up: load() restarts
// the count (the projector must be at the start of its sequence, i.e. just
// started), show(k) sends as many pulses as it takes to get from the
// current pattern to k, then waits the settle time. blank() cannot switch
// the light off through these lines: the last pattern stays up between
// scans (or the controller darkens itself after a pattern's exposure,
// if so set up).

#include <cstdint>
#include <string>

#include "drivers/gpiod/gpiod_lines.hpp"
#include "hal/clock.hpp"
#include "hal/projector.hpp"

namespace binlight::drivers {

struct DlpProjectorSettings {
    int width = 0;  // the projector's resolution, as calibrated
    int height = 0;
    std::uint32_t stored_patterns = 0;  // how many patterns the projector's flash holds
    hal::Nanoseconds advance_pulse = hal::microseconds(20);
    hal::Nanoseconds settle = 0;  // after the last pulse, before the pattern counts as shown
};

class DlpProjector final : public hal::PatternProjector {
public:
    // `lines` must have an advance line and outlive the projector.
    DlpProjector(GpiodLines& lines, const DlpProjectorSettings& settings);

    int width() const override { return settings_.width; }
    int height() const override { return settings_.height; }
    // Checks the sequence against what the projector stores: the same
    // number of images of its resolution (the images themselves are in its
    // flash and cannot be compared). Restarts the pulse count.
    hal::Status load(std::span<const hal::PatternImage> sequence) override;
    std::uint32_t pattern_count() const override { return count_; }
    hal::Status show(std::uint32_t index) override;
    hal::Status advance() override;
    std::uint32_t current() const override { return lit_ ? position_ : count_; }
    hal::Status blank() override;

    const std::string& last_error() const { return error_; }

private:
    GpiodLines& lines_;
    DlpProjectorSettings settings_;
    std::uint32_t count_ = 0;
    std::uint32_t position_ = 0;  // the pattern the projector is on (or will show first, before any pulse)
    bool started_ = false;        // a pulse has been sent since load()
    bool lit_ = false;
    std::string error_;
};

}  // namespace binlight::drivers
