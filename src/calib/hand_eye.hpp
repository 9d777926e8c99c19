#pragma once
// Hand-eye calibration of a fixed camera (eye-to-hand) with a ball on the
// robot's flange. Each sample pairs the flange pose the robot reports with
// the ball's centre the cell measured in the camera frame; for every
// sample
//
//   T_base_camera * centre_camera = T_base_flange * ball_flange
//
// with two unknowns: the camera's pose in the robot base frame, and where
// the ball sits on the tool. Leaving the rotation as nine free numbers
// makes the equations linear; that solution, projected onto a rotation,
// starts a Levenberg-Marquardt over the rotation and both translations
// that minimises the 3D distances. The residuals are then in millimetres
// in the base frame: what a pick would be off by.
//
// Everything is fixed-size: a solve allocates nothing.

#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "geom/pose.hpp"

namespace binlight::calib {

struct BallSample {
    geom::Pose T_base_flange = geom::Pose::Identity();
    Eigen::Vector3d centre_camera = Eigen::Vector3d::Zero();  // mm
};

// Five samples give the fifteen linear equations of the start.
inline constexpr std::size_t kMinBallSamples = 5;

enum class HandEyeStatus : std::uint8_t {
    solved,
    too_few_samples,
    // The samples do not pin the solution down: the flange was turned
    // about one axis only (or not at all), or the ball stayed in a plane.
    degenerate,
};

struct HandEyeSolution {
    HandEyeStatus status = HandEyeStatus::too_few_samples;
    geom::Pose T_base_camera = geom::Pose::Identity();
    Eigen::Vector3d ball_flange = Eigen::Vector3d::Zero();  // the ball's centre on the tool, mm
    double rms_mm = 0.0;                                    // of the samples' 3D residuals
    double worst_mm = 0.0;
    std::size_t worst_sample = 0;
};

HandEyeSolution solve_eye_to_hand(std::span<const BallSample> samples);

}  // namespace binlight::calib
