#pragma once
// Gripper models, one TOML file per gripper in firmware_config/grippers/
// (docs/parts.md lists every key). Read at start-up (throws ConfigError
// naming the file and key); the cycle path only reads the structs.
//
// The tool frame of every gripper: origin at the tool centre point (TCP),
// z along the approach, pointing into the part. Suction: the TCP is the
// centre of the cup's lip, where it meets the surface; the cup and body lie
// at z <= 0. Parallel: the TCP is midway between the finger pads, the
// fingers close along x, their tips reach `tip_depth_mm` past the TCP (z > 0)
// and the palm sits above them.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace binlight::pick {

enum class GripperKind : std::uint8_t { suction, parallel };

const char* gripper_kind_name(GripperKind kind);

struct SuctionGeometry {
    double cup_radius_mm = 0.0;  // outer radius of the lip
    double cup_height_mm = 0.0;  // lip to the top of the cup, along tool z
    // How far the bellows give along tool z: the surface may deviate from
    // the contact's tangent plane by this much under the lip and still seal.
    double bellows_compliance_mm = 0.0;
    double body_radius_mm = 0.0;  // the body (vacuum generator, holder) above the cup
    double body_length_mm = 0.0;
    // Largest angle between the cup axis and the surface normal that seals.
    double max_tilt_deg = 0.0;
    // The surface must stay within the bellows' compliance of its tangent
    // plane over a disc of this radius about the contact.
    double min_patch_radius_mm = 0.0;
};

struct ParallelGeometry {
    double finger_width_mm = 0.0;      // along tool y
    double finger_thickness_mm = 0.0;  // along tool x, the closing direction
    double finger_length_mm = 0.0;     // along tool z
    double opening_min_mm = 0.0;       // between the inner faces of the fingers
    double opening_max_mm = 0.0;
    Eigen::Vector3d palm_size_mm = Eigen::Vector3d::Zero();  // box above the fingers, full sizes along tool x, y, z
    double tip_depth_mm = 0.0;                               // how far the fingertips reach past the TCP along tool z
    double open_clearance_mm = 0.0;                          // fingers approach this much wider than the part, per side
};

struct GripperModel {
    std::string name;  // equals the file's stem
    GripperKind kind = GripperKind::suction;
    // Largest angle between tool z and straight down (base -z) the robot
    // may approach at.
    double max_approach_angle_deg = 0.0;
    // How far the real grasp may be from the planned one and still hold:
    // position of the TCP, and angle between the planned and actual tool z.
    double position_tolerance_mm = 0.0;
    double angle_tolerance_deg = 0.0;
    SuctionGeometry suction{};    // kind == suction
    ParallelGeometry parallel{};  // kind == parallel
    std::string file;             // where it was read from, for messages
};

struct GripperLibrary {
    std::vector<GripperModel> grippers;  // sorted by name

    // nullptr when there is none of that name.
    const GripperModel* find(std::string_view name) const;
    // The gripper's position in `grippers`, or grippers.size().
    std::size_t index_of(std::string_view name) const;
};

// One gripper file; `file`'s stem must equal the name inside.
GripperModel load_gripper_model(const std::filesystem::path& file);
// `file` is the name used in messages (its stem is checked against `name`).
GripperModel parse_gripper_model(std::string_view text, const std::string& file);
// Every *.toml in `dir`, sorted by name. An empty or missing folder and a
// duplicate name are errors.
GripperLibrary load_gripper_library(const std::filesystem::path& dir);

}  // namespace binlight::pick
