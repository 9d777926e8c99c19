#pragma once
// A stand-in for libgpiod 1.6, for machines whose kernel has no GPIO (no
// gpiochip, no gpio-sim): a shared library that implements the part of the
// libgpiod v1 C API the gpiod drivers call, on one chip held in memory. A
// test binary links it instead of libgpiod. Output lines record every level
// change with its CLOCK_MONOTONIC time; the test drives input lines, and a
// gpiod_line_event_wait() on one wakes at the edge as the kernel's would.
// Levels are physical: an active-low line reads 1 when its pin is low.

#include <cstdint>
#include <string>
#include <vector>

namespace binlight::test::gpiod_standin {

struct Edge {
    int level = 0;        // the pin's physical level after the change
    std::int64_t ns = 0;  // CLOCK_MONOTONIC
};

// A fresh chip that gpiod_chip_open_lookup() finds by `name` (or
// "/dev/<name>"), with `lines` lines, all low and unrequested.
void reset(const std::string& name, unsigned lines);
// Level changes of a line driven as output, in order.
std::vector<Edge> edges(unsigned offset);
// Drives an input line's pin, now or `after_ns` from now (from a thread of
// the stand-in), with an edge event for a line requested for events.
void set_input(unsigned offset, int level, std::int64_t after_ns = 0);
int pin_level(unsigned offset);
bool requested(unsigned offset);
std::string consumer(unsigned offset);
// How often the chip was opened and closed.
int opens();
int closes();

}  // namespace binlight::test::gpiod_standin
