#include "drivers/replay/replay_overlay.hpp"

#include <cstring>
#include <utility>

namespace binlight::replay {

void ReplayOverlay::queue(std::vector<ReplayCapture> captures) {
    captures_ = std::move(captures);
    next_ = 0;
}

hal::Status ReplayOverlay::arm(std::uint32_t frames) {
    if (next_ >= captures_.size()) {
        replaying_ = replaying_last_ = false;
        return device_.arm(frames);
    }
    if (frames != captures_[next_].manifest.frames.size()) {
        return hal::Status::invalid_argument;
    }
    replaying_ = replaying_last_ = true;
    playing_ = next_++;
    burst_size_ = frames;
    delivered_ = 0;
    return hal::Status::ok;
}

hal::Result<hal::FrameInfo> ReplayOverlay::receive(hal::FrameBuffer buffer, hal::Nanoseconds deadline) {
    if (!replaying_) {
        return device_.receive(buffer, deadline);
    }
    const std::size_t bytes = frame_bytes();
    const std::uint32_t pattern = projector_.current();
    if (buffer.data == nullptr || buffer.capacity < bytes) {
        return hal::failure(hal::Status::invalid_argument);
    }
    if (delivered_ >= burst_size_ || pattern >= burst_size_) {
        clock_.sleep_until(deadline);
        return hal::failure(hal::Status::timeout);
    }
    std::memcpy(buffer.data, captures_[playing_].frames.data() + pattern * bytes, bytes);
    return hal::describe_frame(settings(), next_frame_id_++, clock_.now(), delivered_++);
}

void ReplayOverlay::disarm() {
    if (replaying_) {
        replaying_ = false;
        if (next_ >= captures_.size()) {
            captures_.clear();  // played: the memory goes back
            next_ = 0;
        }
        return;
    }
    device_.disarm();
}

}  // namespace binlight::replay
