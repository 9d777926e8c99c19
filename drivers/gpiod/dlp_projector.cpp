#include "drivers/gpiod/dlp_projector.hpp"

namespace binlight::drivers {

DlpProjector::DlpProjector(GpiodLines& lines, const DlpProjectorSettings& settings)
    : lines_(lines), settings_(settings) {
    error_.reserve(256);
}

hal::Status DlpProjector::load(std::span<const hal::PatternImage> sequence) {
    count_ = 0;
    lit_ = false;
    if (!lines_.has_advance()) {
        error_ = "no advance line to step the projector with";
        return hal::Status::not_configured;
    }
    if (sequence.size() != settings_.stored_patterns) {
        error_ = "the pattern set makes " + std::to_string(sequence.size()) + " images but the projector stores " +
                 std::to_string(settings_.stored_patterns) +
                 " (projector.stored_patterns): flash the images `binlight patterns` writes and set "
                 "stored_patterns to their number";
        return hal::Status::invalid_argument;
    }
    const std::size_t bytes = static_cast<std::size_t>(settings_.width) * static_cast<std::size_t>(settings_.height);
    for (std::size_t k = 0; k < sequence.size(); ++k) {
        if (sequence[k].pixels.size() != bytes) {
            error_ = "pattern " + std::to_string(k) + " is not " + std::to_string(settings_.width) + "x" +
                     std::to_string(settings_.height);
            return hal::Status::invalid_argument;
        }
    }
    count_ = static_cast<std::uint32_t>(sequence.size());
    // Before the first pulse the projector waits at the start of its
    // sequence: one pulse shows pattern 0, as if it stood on the last.
    position_ = count_ - 1;
    started_ = false;
    return hal::Status::ok;
}

hal::Status DlpProjector::show(std::uint32_t index) {
    if (count_ == 0) {
        error_.assign("show before load");
        return hal::Status::not_configured;
    }
    if (index >= count_) {
        error_.assign("no such pattern");
        return hal::Status::invalid_argument;
    }
    std::uint32_t pulses = (index + count_ - position_) % count_;
    if (pulses == 0 && !started_) {
        pulses = count_;
    }
    for (std::uint32_t p = 0; p < pulses; ++p) {
        if (p > 0) {
            // As long low as high between two pulses, so that the
            // controller sees each edge.
            wait_precisely_until(monotonic_ns() + settings_.advance_pulse);
        }
        if (lines_.pulse_advance(settings_.advance_pulse) != hal::Status::ok) {
            error_.assign("the advance line cannot be driven");
            lit_ = false;
            return hal::Status::device_error;
        }
        position_ = (position_ + 1) % count_;
        started_ = true;
    }
    if (pulses > 0 && settings_.settle > 0) {
        wait_precisely_until(monotonic_ns() + settings_.settle);
    }
    lit_ = true;
    return hal::Status::ok;
}

hal::Status DlpProjector::advance() {
    if (count_ == 0) {
        error_.assign("advance before load");
        return hal::Status::not_configured;
    }
    return show(lit_ || started_ ? (position_ + 1) % count_ : 0);
}

hal::Status DlpProjector::blank() {
    lit_ = false;
    return hal::Status::ok;
}

}  // namespace binlight::drivers
