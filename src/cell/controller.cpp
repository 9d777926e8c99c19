#include "cell/controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace binlight::cell {

namespace {

using protocol::ErrorCode;
using protocol::Response;

protocol::RotationFormat rotation_format(pick::PoseFormat format) {
    switch (format) {
    case pick::PoseFormat::zyx_deg:
        return protocol::RotationFormat::zyx_deg;
    case pick::PoseFormat::xyz_deg:
        return protocol::RotationFormat::xyz_deg;
    case pick::PoseFormat::quat:
        return protocol::RotationFormat::quat;
    case pick::PoseFormat::rotvec:
        return protocol::RotationFormat::rotvec;
    }
    return protocol::RotationFormat::zyx_deg;
}

protocol::PickPose pose_of(const PublishedPick& pick, const PoseStyle& style) {
    protocol::PickPose pose;
    const double scale = style.metres ? 1e-3 : 1.0;
    for (std::size_t i = 0; i < 3; ++i) {
        pose.position[i] = pick.position[i] * scale;
    }
    Eigen::Matrix3d rotation;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            rotation(i, j) = pick.rotation[static_cast<std::size_t>(3 * i + j)];
        }
    }
    const pick::RotationNumbers numbers = pick::rotation_to_numbers(rotation, style.format);
    for (int k = 0; k < numbers.count; ++k) {
        pose.rotation[static_cast<std::size_t>(k)] = numbers.values[static_cast<std::size_t>(k)];
    }
    pose.format = rotation_format(style.format);
    pose.unit = style.metres ? protocol::LengthUnit::m : protocol::LengthUnit::mm;
    return pose;
}

protocol::NoneReason none_reason(NoPickReason reason) {
    switch (reason) {
    case NoPickReason::collision:
        return protocol::NoneReason::collision;
    case NoPickReason::reach:
        return protocol::NoneReason::reach;
    case NoPickReason::unsure:
        return protocol::NoneReason::unsure;
    }
    return protocol::NoneReason::unsure;
}

}  // namespace

bool flange_pose_of(const protocol::FlangePose& numbers, const PoseStyle& style, geom::Pose& pose) {
    pick::RotationNumbers rotation;
    if (style.format == pick::PoseFormat::quat) {
        const double squares = numbers[3] * numbers[3] + numbers[4] * numbers[4] + numbers[5] * numbers[5];
        if (!(squares <= 1.0 + 1e-6)) {
            return false;
        }
        rotation.count = 4;
        rotation.values = {std::sqrt(std::max(0.0, 1.0 - squares)), numbers[3], numbers[4], numbers[5]};
    } else {
        rotation.values = {numbers[3], numbers[4], numbers[5], 0.0};
    }
    Eigen::Matrix3d r;
    if (!pick::rotation_from_numbers(rotation, style.format, r)) {
        return false;
    }
    const double scale = style.metres ? 1e3 : 1.0;
    pose = geom::Pose::Identity();
    pose.linear() = r;
    pose.translation() = Eigen::Vector3d(numbers[0], numbers[1], numbers[2]) * scale;
    return pose.matrix().allFinite();
}

Controller::Controller(const pick::PartLibrary& parts, ScanControl& scans, const ControllerParams& params)
    : parts_(parts), scans_(scans), params_(params) {
    book_.set_disturbed_radius(params.disturbed_radius_mm);
}

void Controller::observe(std::uint32_t ticket, CellState state, const ScanReport* report) {
    progress_ticket_ = ticket;
    progress_state_ = state;
    if (report != nullptr) {
        report_ = report;
        book_.reset(*report);
    }
}

CellState Controller::state() const {
    if (requested_ticket_ == 0) {
        return CellState::idle;
    }
    if (progress_ticket_ < requested_ticket_) {
        return CellState::acquiring;  // asked for, not yet begun
    }
    return progress_state_;
}

bool Controller::captured() const {
    return progress_ticket_ == requested_ticket_ && (progress_state_ != CellState::acquiring || !running());
}

int Controller::picks_left() const {
    return report_ != nullptr && !running() && report_->outcome == ScanOutcome::picks ? book_.left() : 0;
}

const pick::PartModel* Controller::part_of(const protocol::PartRef& ref) const {
    return ref.number != 0 ? parts_.find_number(ref.number) : parts_.find_name(ref.name.view());
}

