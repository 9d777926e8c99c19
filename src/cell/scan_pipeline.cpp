#include "cell/scan_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>

namespace binlight::cell {

namespace {

using Clock = std::chrono::steady_clock;

float milliseconds_between(Clock::time_point start, Clock::time_point end) {
    return std::chrono::duration<float, std::milli>(end - start).count();
}

std::vector<light::PatternSpec> sequence_of(const ScanPipelineConfig& config) {
    return light::build_sequence(config.patterns, config.rig.projector.width, config.rig.projector.height);
}

void copy_pick(const pick::PickCandidate& candidate, const pick::PartModel& part, int part_index, PublishedPick& out) {
    out.part_number = static_cast<std::uint16_t>(part.number);
    out.part_index = static_cast<std::int16_t>(part_index);
    out.grasp = static_cast<std::uint8_t>(candidate.grasp);
    const Eigen::Vector3d p = candidate.T_base_tool.translation();
    const Eigen::Matrix3d r = candidate.T_base_tool.linear();
    for (int i = 0; i < 3; ++i) {
        out.position[static_cast<std::size_t>(i)] = p[i];
        out.part_centre[static_cast<std::size_t>(i)] = candidate.part_centre[i];
        for (int j = 0; j < 3; ++j) {
            out.rotation[static_cast<std::size_t>(3 * i + j)] = r(i, j);
        }
    }
    out.score = static_cast<float>(candidate.score);
}

// Why nothing is pickable, from the reasons the candidates were refused:
// any collision says COLLISION (the robot may wait for another scan), else
// a reach limit says REACH, else (only incomplete poses) UNSURE.
NoPickReason no_pick_reason(std::span<const pick::PickCandidate> rejected) {
    bool reach = false;
    for (const pick::PickCandidate& c : rejected) {
        switch (c.reason) {
        case pick::RejectReason::collision_bin:
        case pick::RejectReason::collision_part:
        case pick::RejectReason::collision_cloud:
            return NoPickReason::collision;
        case pick::RejectReason::reach:
            reach = true;
            break;
        default:
            break;
        }
    }
    return reach ? NoPickReason::reach : NoPickReason::unsure;
}

}  // namespace

ScanPipeline::ScanPipeline(const ScanPipelineConfig& config, const pick::PartLibrary& parts,
                           const pick::GripperLibrary& grippers)
    : config_(config),
      parts_(parts),
      sequence_(sequence_of(config)),
      with_phase_(config.patterns.codec == "gray+phase"),
      stripes_(sequence_, config.rig.camera.width, config.rig.camera.height, config.bit_depth, {},
               {config.rig.projector.width, config.rig.projector.height}),
      phase_(sequence_, config.rig.camera.width, config.rig.camera.height, config.bit_depth),
      triangulator_(config.rig),
      camera_cloud_(config.rig.camera.width, config.rig.camera.height) {
    const std::size_t pixels = static_cast<std::size_t>(width()) * height();
    projector_x_.assign(pixels, std::numeric_limits<float>::quiet_NaN());
    projector_y_.assign(pixels, std::numeric_limits<float>::quiet_NaN());
    status_.assign(pixels, light::PixelStatus::shadow);
    white_.assign(pixels, 0.0f);
    if (stripes_.decodes(light::Axis::x) && stripes_.decodes(light::Axis::y)) {
        method_ = light::TriangulationMethod::both;
    } else if (stripes_.decodes(light::Axis::y)) {
        method_ = light::TriangulationMethod::row;
    }
    finder_ = std::make_unique<pick::PartFinder>(width(), height(), parts, config.finder);
    planner_ = std::make_unique<pick::PickPlanner>(parts, grippers, pixels, config.picks);
    ball_finder_ = std::make_unique<calib::BallFinder>(width(), height());
}

ScanPipeline::~ScanPipeline() = default;

void ScanPipeline::begin() {
    stripes_.begin();
    phase_.begin();
    folded_ = 0;
    fold_ms_ = 0.0;
}

bool ScanPipeline::fold(std::uint32_t frame, std::span<const std::uint8_t> pixels) {
    return fold_pixels(frame, pixels);
}

bool ScanPipeline::fold(std::uint32_t frame, std::span<const std::uint16_t> pixels) {
    return fold_pixels(frame, pixels);
}

template <typename Pixel>
bool ScanPipeline::fold_pixels(std::uint32_t frame, std::span<const Pixel> pixels) {
    const Clock::time_point start = Clock::now();
    const int k = static_cast<int>(frame);
    if (frame != folded_ || !stripes_.fold(k, pixels) || (with_phase_ && !phase_.fold(k, pixels))) {
        return false;
    }
    ++folded_;
    fold_ms_ += milliseconds_between(start, Clock::now());
    return true;
}

bool ScanPipeline::measure(ScanReport& report) {
    if (folded_ != frame_count()) {
        return false;
    }
    const Clock::time_point start = Clock::now();
    if (!stripes_.finish()) {
        return false;
    }
    const std::span<const float> sx = stripes_.projector_x();
    const std::span<const float> sy = stripes_.projector_y();
    std::copy(sx.begin(), sx.end(), projector_x_.begin());
    std::copy(sy.begin(), sy.end(), projector_y_.begin());
    if (with_phase_ && !phase_.finish(stripes_, projector_x_, projector_y_, status_)) {
        return false;
    }
    const std::span<const std::uint16_t> white = stripes_.white();
    if (!white.empty()) {
        const float scale = 1.0f / static_cast<float>((1 << config_.bit_depth) - 1);
        for (std::size_t i = 0; i < white.size(); ++i) {
            white_[i] = white[i] * scale;
        }
    }
    const Clock::time_point decoded = Clock::now();
    triangulator_.triangulate(projector_x_, projector_y_, method_, camera_cloud_);
    report.valid_points = static_cast<std::uint32_t>(camera_cloud_.valid_count());
    report.timings.decode_ms = static_cast<float>(fold_ms_) + milliseconds_between(start, decoded);
    report.timings.triangulate_ms = milliseconds_between(decoded, Clock::now());
    report.T_base_camera = geom::to_rows(config_.rig.T_base_camera);
    return true;
}

bool ScanPipeline::finish(int part_filter, ScanReport& report) {
    if (!measure(report)) {
        return false;
    }
    const std::span<const std::uint16_t> white = stripes_.white();
    const Clock::time_point triangulated = Clock::now();
    finder_->find(camera_cloud_, white.empty() ? std::span<const float>() : std::span<const float>(white_),
                  config_.rig.T_base_camera, config_.bin, part_filter);
    const Clock::time_point found = Clock::now();
    planner_->plan(*finder_);
    const Clock::time_point planned = Clock::now();

    report.part_filter = static_cast<std::int16_t>(part_filter);
    report.detections = static_cast<std::uint16_t>(finder_->detections().size());
    report.unknown_objects = static_cast<std::uint16_t>(finder_->unknown_objects());
    report.timings.find_ms = milliseconds_between(triangulated, found);
    report.timings.plan_ms = milliseconds_between(found, planned);

    report.rejected = {};
    for (const pick::PickCandidate& c : planner_->rejected()) {
        std::uint16_t& count = report.rejected[static_cast<std::size_t>(c.reason)];
        count = static_cast<std::uint16_t>(std::min<int>(count + 1, UINT16_MAX));
    }
    const std::span<const pick::PickCandidate> picks = planner_->picks();
    report.pick_count = static_cast<std::uint16_t>(std::min(picks.size(), report.picks.size()));
    for (std::size_t k = 0; k < report.pick_count; ++k) {
        const pick::Detection& d = finder_->detections()[static_cast<std::size_t>(picks[k].detection)];
        copy_pick(picks[k], parts_.parts[static_cast<std::size_t>(d.part)], d.part, report.picks[k]);
    }
    if (report.pick_count > 0) {
        report.outcome = ScanOutcome::picks;
    } else if (report.detections == 0 && report.unknown_objects == 0) {
        report.outcome = ScanOutcome::empty;
    } else {
        report.outcome = ScanOutcome::no_pick;
        report.no_pick_reason = no_pick_reason(planner_->rejected());
    }
    return true;
}

bool ScanPipeline::finish_calibration(const geom::Pose& T_base_flange, ScanReport& report) {
    if (!measure(report)) {
        return false;
    }
    const Clock::time_point triangulated = Clock::now();
    calib::BallSearch search;
    search.predicted_centre = config_.rig.T_base_camera.inverse() * (T_base_flange * config_.ball.flange_offset);
    search.search_radius_mm = config_.ball.search_radius_mm;
    search.radius_mm = config_.ball.radius_mm;
    search.focal_px = config_.rig.camera.fx;
    const calib::BallMeasurement ball = ball_finder_->find(camera_cloud_, search, {});
    report.timings.find_ms = milliseconds_between(triangulated, Clock::now());
    report.outcome = ScanOutcome::ball;
    report.pick_count = 0;
    report.ball.found = ball.found;
    for (int i = 0; i < 3; ++i) {
        report.ball.centre_camera[static_cast<std::size_t>(i)] = ball.centre(i);
    }
    report.ball.fitted_radius_mm = static_cast<float>(ball.fitted_radius_mm);
    report.ball.rms_mm = static_cast<float>(ball.rms_mm);
    report.ball.coverage = static_cast<float>(ball.coverage);
    report.ball.points = static_cast<std::uint32_t>(ball.points);
    return true;
}

}  // namespace binlight::cell
