#pragma once
// The camera as the core sees it: configured once, armed for a burst of N
// triggered exposures, then delivering each frame into a buffer it is handed.
// Lifecycle: configure() -> arm(N) -> N x receive() -> (arm again | disarm()).
// A GigE Vision / USB3 Vision camera, the simulated camera and the replay
// camera all implement it.

#include <cstdint>

#include "hal/clock.hpp"
#include "hal/frame.hpp"
#include "hal/status.hpp"

namespace binlight::hal {

enum class TriggerSource : std::uint8_t {
    software,  // trigger() starts an exposure
    line,      // the projector's trigger-out line starts an exposure
};

struct CameraSettings {
    int width = 0;   // 0: the sensor's full width
    int height = 0;  // 0: the sensor's full height
    PixelFormat format = PixelFormat::mono8;
    double exposure_us = 8000.0;
    double gain_db = 0.0;
    TriggerSource trigger = TriggerSource::line;
};

struct CameraInfo {
    const char* vendor = "";
    const char* model = "";
    const char* serial = "";
    int sensor_width = 0;
    int sensor_height = 0;
};

// The FrameInfo of a frame taken at `settings`, for a driver to fill in.
inline FrameInfo describe_frame(const CameraSettings& settings, std::uint64_t frame_id, Nanoseconds timestamp,
                                std::uint32_t burst_index) {
    return {.frame_id = frame_id,
            .timestamp = timestamp,
            .burst_index = burst_index,
            .width = settings.width,
            .height = settings.height,
            .stride = static_cast<std::size_t>(settings.width) * bytes_per_pixel(settings.format),
            .format = settings.format};
}

class Camera {
public:
    virtual ~Camera() = default;

    virtual CameraInfo info() const = 0;

    // Applies settings; not allowed while armed. The settings in force (the
    // device may round exposure or gain) are read back with settings().
    virtual Status configure(const CameraSettings& settings) = 0;
    virtual CameraSettings settings() const = 0;

    // Bytes a FrameBuffer needs for one frame at the current settings.
    virtual std::size_t frame_bytes() const = 0;

    // Prepares for exactly `frames` exposures, each started by the configured
    // trigger. Frames of an earlier burst not yet received are discarded.
    virtual Status arm(std::uint32_t frames) = 0;

    // Starts one exposure (TriggerSource::software only).
    virtual Status trigger() = 0;

    // Waits until `deadline` for the next frame of the burst and writes it
    // into `buffer`. Status::timeout if none arrived, invalid_argument if the
    // buffer is too small, not_configured if not armed.
    virtual Result<FrameInfo> receive(FrameBuffer buffer, Nanoseconds deadline) = 0;

    // Stops the burst; frames still in flight are dropped.
    virtual void disarm() = 0;
};

}  // namespace binlight::hal
