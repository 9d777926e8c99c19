#pragma once
// Rigid transforms. Naming: T_a_b maps coordinates in frame b into frame a
// (it is the pose of b expressed in a), so T_a_c = T_a_b * T_b_c.

#include <array>

#include <Eigen/Geometry>

namespace binlight::geom {

using Pose = Eigen::Isometry3d;
using Matrix4Rows = std::array<std::array<double, 4>, 4>;

Matrix4Rows to_rows(const Pose& pose);
// Rejects (returns false) a matrix whose rotation part is not orthonormal to
// 1e-6 or whose last row is not (0 0 0 1).
bool from_rows(const Matrix4Rows& rows, Pose& pose);
// The rows as they are, unchecked: for rows to_rows made (a pose passed
// between threads as plain numbers).
Pose pose_of_rows(const Matrix4Rows& rows);

// A frame at `eye` whose +z axis looks at `target`, with +x as close to
// `right_hint` as possible: the usual optical frame (x right, y down, z ahead).
// A hint along the view direction yields some perpendicular x.
Pose look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& right_hint);

}  // namespace binlight::geom
