#include "daemon/replay_queue.hpp"

#include <cmath>
#include <cstdio>

#include "capture/capture.hpp"

namespace binlight::daemon {

namespace {

bool near(double a, double b, double tolerance) {
    return std::abs(a - b) <= tolerance;
}

bool same_lens(const geom::LensModel& a, const geom::LensModel& b) {
    return a.width == b.width && a.height == b.height && near(a.fx, b.fx, 1e-3) && near(a.fy, b.fy, 1e-3) &&
           near(a.cx, b.cx, 1e-3) && near(a.cy, b.cy, 1e-3) && near(a.k1, b.k1, 1e-6) && near(a.k2, b.k2, 1e-6) &&
           near(a.p1, b.p1, 1e-6) && near(a.p2, b.p2, 1e-6) && near(a.k3, b.k3, 1e-6);
}

bool same_pose(const geom::Pose& a, const geom::Pose& b) {
    return (a.translation() - b.translation()).norm() <= 1e-3 && (a.linear() - b.linear()).norm() <= 1e-6;
}

// Why the captures do not fit the cell, or "" when they do.
std::string misfit(const std::vector<replay::ReplayCapture>& captures, const ReplayFit& fit) {
    const replay::ReplayCapture& first = captures.front();
    const capture::Manifest& m = first.manifest;
    if (m.camera_width != fit.width || m.camera_height != fit.height || m.bit_depth != fit.bit_depth) {
        return "its frames are " + std::to_string(m.camera_width) + "x" + std::to_string(m.camera_height) + ", " +
               std::to_string(m.bit_depth) + "-bit; this cell's camera gives " + std::to_string(fit.width) + "x" +
               std::to_string(fit.height) + ", " + std::to_string(fit.bit_depth) + "-bit";
    }
    if (capture::pattern_sequence(m) != fit.sequence) {
        return "its frames are not this cell's [patterns] sequence";
    }
    if (m.calibration.empty()) {
        return "it has no calibration to compare with this cell's";
    }
    // The camera's pose in the base frame is not compared: CAL SOLVE may
    // have put it right since the recording, and the frames are replayed
    // through the pose in force now.
    const geom::RigCalibration rig = capture::load_calibration(first.manifest_file, m);
    if (!same_lens(rig.camera, fit.rig.camera) || !same_lens(rig.projector, fit.rig.projector) ||
        !same_pose(rig.T_camera_projector, fit.rig.T_camera_projector)) {
        return "it was calibrated differently from this cell (start binlightd with camera.driver = \"replay\" "
               "to play it with its own calibration)";
    }
    return "";
}

}  // namespace

std::uint32_t ReplayQueue::request(std::string_view path) {
    Request r;
    if (path.empty() || path.size() >= r.path.size() - 1 ||
        made_ != static_cast<std::uint32_t>(served_.load(std::memory_order_acquire) >> 32)) {
        return 0;
    }
    r.number = made_ + 1;
    path.copy(r.path.data(), path.size());
    if (!requests_.push(r)) {
        return 0;
    }
    made_ = r.number;
    return r.number;
}

ReplayQueue::Outcome ReplayQueue::outcome() const {
    const std::uint64_t word = served_.load(std::memory_order_acquire);
    Outcome o;
    o.served = static_cast<std::uint32_t>(word >> 32);
    o.accepted = (word & 1) != 0;
    o.captures = static_cast<std::size_t>((word >> 1) & 0x7fffffff);
    // The acquisition thread writes the message only while a request is
    // outstanding; once it has served the latest one the message stays put.
    if (o.served == made_) {
        o.message = message_.data();
    }
    return o;
}

void ReplayQueue::serve() {
    Request r;
    if (!requests_.pop(r)) {
        return;
    }
    std::string why;
    std::size_t count = 0;
    try {
        std::vector<replay::ReplayCapture> captures = replay::load_replay_captures(r.path.data());
        why = misfit(captures, fit_);
        if (why.empty()) {
            count = captures.size();
            overlay_.queue(std::move(captures));
        }
    } catch (const capture::CaptureError& e) {
        why = e.what();
    }
    std::snprintf(message_.data(), message_.size(), "%s", why.c_str());
    served_.store((static_cast<std::uint64_t>(r.number) << 32) | (static_cast<std::uint64_t>(count) << 1) |
                      (why.empty() ? 1U : 0U),
                  std::memory_order_release);
    if (!why.empty()) {
        std::fprintf(stderr, "binlightd: replay %s refused: %s\n", r.path.data(), why.c_str());
    } else {
        std::fprintf(stderr, "binlightd: replay %s: %zu capture(s) play in the next scans\n", r.path.data(), count);
    }
}

}  // namespace binlight::daemon
