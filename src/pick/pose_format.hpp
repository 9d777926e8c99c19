#pragma once
// The rotation formats of the robot protocol (ROBOT-PROTOCOL.md, "Poses"),
// both ways: to the numbers a PICK line carries and from the numbers a
// robot sends (SCAN, CAL ADD). Angles in degrees, rotation vectors in
// radians. Inputs are rotation matrices (orthonormal, determinant +1).
//
//   zyx_deg  A B C, intrinsic Z-Y'-X'': R = Rz(A) Ry(B) Rx(C) (KUKA)
//   xyz_deg  W P R about the fixed axes X, then Y, then Z:
//            R = Rz(R) Ry(P) Rx(W), the same matrix, so (W, P, R) = (C, B, A)
//            (Fanuc; Yaskawa Rx Ry Rz)
//   quat     w x y z, unit, w >= 0 (ABB)
//   rotvec   axis times angle, angle in [0, pi] (Universal Robots)
//
// Angles come out with B (P) in [-90, 90] and A, C (R, W) in (-180, 180].
// At gimbal lock (B = +-90 degrees) only A - C (B = 90) or A + C (B = -90)
// is defined; C (W) is then 0. A quaternion with w = 0 (a half-turn) takes
// the sign that makes its first non-zero of x, y, z positive.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include <Eigen/Core>

namespace binlight::pick {

enum class PoseFormat : std::uint8_t { zyx_deg, xyz_deg, quat, rotvec };

const char* pose_format_name(PoseFormat format);
std::optional<PoseFormat> parse_pose_format(std::string_view name);

// The rotation numbers of one pose line: 3, or 4 for a quaternion.
struct RotationNumbers {
    std::array<double, 4> values{};
    int count = 3;
};

RotationNumbers rotation_to_numbers(const Eigen::Matrix3d& rotation, PoseFormat format);
// False (and `rotation` untouched) for a wrong count, a non-finite number or
// a quaternion of length 0; a quaternion of any other length is normalised.
bool rotation_from_numbers(const RotationNumbers& numbers, PoseFormat format, Eigen::Matrix3d& rotation);

Eigen::Vector3d to_zyx_deg(const Eigen::Matrix3d& rotation);  // A, B, C
Eigen::Matrix3d from_zyx_deg(const Eigen::Vector3d& abc);
Eigen::Vector3d to_xyz_deg(const Eigen::Matrix3d& rotation);  // W, P, R
Eigen::Matrix3d from_xyz_deg(const Eigen::Vector3d& wpr);
Eigen::Vector4d to_quat_wxyz(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d from_quat_wxyz(const Eigen::Vector4d& wxyz);  // normalises; not for length 0
Eigen::Vector3d to_rotvec(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d from_rotvec(const Eigen::Vector3d& rotvec);

}  // namespace binlight::pick
