// The replay camera on small captures written here: it delivers, for each
// trigger, the recorded frame of the pattern the projector shows, one
// capture per burst in name order, and refuses what it cannot play; and
// the cell's sequencer on it takes burst after burst without touching the
// heap.

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/capture.hpp"
#include "cell/sequencer.hpp"
#include "drivers/replay/replay_camera.hpp"
#include "drivers/sim/sim_devices.hpp"
#include "support/allocation_counter.hpp"
#include "support/malloc_counter.hpp"

namespace binlight::replay {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 16;
constexpr int kHeight = 8;
constexpr int kFrames = 3;

fs::path temporary_folder() {
    char pattern[] = "/tmp/binlight-replay-XXXXXX";
    return ::mkdtemp(pattern) != nullptr ? fs::path(pattern) : fs::path("/tmp");
}

// Frame k of capture `tag` is filled with the value 10 * tag + k.
void write_capture(const fs::path& folder, int tag, int width = kWidth) {
    capture::Manifest m;
    m.camera_width = width;
    m.camera_height = kHeight;
    m.projector_width = 32;
    m.projector_height = 16;
    fs::create_directories(folder / "frames");
    for (int k = 0; k < kFrames; ++k) {
        const std::string name = "frames/f" + std::to_string(k) + ".png";
        capture::write_frame(folder / name, cv::Mat(kHeight, width, CV_8U, cv::Scalar(10 * tag + k)));
        light::PatternSpec spec;
        spec.kind = light::PatternKind::gray;
        spec.bit = k;
        m.frames.push_back({.file = name, .pattern = spec, .frame_id = static_cast<std::uint64_t>(k + 1)});
    }
    capture::write_manifest(folder / "manifest.toml", m);
}

class ReplayCameraTest : public ::testing::Test {
protected:
    void SetUp() override {
        std::vector<std::uint8_t> image(32 * 16, 0);
        std::vector<hal::PatternImage> sequence(kFrames, hal::PatternImage{image});
        ASSERT_EQ(projector_.load(sequence), hal::Status::ok);
        frame_.resize(kWidth * kHeight);
    }
    void TearDown() override { fs::remove_all(root_); }

    std::unique_ptr<ReplayCamera> camera_of(const std::vector<ReplayCapture>& captures) {
        auto camera = std::make_unique<ReplayCamera>(captures, projector_, clock_);
        hal::CameraSettings settings = camera->settings();
        settings.trigger = hal::TriggerSource::line;
        EXPECT_EQ(camera->configure(settings), hal::Status::ok);
        return camera;
    }
    // Shows `pattern`, pulses the trigger line, receives: the frame's value.
    int expose(ReplayCamera& camera, std::uint32_t pattern) {
        ReplayTriggerLines lines(camera, projector_, clock_);
        EXPECT_EQ(projector_.show(pattern), hal::Status::ok);
        EXPECT_EQ(lines.pulse_trigger(1000), hal::Status::ok);
        const hal::Result<hal::FrameInfo> info =
            camera.receive({reinterpret_cast<std::byte*>(frame_.data()), frame_.size()}, clock_.now() + 1000000);
        return info ? frame_[0] : -1;
    }

