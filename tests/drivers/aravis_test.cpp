// The Aravis camera driver against Aravis's fake GigE Vision camera on the
// loopback interface: bursts with a software trigger, the frame timeout,
// and frames under packet loss (the fake camera drops a share of its GVSP
// packets on purpose). Skips when the fake camera is not installed or is
// not discovered on the loopback interface.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <utility>
#include <vector>

#include "drivers/aravis/aravis_camera.hpp"
#include "drivers/system/system_clock.hpp"
#include "support/fake_gv_camera.hpp"

namespace binlight {
namespace {

using drivers::AravisCamera;
using drivers::AravisSettings;

constexpr hal::Nanoseconds kFrameTimeout = hal::milliseconds(1000);

// Opens the fake camera, waiting for it to answer discovery; false (with
// `why`) if it never does.
bool open_fake(AravisCamera& camera, const test::FakeGvCamera& fake, AravisSettings settings, std::string& why) {
    settings.device_id = fake.device_id();
    for (int attempt = 0; attempt < 30; ++attempt) {
        if (camera.open(settings, why)) {
            return true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
}

#define START_FAKE_CAMERA(fake, camera, settings)                                                                 \
    if (!test::FakeGvCamera::installed()) {                                                                       \
        GTEST_SKIP() << test::kFakeGvCamera << " is not installed (Debian: aravis-tools; tools/install-deps.sh)"; \
    }                                                                                                             \
    std::string why;                                                                                              \
    if (!open_fake(camera, fake, settings, why)) {                                                                \
        GTEST_SKIP() << "the fake GigE Vision camera is not discovered on 127.0.0.1: " << why;                    \
    }

hal::CameraSettings software_triggered(int width, int height) {
    hal::CameraSettings settings;
    settings.width = width;
    settings.height = height;
    settings.format = hal::PixelFormat::mono8;
    // The fake camera's image is (x + y + frame id) mod 255 times
    // 1 + gain + log10(exposure / 10 ms): exactly the ramp at 10 ms, 0 dB.
    settings.exposure_us = 10000.0;
    settings.trigger = hal::TriggerSource::software;
    return settings;
}

TEST(AravisCamera, OpenFailsWithTheReasonWhenTheCameraIsAbsent) {
    AravisCamera camera;
    std::string error;
    AravisSettings settings;
    settings.device_id = "Binlight-NoSuchCamera-0";
    EXPECT_FALSE(camera.open(settings, error));
    EXPECT_FALSE(error.empty());
    EXPECT_EQ(camera.configure(software_triggered(64, 64)), hal::Status::not_configured);
    std::printf("absent camera: %s\n", error.c_str());
}

TEST(AravisCamera, BurstOfTwelveWithSoftwareTrigger) {
    test::FakeGvCamera fake("BLBURST");
    AravisCamera camera;
    AravisSettings options;
    options.offset_x = 16;
    options.offset_y = 8;
    options.stream_buffers = 4;
    START_FAKE_CAMERA(fake, camera, options);
    EXPECT_STREQ(camera.info().serial, "BLBURST");
    ASSERT_GT(camera.info().sensor_width, 320);
    ASSERT_TRUE(camera.is_gige());

    ASSERT_EQ(camera.configure(software_triggered(320, 240)), hal::Status::ok) << camera.last_error();
    const hal::CameraSettings in_force = camera.settings();
    EXPECT_EQ(in_force.width, 320);
    EXPECT_EQ(in_force.height, 240);
    EXPECT_EQ(camera.frame_bytes(), 320u * 240u);
    std::printf("packet size in force: %d bytes\n", camera.packet_size());

    drivers::SystemClock clock;
    std::vector<std::byte> frame(camera.frame_bytes());
    // Two bursts: ids go on increasing across them, burst indices restart.
    std::uint64_t previous_id = 0;
    std::vector<double> latency_ms;
    for (int burst = 0; burst < 2; ++burst) {
        ASSERT_EQ(camera.arm(12), hal::Status::ok);
        const hal::Nanoseconds burst_start = clock.now();
        for (std::uint32_t k = 0; k < 12; ++k) {
            const hal::Nanoseconds triggered = clock.now();
            ASSERT_EQ(camera.trigger(), hal::Status::ok) << camera.last_error();
            const hal::Result<hal::FrameInfo> info =
                camera.receive({frame.data(), frame.size()}, clock.now() + kFrameTimeout);
            ASSERT_TRUE(info) << burst << "/" << k << ": " << hal::to_string(info.error()) << " "
                              << camera.last_error();
            latency_ms.push_back(static_cast<double>(clock.now() - triggered) * 1e-6);
            EXPECT_EQ(info->burst_index, k);
            EXPECT_EQ(info->width, 320);
            EXPECT_EQ(info->height, 240);
            EXPECT_EQ(info->stride, 320u);
            EXPECT_GT(info->frame_id, previous_id);
            if (previous_id != 0) {
                EXPECT_EQ(info->frame_id, previous_id + 1);
            }
            previous_id = info->frame_id;
            EXPECT_GE(info->timestamp, burst_start);
            EXPECT_LE(info->timestamp, clock.now());
            // The fake camera's ramp of this very frame, copied whole.
            for (const auto& [x, y] : {std::pair{0, 0}, std::pair{319, 0}, std::pair{17, 123}, std::pair{319, 239}}) {
                EXPECT_EQ(static_cast<unsigned>(frame[static_cast<std::size_t>(y) * 320 + x]),
                          (x + y + info->frame_id) % 255)
                    << x << "," << y;
            }
            std::fill(frame.begin(), frame.end(), std::byte{0});
        }
        camera.disarm();
    }
    EXPECT_EQ(camera.delivered_frames(), 24u);
    EXPECT_EQ(camera.dropped_frames(), 0u);
    std::sort(latency_ms.begin(), latency_ms.end());
    std::printf("software trigger -> frame in memory, 320x240 mono8: median %.2f ms, max %.2f ms\n",
                latency_ms[latency_ms.size() / 2], latency_ms.back());
}

TEST(AravisCamera, UntriggeredReceiveTimesOutAtItsDeadline) {
    test::FakeGvCamera fake("BLTIMEOUT");
    AravisCamera camera;
    START_FAKE_CAMERA(fake, camera, AravisSettings{});
    ASSERT_EQ(camera.configure(software_triggered(128, 128)), hal::Status::ok) << camera.last_error();
    drivers::SystemClock clock;
    std::vector<std::byte> frame(camera.frame_bytes());
    EXPECT_FALSE(camera.receive({frame.data(), frame.size()}, clock.now() + kFrameTimeout));  // not armed
    ASSERT_EQ(camera.arm(3), hal::Status::ok);
    double worst_late_ms = 0.0;
    for (const int wait_ms : {20, 50, 120}) {
        const hal::Nanoseconds deadline = clock.now() + hal::milliseconds(wait_ms);
        const hal::Result<hal::FrameInfo> info = camera.receive({frame.data(), frame.size()}, deadline);
        const hal::Nanoseconds returned = clock.now();
        ASSERT_FALSE(info);
        EXPECT_EQ(info.error(), hal::Status::timeout);
        EXPECT_GE(returned, deadline);
        const double late_ms = static_cast<double>(returned - deadline) * 1e-6;
        // A few ms: the bound is loose for a loaded, sanitized CI machine.
        EXPECT_LT(late_ms, 10.0) << "waited " << wait_ms << " ms";
        worst_late_ms = std::max(worst_late_ms, late_ms);
    }
    std::printf("untriggered receive returned at most %.3f ms after its deadline\n", worst_late_ms);
    // A too small buffer is refused before any wait.
    EXPECT_EQ(camera.receive({frame.data(), frame.size() - 1}, clock.now() + kFrameTimeout).error(),
              hal::Status::invalid_argument);
    EXPECT_EQ(camera.configure(software_triggered(128, 128)), hal::Status::busy);
    camera.disarm();
}

TEST(AravisCamera, RefusesWhatTheCameraCannotDo) {
    test::FakeGvCamera fake("BLREFUSE");
    AravisCamera camera;
    AravisSettings options;
    options.trigger_line = "Line7";
    START_FAKE_CAMERA(fake, camera, options);
    hal::CameraSettings line = software_triggered(64, 64);
    line.trigger = hal::TriggerSource::line;
    EXPECT_EQ(camera.configure(line), hal::Status::invalid_argument);
    EXPECT_NE(camera.last_error().find("Line0"), std::string::npos) << camera.last_error();  // what it offers
    hal::CameraSettings twelve = software_triggered(64, 64);
    twelve.format = hal::PixelFormat::mono12;  // the fake camera has Mono8 and Mono16 only
    EXPECT_EQ(camera.configure(twelve), hal::Status::invalid_argument);
    std::printf("mono12 refused: %s\n", camera.last_error().c_str());
    hal::CameraSettings sixteen = software_triggered(64, 64);
    sixteen.format = hal::PixelFormat::mono16;
    ASSERT_EQ(camera.configure(sixteen), hal::Status::ok) << camera.last_error();
    EXPECT_EQ(camera.frame_bytes(), 64u * 64u * 2u);
    EXPECT_EQ(camera.trigger(), hal::Status::not_configured);  // not armed
}

// Lost packets without resend: every frame Aravis could not complete is
// dropped, never delivered, and the ids of the delivered ones show the gap.
// (With resend asked for, Debian 12's fake camera (Aravis 0.8.26) lost
// frames at the same rate: it answers no resend request, so resend is not
// tested here.)
TEST(AravisCamera, IncompleteFramesAreNeverDelivered) {
    test::FakeGvCamera fake("BLLOSSY", 20);
    AravisCamera camera;
    AravisSettings options;
    options.packet_resend = false;
    options.packet_size = 1400;
    START_FAKE_CAMERA(fake, camera, options);
    ASSERT_EQ(camera.configure(software_triggered(256, 256)), hal::Status::ok) << camera.last_error();
    drivers::SystemClock clock;
    std::vector<std::byte> frame(camera.frame_bytes());
    constexpr std::uint32_t kTriggers = 24;
    ASSERT_EQ(camera.arm(kTriggers), hal::Status::ok);
    std::uint32_t delivered = 0;
    std::uint32_t timeouts = 0;
    std::uint64_t last_index = 0;
    bool gap_seen = false;
    for (std::uint32_t k = 0; k < kTriggers; ++k) {
        ASSERT_EQ(camera.trigger(), hal::Status::ok);
        const hal::Result<hal::FrameInfo> info =
            camera.receive({frame.data(), frame.size()}, clock.now() + hal::milliseconds(250));
        if (!info) {
            ASSERT_EQ(info.error(), hal::Status::timeout);
            ++timeouts;
            continue;
        }
        if (delivered > 0 && info->burst_index != last_index + 1) {
            gap_seen = true;
        }
        EXPECT_GT(info->burst_index + (delivered == 0 ? 1u : 0u), last_index);
        last_index = info->burst_index;
        ++delivered;
        EXPECT_EQ(info->width, 256);
    }
    camera.disarm();
    std::printf("2%% of packets lost, no resend: %u of %u frames delivered, %u timed out, %llu dropped incomplete\n",
                delivered, kTriggers, timeouts, static_cast<unsigned long long>(camera.dropped_frames()));
    // 256x256 at 1400-byte packets is ~48 packets: about 6 frames in 10
    // lose one. None of those may come through.
    EXPECT_GT(camera.dropped_frames(), 0u);
    EXPECT_EQ(delivered + timeouts, kTriggers);
    EXPECT_LE(delivered, kTriggers - static_cast<std::uint32_t>(camera.dropped_frames()));
    if (camera.dropped_frames() > 0 && delivered > 1) {
        EXPECT_TRUE(gap_seen);
    }
}

}  // namespace
}  // namespace binlight
