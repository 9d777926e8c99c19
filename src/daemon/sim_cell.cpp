#include "daemon/sim_cell.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "drivers/sim/random.hpp"
#include "drivers/sim/scene.hpp"
#include "util/config_reader.hpp"

namespace binlight::daemon {

sim::SceneConfig simulated_scene(const cell::CellConfig& config) {
    toml::table document = parse_toml_file(config.sim.scene.string());
    for (const std::string& assignment : config.sim.scene_overrides) {
        apply_override(document, assignment);
    }
    sim::SceneConfig scene = sim::load_scene_table(document, config.sim.scene.string());
    if (config.sim.seed) {
        scene.seed = *config.sim.seed;
    }
    scene.patterns = config.patterns;
    return scene;
}

SimCell::SimCell(const cell::CellConfig& config, const pick::PartLibrary& parts, const pick::GripperLibrary& grippers,
                 hal::Clock& clock)
    : judge_(parts, grippers) {
    world_ = std::make_unique<sim::SimWorld>(simulated_scene(config));
    const geom::RigCalibration& rig = world_->rig();
    projector_ = std::make_unique<sim::SimProjector>(rig.projector.width, rig.projector.height);
    load_pattern_sequence(*projector_, config.patterns, rig.projector);
    camera_ = std::make_unique<sim::SimCamera>(*world_, *projector_, clock);
    hal::CameraSettings settings = camera_->settings();
    settings.trigger = hal::TriggerSource::line;
    settings.exposure_us = config.camera.exposure_us;
    settings.gain_db = config.camera.gain_db;
    if (camera_->configure(settings) != hal::Status::ok) {
        throw std::runtime_error(config.file + ": camera: the simulated camera refuses exposure_us / gain_db");
    }
    lines_ = std::make_unique<sim::SimTriggerLines>(*camera_, *projector_, clock);
    stalling_ = std::make_unique<sim::StallingCamera>(*camera_, clock);
    parts_left_ = world_->parts().size();
    stall_scans_ = config.sim.stall_scans;
    stall_after_frames_ = config.sim.stall_after_frames;
    ball_offset_ = config.sim.ball_offset;
    ball_radius_mm_ = config.calibration.ball_radius_mm;
    robot_accuracy_mm_ = config.sim.robot_accuracy_mm;
    seed_ = world_->scene().seed;

    believed_rig_ = rig;
    const std::array<double, 6>& e = config.sim.camera_pose_error;
    geom::Pose error = geom::Pose::Identity();
    const double deg = 3.14159265358979323846 / 180.0;
    error.linear() = (Eigen::AngleAxisd(e[5] * deg, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(e[4] * deg, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(e[3] * deg, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
    error.translation() = Eigen::Vector3d(e[0], e[1], e[2]);
    believed_rig_.T_base_camera = rig.T_base_camera * error;
}

void SimCell::picked(const cell::PublishedPick& pick) {
    if (!picks_.push(pick)) {
        std::fprintf(stderr, "sim: more than %zu picks between two scans; one was not applied\n", picks_.capacity());
    }
}

void SimCell::before_burst(std::uint32_t ticket, const geom::Pose* ball_flange) {
    // The tool leaves before the robot picks again.
    if (without_tool_) {
        *world_ = std::move(*without_tool_);
        without_tool_.reset();
    }
    cell::PublishedPick pick;
    while (picks_.pop(pick)) {
        // Whatever the gripper holds leaves the bin, the right part or not.
        if (const std::optional<int> taken = judge_.judge(*world_, pick)) {
            *world_ = world_->without_part(*taken);
            parts_left_.store(world_->parts().size(), std::memory_order_relaxed);
        }
    }
    if (ball_flange != nullptr) {
        // The flange stands where the robot says, within its accuracy.
        geom::Pose flange = *ball_flange;
        sim::Random random(sim::Random::mix(seed_, ticket));
        for (int i = 0; i < 3; ++i) {
            flange.translation()(i) += robot_accuracy_mm_ * random.normal();
        }
        without_tool_ = *world_;
        *world_ = world_->with_fixtures(sim::calibration_tool(flange, ball_offset_, ball_radius_mm_));
    }
    if (std::find(stall_scans_.begin(), stall_scans_.end(), ticket) != stall_scans_.end()) {
        stalling_->stall_next_burst_after(stall_after_frames_);
    }
}

void SimCell::print_summary(std::FILE* out) const {
    std::fprintf(out, "sim: %d picks held, %d not held or wrong, %zu parts left in the bin\n", judge_.held(),
                 judge_.failed(), parts_left_.load(std::memory_order_relaxed));
    // What is left, for a technician asking why: where each part lies, how
    // far its axis leans from the vertical, how much of it the camera sees.
    for (std::size_t k = 0; k < world_->parts().size(); ++k) {
        const sim::PlacedPart& part = world_->parts()[k];
        const sim::PartVisibility& seen = world_->visibility()[k];
        const Eigen::Vector3d at = part.T_base_part.translation();
        const double lean_deg =
            std::acos(std::clamp(part.T_base_part.linear().col(2).z(), -1.0, 1.0)) * 180.0 / 3.14159265358979;
        std::fprintf(out,
                     "sim: left: part %d (%s) at x %.1f y %.1f z %.1f, axis %.0f deg from vertical, %d of %d pixels "
                     "visible, %d lit\n",
                     part.id, world_->scene().parts[static_cast<std::size_t>(part.template_index)].name.c_str(), at.x(),
                     at.y(), at.z(), lean_deg, seen.visible_pixels, seen.silhouette_pixels, seen.lit_pixels);
    }
}

}  // namespace binlight::daemon
