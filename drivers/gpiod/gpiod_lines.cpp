#include "drivers/gpiod/gpiod_lines.hpp"

#include <gpiod.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace binlight::drivers {

namespace {

constexpr const char* kConsumer = "binlightd";

timespec to_timespec(hal::Nanoseconds ns) {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
    return ts;
}

int request_flags(const GpioLine& line) {
    return line.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
}

}  // namespace

hal::Nanoseconds monotonic_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<hal::Nanoseconds>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void wait_precisely_until(hal::Nanoseconds deadline, hal::Nanoseconds spin) {
    if (deadline - monotonic_ns() > spin) {
        const timespec wake = to_timespec(deadline - spin);
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
        }
    }
    while (monotonic_ns() < deadline) {
    }
}

GpiodLines::~GpiodLines() {
    close();
}

void GpiodLines::close() {
    for (gpiod_line** line : {&trigger_, &ready_, &advance_}) {
        if (*line != nullptr) {
            gpiod_line_release(*line);
            *line = nullptr;
        }
    }
    if (chip_ != nullptr) {
        gpiod_chip_close(chip_);
        chip_ = nullptr;
    }
}

bool GpiodLines::open(const GpiodLinesSettings& settings, std::string& error) {
    close();
    chip_ = gpiod_chip_open_lookup(settings.chip.c_str());
    if (chip_ == nullptr) {
        error = "GPIO chip " + settings.chip + ": " + std::strerror(errno) +
                " (is the binlight user in the gpio group? docs/hardware.md)";
        return false;
    }
    const auto get = [&](const char* what, const GpioLine& config, gpiod_line*& line) {
        line = gpiod_chip_get_line(chip_, static_cast<unsigned>(config.offset));
        if (line == nullptr) {
            error = "GPIO chip " + settings.chip + ": no " + what + " line " + std::to_string(config.offset) + ": " +
                    std::strerror(errno);
            return false;
        }
        return true;
    };
    const auto output = [&](const char* what, const GpioLine& config, gpiod_line*& line) {
        if (!get(what, config, line)) {
            return false;
        }
        if (gpiod_line_request_output_flags(line, kConsumer, request_flags(config), 0) != 0) {
            line = nullptr;
            error = "GPIO chip " + settings.chip + ": " + what + " line " + std::to_string(config.offset) +
                    " cannot be driven: " + std::strerror(errno) + " (another program holds it?)";
            return false;
        }
        return true;
    };
    if (settings.trigger.offset < 0) {
        error = "GPIO chip " + settings.chip + ": no trigger line configured";
        close();
        return false;
    }
    bool ok = output("trigger", settings.trigger, trigger_);
    if (ok && settings.advance.offset >= 0) {
        ok = output("advance", settings.advance, advance_);
    }
    if (ok && settings.ready.offset >= 0) {
        ok = get("ready", settings.ready, ready_);
        // Edge events let wait_ready sleep until the line changes instead
        // of polling it.
        if (ok && gpiod_line_request_both_edges_events_flags(ready_, kConsumer, request_flags(settings.ready)) != 0) {
            ready_ = nullptr;
            error = "GPIO chip " + settings.chip + ": ready line " + std::to_string(settings.ready.offset) +
                    " cannot be read: " + std::strerror(errno);
            ok = false;
        }
    }
    if (!ok) {
        close();
    }
    return ok;
}

hal::Status GpiodLines::pulse(gpiod_line* line, hal::Nanoseconds width) {
    if (line == nullptr) {
        return hal::Status::not_configured;
    }
    if (gpiod_line_set_value(line, 1) != 0) {
        return hal::Status::device_error;
    }
    wait_precisely_until(monotonic_ns() + width);
    return gpiod_line_set_value(line, 0) == 0 ? hal::Status::ok : hal::Status::device_error;
}

hal::Status GpiodLines::pulse_trigger(hal::Nanoseconds width) {
    const hal::Status status = pulse(trigger_, width);
    trigger_pulses_.fetch_add(status == hal::Status::ok ? 1 : 0, std::memory_order_relaxed);
    return status;
}

hal::Status GpiodLines::pulse_advance(hal::Nanoseconds width) {
    const hal::Status status = pulse(advance_, width);
    advance_pulses_.fetch_add(status == hal::Status::ok ? 1 : 0, std::memory_order_relaxed);
    return status;
}

hal::Result<bool> GpiodLines::ready() const {
    if (chip_ == nullptr) {
        return hal::failure(hal::Status::not_configured);
    }
    if (ready_ == nullptr) {
        return true;
    }
    const int value = gpiod_line_get_value(ready_);
    if (value < 0) {
        return hal::failure(hal::Status::device_error);
    }
    return value == 1;
}

hal::Status GpiodLines::wait_ready(hal::Nanoseconds deadline) {
    while (true) {
        const hal::Result<bool> level = ready();
        if (!level) {
            return level.error();
        }
        if (*level) {
            return hal::Status::ok;
        }
        const hal::Nanoseconds now = monotonic_ns();
        if (now >= deadline) {
            return hal::Status::timeout;
        }
        const timespec left = to_timespec(deadline - now);
        const int waited = gpiod_line_event_wait(ready_, &left);
        if (waited < 0) {
            return hal::Status::device_error;
        }
        if (waited == 1) {
            // The edge itself says little (it may be an old one): the
            // level is read again above.
            gpiod_line_event event{};
            if (gpiod_line_event_read(ready_, &event) != 0) {
                return hal::Status::device_error;
            }
        }
    }
}

}  // namespace binlight::drivers
