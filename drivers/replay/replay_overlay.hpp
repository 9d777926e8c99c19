#pragma once
// A camera that replays captures in place of the cell's own: wraps the
// device camera, and while captures are queued, each armed burst delivers
// the next capture's frames (the frame of the pattern the projector shows
// at each receive) instead of arming the device. When the queue is empty
// the device camera works as before. This is how `binlight replay` plays
// a recording through a running cell; the captures must fit the cell
// (checked by whoever queues them).

#include <cstdint>
#include <vector>

#include "drivers/replay/replay_camera.hpp"
#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/projector.hpp"

namespace binlight::replay {

class ReplayOverlay final : public hal::Camera {
public:
    ReplayOverlay(hal::Camera& device, const hal::PatternProjector& projector, hal::Clock& clock)
        : device_(device), projector_(projector), clock_(clock) {}

    // Not while armed: the acquisition thread queues between bursts.
    void queue(std::vector<ReplayCapture> captures);
    // Captures not yet played.
    std::size_t queued() const { return captures_.size() - next_; }
    // Whether the latest armed burst is (was) a replay.
    bool replayed_last_burst() const { return replaying_last_; }

    hal::CameraInfo info() const override { return device_.info(); }
    hal::Status configure(const hal::CameraSettings& settings) override { return device_.configure(settings); }
    hal::CameraSettings settings() const override { return device_.settings(); }
    std::size_t frame_bytes() const override { return device_.frame_bytes(); }
    hal::Status arm(std::uint32_t frames) override;
    hal::Status trigger() override { return replaying_ ? hal::Status::ok : device_.trigger(); }
    hal::Result<hal::FrameInfo> receive(hal::FrameBuffer buffer, hal::Nanoseconds deadline) override;
    void disarm() override;

private:
    hal::Camera& device_;
    const hal::PatternProjector& projector_;
    hal::Clock& clock_;
    std::vector<ReplayCapture> captures_;
    std::size_t next_ = 0;
    bool replaying_ = false;
    bool replaying_last_ = false;
    std::size_t playing_ = 0;
    std::uint32_t burst_size_ = 0;
    std::uint32_t delivered_ = 0;
    std::uint64_t next_frame_id_ = 1u << 30;  // apart from the device's ids, for the log
};

}  // namespace binlight::replay
