// The libgpiod 1.6 stand-in (gpiod_standin.hpp): the C functions the gpiod
// drivers call, with the signatures of Debian 12's <gpiod.h>, on one chip
// in memory.

#include "support/gpiod_standin.hpp"

#include <gpiod.h>
#include <time.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

struct gpiod_line {
    unsigned offset = 0;
};

struct gpiod_chip {
    int unused = 0;
};

namespace binlight::test::gpiod_standin {
namespace {

std::int64_t now_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct Line {
    gpiod_line handle;
    bool requested = false;
    bool output = false;
    bool events = false;
    bool active_low = false;
    std::string consumer;
    int pin = 0;
    std::vector<Edge> edges;
    std::deque<gpiod_line_event> pending;
};

struct Chip {
    std::mutex mutex;
    std::condition_variable changed;
    std::string name = "gpiochip0";
    std::deque<Line> lines;  // stable addresses for the handles
    gpiod_chip handle;
    bool open = false;
    int opens = 0;
    int closes = 0;
    std::vector<std::thread> drivers;  // delayed set_input

    ~Chip() { join(); }
    void join() {
        for (std::thread& t : drivers) {
            t.join();
        }
        drivers.clear();
    }
};

Chip& chip() {
    static Chip instance;
    return instance;
}

Line* line_of(gpiod_line* handle) {
    Chip& c = chip();
    if (handle == nullptr || handle->offset >= c.lines.size()) {
        return nullptr;
    }
    return &c.lines[handle->offset];
}

void drive_pin(Chip& c, unsigned offset, int level) {
    Line& line = c.lines.at(offset);
    if (line.pin == level) {
        return;
    }
    line.pin = level;
    if (line.events) {
        gpiod_line_event event{};
        const std::int64_t ns = now_ns();
        event.ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
        event.ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
        const int logical = level ^ (line.active_low ? 1 : 0);
        event.event_type = logical == 1 ? GPIOD_LINE_EVENT_RISING_EDGE : GPIOD_LINE_EVENT_FALLING_EDGE;
        line.pending.push_back(event);
    }
    c.changed.notify_all();
}

}  // namespace

void reset(const std::string& name, unsigned lines) {
    Chip& c = chip();
    c.join();
    std::lock_guard lock(c.mutex);
    c.name = name;
    c.lines.clear();
    for (unsigned k = 0; k < lines; ++k) {
        c.lines.emplace_back();
        c.lines.back().handle.offset = k;
    }
    c.open = false;
    c.opens = 0;
    c.closes = 0;
}

std::vector<Edge> edges(unsigned offset) {
    Chip& c = chip();
    std::lock_guard lock(c.mutex);
    return c.lines.at(offset).edges;
}

void set_input(unsigned offset, int level, std::int64_t after_ns) {
    Chip& c = chip();
    if (after_ns <= 0) {
        std::lock_guard lock(c.mutex);
        drive_pin(c, offset, level);
        return;
    }
    const std::int64_t at = now_ns() + after_ns;
    c.drivers.emplace_back([&c, offset, level, at] {
        std::this_thread::sleep_for(std::chrono::nanoseconds(at - now_ns()));
        std::lock_guard lock(c.mutex);
        drive_pin(c, offset, level);
    });
}

int pin_level(unsigned offset) {
    Chip& c = chip();
    std::lock_guard lock(c.mutex);
    return c.lines.at(offset).pin;
}

bool requested(unsigned offset) {
    Chip& c = chip();
    std::lock_guard lock(c.mutex);
    return c.lines.at(offset).requested;
}

std::string consumer(unsigned offset) {
    Chip& c = chip();
    std::lock_guard lock(c.mutex);
    return c.lines.at(offset).consumer;
}

int opens() {
    return chip().opens;
}

int closes() {
    return chip().closes;
}

}  // namespace binlight::test::gpiod_standin

using binlight::test::gpiod_standin::chip;
using binlight::test::gpiod_standin::line_of;
using binlight::test::gpiod_standin::now_ns;

