#pragma once
// The robot protocol's meaning (ROBOT-PROTOCOL.md): each Request answered
// from the latest published scan and the pick book, never by waiting on
// the pipeline. A NEXT or CAPTURED that must wait for a running scan is
// parked by the caller with a deadline and resumed when the scan
// progresses; every transport shares this one controller, on the one
// thread that serves all links, so no lock is needed.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "calib/hand_eye.hpp"
#include "cell/pick_book.hpp"
#include "cell/scan_report.hpp"
#include "hal/clock.hpp"
#include "pick/part_model.hpp"
#include "pick/pose_format.hpp"
#include "protocol/request.hpp"
#include "protocol/response.hpp"

namespace binlight::cell {

// The protocol's view of a state (the same numbers).
inline protocol::CellState protocol_state(CellState state) {
    return static_cast<protocol::CellState>(static_cast<std::uint8_t>(state));
}

// What the controller asks of the scanning side.
class ScanControl {
public:
    virtual ~ScanControl() = default;
    // False when the request cannot be queued.
    virtual bool start_scan(std::uint32_t ticket, std::uint16_t scan, int part) = 0;
    virtual void abort_through(std::uint32_t ticket) = 0;
    // The robot reported this pick of scan `of` done and the part gone (DONE OK).
    virtual void picked(const PublishedPick& pick, const ScanReport& of) = 0;
    // Keep the latest finished scan as a recording (SAVE): its scan id, or
    // nothing when no scan is kept to save.
    virtual std::optional<std::uint16_t> save(std::string_view label) = 0;
    // A calibration capture (CAL ADD): the ball measured with the robot's
    // flange at T_base_flange. False when the request cannot be queued.
    virtual bool start_calibration(std::uint32_t ticket, std::uint16_t scan, const geom::Pose& T_base_flange) = 0;
    // CAL SOLVE: keep the camera's new pose and use it from the next scan.
    // False when it could not be stored.
    virtual bool store_hand_eye(const calib::HandEyeSolution& solution, std::size_t samples) = 0;
};

// The most CAL ADD samples kept; one more is ERR 409 until CAL RESET.
inline constexpr std::size_t kMaxCalibrationSamples = 64;

struct ControllerParams {
    int default_wait_ms = 0;
    int max_wait_ms = 30000;
    double disturbed_radius_mm = 60.0;
};

// How one link wants poses.
struct PoseStyle {
    pick::PoseFormat format = pick::PoseFormat::zyx_deg;
    bool metres = false;
};

class Controller {
public:
    Controller(const pick::PartLibrary& parts, ScanControl& scans, const ControllerParams& params);

    // The scanning side's progress: the newest ticket it works on and its
    // state, and the newest report (nullptr when none is newer).
    void observe(std::uint32_t ticket, CellState state, const ScanReport* report);

    struct Answer {
        std::optional<protocol::Response> response;  // empty: park until `deadline`
        hal::Nanoseconds deadline = 0;
    };
    Answer handle(const protocol::Request& request, const PoseStyle& style, hal::Nanoseconds now);
    // A parked request again: its response, or empty to keep waiting. At or
    // after the deadline it is always answered (BUSY).
    std::optional<protocol::Response> resume(const protocol::Request& request, const PoseStyle& style,
                                             bool deadline_passed);

    CellState state() const;
    std::uint16_t latest_scan() const { return latest_scan_; }
    const ScanReport* report() const { return report_; }
    int picks_left() const;

private:
    bool running() const { return requested_ticket_ > (report_ != nullptr ? report_->ticket : 0); }
    bool captured() const;
    protocol::Response answer_next(const PoseStyle& style);
    protocol::Response answer_scan(const protocol::Request& request);
    protocol::Response answer_done(const protocol::Request& request);
    Answer answer_cal_add(const protocol::Request& request, const PoseStyle& style, hal::Nanoseconds now);
    std::optional<protocol::Response> resume_cal_add(bool deadline_passed);
    protocol::Response answer_cal_solve();
    protocol::Response fault_of_latest() const;
    hal::Nanoseconds wait_of(const protocol::Request& request, hal::Nanoseconds now) const;
    const pick::PartModel* part_of(const protocol::PartRef& ref) const;

    const pick::PartLibrary& parts_;
    ScanControl& scans_;
    ControllerParams params_;
    PickBook book_;
    const ScanReport* report_ = nullptr;
    std::uint32_t requested_ticket_ = 0;
    std::uint16_t latest_scan_ = 0;
    std::uint32_t progress_ticket_ = 0;
    CellState progress_state_ = CellState::idle;
    int selected_part_ = -1;  // PART: library index, -1 for every part
    // CAL ADD: the samples so far, and the capture under way (0: none).
    std::array<calib::BallSample, kMaxCalibrationSamples> samples_{};
    std::size_t sample_count_ = 0;
    std::uint32_t calibration_ticket_ = 0;
    geom::Pose calibration_flange_ = geom::Pose::Identity();
};

// The robot's flange pose of a SCAN or CAL ADD, in the link's units and
// pose_format. Six numbers carry no whole quaternion: a quat link sends
// its x y z, and w = sqrt(1 - x^2 - y^2 - z^2) >= 0 (negate the quaternion
// first if its w is negative). False for numbers that are no pose.
bool flange_pose_of(const protocol::FlangePose& numbers, const PoseStyle& style, geom::Pose& pose);

}  // namespace binlight::cell
