#pragma once
// A pick the robot reported done, judged against a simulated world's
// truth as the gripper's sensor would: held, or why not (wrong part, cup
// off the surface, fingers miss, gripper hits the bin or another part).
// Used by the simulated cell and by the replay of simulated captures.

#include <atomic>
#include <optional>

#include "cell/scan_report.hpp"
#include "drivers/sim/world.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_model.hpp"

namespace binlight::daemon {

class TruthJudge {
public:
    TruthJudge(const pick::PartLibrary& parts, const pick::GripperLibrary& grippers)
        : parts_(parts), grippers_(grippers) {}

    // The id of the part the gripper holds, nothing when it holds none.
    // held() counts picks of the part the cell named; failed() the rest,
    // each logged with its reason (a wrong part is held, yet failed).
    std::optional<int> judge(const sim::SimWorld& world, const cell::PublishedPick& pick);

    int held() const { return held_.load(std::memory_order_relaxed); }
    int failed() const { return failed_.load(std::memory_order_relaxed); }

private:
    const pick::PartLibrary& parts_;
    const pick::GripperLibrary& grippers_;
    std::atomic<int> held_{0};
    std::atomic<int> failed_{0};
};

// The tool pose of a published pick, in the robot base frame.
geom::Pose tool_pose(const cell::PublishedPick& pick);

}  // namespace binlight::daemon
