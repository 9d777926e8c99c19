#include "daemon/real_cell.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

#include "capture/capture.hpp"
#include "drivers/aravis/aravis_camera.hpp"
#include "drivers/gpiod/dlp_projector.hpp"
#include "drivers/gpiod/gpiod_lines.hpp"
#include "util/config_reader.hpp"

namespace binlight::daemon {

namespace {

hal::PixelFormat pixel_format(const std::string& name) {
    if (name == "mono12") {
        return hal::PixelFormat::mono12;
    }
    return name == "mono16" ? hal::PixelFormat::mono16 : hal::PixelFormat::mono8;
}

int bits_of(hal::PixelFormat format) {
    switch (format) {
    case hal::PixelFormat::mono8:
        return 8;
    case hal::PixelFormat::mono12:
        return 12;
    case hal::PixelFormat::mono16:
        return 16;
    }
    return 8;
}

}  // namespace

RealCell::RealCell(const cell::CellConfig& config, hal::Clock&) {
    const cell::CameraConfig& c = config.camera;
    const cell::ProjectorConfig& p = config.projector;
    try {
        rig_ = capture::read_calibration(c.calibration);
    } catch (const std::exception& e) {
        throw ConfigError(config.file + ": camera.calibration: " + e.what());
    }
    const int width = c.width > 0 ? c.width : rig_.camera.width;
    const int height = c.height > 0 ? c.height : rig_.camera.height;
    if (width != rig_.camera.width || height != rig_.camera.height) {
        throw ConfigError(config.file + ": camera.width: the region " + std::to_string(width) + "x" +
                          std::to_string(height) + " is not the calibrated camera's " +
                          std::to_string(rig_.camera.width) + "x" + std::to_string(rig_.camera.height) +
                          " (calibrate with the region the cell uses)");
    }

    drivers::AravisSettings options;
    options.device_id = c.device;
    options.offset_x = c.offset_x;
    options.offset_y = c.offset_y;
    options.trigger_line = c.trigger_source;
    options.packet_size = c.packet_size;
    options.packet_resend = c.packet_resend;
    options.stream_buffers = c.stream_buffers;
    camera_ = std::make_unique<drivers::AravisCamera>();
    std::string error;
    if (!camera_->open(options, error)) {
        throw std::runtime_error("camera: " + error);
    }
    hal::CameraSettings settings;
    settings.width = width;
    settings.height = height;
    settings.format = pixel_format(c.pixel_format);
    settings.exposure_us = c.exposure_us;
    settings.gain_db = c.gain_db;
    settings.trigger = c.trigger_source == "Software" ? hal::TriggerSource::software : hal::TriggerSource::line;
    if (camera_->configure(settings) != hal::Status::ok) {
        throw std::runtime_error("camera " + std::string(camera_->info().model) + ": " + camera_->last_error());
    }
    const hal::CameraSettings in_force = camera_->settings();
    if (in_force.width != width || in_force.height != height) {
        throw std::runtime_error("camera: it set its region to " + std::to_string(in_force.width) + "x" +
                                 std::to_string(in_force.height) + ", not the calibrated " + std::to_string(width) +
                                 "x" + std::to_string(height) + " (its size increments?)");
    }
    bit_depth_ = bits_of(in_force.format);

    drivers::GpiodLinesSettings wiring;
    wiring.chip = p.gpio_chip;
    wiring.trigger = {.offset = p.trigger_line, .active_low = p.trigger_active_low};
    wiring.advance = {.offset = p.advance_line, .active_low = p.advance_active_low};
    if (p.ready_signal == "line") {
        wiring.ready = {.offset = p.ready_line, .active_low = p.ready_active_low};
    }
    lines_ = std::make_unique<drivers::GpiodLines>();
    if (!lines_->open(wiring, error)) {
        throw std::runtime_error("projector: " + error);
    }
    projector_ = std::make_unique<drivers::DlpProjector>(
        *lines_, drivers::DlpProjectorSettings{.width = rig_.projector.width,
                                               .height = rig_.projector.height,
                                               .stored_patterns = static_cast<std::uint32_t>(p.stored_patterns),
                                               .advance_pulse = static_cast<hal::Nanoseconds>(p.advance_pulse_us * 1e3),
                                               .settle = static_cast<hal::Nanoseconds>(p.settle_us * 1e3)});
    try {
        load_pattern_sequence(*projector_, config.patterns, rig_.projector);
    } catch (const std::runtime_error&) {
        throw ConfigError(config.file + ": projector.stored_patterns: " + projector_->last_error());
    }
    const hal::CameraInfo info = camera_->info();
    std::fprintf(
        stderr,
        "real cell: camera %s %s (serial %s) %dx%d %d-bit, %s; projector %dx%d, %u stored patterns on %s "
        "(trigger line %d, advance line %d, ready %s)\n",
        info.vendor, info.model, info.serial, width, height, bit_depth_,
        camera_->is_gige() ? ("GigE, packets of " + std::to_string(camera_->packet_size()) + " bytes").c_str() : "USB3",
        rig_.projector.width, rig_.projector.height, projector_->pattern_count(), p.gpio_chip.c_str(), p.trigger_line,
        p.advance_line, p.ready_signal == "line" ? ("line " + std::to_string(p.ready_line)).c_str() : "not wired");
}

RealCell::~RealCell() = default;

hal::Camera& RealCell::camera() {
    return *camera_;
}

hal::PatternProjector& RealCell::projector() {
    return *projector_;
}

hal::TriggerLines& RealCell::lines() {
    return *lines_;
}

void RealCell::picked(const cell::PublishedPick&) {
    picks_.fetch_add(1, std::memory_order_relaxed);
}

void RealCell::before_burst(std::uint32_t, const geom::Pose*) {
    bursts_.fetch_add(1, std::memory_order_relaxed);
}

void RealCell::print_summary(std::FILE* out) const {
    std::fprintf(out,
                 "real cell: %llu bursts, %llu frames delivered, %llu incomplete frames dropped, %llu trigger and "
                 "%llu advance pulses, %llu picks reported done\n",
                 static_cast<unsigned long long>(bursts_.load(std::memory_order_relaxed)),
                 static_cast<unsigned long long>(camera_->delivered_frames()),
                 static_cast<unsigned long long>(camera_->dropped_frames()),
                 static_cast<unsigned long long>(lines_->trigger_pulses()),
                 static_cast<unsigned long long>(lines_->advance_pulses()),
                 static_cast<unsigned long long>(picks_.load(std::memory_order_relaxed)));
}

}  // namespace binlight::daemon
