#include "drivers/aravis/aravis_camera.hpp"

#include <time.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include <arv.h>

namespace binlight::drivers {

namespace {

hal::Nanoseconds monotonic_now() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<hal::Nanoseconds>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

hal::Nanoseconds realtime_now() {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<hal::Nanoseconds>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

ArvPixelFormat arv_format(hal::PixelFormat format) {
    switch (format) {
    case hal::PixelFormat::mono8:
        return ARV_PIXEL_FORMAT_MONO_8;
    case hal::PixelFormat::mono12:
        return ARV_PIXEL_FORMAT_MONO_12;
    case hal::PixelFormat::mono16:
        return ARV_PIXEL_FORMAT_MONO_16;
    }
    return ARV_PIXEL_FORMAT_MONO_8;
}

const char* format_name(hal::PixelFormat format) {
    switch (format) {
    case hal::PixelFormat::mono8:
        return "Mono8";
    case hal::PixelFormat::mono12:
        return "Mono12";
    case hal::PixelFormat::mono16:
        return "Mono16";
    }
    return "?";
}

// Takes a GError's message and frees it; true if there was one.
bool take_error(GError*& error, std::string& message) {
    if (error == nullptr) {
        return false;
    }
    message = error->message != nullptr ? error->message : "unknown Aravis error";
    g_clear_error(&error);
    return true;
}

std::string available_devices() {
    std::string list;
    for (unsigned k = 0; k < arv_get_n_devices(); ++k) {
        if (!list.empty()) {
            list += ", ";
        }
        const char* id = arv_get_device_id(k);
        const char* address = arv_get_device_address(k);
        list += id != nullptr ? id : "?";
        if (address != nullptr) {
            list += std::string(" (") + address + ")";
        }
    }
    return list;
}

}  // namespace

struct AravisCamera::Device {
    ArvCamera* camera = nullptr;
    ArvStream* stream = nullptr;
    std::size_t buffer_bytes = 0;  // payload of each stream buffer
    bool acquiring = false;

