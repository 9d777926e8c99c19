#include "daemon/replay_cell.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "capture/capture.hpp"
#include "drivers/sim/scene.hpp"
#include "util/config_reader.hpp"

namespace binlight::daemon {

namespace fs = std::filesystem;

namespace {

// The world a simulated capture was rendered from, rebuilt from its
// scene.toml, if it reproduces the capture's truth.json; null otherwise (a
// recorded capture, or a world the robot's picks had changed).
std::unique_ptr<sim::SimWorld> truth_world(const replay::ReplayCapture& capture) {
    const fs::path folder = capture.manifest_file.parent_path();
    if (capture.manifest.truth.empty() || !fs::is_regular_file(folder / "scene.toml")) {
        return nullptr;
    }
    const std::string scene_file = (folder / "scene.toml").string();
    auto world = std::make_unique<sim::SimWorld>(sim::load_scene_table(parse_toml_file(scene_file), scene_file));
    const capture::Truth truth = capture::read_truth(folder / capture.manifest.truth);
    bool same = truth.parts.size() == world->parts().size();
    for (std::size_t k = 0; same && k < truth.parts.size(); ++k) {
        const geom::Pose& recorded = truth.parts[k].T_base_part;
        const geom::Pose& rebuilt = world->parts()[k].T_base_part;
        same = (recorded.translation() - rebuilt.translation()).norm() < 0.01;
    }
    if (!same) {
        std::fprintf(stderr, "replay: %s: scene.toml does not rebuild truth.json; its picks are not judged\n",
                     folder.string().c_str());
        return nullptr;
    }
    return world;
}

}  // namespace

ReplayCell::ReplayCell(const cell::CellConfig& config, const pick::PartLibrary& parts,
                       const pick::GripperLibrary& grippers, hal::Clock& clock)
    : judge_(parts, grippers) {
    const std::string where = config.file + ": camera.replay: ";
    try {
        captures_ = replay::load_replay_captures(config.camera.replay);
        const replay::ReplayCapture& first = captures_.front();
        if (first.manifest.calibration.empty()) {
            throw ConfigError(where + first.manifest_file.string() + " has no calibration to triangulate with");
        }
        rig_ = capture::load_calibration(first.manifest_file, first.manifest);
    } catch (const capture::CaptureError& e) {
        throw ConfigError(where + e.what());
    }
    const std::vector<light::PatternSpec> sequence =
        light::build_sequence(config.patterns, rig_.projector.width, rig_.projector.height);
    if (sequence != capture::pattern_sequence(captures_.front().manifest)) {
        throw ConfigError(where + captures_.front().manifest_file.string() + ": its " +
                          std::to_string(captures_.front().manifest.frames.size()) +
                          " frames are not the configured [patterns] sequence of " + std::to_string(sequence.size()) +
                          "; set [patterns] as the capture's manifest does");
    }
    for (const replay::ReplayCapture& capture : captures_) {
        truth_.push_back(truth_world(capture));
    }
    projector_ = std::make_unique<sim::SimProjector>(rig_.projector.width, rig_.projector.height);
    load_pattern_sequence(*projector_, config.patterns, rig_.projector);
    camera_ = std::make_unique<replay::ReplayCamera>(captures_, *projector_, clock);
    hal::CameraSettings settings = camera_->settings();
    settings.trigger = hal::TriggerSource::line;
    if (camera_->configure(settings) != hal::Status::ok) {
        throw ConfigError(where + "the replay camera refuses the capture's frame size");
    }
    lines_ = std::make_unique<replay::ReplayTriggerLines>(*camera_, *projector_, clock);
    std::fprintf(stderr, "replay: %zu capture(s) from %s, %zu with truth to judge picks\n", captures_.size(),
                 config.camera.replay.string().c_str(),
                 static_cast<std::size_t>(
                     std::count_if(truth_.begin(), truth_.end(), [](const auto& w) { return w != nullptr; })));
}

void ReplayCell::picked(const cell::PublishedPick& pick) {
    if (!picks_.push(pick)) {
        std::fprintf(stderr, "replay: more than %zu picks between two scans; one was not judged\n", picks_.capacity());
    }
}

void ReplayCell::before_burst(std::uint32_t, const geom::Pose*) {
    // The picks come from the scan of the capture played last. As on the
    // simulated cell, a part the gripper held is gone for the picks after
    // it; the next scan replays its capture afresh.
    const sim::SimWorld* truth = truth_[camera_->playing()].get();
    std::optional<sim::SimWorld> world;
    cell::PublishedPick pick;
    while (picks_.pop(pick)) {
        if (truth == nullptr) {
            unjudged_.fetch_add(1, std::memory_order_relaxed);
            continue;
        }
        const sim::SimWorld& now = world ? *world : *truth;
        if (const std::optional<int> taken = judge_.judge(now, pick)) {
            world = now.without_part(*taken);
        }
    }
}

void ReplayCell::print_summary(std::FILE* out) const {
    std::fprintf(out, "replay: %d picks held, %d not held or wrong, %d without truth to judge them\n", judge_.held(),
                 judge_.failed(), unjudged_.load(std::memory_order_relaxed));
}

}  // namespace binlight::daemon
