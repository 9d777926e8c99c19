#pragma once
// The replay camera: recorded or simulated captures played back through the
// cell as if a camera saw them. Each armed burst plays the next capture
// (in name order, wrapping); at each trigger it delivers the frame of the
// pattern the projector shows, so a sequencer that steps the projector out
// of order gets the wrong frames, as it would on a real cell.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "capture/capture.hpp"
#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/projector.hpp"

namespace binlight::replay {

struct ReplayCapture {
    std::filesystem::path manifest_file;
    capture::Manifest manifest;
    std::vector<std::byte> frames;  // every frame back to back, in manifest order
};

// `path` is a capture folder, its manifest file, or a folder of capture
// folders. Every frame is read now, so playback never touches the disk.
// Throws capture::CaptureError when nothing is there, a frame is missing,
// or the captures differ in size, bit depth or pattern sequence.
std::vector<ReplayCapture> load_replay_captures(const std::filesystem::path& path);

class ReplayCamera final : public hal::Camera {
public:
    // The captures, projector and clock must outlive the camera.
    ReplayCamera(const std::vector<ReplayCapture>& captures, const hal::PatternProjector& projector, hal::Clock& clock);

    hal::CameraInfo info() const override;
    hal::Status configure(const hal::CameraSettings& settings) override;
    hal::CameraSettings settings() const override { return settings_; }
    std::size_t frame_bytes() const override;
    // Moves on to the next capture; its frame count must be `frames`.
    hal::Status arm(std::uint32_t frames) override;
    hal::Status trigger() override;
    hal::Result<hal::FrameInfo> receive(hal::FrameBuffer buffer, hal::Nanoseconds deadline) override;
    void disarm() override;

    // Called by the trigger line (TriggerSource::line).
    void line_trigger();
    // The capture the latest burst played (0 before the first).
    std::size_t playing() const { return playing_; }

private:
    void expose();

    const std::vector<ReplayCapture>& captures_;
    const hal::PatternProjector& projector_;
    hal::Clock& clock_;
    hal::CameraSettings settings_;
    bool configured_ = false;
    bool armed_ = false;
    std::size_t playing_ = 0;
    std::size_t next_ = 0;
    std::uint32_t burst_size_ = 0;
    std::uint32_t exposed_ = 0;
    std::uint32_t delivered_ = 0;
    std::uint64_t next_frame_id_ = 1;
    // Per exposure of the burst: which frame of the capture, and its info.
    std::vector<std::uint32_t> exposed_pattern_;
    std::vector<hal::FrameInfo> exposed_info_;
};

// The trigger line of a replay cell: each pulse exposes the replay camera;
// the projector is ready whenever it shows a pattern.
class ReplayTriggerLines final : public hal::TriggerLines {
public:
    ReplayTriggerLines(ReplayCamera& camera, const hal::PatternProjector& projector, hal::Clock& clock)
        : camera_(camera), projector_(projector), clock_(clock) {}

    hal::Status pulse_trigger(hal::Nanoseconds width) override;
    hal::Result<bool> ready() const override;
    hal::Status wait_ready(hal::Nanoseconds deadline) override;

private:
    ReplayCamera& camera_;
    const hal::PatternProjector& projector_;
    hal::Clock& clock_;
};

}  // namespace binlight::replay
