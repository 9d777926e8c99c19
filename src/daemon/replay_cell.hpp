#pragma once
// The replay cell: captures (recorded by `binlight save`/`record`, or
// simulated) played through the daemon by the replay camera, one capture
// per scan in name order, wrapping. The rig calibration is the first
// capture's. Simulated captures carry their scene: DONE OK picks of their
// scans are judged against its truth, as on the simulated cell, but the
// recorded frames do not change.

#include <memory>
#include <vector>

#include "cell/spsc_ring.hpp"
#include "daemon/cell_devices.hpp"
#include "daemon/truth_judge.hpp"
#include "drivers/replay/replay_camera.hpp"
#include "drivers/sim/sim_devices.hpp"
#include "drivers/sim/world.hpp"

namespace binlight::daemon {

class ReplayCell final : public CellDevices {
public:
    // Reads every frame of config.camera.replay and checks it against the
    // configured patterns. Throws ConfigError naming the capture.
    ReplayCell(const cell::CellConfig& config, const pick::PartLibrary& parts, const pick::GripperLibrary& grippers,
               hal::Clock& clock);

    const geom::RigCalibration& rig() const override { return rig_; }
    int bit_depth() const override { return captures_.front().manifest.bit_depth; }
    hal::Camera& camera() override { return *camera_; }
    hal::PatternProjector& projector() override { return *projector_; }
    hal::TriggerLines& lines() override { return *lines_; }
    bool acquisition_computes() const override { return false; }
    void picked(const cell::PublishedPick& pick) override;
    // The picks of the scan just played are judged on its capture's truth.
    void before_burst(std::uint32_t ticket, const geom::Pose* ball_flange) override;
    void print_summary(std::FILE* out) const override;

    std::size_t capture_count() const { return captures_.size(); }

private:
    std::vector<replay::ReplayCapture> captures_;
    geom::RigCalibration rig_;
    // Per capture: its simulated world, or null for a recorded capture.
    std::vector<std::unique_ptr<sim::SimWorld>> truth_;
    std::unique_ptr<sim::SimProjector> projector_;
    std::unique_ptr<replay::ReplayCamera> camera_;
    std::unique_ptr<replay::ReplayTriggerLines> lines_;
    TruthJudge judge_;
    cell::SpscRing<cell::PublishedPick, 64> picks_;
    std::atomic<int> unjudged_{0};
};

}  // namespace binlight::daemon