extern "C" {

struct gpiod_chip* gpiod_chip_open_lookup(const char* descr) {
    auto& c = chip();
    std::lock_guard lock(c.mutex);
    if (descr == nullptr || (c.name != descr && "/dev/" + c.name != descr) || c.lines.empty()) {
        errno = ENOENT;
        return nullptr;
    }
    c.open = true;
    ++c.opens;
    return &c.handle;
}

void gpiod_chip_close(struct gpiod_chip* handle) {
    auto& c = chip();
    std::lock_guard lock(c.mutex);
    if (handle == &c.handle) {
        c.open = false;
        ++c.closes;
    }
}

struct gpiod_line* gpiod_chip_get_line(struct gpiod_chip* handle, unsigned int offset) {
    auto& c = chip();
    std::lock_guard lock(c.mutex);
    if (handle != &c.handle || !c.open || offset >= c.lines.size()) {
        errno = EINVAL;
        return nullptr;
    }
    return &c.lines[offset].handle;
}

int gpiod_line_request_output_flags(struct gpiod_line* handle, const char* consumer, int flags, int default_val) {
    auto& c = chip();
    std::lock_guard lock(c.mutex);
    auto* line = line_of(handle);
    if (line == nullptr || line->requested) {
        errno = EBUSY;
        return -1;
    }
    line->requested = true;
    line->output = true;
    line->active_low = (flags & GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW) != 0;
    line->consumer = consumer != nullptr ? consumer : "";
    line->pin = (default_val != 0 ? 1 : 0) ^ (line->active_low ? 1 : 0);
    line->edges.push_back({line->pin, now_ns()});
    return 0;
}

int gpiod_line_request_both_edges_events_flags(struct gpiod_line* handle, const char* consumer, int flags) {
    auto& c = chip();
    std::lock_guard lock(c.mutex);
    auto* line = line_of(handle);
    if (line == nullptr || line->requested) {
        errno = EBUSY;
        return -1;
    }
    line->requested = true;
    line->output = false;
    line->events = true;
    line->active_low = (flags & GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW) != 0;
    line->consumer = consumer != nullptr ? consumer : "";
    line->pending.clear();
    return 0;
}

void gpiod_line_release(struct gpiod_line* handle) {
    auto& c = chip();
    std::lock_guard lock(c.mutex);
    if (auto* line = line_of(handle)) {
        line->requested = false;
        line->output = false;
        line->events = false;
        line->pending.clear();
    }
}

int gpiod_line_get_value(struct gpiod_line* handle) {
    auto& c = chip();
    std::lock_guard lock(c.mutex);
    auto* line = line_of(handle);
    if (line == nullptr || !line->requested) {
        errno = EPERM;
        return -1;
    }
    return line->pin ^ (line->active_low ? 1 : 0);
}

int gpiod_line_set_value(struct gpiod_line* handle, int value) {
    auto& c = chip();
    std::lock_guard lock(c.mutex);
    auto* line = line_of(handle);
    if (line == nullptr || !line->requested || !line->output) {
        errno = EPERM;
        return -1;
    }
    const int pin = (value != 0 ? 1 : 0) ^ (line->active_low ? 1 : 0);
    if (pin != line->pin) {
        line->pin = pin;
        line->edges.push_back({pin, now_ns()});
    }
    return 0;
}

int gpiod_line_event_wait(struct gpiod_line* handle, const struct timespec* timeout) {
    auto& c = chip();
    std::unique_lock lock(c.mutex);
    auto* line = line_of(handle);
    if (line == nullptr || !line->events) {
        errno = EPERM;
        return -1;
    }
    const auto wait = std::chrono::seconds(timeout->tv_sec) + std::chrono::nanoseconds(timeout->tv_nsec);
    return c.changed.wait_for(lock, wait, [line] { return !line->pending.empty(); }) ? 1 : 0;
}

int gpiod_line_event_read(struct gpiod_line* handle, struct gpiod_line_event* event) {
    auto& c = chip();
    std::lock_guard lock(c.mutex);
    auto* line = line_of(handle);
    if (line == nullptr || !line->events || line->pending.empty()) {
        errno = EAGAIN;
        return -1;
    }
    *event = line->pending.front();
    line->pending.pop_front();
    return 0;
}

}  // extern "C"
