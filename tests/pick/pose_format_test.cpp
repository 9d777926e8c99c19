// The robot pose formats: known rotations give the numbers each robot
// vendor documents, random rotations go round both ways, and the singular
// cases (gimbal lock at B = +-90, half-turns, tiny angles) stay exact.

#include "pick/pose_format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

namespace binlight::pick {
namespace {

Eigen::Matrix3d about(const Eigen::Vector3d& axis, double degrees) {
    return Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()).toRotationMatrix();
}

double rotation_error(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return (a - b).cwiseAbs().maxCoeff();
}

// Angles equal up to whole turns: +-180 are one angle, and which one
// rounding picks at the end of the range does not matter.
void expect_angles_near(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double tolerance) {
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(std::remainder(actual[i] - expected[i], 360.0), 0.0, tolerance)
            << "actual " << actual.transpose() << " expected " << expected.transpose();
    }
}

void expect_vector_near(const Eigen::VectorXd& actual, const Eigen::VectorXd& expected, double tolerance) {
    ASSERT_EQ(actual.size(), expected.size());
    EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), tolerance)
        << "actual " << actual.transpose() << " expected " << expected.transpose();
}

TEST(PoseFormat, NamesRoundTrip) {
    for (PoseFormat f : {PoseFormat::zyx_deg, PoseFormat::xyz_deg, PoseFormat::quat, PoseFormat::rotvec}) {
        EXPECT_EQ(parse_pose_format(pose_format_name(f)), f);
    }
    EXPECT_EQ(parse_pose_format("ZYX_DEG"), std::nullopt);
    EXPECT_EQ(parse_pose_format("euler"), std::nullopt);
}

TEST(PoseFormat, KnownRotations) {
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
    const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    expect_vector_near(to_zyx_deg(Eigen::Matrix3d::Identity()), Eigen::Vector3d(0, 0, 0), 1e-12);
    expect_vector_near(to_zyx_deg(about(z, 90)), Eigen::Vector3d(90, 0, 0), 1e-12);
    expect_vector_near(to_zyx_deg(about(y, 30)), Eigen::Vector3d(0, 30, 0), 1e-12);
    expect_vector_near(to_zyx_deg(about(x, -45)), Eigen::Vector3d(0, 0, -45), 1e-12);
    // Intrinsic: first about Z, then about the new Y, then the newest X.
    expect_vector_near(to_zyx_deg(about(z, 10) * about(y, 20) * about(x, 30)), Eigen::Vector3d(10, 20, 30), 1e-12);
    expect_vector_near(to_xyz_deg(about(z, 10) * about(y, 20) * about(x, 30)), Eigen::Vector3d(30, 20, 10), 1e-12);
    // A tool pointing straight down, as a KUKA programmer writes it: A 0, B 0, C 180.
    expect_vector_near(to_zyx_deg(about(x, 180)), Eigen::Vector3d(0, 0, 180), 1e-12);
    // -180 and 180 are one angle; the range is (-180, 180].
    expect_vector_near(to_zyx_deg(about(z, -180)), Eigen::Vector3d(180, 0, 0), 1e-12);

    expect_vector_near(to_quat_wxyz(Eigen::Matrix3d::Identity()), Eigen::Vector4d(1, 0, 0, 0), 1e-12);
    expect_vector_near(to_quat_wxyz(about(z, 90)), Eigen::Vector4d(std::sqrt(0.5), 0, 0, std::sqrt(0.5)), 1e-12);
    expect_vector_near(to_quat_wxyz(about(z, -90)), Eigen::Vector4d(std::sqrt(0.5), 0, 0, -std::sqrt(0.5)), 1e-12);
    // 270 about +z is -90 about z: w stays positive.
    expect_vector_near(to_quat_wxyz(about(z, 270)), Eigen::Vector4d(std::sqrt(0.5), 0, 0, -std::sqrt(0.5)), 1e-12);
    // Half-turns: w = 0, the first non-zero component positive.
    expect_vector_near(to_quat_wxyz(about(-x, 180)), Eigen::Vector4d(0, 1, 0, 0), 1e-12);
    expect_vector_near(to_quat_wxyz(about(Eigen::Vector3d(0, -1, 1), 180)),
                       Eigen::Vector4d(0, 0, std::sqrt(0.5), -std::sqrt(0.5)), 1e-12);

    expect_vector_near(to_rotvec(Eigen::Matrix3d::Identity()), Eigen::Vector3d(0, 0, 0), 1e-15);
    expect_vector_near(to_rotvec(about(z, 90)), Eigen::Vector3d(0, 0, M_PI / 2), 1e-12);
    expect_vector_near(to_rotvec(about(Eigen::Vector3d(1, 1, 0), -60)),
                       -M_PI / 3 * Eigen::Vector3d(1, 1, 0).normalized(), 1e-12);
    // UR's "tool down": rx = pi, ry = rz = 0.
    expect_vector_near(to_rotvec(about(x, 180)), Eigen::Vector3d(M_PI, 0, 0), 1e-12);
    // Tiny angles keep their precision.
    expect_vector_near(to_rotvec(about(y, 1e-7)), Eigen::Vector3d(0, 1e-7 * M_PI / 180.0, 0), 1e-20);
}