hal::Nanoseconds Controller::wait_of(const protocol::Request& request, hal::Nanoseconds now) const {
    const int wait =
        std::min<int>(request.wait_ms ? static_cast<int>(std::min<std::uint32_t>(*request.wait_ms, 1u << 30))
                                      : params_.default_wait_ms,
                      params_.max_wait_ms);
    return now + hal::milliseconds(wait);
}

Response Controller::fault_of_latest() const {
    return Response::failure(report_ != nullptr && report_->fault_code == 504 ? ErrorCode::deadline
                                                                              : ErrorCode::hardware);
}

Controller::Answer Controller::handle(const protocol::Request& request, const PoseStyle& style, hal::Nanoseconds now) {
    switch (request.command) {
    case protocol::Command::ping:
        return {Response::pong()};
    case protocol::Command::status: {
        const std::uint16_t fault = report_ != nullptr ? report_->fault_code : 0;
        const auto cycle = static_cast<std::uint32_t>(report_ != nullptr ? report_->timings.cycle_ms + 0.5f : 0.0f);
        return {Response::status(protocol_state(state()), latest_scan_, static_cast<std::uint16_t>(picks_left()), cycle,
                                 fault)};
    }
    case protocol::Command::scan:
        return {answer_scan(request)};
    case protocol::Command::captured:
    case protocol::Command::next: {
        if (requested_ticket_ == 0) {
            return {Response::failure(ErrorCode::state)};
        }
        if (std::optional<Response> response = resume(request, style, false)) {
            return {response};
        }
        const hal::Nanoseconds deadline = wait_of(request, now);
        if (deadline <= now) {
            return {resume(request, style, true)};
        }
        return {std::nullopt, deadline};
    }
    case protocol::Command::done:
        return {answer_done(request)};
    case protocol::Command::part: {
        const pick::PartModel* part = part_of(request.part);
        if (part == nullptr) {
            return {Response::failure(ErrorCode::unknown)};
        }
        selected_part_ = static_cast<int>(part - parts_.parts.data());
        return {Response::part_selected(static_cast<std::uint8_t>(part->number), part->name)};
    }
    case protocol::Command::cal_add:
        return answer_cal_add(request, style, now);
    case protocol::Command::cal_solve:
        return {answer_cal_solve()};
    case protocol::Command::cal_reset:
        sample_count_ = 0;
        return {Response::cal(0)};
    case protocol::Command::save:
        // Nothing kept (no scan yet, or this one is already being saved): 409.
        if (const std::optional<std::uint16_t> scan = scans_.save(request.label.view())) {
            return {Response::saved(*scan)};
        }
        return {Response::failure(ErrorCode::state)};
    case protocol::Command::abort:
        scans_.abort_through(requested_ticket_);
        return {Response::aborted()};
    }
    return {Response::failure(ErrorCode::syntax)};
}

std::optional<Response> Controller::resume(const protocol::Request& request, const PoseStyle& style,
                                           bool deadline_passed) {
    if (request.command == protocol::Command::cal_add) {
        return resume_cal_add(deadline_passed);
    }
    if (request.command == protocol::Command::captured) {
        if (!running() && report_ != nullptr && report_->outcome == ScanOutcome::fault) {
            return fault_of_latest();
        }
        if (captured()) {
            return Response::captured(latest_scan_);
        }
        return deadline_passed ? std::optional<Response>(Response::busy(latest_scan_)) : std::nullopt;
    }
    if (running()) {
        return deadline_passed ? std::optional<Response>(Response::busy(latest_scan_)) : std::nullopt;
    }
    return answer_next(style);
}

Response Controller::answer_scan(const protocol::Request& request) {
    if (running()) {
        return Response::scan_started(latest_scan_);  // the running scan's id
    }
    int part = selected_part_;
    if (request.part.given()) {
        const pick::PartModel* model = part_of(request.part);
        if (model == nullptr) {
            return Response::failure(ErrorCode::unknown);
        }
        part = static_cast<int>(model - parts_.parts.data());
    }
    const std::uint16_t scan = static_cast<std::uint16_t>(latest_scan_ >= 9999 ? 1 : latest_scan_ + 1);
    if (!scans_.start_scan(requested_ticket_ + 1, scan, part)) {
        return Response::failure(ErrorCode::hardware);
    }
    ++requested_ticket_;
    latest_scan_ = scan;
    return Response::scan_started(scan);
}

