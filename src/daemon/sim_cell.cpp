#include "daemon/sim_cell.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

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
}

void SimCell::picked(const cell::PublishedPick& pick) {
    if (!picks_.push(pick)) {
        std::fprintf(stderr, "sim: more than %zu picks between two scans; one was not applied\n", picks_.capacity());
    }
}

void SimCell::before_burst(std::uint32_t ticket) {
    cell::PublishedPick pick;
    while (picks_.pop(pick)) {
        // Whatever the gripper holds leaves the bin, the right part or not.
        if (const std::optional<int> taken = judge_.judge(*world_, pick)) {
            *world_ = world_->without_part(*taken);
            parts_left_.store(world_->parts().size(), std::memory_order_relaxed);
        }
    }
    if (std::find(stall_scans_.begin(), stall_scans_.end(), ticket) != stall_scans_.end()) {
        stalling_->stall_next_burst_after(stall_after_frames_);
    }
}

void SimCell::print_summary(std::FILE* out) const {
    std::fprintf(out, "sim: %d picks held, %d not held or wrong, %zu parts left in the bin\n", judge_.held(),
                 judge_.failed(), parts_left_.load(std::memory_order_relaxed));
}

}  // namespace binlight::daemon
