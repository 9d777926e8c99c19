#pragma once
// From detected parts to the ordered picks a robot may execute:
//
//   1. candidates: each grasp of each detected part's model, placed on the
//      side the camera sees (pick/part_model.hpp says how), over the part's
//      symmetry;
//   2. checks, in this order, the first that fails is the candidate's
//      reason: the detection must be complete (its pose fixed), the approach
//      within the gripper's angle from vertical (REACH), the gripper and its
//      approach path clear of the bin, of the other detected parts and of
//      every cloud point that is not the grasped surface (COLLISION);
//   3. per part its best candidate; parts ordered by the configured rule
//      (highest first by default, as planar bin picking and Roboscan do:
//      the top of the pile is the least occluded).
//
// Nothing is allocated after construction.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "cloud/bin_model.hpp"
#include "pick/collision.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_finder.hpp"
#include "pick/part_model.hpp"

namespace binlight::pick {

enum class PickOrder : std::uint8_t { highest, bin_centre, score };

struct PickParams {
    PickOrder order = PickOrder::highest;
    double clearance_mm = 1.0;  // every gripper solid grows by this
    // A few stray points (mixed pixels at edges) are no collision.
    int max_colliding_points = 3;
    int side_heights = 3;  // placements along the axis of a side grasp
    // A side pinch on a leaning shaft that no grasp square to its surface
    // can take is tried with the approach turned about the closing
    // direction towards straight down, by up to this much (a wall or a
    // neighbour on the side the surface normal leans to).
    double max_pinch_pitch_deg = 30.0;
    // Parts whose centre lies this close to a picked one are disturbed
    // (not offered again from the same scan).
    double disturbed_radius_mm = 60.0;
    int max_candidates = 1024;
};

enum class RejectReason : std::uint8_t { none, incomplete, reach, collision_bin, collision_part, collision_cloud };
const char* reject_reason_name(RejectReason reason);

struct PickCandidate {
    int detection = -1;
    int grasp = -1;  // index into the part model's grasps
    Eigen::Isometry3d T_base_tool = Eigen::Isometry3d::Identity();
    double score = 0.0;
    RejectReason reason = RejectReason::none;
    int colliding_points = 0;
    int colliding_part = -1;                                // the detection hit, for collision_part
    Eigen::Vector3d part_centre = Eigen::Vector3d::Zero();  // the detection's origin, base frame
};

class PickPlanner {
public:
    // `max_points`: the largest working cloud the finder hands over.
    PickPlanner(const PartLibrary& parts, const GripperLibrary& grippers, std::size_t max_points,
                const PickParams& params = {});

    // Candidates and picks for the finder's latest detections.
    void plan(const PartFinder& finder);

    // Accepted, one per part, in pick order.
    std::span<const PickCandidate> picks() const { return {picks_.data(), pick_count_}; }
    // Every candidate that failed a check, with its reason.
    std::span<const PickCandidate> rejected() const { return {rejected_.data(), rejected_count_}; }

    // The cell after DONE <pick> OK: that part is gone and the parts near
    // it may have moved. Returns how many picks are now disturbed.
    int mark_picked(std::size_t pick);
    // Offered again? False once picked or disturbed.
    bool available(std::size_t pick) const { return pick < pick_count_ && !used_[pick]; }

private:
    // Every grasp of the detection's part at its placements; with
    // `pitched_pass`, only side pinches, turned towards straight down.
    void consider_grasps(const PartFinder& finder, int detection, bool pitched_pass, PickCandidate& best);
    void consider(const PartFinder& finder, int detection, int grasp, const Eigen::Isometry3d& T_base_part,
                  const GraspPlacement& placement, PickCandidate& best);
    void index_cloud(const cloud::OrganisedCloud& cloud);
    // The cloud points inside the axis-aligned bounds of any solid.
    void gather_near(const cloud::OrganisedCloud& cloud, const GripperSolids& solids);

    const PartLibrary& parts_;
    const GripperLibrary& grippers_;
    PickParams params_;
    std::vector<PickCandidate> picks_;
    std::vector<PickCandidate> rejected_;
    std::vector<std::uint8_t> used_;
    std::vector<DetectedPart> others_;
    std::vector<cloud::Point3f> near_points_;  // the cloud points near one candidate
    // The working cloud's points by cell of a grid over base x, y.
    std::vector<std::int32_t> cell_start_;
    std::vector<std::int32_t> cell_fill_;
    std::vector<std::int32_t> cell_points_;
    Eigen::Vector2d grid_origin_ = Eigen::Vector2d::Zero();
    double cell_mm_ = 10.0;
    int grid_x_ = 0;
    int grid_y_ = 0;
    std::size_t pick_count_ = 0;
    std::size_t rejected_count_ = 0;
    int candidates_ = 0;
    BinPlanes bin_planes_{};
    Eigen::Vector3d bin_centre_ = Eigen::Vector3d::Zero();
};

}  // namespace binlight::pick
