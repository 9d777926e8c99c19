#pragma once
// One scan from frames to a pick list, as the processing worker runs it:
// each frame folded into the decoders as it arrives, then after the last
// one the finishing work, triangulation, the part finder and the pick
// planner, and a ScanReport. Everything is sized in the constructor from
// the cell's configuration; a scan allocates only what the fitting stages
// document (docs/fitting.md). No threads, no devices: the same class runs
// in the daemon, the tests and the tools.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "calib/ball_finder.hpp"
#include "cell/scan_report.hpp"
#include "cloud/bin_model.hpp"
#include "cloud/organised_cloud.hpp"
#include "geom/rig.hpp"
#include "light/pattern.hpp"
#include "light/phase_decoder.hpp"
#include "light/stripe_decoder.hpp"
#include "light/triangulator.hpp"
#include "pick/part_finder.hpp"
#include "pick/pick_planner.hpp"

namespace binlight::cell {

// The calibration ball on the robot's tool (CAL ADD).
struct CalibrationBall {
    double radius_mm = 25.0;
    Eigen::Vector3d flange_offset{0.0, 80.0, 120.0};  // the drawing's: where to look
    double search_radius_mm = 100.0;
};

struct ScanPipelineConfig {
    geom::RigCalibration rig;
    light::PatternSetSpec patterns;
    int bit_depth = 8;  // of the camera frames
    cloud::BinGeometry bin;
    pick::PartFinderParams finder;
    pick::PickParams picks;
    CalibrationBall ball;
};

class ScanPipeline {
public:
    // The libraries must outlive the pipeline. Throws std::invalid_argument
    // for a pattern set that does not decode (start-up only).
    ScanPipeline(const ScanPipelineConfig& config, const pick::PartLibrary& parts,
                 const pick::GripperLibrary& grippers);
    ~ScanPipeline();

    std::uint32_t frame_count() const { return static_cast<std::uint32_t>(sequence_.size()); }
    const std::vector<light::PatternSpec>& sequence() const { return sequence_; }
    int width() const { return config_.rig.camera.width; }
    int height() const { return config_.rig.camera.height; }

    // Starts a scan; frames must then come in sequence order.
    void begin();
    // False when the frame is not the one expected next (or its size is
    // wrong): the burst is inconsistent and must not be finished.
    [[nodiscard]] bool fold(std::uint32_t frame, std::span<const std::uint8_t> pixels);
    [[nodiscard]] bool fold(std::uint32_t frame, std::span<const std::uint16_t> pixels);
    std::uint32_t frames_folded() const { return folded_; }

    // After the last frame: the cloud, the parts and the picks into
    // `report` (its scan id and cycle timing are the caller's). False when
    // frames are missing. `part_filter`: a library index, -1 for all.
    [[nodiscard]] bool finish(int part_filter, ScanReport& report);
    // After the last frame of a calibration capture, with the robot's
    // flange at T_base_flange: the cloud and the ball into `report`
    // (outcome ball), looked for where the current calibration puts it.
    [[nodiscard]] bool finish_calibration(const geom::Pose& T_base_flange, ScanReport& report);

    // The camera's pose in the robot base frame, for the scans begun after
    // (CAL SOLVE).
    void set_base_camera(const geom::Pose& T_base_camera) { config_.rig.T_base_camera = T_base_camera; }
    const geom::Pose& base_camera() const { return config_.rig.T_base_camera; }

    // The latest scan's products, for the diagnostic socket and tests.
    const cloud::OrganisedCloud& camera_cloud() const { return camera_cloud_; }
    std::span<const float> white() const { return white_; }
    const pick::PartFinder& finder() const { return *finder_; }
    const pick::PickPlanner& planner() const { return *planner_; }

private:
    template <typename Pixel>
    bool fold_pixels(std::uint32_t frame, std::span<const Pixel> pixels);
    // Decoding and triangulation after the last frame, and their share of
    // the report; false when frames are missing or do not decode.
    bool measure(ScanReport& report);

    ScanPipelineConfig config_;
    const pick::PartLibrary& parts_;
    std::vector<light::PatternSpec> sequence_;
    bool with_phase_ = false;
    light::TriangulationMethod method_ = light::TriangulationMethod::column;
    light::StripeDecoder stripes_;
    light::PhaseDecoder phase_;
    light::Triangulator triangulator_;
    std::vector<float> projector_x_;
    std::vector<float> projector_y_;
    std::vector<light::PixelStatus> status_;
    std::vector<float> white_;
    cloud::OrganisedCloud camera_cloud_;
    std::unique_ptr<pick::PartFinder> finder_;
    std::unique_ptr<pick::PickPlanner> planner_;
    std::unique_ptr<calib::BallFinder> ball_finder_;
    std::uint32_t folded_ = 0;
    double fold_ms_ = 0.0;
};

}  // namespace binlight::cell
