#pragma once
// The devices a daemon drives, chosen by the config's camera.driver: the
// simulated cell (a world rendered as the scan runs, which the robot's
// picks change), the replay cell (captures played back) or the real cell
// (an Aravis camera and a GPIO-stepped DLP projector). Each hands
// the runtime the hal/ camera, projector and trigger lines, and the rig
// calibration the pipeline triangulates with.

#include <cstdio>
#include <memory>

#include "cell/cell_config.hpp"
#include "cell/scan_report.hpp"
#include "geom/rig.hpp"
#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/projector.hpp"
#include "light/pattern.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_model.hpp"

namespace binlight::daemon {

class CellDevices {
public:
    virtual ~CellDevices() = default;

    virtual const geom::RigCalibration& rig() const = 0;
    virtual int bit_depth() const = 0;
    virtual hal::Camera& camera() = 0;
    virtual hal::PatternProjector& projector() = 0;
    virtual hal::TriggerLines& lines() = 0;
    // Whether acquisition computes (renders) rather than waits on a device:
    // such a thread must not run at SCHED_FIFO.
    virtual bool acquisition_computes() const = 0;

    // On the I/O thread: the robot reports a pick done (DONE OK). A real
    // cell's robot takes the part away itself; simulated truth judges it.
    virtual void picked(const cell::PublishedPick& pick) = 0;
    // On the acquisition thread before each burst; `ball_flange` is the
    // robot's flange pose for a calibration capture (the robot holds the
    // calibration ball in view), else null.
    virtual void before_burst(std::uint32_t ticket, const geom::Pose* ball_flange) = 0;
    // At shutdown: what the devices saw of the picks.
    virtual void print_summary(std::FILE* out) const = 0;
};

// Builds the configured devices (start-up: may take seconds, reads files).
// Throws ConfigError or std::runtime_error with the reason.
std::unique_ptr<CellDevices> make_cell_devices(const cell::CellConfig& config, const pick::PartLibrary& parts,
                                               const pick::GripperLibrary& grippers, hal::Clock& clock);

// Loads the config's pattern sequence, rendered for the rig's projector,
// into the projector. Throws when it does not load.
void load_pattern_sequence(hal::PatternProjector& projector, const light::PatternSetSpec& patterns,
                           const geom::LensModel& projector_lens);

}  // namespace binlight::daemon
