#pragma once
// A GigE Vision or USB3 Vision camera through Aravis 0.8, as a hal::Camera.
//
// open() finds the camera; configure() sets pixel format, region, exposure,
// gain, the FrameStart trigger and (GigE) the packet size, allocates the
// fixed pool of stream buffers and starts the acquisition, which then runs,
// triggered, until the next configure() or the destructor. arm() discards
// what arrived between bursts; receive() pops the next buffer before its
// deadline, drops (and counts) every buffer Aravis did not complete, copies
// a complete one into the caller's FrameBuffer and hands the buffer back to
// the stream: no allocation per frame.
//
// Frame ids are the camera's block ids made 64-bit (GigE Vision 1.x ids are
// 16-bit and wrap, skipping 0), so a frame lost or dropped between two
// delivered ones leaves a gap the sequencer sees. The timestamp is the
// cell's monotonic clock when the frame's first packet reached the host
// (Aravis's system timestamp): exposure began at most the exposure time
// plus the readout earlier. The camera's own clock is not mapped onto the
// host's.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "hal/camera.hpp"

namespace binlight::drivers {

struct AravisSettings {
    std::string device_id;  // Aravis device id ("Vendor-Model-Serial"), address or empty: the first found
    int offset_x = 0;       // region of interest origin on the sensor
    int offset_y = 0;
    // TriggerSource for hal::TriggerSource::line ("Line0", "Line1", ...);
    // hal::TriggerSource::software uses "Software".
    std::string trigger_line = "Line0";
    int packet_size = 0;        // GigE: bytes per stream packet; 0: negotiated with the camera
    bool packet_resend = true;  // GigE: ask the camera to resend lost packets
    int stream_buffers = 8;     // buffers the stream fills, allocated at configure()
};

class AravisCamera final : public hal::Camera {
public:
    AravisCamera();
    ~AravisCamera() override;
    AravisCamera(const AravisCamera&) = delete;
    AravisCamera& operator=(const AravisCamera&) = delete;

    // Finds and opens the camera; `error` says why not (no camera found,
    // which ones were, or what Aravis answered).
    bool open(const AravisSettings& settings, std::string& error);

    hal::CameraInfo info() const override;
    hal::Status configure(const hal::CameraSettings& settings) override;
    hal::CameraSettings settings() const override { return settings_; }
    std::size_t frame_bytes() const override;
    hal::Status arm(std::uint32_t frames) override;
    hal::Status trigger() override;
    hal::Result<hal::FrameInfo> receive(hal::FrameBuffer buffer, hal::Nanoseconds deadline) override;
    void disarm() override;

    // Why the latest failing call failed, for the log.
    const std::string& last_error() const { return error_; }
    bool is_gige() const;
    // GigE: the stream packet size in force (after negotiation); 0 on USB.
    int packet_size() const { return packet_size_; }
    std::uint64_t delivered_frames() const { return delivered_.load(std::memory_order_relaxed); }
    // Buffers Aravis returned incomplete (missing packets, timeouts, ...):
    // never delivered.
    std::uint64_t dropped_frames() const { return dropped_.load(std::memory_order_relaxed); }

private:
    struct Device;

    hal::Status fail(hal::Status status, const std::string& what);
    // Into the reserved message: no allocation on the acquisition thread.
    hal::Status fail(hal::Status status, const char* what);
    hal::Status apply(const hal::CameraSettings& wanted);
    hal::Status start_stream();
    void stop_stream();
    // The 64-bit id of a buffer with block id `raw`.
    std::uint64_t extend_id(std::uint64_t raw);

    std::unique_ptr<Device> device_;
    AravisSettings options_;
    hal::CameraSettings settings_;
    std::string vendor_;
    std::string model_;
    std::string serial_;
    int sensor_width_ = 0;
    int sensor_height_ = 0;
    int packet_size_ = 0;
    bool configured_ = false;
    bool armed_ = false;
    std::string error_;
    // Frame ids: the last raw block id seen and its 64-bit extension.
    bool id_known_ = false;
    std::uint64_t last_raw_id_ = 0;
    std::uint64_t last_id_ = 0;
    std::uint64_t burst_base_id_ = 0;  // the id before the burst's first frame
    bool burst_base_known_ = false;
    std::atomic<std::uint64_t> delivered_{0};
    std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace binlight::drivers
