#pragma once
// Part models, one TOML file per part in firmware_config/parts/ (every key
// in docs/parts.md): the primitive and its nominal dimensions in the part
// frame of pick/part_shape.hpp, how closely a measurement must match them,
// the part's symmetry, the segmentation to find it with, and the grasps the
// robot may use on it. Read at start-up (throws ConfigError naming the file
// and key); the cycle path only reads the structs.
//
// Grasps. Each grasp names a gripper and a region of the part where that
// gripper may take it. The tool frame is the gripper's (pick/gripper_model.hpp):
// z along the approach, into the part; the robot travels `approach_mm`
// straight along tool z to reach the grasp. Regions:
//   point  one TCP position and approach (and, for a pinch, the closing
//          direction and the width) in the part frame;
//   side   anywhere on the lateral surface of a cylinder, cone or shaft,
//          at any angle about the part axis and any height z in
//          [z_min, z_max]: suction on the surface with the approach along
//          the inward normal; a pinch with the TCP on the axis at z, the
//          approach radial and the fingers closing across the axis;
//   faces  suction at the centre of one of the listed flat faces, approach
//          along the face's inward normal.
//
// How candidates are generated from them (the planner, per detected part
// with pose T_base_part, for each grasp in the order of the file):
//   1. Expand the grasp over the part's symmetry: the fitted pose is known
//      only up to it, so every symmetric image of a grasp is as valid as the
//      grasp (half_turns: the identity and the three half-turns; axial: any
//      turn about part z; axial_flip: also a half-turn about part x; full: any
//      rotation, i.e. a point grasp on a sphere moves to wherever its approach
//      points straight down).
//   2. Choose the free parameters so the approach points as nearly straight
//      down (base -z) as possible, which is also the visible side for a
//      camera above the bin: side grasps take the angle about the axis whose
//      surface normal is nearest base +z (a cylinder's top line), then a few
//      heights spread over [z_min, z_max]; faces grasps take the listed faces
//      whose outward normal points up (a plate's upper face, whichever it is).
//   3. T_base_tool = T_base_part * grasp_tool_pose(...); drop candidates whose
//      approach angle exceeds the gripper's limit or whose surface is not
//      seen (suction: measured points under the cup, flat to within the
//      bellows' compliance over min_patch_radius_mm), then check collisions
//      (pick/collision.hpp) and score what is left.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "geom/pose.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_shape.hpp"

namespace binlight::pick {

// The rotations that map the part onto itself, as far as grasping and pose
// comparison are concerned (docs/capture-format.md, "Part frames").
enum class Symmetry : std::uint8_t {
    none,        // every pose distinct
    half_turns,  // the half-turns about part x, y and z (a box)
    axial,       // any turn about part z (a cone, a shaft)
    axial_flip,  // any turn about z and a half-turn about an axis normal to z (a cylinder)
    full,        // any rotation (a sphere)
};

const char* symmetry_name(Symmetry symmetry);
// The symmetry of the bare primitive, the default of a part file.
Symmetry primitive_symmetry(PartPrimitive primitive);

enum class Segmentation : std::uint8_t { edges, region_growing, dbscan };

const char* segmentation_name(Segmentation segmentation);

enum class GraspKind : std::uint8_t { suction, pinch };
enum class GraspRegion : std::uint8_t { point, side, faces };

// The flat faces a faces grasp may name: "+x", "-x", ... in the part frame.
enum class PartFace : std::uint8_t { pos_x, neg_x, pos_y, neg_y, pos_z, neg_z };

const char* face_name(PartFace face);
Eigen::Vector3d face_normal(PartFace face);  // outward, unit

struct GraspModel {
    std::string name;
    std::string gripper;
    std::size_t gripper_index = 0;  // in the GripperLibrary the part was read with
    GraspKind kind = GraspKind::suction;
    GraspRegion region = GraspRegion::point;
    // point: TCP, tool z (unit) and, pinch, tool x (unit, normal to
    // approach) in the part frame; the width the fingers close on.
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Vector3d approach = -Eigen::Vector3d::UnitZ();
    Eigen::Vector3d closing = Eigen::Vector3d::UnitX();
    double width_mm = 0.0;
    // side: the band of heights along part z.
    double z_min = 0.0;
    double z_max = 0.0;
    // faces: bit (1 << PartFace) for each face allowed.
    std::uint8_t faces = 0;
    // Straight travel along tool z from the stand-off pose to the grasp.
    double approach_mm = 50.0;

    bool allows(PartFace face) const { return (faces & (1u << static_cast<unsigned>(face))) != 0; }
};

// The free parameters of one placement of a grasp on its region.
struct GraspPlacement {
    double z = 0.0;                   // side: height on the part axis
    double angle_rad = 0.0;           // side: about part z, from part x towards part y
    PartFace face = PartFace::pos_z;  // faces
    // Side pinch: the tool turned about its closing direction, the approach
    // leaning from the radial towards -part z (positive) or +part z. The
    // closing stays normal to the axis, so the fingers still close across
    // the shaft, their pads meeting it along a slanted line.
    double pitch_rad = 0.0;
};

// T_part_tool of a grasp at a placement. Tool x is the closing direction of
// a pinch. A turn about a cup's axis does not matter, so for suction it is
// only made deterministic: on a side, the surface line towards +z; on a
// face, the next part axis (x on the z faces, y on the x faces, z on the y
// faces); at a point, part x made normal to the approach (or part y).
geom::Pose grasp_tool_pose(const PartShape& shape, const GraspModel& grasp, const GraspPlacement& placement);
// The part's width between the fingers of a pinch: 2 r(z) on a side, the
// file's width_mm at a point; 0 for suction.
double grasp_width_mm(const PartShape& shape, const GraspModel& grasp, const GraspPlacement& placement);

struct PartModel {
    std::string name;  // equals the file's stem; a-z, 0-9, _
    int number = 0;    // 1..99, what PICK reports
    PartShape shape{};
    // A measured dimension matches the nominal one within
    // max(tolerance_mm, tolerance_rel * nominal).
    double tolerance_mm = 1.0;
    double tolerance_rel = 0.0;
    Symmetry symmetry = Symmetry::none;
    Segmentation segmentation = Segmentation::edges;
    std::vector<GraspModel> grasps;  // in order of preference
    std::string file;

    bool dimension_matches(double nominal, double measured) const;
};

struct PartLibrary {
    std::vector<PartModel> parts;  // sorted by name

    const PartModel* find_name(std::string_view name) const;  // any letter case
    const PartModel* find_number(int number) const;
    // A part as the robot protocol names it (PART, SCAN): a number 1..99 or
    // a name in any letter case. nullptr when there is no such part.
    const PartModel* lookup(std::string_view token) const;
};

// `file` is the name used in messages; its stem must equal `name`.
PartModel parse_part_model(std::string_view text, const std::string& file, const GripperLibrary& grippers);
PartModel load_part_model(const std::filesystem::path& file, const GripperLibrary& grippers);
// Every *.toml in `dir`, sorted by name. Errors: a missing or empty folder,
// two parts with one name or number, a grasp naming a gripper that
// `grippers` lacks, and anything wrong inside a file.
PartLibrary load_part_library(const std::filesystem::path& dir, const GripperLibrary& grippers);

}  // namespace binlight::pick
