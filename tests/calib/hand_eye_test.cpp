// The hand-eye solver against a camera and a tool whose poses are known:
// exact samples give them back to rounding, noisy ones within what the
// noise allows, and samples that cannot pin them down are refused.

#include "calib/hand_eye.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "support/allocation_counter.hpp"

namespace binlight::calib {
namespace {

using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

geom::Pose true_camera() {
    return geom::look_at({612.0, -8.0, 947.0}, {600.0, 0.0, 50.0}, Vector3d::UnitY());
}

const Vector3d kBallFlange(1.3, -2.1, 151.2);

Eigen::Matrix3d rotation(double ax_deg, double ay_deg, double az_deg) {
    const double d = kPi / 180.0;
    return (Eigen::AngleAxisd(az_deg * d, Vector3d::UnitZ()) * Eigen::AngleAxisd(ay_deg * d, Vector3d::UnitY()) *
            Eigen::AngleAxisd(ax_deg * d, Vector3d::UnitX()))
        .toRotationMatrix();
}

// The tool pointing down (flange z towards the floor), tilted and turned
// as a calibration routine moves it, over the bin.
std::vector<geom::Pose> flange_poses(int count, bool tilt = true, bool turn = true) {
    std::vector<geom::Pose> poses;
    const Eigen::Matrix3d down = rotation(180.0, 0.0, 0.0);
    for (int k = 0; k < count; ++k) {
        geom::Pose pose = geom::Pose::Identity();
        const double a = 2.0 * kPi * k / count;
        pose.translation() = Vector3d(600.0 + 110.0 * std::cos(a), 90.0 * std::sin(a), 380.0 + 60.0 * ((k % 3) - 1));
        const double tx = tilt ? 25.0 * std::sin(1.7 * a) : 0.0;
        const double ty = tilt ? 20.0 * std::cos(2.3 * a) : 0.0;
        const double tz = turn ? 80.0 * std::sin(a) : 0.0;
        pose.linear() = rotation(tx, ty, tz) * down;
        poses.push_back(pose);
    }
    return poses;
}

std::vector<BallSample> samples_of(const std::vector<geom::Pose>& flanges, double noise_mm = 0.0, unsigned seed = 1) {
    std::mt19937 random(seed);
    std::normal_distribution<double> noise(0.0, noise_mm);
    const geom::Pose camera_base = true_camera().inverse();
    std::vector<BallSample> samples;
    for (const geom::Pose& flange : flanges) {
        BallSample s;
        s.T_base_flange = flange;
        s.centre_camera = camera_base * (flange * kBallFlange);
        if (noise_mm > 0.0) {
            s.centre_camera += Vector3d(noise(random), noise(random), noise(random));
        }
        samples.push_back(s);
    }
    return samples;
}

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / kPi;
}

TEST(HandEye, ExactSamplesGiveTheCameraAndTheBallBack) {
    const HandEyeSolution s = solve_eye_to_hand(samples_of(flange_poses(10)));
    ASSERT_EQ(s.status, HandEyeStatus::solved);
    EXPECT_LT((s.T_base_camera.translation() - true_camera().translation()).norm(), 1e-6);
    EXPECT_LT(angle_deg(s.T_base_camera.linear(), true_camera().linear()), 1e-6);
    EXPECT_LT((s.ball_flange - kBallFlange).norm(), 1e-6);
    EXPECT_LT(s.rms_mm, 1e-6);
}

TEST(HandEye, FiveSamplesAreEnough) {
    const HandEyeSolution s = solve_eye_to_hand(samples_of(flange_poses(5)));
    ASSERT_EQ(s.status, HandEyeStatus::solved);
    EXPECT_LT((s.T_base_camera.translation() - true_camera().translation()).norm(), 1e-6);
}

TEST(HandEye, NoisyCentresGiveACameraWithinWhatTheNoiseAllows) {
    // 0.2 mm per axis is what the ball finder measures on the simulator.
    const HandEyeSolution s = solve_eye_to_hand(samples_of(flange_poses(12), 0.2, 7));
    ASSERT_EQ(s.status, HandEyeStatus::solved);
    EXPECT_LT((s.T_base_camera.translation() - true_camera().translation()).norm(), 1.0);
    EXPECT_LT(angle_deg(s.T_base_camera.linear(), true_camera().linear()), 0.1);
    EXPECT_LT((s.ball_flange - kBallFlange).norm(), 1.0);
    // The residual rms is the noise, less the nine parameters' share.
    EXPECT_GT(s.rms_mm, 0.15);
    EXPECT_LT(s.rms_mm, 0.4);
    // A pick at the bin floor is off by about what the camera is off there.
    const Vector3d floor(600.0, 0.0, 50.0);
    const Vector3d seen = s.T_base_camera * (true_camera().inverse() * floor);
    EXPECT_LT((seen - floor).norm(), 1.0);
}

TEST(HandEye, AWrongFlangePoseStandsOutAsTheWorstSample) {
    std::vector<BallSample> samples = samples_of(flange_poses(12), 0.1, 3);
    samples[4].T_base_flange.translation().x() += 15.0;  // a pose typed wrong
    const HandEyeSolution s = solve_eye_to_hand(samples);
    ASSERT_EQ(s.status, HandEyeStatus::solved);
    EXPECT_EQ(s.worst_sample, 4u);
    EXPECT_GT(s.rms_mm, 2.0);  // the technician sees the solve is bad
}

TEST(HandEye, TooFewSamplesAreRefused) {
    EXPECT_EQ(solve_eye_to_hand(samples_of(flange_poses(4))).status, HandEyeStatus::too_few_samples);
    EXPECT_EQ(solve_eye_to_hand({}).status, HandEyeStatus::too_few_samples);
}

TEST(HandEye, SamplesThatDoNotPinTheSolutionDownAreRefused) {
    // Only moved, never turned: where the ball sits on the tool cannot be
    // told from where the camera is.
    EXPECT_EQ(solve_eye_to_hand(samples_of(flange_poses(10, false, false))).status, HandEyeStatus::degenerate);
    // Turned about the tool axis only: the ball's height on the tool is
    // not seen.
    EXPECT_EQ(solve_eye_to_hand(samples_of(flange_poses(10, false, true))).status, HandEyeStatus::degenerate);
    // The same pose again and again.
    std::vector<BallSample> same(8, samples_of(flange_poses(1)).front());
    EXPECT_EQ(solve_eye_to_hand(same).status, HandEyeStatus::degenerate);
}

TEST(HandEye, ASolveAllocatesNothing) {
    const std::vector<BallSample> samples = samples_of(flange_poses(20), 0.2);
    const long before = binlight::testing::heap_allocations();
    const HandEyeSolution s = solve_eye_to_hand(samples);
    EXPECT_EQ(binlight::testing::heap_allocations() - before, 0);
    EXPECT_EQ(s.status, HandEyeStatus::solved);
}

}  // namespace
}  // namespace binlight::calib
