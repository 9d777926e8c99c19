#pragma once
// The cell's digital lines on one GPIO chip through libgpiod 1.6 (the
// character device, /dev/gpiochipN): the trigger output (to the camera's
// trigger input, or to the projector's), the projector's ready input, and
// the advance output that steps a DLP projector through its stored
// sequence (dlp_projector.hpp). Lines are requested at open() under the
// consumer name "binlightd" and held until the object goes.
//
// A pulse drives the line active for its width, timed on CLOCK_MONOTONIC:
// a clock_nanosleep to shortly before the end, then a spin, so that the
// width is right to a few microseconds unless the thread is preempted
// (SCHED_FIFO, realtime.fifo_priority, keeps that rare). Active-low lines
// are inverted by the kernel (GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW): the
// code speaks of active and inactive only.

#include <atomic>
#include <cstdint>
#include <string>

#include "hal/projector.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace binlight::drivers {

struct GpioLine {
    int offset = -1;  // line number on the chip; -1: not wired
    bool active_low = false;
};

struct GpiodLinesSettings {
    std::string chip;  // "gpiochip0", "/dev/gpiochip0", the chip's label, or its number
    GpioLine trigger;  // output: required
    GpioLine ready;    // input: -1 means the projector has no ready line (always ready)
    GpioLine advance;  // output: -1 when nothing steps a projector
};

class GpiodLines final : public hal::TriggerLines {
public:
    GpiodLines() = default;
    ~GpiodLines() override;
    GpiodLines(const GpiodLines&) = delete;
    GpiodLines& operator=(const GpiodLines&) = delete;

    // Opens the chip and requests the lines (outputs inactive); `error`
    // names the chip or line and what the kernel answered.
    bool open(const GpiodLinesSettings& settings, std::string& error);

    hal::Status pulse_trigger(hal::Nanoseconds width) override;
    hal::Result<bool> ready() const override;
    hal::Status wait_ready(hal::Nanoseconds deadline) override;

    // One pulse on the advance line.
    hal::Status pulse_advance(hal::Nanoseconds width);
    bool has_advance() const { return advance_ != nullptr; }
    bool has_ready() const { return ready_ != nullptr; }
    // Read from any thread (the daemon's summary).
    std::uint64_t trigger_pulses() const { return trigger_pulses_.load(std::memory_order_relaxed); }
    std::uint64_t advance_pulses() const { return advance_pulses_.load(std::memory_order_relaxed); }

private:
    hal::Status pulse(gpiod_line* line, hal::Nanoseconds width);
    void close();

    gpiod_chip* chip_ = nullptr;
    gpiod_line* trigger_ = nullptr;
    gpiod_line* ready_ = nullptr;
    gpiod_line* advance_ = nullptr;
    std::atomic<std::uint64_t> trigger_pulses_{0};
    std::atomic<std::uint64_t> advance_pulses_{0};
};

// Spins until `deadline` on CLOCK_MONOTONIC, sleeping through all but the
// last `spin` of it.
void wait_precisely_until(hal::Nanoseconds deadline, hal::Nanoseconds spin = hal::microseconds(100));
hal::Nanoseconds monotonic_ns();

}  // namespace binlight::drivers
