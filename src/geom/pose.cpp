#include "geom/pose.hpp"

#include <cmath>

namespace binlight::geom {

Matrix4Rows to_rows(const Pose& pose) {
    Matrix4Rows rows{};
    const Eigen::Matrix4d& m = pose.matrix();
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            rows[r][c] = m(r, c);
        }
    }
    return rows;
}

Pose pose_of_rows(const Matrix4Rows& rows) {
    Pose pose;
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            pose.matrix()(r, c) = rows[r][c];
        }
    }
    return pose;
}

bool from_rows(const Matrix4Rows& rows, Pose& pose) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            if (!std::isfinite(rows[r][c])) {
                return false;
            }
            m(r, c) = rows[r][c];
        }
    }
    const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
    const double orthonormality = (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    const bool last_row_ok = m(3, 0) == 0.0 && m(3, 1) == 0.0 && m(3, 2) == 0.0 && m(3, 3) == 1.0;
    if (orthonormality > 1e-6 || rotation.determinant() < 0.0 || !last_row_ok) {
        return false;
    }
    pose.matrix() = m;
    return true;
}

Pose look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& right_hint) {
    const Eigen::Vector3d z = (target - eye).normalized();
    Eigen::Vector3d x = right_hint - right_hint.dot(z) * z;
    if (x.norm() < 1e-9) {
        // The hint is along the view: any perpendicular will do.
        x = z.unitOrthogonal();
    }
    x.normalize();
    const Eigen::Vector3d y = z.cross(x);
    Pose pose = Pose::Identity();
    pose.linear().col(0) = x;
    pose.linear().col(1) = y;
    pose.linear().col(2) = z;
    pose.translation() = eye;
    return pose;
}

}  // namespace binlight::geom