Response Controller::answer_next(const PoseStyle& style) {
    switch (report_->outcome) {
    case ScanOutcome::none_yet:
    case ScanOutcome::aborted:
    case ScanOutcome::ball:  // the latest scan measured the calibration ball: SCAN first
        return Response::failure(ErrorCode::state);
    case ScanOutcome::fault:
        return fault_of_latest();
    case ScanOutcome::empty:
        return Response::empty(latest_scan_);
    case ScanOutcome::no_pick:
        return Response::none(latest_scan_, none_reason(report_->no_pick_reason));
    case ScanOutcome::picks:
        break;
    }
    const int k = book_.next();
    if (k < 0) {
        return Response::none(latest_scan_, protocol::NoneReason::used);
    }
    const PublishedPick& pick = report_->picks[static_cast<std::size_t>(k)];
    const int left = book_.left() - 1;
    return Response::pick_offer(latest_scan_, static_cast<std::uint16_t>(k + 1),
                                static_cast<std::uint8_t>(pick.part_number), pose_of(pick, style), pick.score,
                                static_cast<std::uint16_t>(std::max(left, 0)));
}

// The capture is asked for at once; the answer waits for its ball, parked
// like a NEXT, so the robot holds still until it has it.
Controller::Answer Controller::answer_cal_add(const protocol::Request& request, const PoseStyle& style,
                                              hal::Nanoseconds now) {
    if (running() || sample_count_ >= samples_.size()) {
        return {Response::failure(ErrorCode::state)};
    }
    geom::Pose flange;
    if (!request.flange || !flange_pose_of(*request.flange, style, flange)) {
        return {Response::failure(ErrorCode::syntax)};
    }
    const std::uint16_t scan = static_cast<std::uint16_t>(latest_scan_ >= 9999 ? 1 : latest_scan_ + 1);
    if (!scans_.start_calibration(requested_ticket_ + 1, scan, flange)) {
        return {Response::failure(ErrorCode::hardware)};
    }
    ++requested_ticket_;
    latest_scan_ = scan;
    calibration_ticket_ = requested_ticket_;
    calibration_flange_ = flange;
    return {std::nullopt, now + hal::milliseconds(params_.max_wait_ms)};
}

std::optional<Response> Controller::resume_cal_add(bool deadline_passed) {
    if (running()) {
        return deadline_passed ? std::optional<Response>(Response::failure(ErrorCode::deadline)) : std::nullopt;
    }
    const bool ours = calibration_ticket_ != 0 && report_ != nullptr && report_->ticket == calibration_ticket_;
    calibration_ticket_ = 0;  // answered once, whatever the answer
    if (!ours || report_->outcome == ScanOutcome::aborted) {
        return Response::failure(ErrorCode::state);
    }
    if (report_->outcome == ScanOutcome::fault) {
        return fault_of_latest();
    }
    if (report_->outcome != ScanOutcome::ball || !report_->ball.found) {
        return Response::failure(ErrorCode::state);  // the ball is not in view
    }
    calib::BallSample& sample = samples_[sample_count_++];
    sample.T_base_flange = calibration_flange_;
    sample.centre_camera =
        Eigen::Vector3d(report_->ball.centre_camera[0], report_->ball.centre_camera[1], report_->ball.centre_camera[2]);
    return Response::cal(static_cast<std::uint16_t>(sample_count_));
}

Response Controller::answer_cal_solve() {
    const calib::HandEyeSolution solution = calib::solve_eye_to_hand({samples_.data(), sample_count_});
    if (solution.status != calib::HandEyeStatus::solved || !scans_.store_hand_eye(solution, sample_count_)) {
        return Response::failure(ErrorCode::state);
    }
    return Response::cal_solved(static_cast<std::uint16_t>(sample_count_), solution.rms_mm);
}

Response Controller::answer_done(const protocol::Request& request) {
    if (report_ == nullptr || requested_ticket_ == 0) {
        return Response::failure(ErrorCode::state);
    }
    // While a new scan runs, the picks of the one before stay valid until
    // its list lands.
    const bool ok = request.result == protocol::PickResult::ok;
    switch (book_.done(static_cast<int>(request.pick), ok)) {
    case DoneResult::accepted:
        if (ok) {
            scans_.picked(report_->picks[request.pick - 1], *report_);
        }
        return Response::done(static_cast<std::uint16_t>(request.pick));
    case DoneResult::repeated:
        return Response::done(static_cast<std::uint16_t>(request.pick));
    case DoneResult::unknown_pick:
        return Response::failure(ErrorCode::unknown);
    case DoneResult::older_scan:
        return Response::failure(ErrorCode::state);
    }
    return Response::failure(ErrorCode::state);
}

}  // namespace binlight::cell
