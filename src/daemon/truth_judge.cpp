#include "daemon/truth_judge.hpp"

#include <cstdio>

#include "drivers/sim/sim_picking.hpp"

namespace binlight::daemon {

geom::Pose tool_pose(const cell::PublishedPick& pick) {
    geom::Pose T_base_tool = geom::Pose::Identity();
    for (int i = 0; i < 3; ++i) {
        T_base_tool.translation()[i] = pick.position[static_cast<std::size_t>(i)];
        for (int j = 0; j < 3; ++j) {
            T_base_tool.linear()(i, j) = pick.rotation[static_cast<std::size_t>(3 * i + j)];
        }
    }
    return T_base_tool;
}

std::optional<int> TruthJudge::judge(const sim::SimWorld& world, const cell::PublishedPick& pick) {
    const pick::PartModel& part = parts_.parts[static_cast<std::size_t>(pick.part_index)];
    const pick::GraspModel& grasp = part.grasps[pick.grasp];
    const pick::GripperModel& gripper = grippers_.grippers[grasp.gripper_index];
    const geom::Pose T_base_tool = tool_pose(pick);
    const sim::PickJudgment judgment = sim::judge_pick(world.parts(), world.scene().bin, T_base_tool, grasp, gripper);
    const Eigen::Vector3d p = T_base_tool.translation();
    if (judgment.outcome != sim::PickOutcome::held) {
        failed_.fetch_add(1, std::memory_order_relaxed);
        std::fprintf(stderr, "sim: %s (%s) at (%.1f, %.1f, %.1f): NOT HELD: %s\n", part.name.c_str(),
                     grasp.name.c_str(), p.x(), p.y(), p.z(), sim::pick_outcome_name(judgment.outcome));
        return std::nullopt;
    }
    const sim::PlacedPart& taken = world.parts()[static_cast<std::size_t>(judgment.part)];
    const std::string& true_name = world.scene().parts[static_cast<std::size_t>(taken.template_index)].name;
    if (true_name != part.name) {
        // Held, but not the part the cell said: the robot now carries a
        // part of another kind.
        failed_.fetch_add(1, std::memory_order_relaxed);
        std::fprintf(stderr, "sim: %s (%s) at (%.1f, %.1f, %.1f): WRONG PART: held a %s\n", part.name.c_str(),
                     grasp.name.c_str(), p.x(), p.y(), p.z(), true_name.c_str());
        return taken.id;
    }
    held_.fetch_add(1, std::memory_order_relaxed);
    return taken.id;
}

}  // namespace binlight::daemon