    ~Device() {
        if (camera != nullptr && acquiring) {
            arv_camera_stop_acquisition(camera, nullptr);
        }
        g_clear_object(&stream);  // stops the stream thread, frees its buffers
        g_clear_object(&camera);
    }
};

AravisCamera::AravisCamera() {
    // Room for a message, so that reporting a fault on the acquisition
    // thread need not allocate.
    error_.reserve(256);
}

AravisCamera::~AravisCamera() = default;

hal::Status AravisCamera::fail(hal::Status status, const std::string& what) {
    error_ = what;
    return status;
}

hal::Status AravisCamera::fail(hal::Status status, const char* what) {
    error_.assign(what);
    return status;
}

bool AravisCamera::is_gige() const {
    return device_ != nullptr && arv_camera_is_gv_device(device_->camera);
}

bool AravisCamera::open(const AravisSettings& settings, std::string& error) {
    options_ = settings;
    device_.reset();
    configured_ = false;
    armed_ = false;
    arv_update_device_list();
    if (arv_get_n_devices() == 0) {
        error =
            "no GigE Vision or USB3 Vision camera found (check the cable, the network interface's address "
            "and docs/hardware.md)";
        return false;
    }
    GError* gerror = nullptr;
    auto device = std::make_unique<Device>();
    device->camera = arv_camera_new(settings.device_id.empty() ? nullptr : settings.device_id.c_str(), &gerror);
    std::string message;
    if (take_error(gerror, message) || device->camera == nullptr) {
        error = "camera " + (settings.device_id.empty() ? std::string("(first found)") : settings.device_id) + ": " +
                (message.empty() ? "not found" : message) + "; found: " + available_devices();
        return false;
    }
    const auto text = [&gerror](const char* value) {
        g_clear_error(&gerror);
        return std::string(value != nullptr ? value : "");
    };
    vendor_ = text(arv_camera_get_vendor_name(device->camera, &gerror));
    model_ = text(arv_camera_get_model_name(device->camera, &gerror));
    serial_ = text(arv_camera_get_device_serial_number(device->camera, &gerror));
    arv_camera_get_sensor_size(device->camera, &sensor_width_, &sensor_height_, &gerror);
    if (take_error(gerror, message)) {
        error = "camera " + vendor_ + " " + model_ + ": cannot read the sensor size: " + message;
        return false;
    }
    device_ = std::move(device);
    return true;
}

hal::CameraInfo AravisCamera::info() const {
    return {.vendor = vendor_.c_str(),
            .model = model_.c_str(),
            .serial = serial_.c_str(),
            .sensor_width = sensor_width_,
            .sensor_height = sensor_height_};
}

std::size_t AravisCamera::frame_bytes() const {
    return static_cast<std::size_t>(settings_.width) * static_cast<std::size_t>(settings_.height) *
           static_cast<std::size_t>(hal::bytes_per_pixel(settings_.format));
}

hal::Status AravisCamera::configure(const hal::CameraSettings& wanted) {
    if (device_ == nullptr) {
        return fail(hal::Status::not_configured, "the camera is not open");
    }
    if (armed_) {
        return fail(hal::Status::busy, "configure while armed");
    }
    configured_ = false;
    // Most cameras lock their image format while they acquire.
    stop_stream();
    const hal::Status applied = apply(wanted);
    if (applied != hal::Status::ok) {
        return applied;
    }
    const hal::Status started = start_stream();
    configured_ = started == hal::Status::ok;
    return started;
}

hal::Status AravisCamera::apply(const hal::CameraSettings& wanted) {
    ArvCamera* camera = device_->camera;
    GError* gerror = nullptr;
    std::string message;
    const auto failed = [&](const std::string& what) {
        if (take_error(gerror, message)) {
            error_ = what + ": " + message;
            return true;
        }
        return false;
    };

    arv_camera_set_pixel_format(camera, arv_format(wanted.format), &gerror);
    if (failed(std::string("PixelFormat ") + format_name(wanted.format))) {
        return hal::Status::invalid_argument;
    }
    const int width = wanted.width > 0 ? wanted.width : sensor_width_ - options_.offset_x;
    const int height = wanted.height > 0 ? wanted.height : sensor_height_ - options_.offset_y;
    // Offsets to 0 first, so that a larger region fits while it is set.
    if (arv_camera_is_region_offset_available(camera, nullptr)) {
        arv_camera_set_region(camera, 0, 0, width, height, &gerror);
        g_clear_error(&gerror);
    }
    arv_camera_set_region(camera, options_.offset_x, options_.offset_y, width, height, &gerror);
    if (failed("region " + std::to_string(width) + "x" + std::to_string(height) + "+" +
               std::to_string(options_.offset_x) + "+" + std::to_string(options_.offset_y) + " on a " +
               std::to_string(sensor_width_) + "x" + std::to_string(sensor_height_) + " sensor")) {
        return hal::Status::invalid_argument;
    }
    int x = 0;
    int y = 0;
    int w = 0;
    int h = 0;
    arv_camera_get_region(camera, &x, &y, &w, &h, &gerror);
    if (failed("reading the region back")) {
        return hal::Status::device_error;
    }

    arv_camera_set_exposure_time(camera, wanted.exposure_us, &gerror);
    if (failed("exposure " + std::to_string(wanted.exposure_us) + " us")) {
        return hal::Status::invalid_argument;
    }
    const double exposure = arv_camera_get_exposure_time(camera, &gerror);
    if (failed("reading the exposure back")) {
        return hal::Status::device_error;
    }
    double gain = wanted.gain_db;
    if (arv_camera_is_gain_available(camera, nullptr)) {
        arv_camera_set_gain(camera, wanted.gain_db, &gerror);
        if (failed("gain " + std::to_string(wanted.gain_db) + " dB")) {
            return hal::Status::invalid_argument;
        }
        gain = arv_camera_get_gain(camera, &gerror);
        g_clear_error(&gerror);
    } else if (wanted.gain_db != 0.0) {
        error_ = "this camera has no gain control; set camera.gain_db = 0";
        return hal::Status::invalid_argument;
    }

    // Each frame starts on its trigger, and on nothing else: every other
    // trigger (AcquisitionStart, FrameBurstStart, ...) off.
    arv_camera_clear_triggers(camera, &gerror);
    g_clear_error(&gerror);
    const char* source = wanted.trigger == hal::TriggerSource::software ? "Software" : options_.trigger_line.c_str();
    arv_camera_set_string(camera, "TriggerSelector", "FrameStart", &gerror);
    if (failed("TriggerSelector FrameStart")) {
        return hal::Status::invalid_argument;
    }
    arv_camera_set_string(camera, "TriggerMode", "On", &gerror);
    if (failed("TriggerMode On")) {
        return hal::Status::invalid_argument;
    }
    arv_camera_set_string(camera, "TriggerSource", source, &gerror);
    if (gerror != nullptr) {
        guint n = 0;
        const char** sources = arv_camera_dup_available_trigger_sources(camera, &n, nullptr);
        std::string offered;
        for (guint k = 0; k < n; ++k) {
            offered += (k == 0 ? "" : ", ") + std::string(sources[k]);
        }
        g_free(sources);
        failed(std::string("TriggerSource ") + source);
        error_ += "; the camera offers " + offered;
        return hal::Status::invalid_argument;
    }
    if (arv_camera_is_feature_available(camera, "TriggerActivation", nullptr)) {
        arv_camera_set_string(camera, "TriggerActivation", "RisingEdge", &gerror);
        g_clear_error(&gerror);
    }
    arv_camera_set_acquisition_mode(camera, ARV_ACQUISITION_MODE_CONTINUOUS, &gerror);
    if (failed("AcquisitionMode Continuous")) {
        return hal::Status::device_error;
    }

    packet_size_ = 0;
    if (arv_camera_is_gv_device(camera)) {
        if (options_.packet_size > 0) {
            arv_camera_gv_set_packet_size(camera, options_.packet_size, &gerror);
            if (failed("GevSCPSPacketSize " + std::to_string(options_.packet_size))) {
                return hal::Status::invalid_argument;
            }
        } else {
            // The largest packet that passes the path to the camera (jumbo
            // frames if every hop takes them); a camera that cannot fire
            // test packets keeps its own size.
            arv_camera_gv_auto_packet_size(camera, &gerror);
            g_clear_error(&gerror);
        }
        packet_size_ = static_cast<int>(arv_camera_gv_get_packet_size(camera, &gerror));
        g_clear_error(&gerror);
    }

    settings_ = wanted;
    settings_.width = w;
    settings_.height = h;
    settings_.exposure_us = exposure;
    settings_.gain_db = gain;
    const ArvPixelFormat in_force = arv_camera_get_pixel_format(camera, &gerror);
    if (failed("reading the pixel format back")) {
        return hal::Status::device_error;
    }
    if (in_force != arv_format(wanted.format)) {
        error_ = std::string("the camera did not take PixelFormat ") + format_name(wanted.format);
        return hal::Status::invalid_argument;
    }
    return hal::Status::ok;
}

hal::Status AravisCamera::start_stream() {
    ArvCamera* camera = device_->camera;
    GError* gerror = nullptr;
    std::string message;
    const std::size_t payload = arv_camera_get_payload(camera, &gerror);
    if (take_error(gerror, message)) {
        return fail(hal::Status::device_error, "PayloadSize: " + message);
    }
    if (payload < frame_bytes()) {
        return fail(hal::Status::device_error, "the camera's payload (" + std::to_string(payload) +
                                                   " bytes) is smaller than a frame (" + std::to_string(frame_bytes()) +
                                                   ")");
    }
    device_->stream = arv_camera_create_stream(camera, nullptr, nullptr, &gerror);
    if (take_error(gerror, message) || device_->stream == nullptr) {
        return fail(hal::Status::device_error, "cannot open the stream: " + message);
    }
    if (ARV_IS_GV_STREAM(device_->stream)) {
        // The socket buffer holds a whole frame: the kernel drops what
        // does not fit while the stream thread is not scheduled (rmem_max,
        // docs/hardware.md).
        g_object_set(device_->stream, "packet-resend",
                     options_.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS : ARV_GV_STREAM_PACKET_RESEND_NEVER,
                     "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_AUTO, nullptr);
    }
    // The whole pool now: nothing is allocated per frame.
    for (int k = 0; k < options_.stream_buffers; ++k) {
        arv_stream_push_buffer(device_->stream, arv_buffer_new_allocate(payload));
    }
    device_->buffer_bytes = payload;
    arv_camera_start_acquisition(camera, &gerror);
    if (take_error(gerror, message)) {
        g_clear_object(&device_->stream);
        return fail(hal::Status::device_error, "AcquisitionStart: " + message);
    }
    device_->acquiring = true;
    // A camera may count its block ids afresh from here.
    id_known_ = false;
    return hal::Status::ok;
}

void AravisCamera::stop_stream() {
    if (device_->acquiring) {
        arv_camera_stop_acquisition(device_->camera, nullptr);
        device_->acquiring = false;
    }
    g_clear_object(&device_->stream);
}

std::uint64_t AravisCamera::extend_id(std::uint64_t raw) {
    if (!id_known_) {
        id_known_ = true;
        last_raw_id_ = raw;
        last_id_ = std::max<std::uint64_t>(last_id_ + 1, raw);
        return last_id_;
    }
    std::uint64_t step = 1;
    if (raw > last_raw_id_) {
        step = raw - last_raw_id_;
    } else if (last_raw_id_ <= 0xFFFF && raw != last_raw_id_) {
        // A 16-bit GigE Vision block id wrapped: 65535 is followed by 1.
        step = (0xFFFF - last_raw_id_) + raw;
    }
    // Otherwise the camera started counting again: one step, as no frame
    // can be known lost.
    last_raw_id_ = raw;
    last_id_ += step;
    return last_id_;
}

hal::Status AravisCamera::arm(std::uint32_t frames) {
    if (!configured_) {
        return fail(hal::Status::not_configured, "arm before configure");
    }
    if (frames == 0) {
        return fail(hal::Status::invalid_argument, "a burst of no frames");
    }
    // What arrived since the last burst (stray triggers, frames of an
    // abandoned burst) goes back to the stream unseen, its ids noted.
    while (ArvBuffer* stale = arv_stream_try_pop_buffer(device_->stream)) {
        (void)extend_id(arv_buffer_get_frame_id(stale));
        arv_stream_push_buffer(device_->stream, stale);
    }
    burst_base_known_ = id_known_;
    burst_base_id_ = last_id_;
    armed_ = true;
    return hal::Status::ok;
}

hal::Status AravisCamera::trigger() {
    if (!armed_) {
        return fail(hal::Status::not_configured, "trigger while not armed");
    }
    if (settings_.trigger != hal::TriggerSource::software) {
        return fail(hal::Status::invalid_argument, "software trigger on a line-triggered camera");
    }
    GError* gerror = nullptr;
    arv_camera_software_trigger(device_->camera, &gerror);
    if (gerror != nullptr) {
        g_clear_error(&gerror);
        return fail(hal::Status::device_error, "TriggerSoftware refused");
    }
    return hal::Status::ok;
}

hal::Result<hal::FrameInfo> AravisCamera::receive(hal::FrameBuffer buffer, hal::Nanoseconds deadline) {
    if (!armed_) {
        return hal::failure(fail(hal::Status::not_configured, "receive while not armed"));
    }
    const std::size_t bytes = frame_bytes();
    if (buffer.data == nullptr || buffer.capacity < bytes) {
        return hal::failure(fail(hal::Status::invalid_argument, "frame buffer too small"));
    }
    while (true) {
        const hal::Nanoseconds now = monotonic_now();
        if (now >= deadline) {
            return hal::failure(fail(hal::Status::timeout, "no frame before the deadline"));
        }
        // Whole microseconds, rounded up, so that the wait never ends early.
        const auto wait_us = static_cast<guint64>((deadline - now + 999) / 1000);
        ArvBuffer* arrived = arv_stream_timeout_pop_buffer(device_->stream, wait_us);
        if (arrived == nullptr) {
            continue;
        }
        const std::uint64_t id = extend_id(arv_buffer_get_frame_id(arrived));
        if (!burst_base_known_) {
            burst_base_known_ = true;
            burst_base_id_ = id - 1;
        }
        size_t size = 0;
        const void* data = arv_buffer_get_data(arrived, &size);
        const bool complete = arv_buffer_get_status(arrived) == ARV_BUFFER_STATUS_SUCCESS;
        const bool fits = complete && data != nullptr && size >= bytes &&
                          arv_buffer_get_image_width(arrived) == settings_.width &&
                          arv_buffer_get_image_height(arrived) == settings_.height;
        if (!fits) {
            // Incomplete or not this format: never delivered. The id gap
            // it leaves tells the sequencer a frame is missing.
            dropped_.fetch_add(1, std::memory_order_relaxed);
            arv_stream_push_buffer(device_->stream, arrived);
            continue;
        }
        std::memcpy(buffer.data, data, bytes);
        // Host time of the leader packet (CLOCK_REALTIME) onto the cell's
        // monotonic clock; never later than now.
        const hal::Nanoseconds offset = realtime_now() - monotonic_now();
        const hal::Nanoseconds arrived_at =
            std::min(static_cast<hal::Nanoseconds>(arv_buffer_get_system_timestamp(arrived)) - offset, monotonic_now());
        arv_stream_push_buffer(device_->stream, arrived);
        delivered_.fetch_add(1, std::memory_order_relaxed);
        return hal::describe_frame(settings_, id, arrived_at, static_cast<std::uint32_t>(id - burst_base_id_ - 1));
    }
}

void AravisCamera::disarm() {
    // The acquisition runs on between bursts; what arrives meanwhile is
    // discarded by the next arm().
    armed_ = false;
}

}  // namespace binlight::drivers
