#include "pick/pose_format.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace binlight::pick {

namespace {

constexpr double kDeg = 180.0 / M_PI;

// Below this cos B the Z and X axes are taken as aligned (gimbal lock);
// about 0.0006 degrees from +-90.
constexpr double kGimbalCos = 1e-8;

// (-180, 180]: atan2 may give -180 for what is also +180.
double wrap_deg(double angle) {
    return angle <= -180.0 ? angle + 360.0 : angle;
}

Eigen::Matrix3d rz(double rad) {
    return Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
Eigen::Matrix3d ry(double rad) {
    return Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rx(double rad) {
    return Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

}  // namespace

const char* pose_format_name(PoseFormat format) {
    switch (format) {
    case PoseFormat::zyx_deg:
        return "zyx_deg";
    case PoseFormat::xyz_deg:
        return "xyz_deg";
    case PoseFormat::quat:
        return "quat";
    case PoseFormat::rotvec:
        return "rotvec";
    }
    return "zyx_deg";
}

std::optional<PoseFormat> parse_pose_format(std::string_view name) {
    for (PoseFormat format : {PoseFormat::zyx_deg, PoseFormat::xyz_deg, PoseFormat::quat, PoseFormat::rotvec}) {
        if (name == pose_format_name(format)) {
            return format;
        }
    }
    return std::nullopt;
}

Eigen::Vector3d to_zyx_deg(const Eigen::Matrix3d& r) {
    // R = Rz(A) Ry(B) Rx(C): r20 = -sin B, r00 = cos A cos B, r10 = sin A cos B,
    // r21 = cos B sin C, r22 = cos B cos C.
    const double cos_b = std::hypot(r(0, 0), r(1, 0));
    const double b = std::atan2(-r(2, 0), cos_b);
    double a = 0.0;
    double c = 0.0;
    if (cos_b > kGimbalCos) {
        a = std::atan2(r(1, 0), r(0, 0));
        c = std::atan2(r(2, 1), r(2, 2));
    } else {
        // B = +-90: r01 = -sin(A -+ C), r11 = cos(A -+ C); with C = 0 both
        // give A = atan2(-r01, r11).
        a = std::atan2(-r(0, 1), r(1, 1));
    }
    return {wrap_deg(a * kDeg), b * kDeg, wrap_deg(c * kDeg)};
}

Eigen::Matrix3d from_zyx_deg(const Eigen::Vector3d& abc) {
    return rz(abc.x() / kDeg) * ry(abc.y() / kDeg) * rx(abc.z() / kDeg);
}

Eigen::Vector3d to_xyz_deg(const Eigen::Matrix3d& rotation) {
    const Eigen::Vector3d abc = to_zyx_deg(rotation);
    return {abc.z(), abc.y(), abc.x()};
}

Eigen::Matrix3d from_xyz_deg(const Eigen::Vector3d& wpr) {
    return from_zyx_deg({wpr.z(), wpr.y(), wpr.x()});
}

Eigen::Vector4d to_quat_wxyz(const Eigen::Matrix3d& rotation) {
    Eigen::Quaterniond q(rotation);
    q.normalize();
    Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
    // q and -q are one rotation: w >= 0, and at w = 0 (to rounding: a
    // half-turn's w comes out near 1e-17 of either sign) the first non-zero
    // of x, y, z positive.
    constexpr double kZero = 1e-12;
    int lead = 0;
    while (lead < 3 && std::abs(wxyz[lead]) <= kZero) {
        ++lead;
    }
    if (wxyz[lead] < 0.0) {
        wxyz = -wxyz;
    }
    wxyz[0] = std::abs(wxyz[0]);
    return wxyz;
}

Eigen::Matrix3d from_quat_wxyz(const Eigen::Vector4d& wxyz) {
    return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized().toRotationMatrix();
}

Eigen::Vector3d to_rotvec(const Eigen::Matrix3d& rotation) {
    // From the quaternion with w >= 0: angle = 2 atan2(|v|, w), which stays
    // accurate near 0 and near pi where acos of the trace does not.
    const Eigen::Vector4d q = to_quat_wxyz(rotation);
    const Eigen::Vector3d v = q.tail<3>();
    const double sin_half = v.norm();
    if (sin_half < 1e-12) {
        return 2.0 * v / q[0];  // angle -> 0: v ~ axis * angle / 2
    }
    return v * (2.0 * std::atan2(sin_half, q[0]) / sin_half);
}

Eigen::Matrix3d from_rotvec(const Eigen::Vector3d& rotvec) {
    const double angle = rotvec.norm();
    if (angle < 1e-12) {
        return Eigen::Matrix3d::Identity();
    }
    return Eigen::AngleAxisd(angle, rotvec / angle).toRotationMatrix();
}

RotationNumbers rotation_to_numbers(const Eigen::Matrix3d& rotation, PoseFormat format) {
    RotationNumbers numbers;
    Eigen::Vector3d three = Eigen::Vector3d::Zero();
    switch (format) {
    case PoseFormat::zyx_deg:
        three = to_zyx_deg(rotation);
        break;
    case PoseFormat::xyz_deg:
        three = to_xyz_deg(rotation);
        break;
    case PoseFormat::rotvec:
        three = to_rotvec(rotation);
        break;
    case PoseFormat::quat: {
        const Eigen::Vector4d q = to_quat_wxyz(rotation);
        numbers.values = {q[0], q[1], q[2], q[3]};
        numbers.count = 4;
        return numbers;
    }
    }
    numbers.values = {three[0], three[1], three[2], 0.0};
    return numbers;
}

bool rotation_from_numbers(const RotationNumbers& numbers, PoseFormat format, Eigen::Matrix3d& rotation) {
    const int expected = format == PoseFormat::quat ? 4 : 3;
    if (numbers.count != expected) {
        return false;
    }
    for (int i = 0; i < expected; ++i) {
        if (!std::isfinite(numbers.values[static_cast<std::size_t>(i)])) {
            return false;
        }
    }
    const auto& v = numbers.values;
    switch (format) {
    case PoseFormat::zyx_deg:
        rotation = from_zyx_deg({v[0], v[1], v[2]});
        return true;
    case PoseFormat::xyz_deg:
        rotation = from_xyz_deg({v[0], v[1], v[2]});
        return true;
    case PoseFormat::rotvec:
        rotation = from_rotvec({v[0], v[1], v[2]});
        return true;
    case PoseFormat::quat: {
        const Eigen::Vector4d q(v[0], v[1], v[2], v[3]);
        if (q.norm() < 1e-12) {
            return false;
        }
        rotation = from_quat_wxyz(q);
        return true;
    }
    }
    return false;
}

}  // namespace binlight::pick
