#include "drivers/sim/sim_devices.hpp"

#include <cmath>
#include <cstring>

namespace binlight::sim {

hal::Status SimProjector::load(std::span<const hal::PatternImage> sequence) {
    const std::size_t image_bytes = static_cast<std::size_t>(width_) * height_;
    for (const hal::PatternImage& image : sequence) {
        if (image.pixels.size() != image_bytes) {
            return hal::Status::invalid_argument;
        }
    }
    images_.resize(image_bytes * sequence.size());
    for (std::size_t k = 0; k < sequence.size(); ++k) {
        std::memcpy(images_.data() + k * image_bytes, sequence[k].pixels.data(), image_bytes);
    }
    dark_.assign(image_bytes, 0);
    count_ = static_cast<std::uint32_t>(sequence.size());
    current_ = count_;
    return hal::Status::ok;
}

hal::Status SimProjector::show(std::uint32_t index) {
    if (count_ == 0) {
        return hal::Status::not_configured;
    }
    if (index >= count_) {
        return hal::Status::invalid_argument;
    }
    current_ = index;
    return hal::Status::ok;
}

hal::Status SimProjector::advance() {
    if (count_ == 0) {
        return hal::Status::not_configured;
    }
    current_ = current_ + 1 >= count_ ? 0 : current_ + 1;
    return hal::Status::ok;
}

hal::Status SimProjector::blank() {
    current_ = count_;
    return hal::Status::ok;
}

std::span<const std::uint8_t> SimProjector::displayed() const {
    const std::size_t image_bytes = static_cast<std::size_t>(width_) * height_;
    if (current_ >= count_) {
        return {dark_.data(), dark_.size()};
    }
    return {images_.data() + current_ * image_bytes, image_bytes};
}

SimCamera::SimCamera(const SimWorld& world, const SimProjector& projector, hal::Clock& clock)
    : world_(world), projector_(projector), clock_(clock), renderer_(world) {
    settings_.width = world.rig().camera.width;
    settings_.height = world.rig().camera.height;
    settings_.format = world.scene().sensor.bit_depth == 8 ? hal::PixelFormat::mono8 : hal::PixelFormat::mono12;
    settings_.exposure_us = world.scene().timing.exposure_us;
}

hal::CameraInfo SimCamera::info() const {
    return {.vendor = "binlight",
            .model = "simulated camera",
            .serial = "sim-0",
            .sensor_width = world_.rig().camera.width,
            .sensor_height = world_.rig().camera.height};
}

hal::Status SimCamera::configure(const hal::CameraSettings& settings) {
    if (armed_) {
        return hal::Status::busy;
    }
    if (projector_.width() != world_.rig().projector.width || projector_.height() != world_.rig().projector.height) {
        return hal::Status::invalid_argument;  // the projector is not the world's
    }
    const int width = world_.rig().camera.width;
    const int height = world_.rig().camera.height;
    const hal::PixelFormat native =
        world_.scene().sensor.bit_depth == 8 ? hal::PixelFormat::mono8 : hal::PixelFormat::mono12;
    const bool size_ok =
        (settings.width == 0 || settings.width == width) && (settings.height == 0 || settings.height == height);
    if (!size_ok || settings.format != native || !(settings.exposure_us > 0.0) || !std::isfinite(settings.gain_db) ||
        settings.gain_db < 0.0 || settings.gain_db > 48.0) {
        return hal::Status::invalid_argument;
    }
    settings_ = settings;
    settings_.width = width;
    settings_.height = height;
    configured_ = true;
    return hal::Status::ok;
}

std::size_t SimCamera::frame_bytes() const {
    return static_cast<std::size_t>(settings_.width) * settings_.height * hal::bytes_per_pixel(settings_.format);
}

hal::Status SimCamera::arm(std::uint32_t frames) {
    if (!configured_) {
        return hal::Status::not_configured;
    }
    if (frames == 0) {
        return hal::Status::invalid_argument;
    }
    // Grows once to the largest burst; later bursts reuse the memory.
    if (slots_.size() < frame_bytes() * frames) {
        slots_.resize(frame_bytes() * frames);
    }
    slot_info_.resize(std::max<std::size_t>(slot_info_.size(), frames));
    burst_size_ = frames;
    exposed_ = 0;
    delivered_ = 0;
    armed_ = true;
    return hal::Status::ok;
}

hal::Status SimCamera::trigger() {
    if (!armed_) {
        return hal::Status::not_configured;
    }
    if (settings_.trigger != hal::TriggerSource::software) {
        return hal::Status::invalid_argument;
    }
    expose();
    return hal::Status::ok;
}

void SimCamera::line_trigger() {
    if (armed_ && settings_.trigger == hal::TriggerSource::line) {
        expose();
    }
}

void SimCamera::expose() {
    if (stalled_ || exposed_ >= burst_size_) {
        return;  // a real camera ignores triggers past the burst
    }
    const std::uint32_t slot = exposed_++;
    hal::FrameInfo& info = slot_info_[slot];
    info = hal::describe_frame(settings_, next_frame_id_++, clock_.now(), slot);

    const double scale =
        settings_.exposure_us / world_.scene().timing.exposure_us * std::pow(10.0, settings_.gain_db / 20.0);
    std::byte* memory = slots_.data() + slot * frame_bytes();
    const std::size_t pixels = static_cast<std::size_t>(settings_.width) * settings_.height;
    if (settings_.format == hal::PixelFormat::mono8) {
        renderer_.render(projector_.displayed(), info.frame_id, {reinterpret_cast<std::uint8_t*>(memory), pixels},
                         scale);
    } else {
        renderer_.render(projector_.displayed(), info.frame_id, {reinterpret_cast<std::uint16_t*>(memory), pixels},
                         scale);
    }
}

hal::Result<hal::FrameInfo> SimCamera::receive(hal::FrameBuffer buffer, hal::Nanoseconds deadline) {
    if (!armed_) {
        return hal::failure(hal::Status::not_configured);
    }
    if (buffer.data == nullptr || buffer.capacity < frame_bytes()) {
        return hal::failure(hal::Status::invalid_argument);
    }
    if (delivered_ >= exposed_) {
        clock_.sleep_until(deadline);
        return hal::failure(hal::Status::timeout);
    }
    const std::uint32_t slot = delivered_++;
    std::memcpy(buffer.data, slots_.data() + slot * frame_bytes(), frame_bytes());
    return slot_info_[slot];
}

void SimCamera::disarm() {
    armed_ = false;
    burst_size_ = 0;
    exposed_ = 0;
    delivered_ = 0;
}

hal::Status SimTriggerLines::pulse_trigger(hal::Nanoseconds width) {
    if (width <= 0) {
        return hal::Status::invalid_argument;
    }
    camera_.line_trigger();
    return hal::Status::ok;
}

hal::Result<bool> SimTriggerLines::ready() const {
    return projector_.current() < projector_.pattern_count();
}

hal::Status SimTriggerLines::wait_ready(hal::Nanoseconds deadline) {
    // The simulated projector settles at once; a dark one never gets ready.
    if (projector_.current() < projector_.pattern_count()) {
        return hal::Status::ok;
    }
    clock_.sleep_until(deadline);
    return hal::Status::timeout;
}

}  // namespace binlight::sim
