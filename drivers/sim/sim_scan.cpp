#include "drivers/sim/sim_scan.hpp"

#include <memory>
#include <span>
#include <stdexcept>

#include "light/phase_decoder.hpp"
#include "light/stripe_decoder.hpp"
#include "light/triangulator.hpp"

namespace binlight::sim {
namespace {

// A triangulator's per-pixel tables take longer to build than a burst to
// decode; the scans of one rig (every bin of an evaluation) share them.
const light::Triangulator& triangulator_for(const geom::RigCalibration& rig) {
    thread_local std::unique_ptr<light::Triangulator> cached;
    const auto same = [&rig](const geom::RigCalibration& other) {
        return other.camera == rig.camera && other.projector == rig.projector &&
               other.T_camera_projector.matrix() == rig.T_camera_projector.matrix() &&
               other.T_base_camera.matrix() == rig.T_base_camera.matrix();
    };
    if (!cached || !same(cached->rig())) {
        cached = std::make_unique<light::Triangulator>(rig);
    }
    return *cached;
}

}  // namespace

light::PatternSetSpec precise_pattern_set() {
    light::PatternSetSpec set;
    set.codec = "gray+phase";
    set.gray_bits = 10;
    set.phase_steps = 4;
    set.phase_period_px = 6.0;
    return set;
}

SimScan scan_simulated(const SimWorld& world, const light::PatternSetSpec& set) {
    const geom::LensModel& projector = world.rig().projector;
    const SurfaceMap& surface = world.surface();
    const int bit_depth = world.scene().sensor.bit_depth;
    const std::vector<light::PatternSpec> sequence = light::build_sequence(set, projector.width, projector.height);
    light::StripeDecoder stripes(sequence, surface.width, surface.height, bit_depth, {},
                                 {projector.width, projector.height});
    const bool with_phase = set.codec == "gray+phase";
    light::PhaseDecoder phase(sequence, surface.width, surface.height, bit_depth);
    const std::size_t pixels = static_cast<std::size_t>(surface.width) * surface.height;
    std::vector<std::uint8_t> pattern(static_cast<std::size_t>(projector.width) * projector.height);
    std::vector<std::uint16_t> frame(pixels);
    FrameRenderer renderer(world);
    SimScan scan;
    scan.white.assign(pixels, 0.0f);
    const float full_scale = static_cast<float>((1 << bit_depth) - 1);
    stripes.begin();
    phase.begin();
    for (std::size_t k = 0; k < sequence.size(); ++k) {
        light::render_pattern(sequence[k], projector.width, projector.height, pattern);
        renderer.render(pattern, k + 1, std::span<std::uint16_t>(frame));
        if (!stripes.fold(static_cast<int>(k), frame) || (with_phase && !phase.fold(static_cast<int>(k), frame))) {
            throw std::runtime_error("scan_simulated: frame " + std::to_string(k) + " did not fold");
        }
    }
    if (!stripes.finish()) {
        throw std::runtime_error("scan_simulated: the stripes did not decode");
    }
    const std::span<const std::uint16_t> white = stripes.white();
    for (std::size_t i = 0; i < white.size(); ++i) {
        scan.white[i] = white[i] / full_scale;
    }
    std::vector<float> projector_x(stripes.projector_x().begin(), stripes.projector_x().end());
    std::vector<float> projector_y(stripes.projector_y().begin(), stripes.projector_y().end());
    if (with_phase) {
        std::vector<light::PixelStatus> status(pixels);
        if (!phase.finish(stripes, projector_x, projector_y, status)) {
            throw std::runtime_error("scan_simulated: the phase did not decode");
        }
    }
    scan.camera_cloud = cloud::OrganisedCloud(surface.width, surface.height);
    triangulator_for(world.rig())
        .triangulate(projector_x, projector_y,
                     set.columns ? light::TriangulationMethod::column : light::TriangulationMethod::row,
                     scan.camera_cloud);
    scan.valid_points = static_cast<int>(scan.camera_cloud.valid_count());
    return scan;
}

}  // namespace binlight::sim
