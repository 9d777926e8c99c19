// The gpiod trigger lines and the GPIO-stepped DLP projector, through the
// libgpiod v1 calls they make, on the in-memory stand-in for libgpiod
// (support/gpiod_standin.hpp): this machine's kernel has no GPIO.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "drivers/gpiod/dlp_projector.hpp"
#include "drivers/gpiod/gpiod_lines.hpp"
#include "support/gpiod_standin.hpp"

namespace binlight {
namespace {

namespace standin = test::gpiod_standin;
using drivers::GpiodLines;
using drivers::GpiodLinesSettings;

constexpr unsigned kTrigger = 3;
constexpr unsigned kReady = 5;
constexpr unsigned kAdvance = 7;

GpiodLinesSettings cell_lines() {
    GpiodLinesSettings settings;
    settings.chip = "gpiochip2";
    settings.trigger = {.offset = kTrigger, .active_low = false};
    settings.ready = {.offset = kReady, .active_low = false};
    settings.advance = {.offset = kAdvance, .active_low = false};
    return settings;
}

// Pulses on a line: [start, end) of each time its pin was at `active`.
std::vector<std::pair<std::int64_t, std::int64_t>> pulses(unsigned offset, int active) {
    const std::vector<standin::Edge> edges = standin::edges(offset);
    std::vector<std::pair<std::int64_t, std::int64_t>> found;
    for (std::size_t k = 1; k < edges.size(); ++k) {
        if (edges[k].level == active && k + 1 < edges.size()) {
            found.emplace_back(edges[k].ns, edges[k + 1].ns);
        }
    }
    return found;
}

class GpiodTest : public ::testing::Test {
protected:
    void SetUp() override { standin::reset("gpiochip2", 16); }
};

TEST_F(GpiodTest, OpenRequestsTheLinesAndReleasesThem) {
    {
        GpiodLines lines;
        std::string error;
        ASSERT_TRUE(lines.open(cell_lines(), error)) << error;
        for (const unsigned line : {kTrigger, kReady, kAdvance}) {
            EXPECT_TRUE(standin::requested(line)) << line;
            EXPECT_EQ(standin::consumer(line), "binlightd");
        }
        EXPECT_FALSE(standin::requested(0));
        EXPECT_EQ(standin::pin_level(kTrigger), 0);  // inactive from the start
    }
    EXPECT_FALSE(standin::requested(kTrigger));
    EXPECT_EQ(standin::closes(), 1);
}

TEST_F(GpiodTest, OpenSaysWhatIsMissing) {
    GpiodLines lines;
    std::string error;
    GpiodLinesSettings settings = cell_lines();
    settings.chip = "gpiochip9";
    EXPECT_FALSE(lines.open(settings, error));
    EXPECT_NE(error.find("gpiochip9"), std::string::npos) << error;
    settings = cell_lines();
    settings.advance.offset = 40;  // the chip has 16 lines
    EXPECT_FALSE(lines.open(settings, error));
    EXPECT_NE(error.find("advance line 40"), std::string::npos) << error;
    EXPECT_FALSE(standin::requested(kTrigger));  // nothing held after a failed open
    EXPECT_EQ(lines.pulse_trigger(hal::microseconds(10)), hal::Status::not_configured);
}

// Never shorter than asked. Longer only when the thread is preempted
// (this machine's two cores are shared with builds, and the test does not
// run at SCHED_FIFO): the best of several pulses shows the timing itself.
TEST_F(GpiodTest, PulseWidthIsTheConfiguredOne) {
    GpiodLines lines;
    std::string error;
    ASSERT_TRUE(lines.open(cell_lines(), error)) << error;
    constexpr int kRepeats = 8;
    const std::vector<double> widths_us = {10, 100, 1000, 5000};
    for (const double width_us : widths_us) {
        for (int n = 0; n < kRepeats; ++n) {
            ASSERT_EQ(lines.pulse_trigger(static_cast<hal::Nanoseconds>(width_us * 1e3)), hal::Status::ok);
        }
    }
    const auto measured = pulses(kTrigger, 1);
    ASSERT_EQ(measured.size(), widths_us.size() * kRepeats);
    for (std::size_t w = 0; w < widths_us.size(); ++w) {
        std::vector<double> over_us;
        for (int n = 0; n < kRepeats; ++n) {
            const auto& [start, end] = measured[w * kRepeats + static_cast<std::size_t>(n)];
            const double width_us = static_cast<double>(end - start) * 1e-3;
            EXPECT_GE(width_us, widths_us[w]);
            over_us.push_back(width_us - widths_us[w]);
        }
        std::sort(over_us.begin(), over_us.end());
        EXPECT_LT(over_us.front(), 200.0) << widths_us[w] << " us";
        std::printf("trigger pulse %5.0f us: longer than asked by best %.1f us, median %.1f us, worst %.1f us\n",
                    widths_us[w], over_us.front(), over_us[over_us.size() / 2], over_us.back());
    }
    EXPECT_EQ(lines.trigger_pulses(), widths_us.size() * kRepeats);
    EXPECT_EQ(standin::pin_level(kTrigger), 0);
}

TEST_F(GpiodTest, ActiveLowLinesAreInverted) {
    GpiodLinesSettings settings = cell_lines();
    settings.trigger.active_low = true;
    settings.ready.active_low = true;
    standin::set_input(kReady, 1);  // pin high: not ready on an active-low line
    GpiodLines lines;
    std::string error;
    ASSERT_TRUE(lines.open(settings, error)) << error;
    EXPECT_EQ(standin::pin_level(kTrigger), 1);  // inactive is high
    ASSERT_EQ(lines.pulse_trigger(hal::microseconds(50)), hal::Status::ok);
    const auto low = pulses(kTrigger, 0);
    ASSERT_EQ(low.size(), 1u);
    EXPECT_GE(low[0].second - low[0].first, hal::microseconds(50));
    EXPECT_EQ(standin::pin_level(kTrigger), 1);
    ASSERT_TRUE(lines.ready());
    EXPECT_FALSE(*lines.ready());
    standin::set_input(kReady, 0);
    EXPECT_TRUE(*lines.ready());
    EXPECT_EQ(lines.wait_ready(drivers::monotonic_ns() + hal::milliseconds(10)), hal::Status::ok);
}

TEST_F(GpiodTest, WaitReadyWakesAtTheEdgeOrTimesOutAtItsDeadline) {
    GpiodLines lines;
    std::string error;
    ASSERT_TRUE(lines.open(cell_lines(), error)) << error;
    // Never ready: returns at the deadline, not before, not much after.
    hal::Nanoseconds deadline = drivers::monotonic_ns() + hal::milliseconds(30);
    EXPECT_EQ(lines.wait_ready(deadline), hal::Status::timeout);
    const double late_ms = static_cast<double>(drivers::monotonic_ns() - deadline) * 1e-6;
    EXPECT_GE(late_ms, 0.0);
    EXPECT_LT(late_ms, 10.0);
    // Ready 20 ms from now: woken at the edge.
    const hal::Nanoseconds start = drivers::monotonic_ns();
    standin::set_input(kReady, 1, hal::milliseconds(20));
    EXPECT_EQ(lines.wait_ready(start + hal::milliseconds(500)), hal::Status::ok);
    const double woke_ms = static_cast<double>(drivers::monotonic_ns() - start) * 1e-6;
    EXPECT_GE(woke_ms, 19.0);
    EXPECT_LT(woke_ms, 120.0);
    std::printf("wait_ready: timeout %.3f ms after its deadline; woken %.2f ms after a 20 ms edge was due\n", late_ms,
                woke_ms - 20.0);
    // An edge that came and went leaves the line not ready.
    standin::set_input(kReady, 0);
    deadline = drivers::monotonic_ns() + hal::milliseconds(10);
    EXPECT_EQ(lines.wait_ready(deadline), hal::Status::timeout);
}

TEST_F(GpiodTest, NoReadyLineIsAlwaysReady) {
    GpiodLinesSettings settings = cell_lines();
    settings.ready.offset = -1;
    GpiodLines lines;
    std::string error;
    ASSERT_TRUE(lines.open(settings, error)) << error;
    EXPECT_FALSE(standin::requested(kReady));
    EXPECT_TRUE(*lines.ready());
    EXPECT_EQ(lines.wait_ready(0), hal::Status::ok);
}

std::vector<hal::PatternImage> images(std::vector<std::uint8_t>& pixels, int width, int height, std::size_t count) {
    const std::size_t bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    pixels.assign(bytes * count, 0);
    std::vector<hal::PatternImage> sequence;
    for (std::size_t k = 0; k < count; ++k) {
        sequence.push_back({std::span<const std::uint8_t>(pixels.data() + k * bytes, bytes)});
    }
    return sequence;
}

TEST_F(GpiodTest, ProjectorStepsTheStoredSequenceOnePulsePerPattern) {
    GpiodLines lines;
    std::string error;
    ASSERT_TRUE(lines.open(cell_lines(), error)) << error;
    drivers::DlpProjectorSettings settings{
        .width = 32, .height = 8, .stored_patterns = 6, .advance_pulse = hal::microseconds(20), .settle = 0};
    drivers::DlpProjector projector(lines, settings);
    std::vector<std::uint8_t> pixels;
    ASSERT_EQ(projector.load(images(pixels, 32, 8, 6)), hal::Status::ok) << projector.last_error();
    EXPECT_EQ(projector.current(), 6u);  // dark
    // Two bursts as the sequencer runs them: show(k) for k = 0..5, blank.
    for (int burst = 0; burst < 2; ++burst) {
        for (std::uint32_t k = 0; k < 6; ++k) {
            ASSERT_EQ(projector.show(k), hal::Status::ok);
            EXPECT_EQ(projector.current(), k);
            EXPECT_EQ(lines.advance_pulses(), burst * 6u + k + 1) << "one pulse per pattern";
        }
        ASSERT_EQ(projector.blank(), hal::Status::ok);
        EXPECT_EQ(projector.current(), 6u);
    }
    // Out of order: from 5 to 2 is three pulses on (wrapping), 2 again none.
    ASSERT_EQ(projector.show(2), hal::Status::ok);
    EXPECT_EQ(lines.advance_pulses(), 15u);
    ASSERT_EQ(projector.show(2), hal::Status::ok);
    EXPECT_EQ(lines.advance_pulses(), 15u);
    ASSERT_EQ(projector.advance(), hal::Status::ok);
    EXPECT_EQ(projector.current(), 3u);
    EXPECT_EQ(pulses(kAdvance, 1).size(), 16u);
    for (const auto& [start, end] : pulses(kAdvance, 1)) {
        EXPECT_GE(end - start, hal::microseconds(20));
    }
    EXPECT_EQ(projector.show(6), hal::Status::invalid_argument);
    EXPECT_EQ(lines.trigger_pulses(), 0u);  // stepping never triggers the camera
}

TEST_F(GpiodTest, ProjectorWaitsItsSettleTime) {
    GpiodLines lines;
    std::string error;
    ASSERT_TRUE(lines.open(cell_lines(), error)) << error;
    drivers::DlpProjector projector(lines, {.width = 4,
                                            .height = 4,
                                            .stored_patterns = 2,
                                            .advance_pulse = hal::microseconds(10),
                                            .settle = hal::milliseconds(3)});
    std::vector<std::uint8_t> pixels;
    ASSERT_EQ(projector.load(images(pixels, 4, 4, 2)), hal::Status::ok);
    const hal::Nanoseconds start = drivers::monotonic_ns();
    ASSERT_EQ(projector.show(0), hal::Status::ok);
    EXPECT_GE(drivers::monotonic_ns() - start, hal::milliseconds(3));
}

TEST_F(GpiodTest, ProjectorLoadRefusesAnotherNumberOfPatterns) {
    GpiodLines lines;
    std::string error;
    ASSERT_TRUE(lines.open(cell_lines(), error)) << error;
    drivers::DlpProjector projector(lines, {.width = 16, .height = 4, .stored_patterns = 44});
    std::vector<std::uint8_t> pixels;
    EXPECT_EQ(projector.load(images(pixels, 16, 4, 42)), hal::Status::invalid_argument);
    EXPECT_NE(projector.last_error().find("42 images"), std::string::npos) << projector.last_error();
    EXPECT_NE(projector.last_error().find("stores 44"), std::string::npos);
    EXPECT_EQ(projector.show(0), hal::Status::not_configured);
    EXPECT_EQ(projector.load(images(pixels, 8, 4, 44)), hal::Status::invalid_argument);  // wrong size
    EXPECT_EQ(projector.load(images(pixels, 16, 4, 44)), hal::Status::ok);
    EXPECT_EQ(lines.advance_pulses(), 0u);  // loading sends nothing
}

TEST_F(GpiodTest, ProjectorNeedsAnAdvanceLine) {
    GpiodLinesSettings settings = cell_lines();
    settings.advance.offset = -1;
    GpiodLines lines;
    std::string error;
    ASSERT_TRUE(lines.open(settings, error)) << error;
    drivers::DlpProjector projector(lines, {.width = 4, .height = 4, .stored_patterns = 1});
    std::vector<std::uint8_t> pixels;
    EXPECT_EQ(projector.load(images(pixels, 4, 4, 1)), hal::Status::not_configured);
}

}  // namespace
}  // namespace binlight
