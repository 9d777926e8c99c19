#include "daemon/cell_devices.hpp"

#include <stdexcept>
#include <vector>

#include "daemon/real_cell.hpp"
#include "daemon/replay_cell.hpp"
#include "daemon/sim_cell.hpp"

namespace binlight::daemon {

std::unique_ptr<CellDevices> make_cell_devices(const cell::CellConfig& config, const pick::PartLibrary& parts,
                                               const pick::GripperLibrary& grippers, hal::Clock& clock) {
    if (config.camera.driver == "aravis") {
        return std::make_unique<RealCell>(config, clock);
    }
    if (config.camera.driver == "replay") {
        return std::make_unique<ReplayCell>(config, parts, grippers, clock);
    }
    return std::make_unique<SimCell>(config, parts, grippers, clock);
}

void load_pattern_sequence(hal::PatternProjector& projector, const light::PatternSetSpec& patterns,
                           const geom::LensModel& projector_lens) {
    const std::vector<light::PatternSpec> sequence =
        light::build_sequence(patterns, projector_lens.width, projector_lens.height);
    const std::size_t image_bytes = static_cast<std::size_t>(projector_lens.width) * projector_lens.height;
    std::vector<std::uint8_t> images(image_bytes * sequence.size());
    std::vector<hal::PatternImage> loaded;
    const light::PatternRenderer renderer(projector_lens);
    for (std::size_t k = 0; k < sequence.size(); ++k) {
        const std::span<std::uint8_t> image(images.data() + k * image_bytes, image_bytes);
        renderer.render(sequence[k], image);
        loaded.push_back({image});
    }
    if (projector.load(loaded) != hal::Status::ok) {
        throw std::runtime_error("projector: the pattern sequence does not load");
    }
}

}  // namespace binlight::daemon
