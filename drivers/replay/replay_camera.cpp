#include "drivers/replay/replay_camera.hpp"

#include <algorithm>
#include <cstring>

#include <opencv2/core.hpp>

namespace binlight::replay {

namespace fs = std::filesystem;

namespace {

hal::PixelFormat pixel_format(int bit_depth) {
    if (bit_depth <= 8) {
        return hal::PixelFormat::mono8;
    }
    return bit_depth <= 12 ? hal::PixelFormat::mono12 : hal::PixelFormat::mono16;
}

std::vector<fs::path> manifest_files(const fs::path& path) {
    if (fs::is_regular_file(path)) {
        return {path};
    }
    if (!fs::is_directory(path)) {
        throw capture::CaptureError(path.string() + ": no capture there");
    }
    if (fs::is_regular_file(path / "manifest.toml")) {
        return {path / "manifest.toml"};
    }
    std::vector<fs::path> files;
    for (const fs::directory_entry& entry : fs::directory_iterator(path)) {
        if (entry.is_directory() && fs::is_regular_file(entry.path() / "manifest.toml")) {
            files.push_back(entry.path() / "manifest.toml");
        }
    }
    if (files.empty()) {
        throw capture::CaptureError(path.string() + ": neither a capture nor a folder of captures");
    }
    std::sort(files.begin(), files.end());
    return files;
}

ReplayCapture load_one(const fs::path& manifest_file) {
    ReplayCapture loaded;
    loaded.manifest_file = manifest_file;
    loaded.manifest = capture::read_manifest(manifest_file);
    const capture::Manifest& m = loaded.manifest;
    if (m.frames.empty()) {
        throw capture::CaptureError(manifest_file.string() + ": the capture holds no frames");
    }
    const std::size_t row_bytes =
        static_cast<std::size_t>(m.camera_width) * hal::bytes_per_pixel(pixel_format(m.bit_depth));
    const std::size_t frame_bytes = row_bytes * static_cast<std::size_t>(m.camera_height);
    loaded.frames.resize(frame_bytes * m.frames.size());
    for (std::size_t k = 0; k < m.frames.size(); ++k) {
        const cv::Mat frame = capture::read_frame(capture::frame_path(manifest_file, m, m.frames[k]), m);
        std::byte* out = loaded.frames.data() + k * frame_bytes;
        for (int r = 0; r < frame.rows; ++r) {
            std::memcpy(out + static_cast<std::size_t>(r) * row_bytes, frame.ptr(r), row_bytes);
        }
    }
    return loaded;
}

}  // namespace

std::vector<ReplayCapture> load_replay_captures(const fs::path& path) {
    std::vector<ReplayCapture> captures;
    for (const fs::path& file : manifest_files(path)) {
        captures.push_back(load_one(file));
        const capture::Manifest& first = captures.front().manifest;
        const capture::Manifest& m = captures.back().manifest;
        if (m.camera_width != first.camera_width || m.camera_height != first.camera_height ||
            m.bit_depth != first.bit_depth) {
            throw capture::CaptureError(file.string() + ": frames are not the size and depth of " +
                                        captures.front().manifest_file.string() + "'s");
        }
        if (capture::pattern_sequence(m) != capture::pattern_sequence(first)) {
            throw capture::CaptureError(file.string() + ": the pattern sequence is not " +
                                        captures.front().manifest_file.string() + "'s");
        }
    }
    return captures;
}

ReplayCamera::ReplayCamera(const std::vector<ReplayCapture>& captures, const hal::PatternProjector& projector,
                           hal::Clock& clock)
    : captures_(captures), projector_(projector), clock_(clock) {
    const capture::Manifest& m = captures_.front().manifest;
    settings_.width = m.camera_width;
    settings_.height = m.camera_height;
    settings_.format = pixel_format(m.bit_depth);
    const std::size_t burst = m.frames.size();
    exposed_pattern_.resize(burst);
    exposed_info_.resize(burst);
}

hal::CameraInfo ReplayCamera::info() const {
    const capture::Manifest& m = captures_.front().manifest;
    return {.vendor = "binlight",
            .model = "replay camera",
            .serial = "replay-0",
            .sensor_width = m.camera_width,
            .sensor_height = m.camera_height};
}

hal::Status ReplayCamera::configure(const hal::CameraSettings& settings) {
    if (armed_) {
        return hal::Status::busy;
    }
    const capture::Manifest& m = captures_.front().manifest;
    const bool size_ok = (settings.width == 0 || settings.width == m.camera_width) &&
                         (settings.height == 0 || settings.height == m.camera_height);
    if (!size_ok || settings.format != pixel_format(m.bit_depth)) {
        return hal::Status::invalid_argument;  // the recording is what it is
    }
    settings_ = settings;
    settings_.width = m.camera_width;
    settings_.height = m.camera_height;
    configured_ = true;
    return hal::Status::ok;
}

std::size_t ReplayCamera::frame_bytes() const {
    return static_cast<std::size_t>(settings_.width) * settings_.height * hal::bytes_per_pixel(settings_.format);
}

hal::Status ReplayCamera::arm(std::uint32_t frames) {
    if (!configured_) {
        return hal::Status::not_configured;
    }
    if (frames != exposed_pattern_.size()) {
        return hal::Status::invalid_argument;  // a burst is one whole capture
    }
    playing_ = next_;
    next_ = (next_ + 1) % captures_.size();
    burst_size_ = frames;
    exposed_ = 0;
    delivered_ = 0;
    armed_ = true;
    return hal::Status::ok;
}

hal::Status ReplayCamera::trigger() {
    if (!armed_) {
        return hal::Status::not_configured;
    }
    if (settings_.trigger != hal::TriggerSource::software) {
        return hal::Status::invalid_argument;
    }
    expose();
    return hal::Status::ok;
}

void ReplayCamera::line_trigger() {
    if (armed_ && settings_.trigger == hal::TriggerSource::line) {
        expose();
    }
}

void ReplayCamera::expose() {
    const std::uint32_t pattern = projector_.current();
    if (exposed_ >= burst_size_ || pattern >= burst_size_) {
        return;  // past the burst, or the projector is dark: nothing recorded
    }
    const std::uint32_t slot = exposed_++;
    exposed_pattern_[slot] = pattern;
    exposed_info_[slot] = hal::describe_frame(settings_, next_frame_id_++, clock_.now(), slot);
}

hal::Result<hal::FrameInfo> ReplayCamera::receive(hal::FrameBuffer buffer, hal::Nanoseconds deadline) {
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
    const std::byte* frame = captures_[playing_].frames.data() + exposed_pattern_[slot] * frame_bytes();
    std::memcpy(buffer.data, frame, frame_bytes());
    return exposed_info_[slot];
}

void ReplayCamera::disarm() {
    armed_ = false;
    burst_size_ = 0;
    exposed_ = 0;
    delivered_ = 0;
}

hal::Status ReplayTriggerLines::pulse_trigger(hal::Nanoseconds width) {
    if (width <= 0) {
        return hal::Status::invalid_argument;
    }
    camera_.line_trigger();
    return hal::Status::ok;
}

hal::Result<bool> ReplayTriggerLines::ready() const {
    return projector_.current() < projector_.pattern_count();
}

hal::Status ReplayTriggerLines::wait_ready(hal::Nanoseconds deadline) {
    if (projector_.current() < projector_.pattern_count()) {
        return hal::Status::ok;
    }
    clock_.sleep_until(deadline);
    return hal::Status::timeout;
}

}  // namespace binlight::replay
