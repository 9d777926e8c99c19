#pragma once
// The gripper as solids, and what it must not touch: the cloud, the bin and
// the other detected parts. Everything here after gripper_solids() is on the
// cycle path: no allocation, no exceptions.
//
// Solids. A gripper is a few convex pieces in its tool frame (tool z along
// the approach into the part, origin at the TCP; pick/gripper_model.hpp):
//   suction   cup: cylinder of the cup radius over z in [-cup_height, 0];
//             body: cylinder of the body radius over the body length above it
//   parallel  two fingers: boxes (thickness along x, width along y, length
//             along z) whose inner faces are `opening` apart and whose tips
//             reach tip_depth past the TCP; palm: a box above them
// The approach is a straight move along tool z, so the volume a piece sweeps
// on it is the same cylinder or box, longer by the approach distance at the
// back: each solid below is the piece together with its path. Every solid is
// grown by the clearance on every side.
//
// Tests. Points: exact per solid. Bin: the floor exactly; the walls only
// where a solid is below their top edge (cylinders taken as their
// circumscribed 16-sided prisms, up to 2 % of the radius too large). Other
// parts: an exact convex-convex test (GJK on support functions) against each
// part's own primitive, shafts section by section, which is the tightest
// conservative bounding shape there is.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include <Eigen/Core>

#include "cloud/bin_model.hpp"
#include "cloud/organised_cloud.hpp"
#include "geom/pose.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_shape.hpp"

namespace binlight::pick {

enum class SolidKind : std::uint8_t { cylinder, box };

// One convex piece in the base frame. Its own frame: origin at the centre,
// a cylinder's axis along z.
struct GripperSolid {
    SolidKind kind = SolidKind::box;
    geom::Pose T_base_solid = geom::Pose::Identity();
    // box: half the edge lengths along x, y, z; cylinder: radius, radius,
    // half the length.
    Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
    // For the per-point test: q = R_solid_base * p + t_solid_base.
    Eigen::Matrix3f R_solid_base = Eigen::Matrix3f::Identity();
    Eigen::Vector3f t_solid_base = Eigen::Vector3f::Zero();
};

inline constexpr std::size_t kMaxGripperSolids = 4;

struct GripperSolidParams {
    // Length of the straight approach path behind the grasp, mm; 0: the
    // gripper at the grasp only.
    double approach_mm = 0.0;
    // Parallel grippers: the fingers' inner faces apart during the approach
    // (the part's width plus twice the open clearance), clamped to the
    // gripper's opening range.
    double opening_mm = 0.0;
    // Every solid grows by this on every side, mm.
    double clearance_mm = 1.0;
};

struct GripperSolids {
    std::array<GripperSolid, kMaxGripperSolids> solids{};
    std::size_t count = 0;
    geom::Pose T_base_tool = geom::Pose::Identity();
    // A sphere holding every solid, to reject far parts early.
    Eigen::Vector3d bound_centre = Eigen::Vector3d::Zero();
    double bound_radius = 0.0;
    // The box holding every solid in the tool frame, to reject far points
    // early: the gripper is a column along tool z, far slimmer than its
    // bounding sphere. p_tool = R_tool_base * p + t_tool_base.
    Eigen::Matrix3f R_tool_base = Eigen::Matrix3f::Identity();
    Eigen::Vector3f t_tool_base = Eigen::Vector3f::Zero();
    Eigen::Vector3f tool_box_min = Eigen::Vector3f::Zero();
    Eigen::Vector3f tool_box_max = Eigen::Vector3f::Zero();
};

GripperSolids gripper_solids(const GripperModel& gripper, const geom::Pose& T_base_tool,
                             const GripperSolidParams& params);

// The opening a parallel gripper approaches with for a part `width_mm` wide.
double approach_opening_mm(const GripperModel& gripper, double width_mm);

// Cloud points that belong to the grasped part where the gripper touches
// it, and so are not obstacles.
struct ContactIgnore {
    // Points within `radius_mm` of the tool axis that lie less than
    // `margin_mm` before the contact plane (tool z > -margin_mm) or beyond
    // it; radius 0: none. For suction: the cup radius (plus clearance) and
    // the bellows' compliance.
    double radius_mm = 0.0;
    double margin_mm = 0.0;
    // One byte per point, nonzero: not counted (the target's segment, say).
    // Empty: no mask. A mask shorter than the points covers only its length.
    std::span<const std::uint8_t> mask{};
};

// Suction: the cup's footprint, as above; parallel: nothing (the part lies
// between the fingers, outside every solid).
ContactIgnore contact_ignore(const GripperModel& gripper, const GripperSolidParams& params);

// How many valid points (base frame; NaN z = no point) lie inside any solid
// and are not ignored.
std::size_t count_points_in_gripper(const GripperSolids& solids, std::span<const cloud::Point3f> points,
                                    const ContactIgnore& ignore = {});

// A plane with its normal towards the inside of the bin: distance(p) >= 0
// inside.
struct BinPlane {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit
    double offset = 0.0;

    double distance(const Eigen::Vector3d& p) const { return normal.dot(p) - offset; }
};

// The bin as planes, from a BinGeometry or from walls found in the data.
// A wall counts only below its top edge, wall_height_mm above the floor
// plane along the floor's normal.
struct BinPlanes {
    BinPlane floor{};
    std::array<BinPlane, 4> walls{};
    double wall_height_mm = 0.0;
};

// Its inside is the box of the inner sizes standing on the floor.
BinPlanes bin_planes(const cloud::BinGeometry& bin);

enum class BinContact : std::uint8_t { none, floor, wall };

// Whether a solid crosses the floor (first) or a wall below its top.
[[nodiscard]] BinContact gripper_hits_bin(const GripperSolids& solids, const BinPlanes& bin);

// Another part found in the bin.
struct DetectedPart {
    PartShape shape{};
    geom::Pose T_base_part = geom::Pose::Identity();
};

// The first part (index into `parts`) a solid intersects, skipping
// `target`, the part being grasped.
[[nodiscard]] std::optional<std::size_t> first_colliding_part(const GripperSolids& solids,
                                                              std::span<const DetectedPart> parts,
                                                              std::optional<std::size_t> target = std::nullopt);

// The angle between tool z and straight down (base -z), degrees: 0 for a
// vertical approach from above, 90 from the side.
double approach_angle_deg(const geom::Pose& T_base_tool);
bool within_approach_angle(const GripperModel& gripper, const geom::Pose& T_base_tool);

}  // namespace binlight::pick
