#pragma once
// The simulated cell's devices, wired for the daemon: the world from the
// configured scene, the simulated projector loaded with the cell's
// pattern sequence, the simulated camera and trigger lines on the cell's
// real clock. The robot's picks act on the world: each DONE OK is judged
// against the truth (what the gripper's sensor would say) and a held part
// leaves the bin, the pile settling, before the next burst. For a
// calibration capture the robot's tool holds the ball over the bin. The
// cell may be told a camera pose off from the truth (sim.camera_pose_error):
// an uncalibrated camera, which CAL puts right. Configured scans stall the
// camera part-way, for fault tests.

#include <atomic>
#include <memory>
#include <optional>

#include "cell/spsc_ring.hpp"
#include "daemon/cell_devices.hpp"
#include "daemon/truth_judge.hpp"
#include "drivers/sim/sim_devices.hpp"
#include "drivers/sim/stalling_camera.hpp"
#include "drivers/sim/world.hpp"

namespace binlight::daemon {

class SimCell final : public CellDevices {
public:
    // Builds the world (the pile is dropped and ray-cast: about a second)
    // and loads the projector. Throws with the reason.
    SimCell(const cell::CellConfig& config, const pick::PartLibrary& parts, const pick::GripperLibrary& grippers,
            hal::Clock& clock);

    // What the cell believes: the truth but for camera_pose_error.
    const geom::RigCalibration& rig() const override { return believed_rig_; }
    int bit_depth() const override { return world_->scene().sensor.bit_depth; }
    hal::Camera& camera() override { return *stalling_; }
    hal::PatternProjector& projector() override { return *projector_; }
    hal::TriggerLines& lines() override { return *lines_; }
    bool acquisition_computes() const override { return true; }
    void picked(const cell::PublishedPick& pick) override;
    // The reported picks act on the world; the configured camera stalls.
    void before_burst(std::uint32_t ticket, const geom::Pose* ball_flange) override;
    void print_summary(std::FILE* out) const override;

private:
    std::unique_ptr<sim::SimWorld> world_;
    // The world without the calibration tool while the tool is in it.
    std::optional<sim::SimWorld> without_tool_;
    geom::RigCalibration believed_rig_;
    Eigen::Vector3d ball_offset_ = Eigen::Vector3d::Zero();
    double ball_radius_mm_ = 0.0;
    double robot_accuracy_mm_ = 0.0;
    std::uint64_t seed_ = 0;
    std::unique_ptr<sim::SimProjector> projector_;
    std::unique_ptr<sim::SimCamera> camera_;
    std::unique_ptr<sim::SimTriggerLines> lines_;
    std::unique_ptr<sim::StallingCamera> stalling_;
    std::vector<std::uint32_t> stall_scans_;
    std::uint32_t stall_after_frames_ = 0;
    TruthJudge judge_;
    cell::SpscRing<cell::PublishedPick, 64> picks_;
    std::atomic<std::size_t> parts_left_{0};
};

// The scene the simulated cell renders: the config's scene file with its
// overrides, seed and pattern sequence.
sim::SceneConfig simulated_scene(const cell::CellConfig& config);

}  // namespace binlight::daemon