    fs::path root_ = temporary_folder();
    sim::SimProjector projector_{32, 16};
    sim::SimClock clock_;
    std::vector<std::uint8_t> frame_;
};

TEST_F(ReplayCameraTest, DeliversTheFrameOfThePatternOnDisplay) {
    write_capture(root_, 1);
    const std::vector<ReplayCapture> captures = load_replay_captures(root_);
    ASSERT_EQ(captures.size(), 1U);
    const auto camera = camera_of(captures);
    EXPECT_EQ(camera->frame_bytes(), static_cast<std::size_t>(kWidth * kHeight));
    ASSERT_EQ(camera->arm(kFrames), hal::Status::ok);
    // Out of order on purpose: the camera sees what the projector shows.
    EXPECT_EQ(expose(*camera, 2), 12);
    EXPECT_EQ(expose(*camera, 0), 10);
    EXPECT_EQ(expose(*camera, 1), 11);
    // Past the burst a trigger exposes nothing: the receive times out.
    EXPECT_EQ(expose(*camera, 1), -1);
}

TEST_F(ReplayCameraTest, PlaysOneCapturePerBurstInNameOrderAndWraps) {
    write_capture(root_ / "scan-2", 2);
    write_capture(root_ / "scan-1", 1);
    const std::vector<ReplayCapture> captures = load_replay_captures(root_);
    ASSERT_EQ(captures.size(), 2U);
    const auto camera = camera_of(captures);
    for (const int tag : {1, 2, 1}) {
        ASSERT_EQ(camera->arm(kFrames), hal::Status::ok);
        EXPECT_EQ(expose(*camera, 0), 10 * tag);
        camera->disarm();
    }
}

TEST_F(ReplayCameraTest, FrameIdsKeepIncreasingAcrossBursts) {
    write_capture(root_, 1);
    const std::vector<ReplayCapture> captures = load_replay_captures(root_);
    const auto camera = camera_of(captures);
    ReplayTriggerLines lines(*camera, projector_, clock_);
    std::uint64_t last = 0;
    for (int burst = 0; burst < 2; ++burst) {
        ASSERT_EQ(camera->arm(kFrames), hal::Status::ok);
        for (std::uint32_t k = 0; k < kFrames; ++k) {
            ASSERT_EQ(projector_.show(k), hal::Status::ok);
            ASSERT_EQ(lines.pulse_trigger(1000), hal::Status::ok);
            const hal::Result<hal::FrameInfo> info =
                camera->receive({reinterpret_cast<std::byte*>(frame_.data()), frame_.size()}, clock_.now());
            ASSERT_TRUE(info);
            EXPECT_EQ(info->burst_index, k);
            EXPECT_GT(info->frame_id, last);
            last = info->frame_id;
        }
        camera->disarm();
    }
}

// A pool of two frame buffers, handed back as soon as a frame is in.
class RecyclingPool final : public cell::FrameSink {
public:
    explicit RecyclingPool(std::size_t frame_bytes) : bytes_(frame_bytes), memory_(2 * frame_bytes) {}
    int acquire(hal::FrameBuffer& buffer, hal::Nanoseconds) override {
        const int slot = next_;
        next_ = 1 - next_;
        buffer = {memory_.data() + static_cast<std::size_t>(slot) * bytes_, bytes_};
        return slot;
    }
    void deliver(int, std::uint32_t, const hal::FrameInfo&) override { ++delivered; }
    void release(int) override {}

    int delivered = 0;

private:
    std::size_t bytes_;
    std::vector<std::byte> memory_;
    int next_ = 0;
};

TEST_F(ReplayCameraTest, SequencedBurstsAfterTheFirstMakeNoHeapAllocation) {
    write_capture(root_ / "a", 1);
    write_capture(root_ / "b", 2);
    const std::vector<ReplayCapture> captures = load_replay_captures(root_);
    const auto camera = camera_of(captures);
    ReplayTriggerLines lines(*camera, projector_, clock_);
    cell::Sequencer sequencer(*camera, projector_, lines, clock_, {});
    RecyclingPool pool(camera->frame_bytes());
    std::atomic<std::uint32_t> abort_through{0};
    ASSERT_EQ(sequencer.run(kFrames, pool, abort_through, 1), cell::BurstResult::complete);
    const long news = binlight::testing::heap_allocations();
    const long mallocs = binlight::testing::malloc_calls();
    int complete = 0;
    for (std::uint32_t ticket = 2; ticket <= 101; ++ticket) {
        complete += sequencer.run(kFrames, pool, abort_through, ticket) == cell::BurstResult::complete ? 1 : 0;
    }
    EXPECT_EQ(binlight::testing::heap_allocations() - news, 0);
    EXPECT_EQ(binlight::testing::malloc_calls() - mallocs, 0);
    EXPECT_EQ(complete, 100);
    EXPECT_EQ(pool.delivered, 101 * kFrames);
}

TEST_F(ReplayCameraTest, RefusesWhatItCannotPlay) {
    write_capture(root_ / "a", 1);
    const std::vector<ReplayCapture> captures = load_replay_captures(root_);
    const auto camera = camera_of(captures);
    EXPECT_EQ(camera->arm(kFrames + 1), hal::Status::invalid_argument) << "a burst is one whole capture";
    ASSERT_EQ(camera->arm(kFrames), hal::Status::ok);
    std::vector<std::byte> small(4);
    EXPECT_FALSE(camera->receive({small.data(), small.size()}, clock_.now()));
    hal::CameraSettings other = camera->settings();
    other.width = kWidth * 2;
    camera->disarm();
    EXPECT_EQ(camera->configure(other), hal::Status::invalid_argument) << "the recording has its own size";

    // Captures that do not agree, and places with no capture at all.
    write_capture(root_ / "b", 2, kWidth * 2);
    EXPECT_THROW(load_replay_captures(root_), capture::CaptureError);
    EXPECT_THROW(load_replay_captures(root_ / "missing"), capture::CaptureError);
    fs::create_directories(root_ / "empty");
    EXPECT_THROW(load_replay_captures(root_ / "empty"), capture::CaptureError);
    fs::remove(root_ / "a" / "frames" / "f1.png");
    EXPECT_THROW(load_replay_captures(root_ / "a"), capture::CaptureError);
}

}  // namespace
}  // namespace binlight::replay