TEST(PoseFormat, GimbalLockKeepsTheRotation) {
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    for (double b : {90.0, -90.0}) {
        for (double a : {-170.0, -30.0, 0.0, 45.0, 180.0}) {
            for (double c : {-120.0, 0.0, 60.0}) {
                const Eigen::Matrix3d r = from_zyx_deg({a, b, c});
                const Eigen::Vector3d abc = to_zyx_deg(r);
                EXPECT_NEAR(abc.y(), b, 1e-6);
                EXPECT_EQ(abc.z(), 0.0);  // C is 0 at the lock; A carries A - C or A + C
                EXPECT_LT(rotation_error(from_zyx_deg(abc), r), 1e-12) << a << " " << b << " " << c;
                const Eigen::Vector3d wpr = to_xyz_deg(r);
                EXPECT_EQ(wpr.x(), 0.0);
                EXPECT_LT(rotation_error(from_xyz_deg(wpr), r), 1e-12);
                // Only the combination is defined: A - C at +90, A + C at -90.
                const double combined = b > 0 ? a - c : a + c;
                const double wrapped = std::remainder(abc.x() - combined, 360.0);
                EXPECT_NEAR(wrapped, 0.0, 1e-9);
            }
        }
    }
    // Just off the lock the ordinary branch still gives the rotation back.
    for (double off : {1e-4, 1e-6, 1e-9}) {
        const Eigen::Matrix3d r = from_zyx_deg({20.0, 90.0 - off, 30.0});
        EXPECT_LT(rotation_error(from_zyx_deg(to_zyx_deg(r)), r), 1e-9) << off;
    }
    EXPECT_LT(rotation_error(from_zyx_deg(to_zyx_deg(about(z, 30) * about(Eigen::Vector3d::UnitY(), 90))),
                             about(z, 30) * about(Eigen::Vector3d::UnitY(), 90)),
              1e-12);
}

TEST(PoseFormat, RandomRotationsRoundTripEveryFormat) {
    std::mt19937 random(5);
    std::normal_distribution<double> normal(0.0, 1.0);
    for (int i = 0; i < 2000; ++i) {
        const Eigen::Quaterniond q =
            Eigen::Quaterniond(normal(random), normal(random), normal(random), normal(random)).normalized();
        const Eigen::Matrix3d r = q.toRotationMatrix();
        for (PoseFormat f : {PoseFormat::zyx_deg, PoseFormat::xyz_deg, PoseFormat::quat, PoseFormat::rotvec}) {
            const RotationNumbers numbers = rotation_to_numbers(r, f);
            EXPECT_EQ(numbers.count, f == PoseFormat::quat ? 4 : 3);
            Eigen::Matrix3d back;
            ASSERT_TRUE(rotation_from_numbers(numbers, f, back));
            EXPECT_LT(rotation_error(back, r), 1e-12) << pose_format_name(f);
            // And the numbers again: one canonical set per rotation.
            const RotationNumbers again = rotation_to_numbers(back, f);
            for (int k = 0; k < numbers.count; ++k) {
                const double difference = again.values[k] - numbers.values[k];
                const bool degrees = f == PoseFormat::zyx_deg || f == PoseFormat::xyz_deg;
                EXPECT_NEAR(degrees ? std::remainder(difference, 360.0) : difference, 0.0, 1e-9) << pose_format_name(f);
            }
        }
        const Eigen::Vector3d abc = to_zyx_deg(r);
        EXPECT_GT(abc.x(), -180.0);
        EXPECT_LE(abc.x(), 180.0);
        EXPECT_GE(abc.y(), -90.0);
        EXPECT_LE(abc.y(), 90.0);
        EXPECT_GE(to_quat_wxyz(r)[0], 0.0);
        EXPECT_LE(to_rotvec(r).norm(), M_PI + 1e-12);
    }
}

TEST(PoseFormat, AnglesGoBackToTheSameAngles) {
    for (double a : {-179.0, -90.0, 0.0, 33.0, 180.0}) {
        for (double b : {-89.0, -45.0, 0.0, 12.5, 89.0}) {
            for (double c : {-179.0, -10.0, 0.0, 90.0, 180.0}) {
                expect_angles_near(to_zyx_deg(from_zyx_deg({a, b, c})), Eigen::Vector3d(a, b, c), 1e-9);
                expect_angles_near(to_xyz_deg(from_xyz_deg({c, b, a})), Eigen::Vector3d(c, b, a), 1e-9);
            }
        }
    }
}

TEST(PoseFormat, RotationVectorsNearAHalfTurn) {
    const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    for (double degrees : {179.9, 179.99999, 180.0}) {
        const Eigen::Matrix3d r = about(axis, degrees);
        const Eigen::Vector3d v = to_rotvec(r);
        EXPECT_NEAR(v.norm(), degrees * M_PI / 180.0, 1e-9);
        EXPECT_NEAR(std::abs(v.normalized().dot(axis)), 1.0, 1e-9);
        EXPECT_LT(rotation_error(from_rotvec(v), r), 1e-12);
    }
}

TEST(PoseFormat, BadNumbersAreRejected) {
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    EXPECT_FALSE(rotation_from_numbers({.values = {0, 0, 0, 0}, .count = 4}, PoseFormat::quat, r));
    EXPECT_FALSE(rotation_from_numbers({.values = {1, 0, 0, 0}, .count = 3}, PoseFormat::quat, r));
    EXPECT_FALSE(rotation_from_numbers({.values = {0, 0, 0, 0}, .count = 4}, PoseFormat::zyx_deg, r));
    EXPECT_FALSE(rotation_from_numbers({.values = {0, NAN, 0, 0}, .count = 3}, PoseFormat::rotvec, r));
    EXPECT_EQ(r, Eigen::Matrix3d::Identity());
    // A quaternion of another length is normalised.
    ASSERT_TRUE(rotation_from_numbers({.values = {2, 0, 0, 2}, .count = 4}, PoseFormat::quat, r));
    EXPECT_LT(rotation_error(r, about(Eigen::Vector3d::UnitZ(), 90)), 1e-12);
}

}  // namespace
}  // namespace binlight::pick
