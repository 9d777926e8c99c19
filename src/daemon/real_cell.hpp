#pragma once
// The real cell: a GigE Vision / USB3 Vision camera through Aravis
// (camera.driver = "aravis") and a DLP projector stepped through its stored
// pattern sequence by GPIO lines, which also trigger the camera
// (projector.driver = "gpiod"); docs/hardware.md. The rig calibration is
// the file camera.calibration names. Acquisition only waits on devices, so
// it may run at SCHED_FIFO. The robot takes picked parts away itself:
// picked() only counts.

#include <atomic>
#include <memory>

#include "daemon/cell_devices.hpp"

namespace binlight::drivers {
class AravisCamera;
class DlpProjector;
class GpiodLines;
}  // namespace binlight::drivers

namespace binlight::daemon {

class RealCell final : public CellDevices {
public:
    // Reads the calibration, opens and configures the camera, requests the
    // GPIO lines and checks the projector's stored sequence against the
    // configured patterns, in that order. Throws ConfigError (a bad or
    // missing calibration) or std::runtime_error naming the device and why.
    RealCell(const cell::CellConfig& config, hal::Clock& clock);
    ~RealCell() override;

    const geom::RigCalibration& rig() const override { return rig_; }
    int bit_depth() const override { return bit_depth_; }
    hal::Camera& camera() override;
    hal::PatternProjector& projector() override;
    hal::TriggerLines& lines() override;
    bool acquisition_computes() const override { return false; }
    void picked(const cell::PublishedPick& pick) override;
    void before_burst(std::uint32_t ticket, const geom::Pose* ball_flange) override;
    void print_summary(std::FILE* out) const override;

private:
    geom::RigCalibration rig_;
    int bit_depth_ = 8;
    std::unique_ptr<drivers::AravisCamera> camera_;
    std::unique_ptr<drivers::GpiodLines> lines_;
    std::unique_ptr<drivers::DlpProjector> projector_;
    std::atomic<std::uint64_t> picks_{0};
    std::atomic<std::uint64_t> bursts_{0};
};

}  // namespace binlight::daemon
