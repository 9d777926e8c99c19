// The calibration ball found in simulated scans of the tool held over the
// pile, against the simulator's truth: where the ball's centre really is
// in the camera frame.

#include "calib/ball_finder.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/sim/scene.hpp"
#include "drivers/sim/sim_scan.hpp"
#include "drivers/sim/world.hpp"

namespace binlight::calib {
namespace {

using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kBallRadius = 25.0;
const Vector3d kBallFlange(0.8, 78.9, 121.4);

// The tool pointing down, tilted, with the ball at `ball` in the base frame.
geom::Pose flange_pose(const Vector3d& ball, double tilt_x_deg, double tilt_y_deg) {
    geom::Pose pose = geom::Pose::Identity();
    const double d = kPi / 180.0;
    pose.linear() = (Eigen::AngleAxisd(tilt_y_deg * d, Vector3d::UnitY()) *
                     Eigen::AngleAxisd(tilt_x_deg * d, Vector3d::UnitX()) * Eigen::AngleAxisd(kPi, Vector3d::UnitX()))
                        .toRotationMatrix();
    pose.translation() = ball - pose.linear() * kBallFlange;
    return pose;
}

struct Seen {
    BallMeasurement measurement;
    Vector3d truth;  // camera frame
};

const sim::SimWorld& pile() {
    static const sim::SimWorld world = [] {
        sim::SceneConfig scene = sim::default_scene();
        scene.seed = 11;
        scene.pile.count = 12;
        return sim::SimWorld(scene);
    }();
    return world;
}

Seen scan_ball(const geom::Pose& flange, const Vector3d& prediction_error) {
    const sim::SimWorld world = pile().with_fixtures(sim::calibration_tool(flange, kBallFlange, kBallRadius));
    const sim::SimScan scan = sim::scan_simulated(world, sim::precise_pattern_set());
    const geom::Pose camera_base = world.rig().T_base_camera.inverse();
    Seen seen;
    seen.truth = camera_base * (flange * kBallFlange);
    BallFinder finder(scan.camera_cloud.width, scan.camera_cloud.height);
    // The drawing's offset, and a calibration that is some way off.
    BallSearch search;
    search.predicted_centre = camera_base * (flange * Vector3d(0.0, 80.0, 120.0)) + prediction_error;
    search.radius_mm = kBallRadius;
    search.focal_px = world.rig().camera.fx;
    seen.measurement = finder.find(scan.camera_cloud, search, {});
    return seen;
}

TEST(BallFinderSimulated, TheBallIsFoundWhereTheTruthHasItOverThePile) {
    // Over the bin at three heights, tilted up to 25 degrees, with the
    // prediction up to 40 mm off.
    std::vector<geom::Pose> poses = {
        flange_pose({600.0, 0.0, 280.0}, 0.0, 0.0),      flange_pose({520.0, 60.0, 230.0}, 20.0, -10.0),
        flange_pose({690.0, -70.0, 330.0}, -15.0, 25.0), flange_pose({560.0, -80.0, 200.0}, 10.0, 15.0),
        flange_pose({650.0, 70.0, 300.0}, -25.0, -5.0),
    };
#if defined(BINLIGHT_SANITIZED)
    poses.resize(3);  // a sanitized scan takes half a minute
#endif
    std::vector<double> errors;
    for (std::size_t k = 0; k < poses.size(); ++k) {
        const Vector3d off(std::cos(k) * 25.0, std::sin(k) * 25.0, (static_cast<double>(k) - 2.0) * 10.0);
        const Seen seen = scan_ball(poses[k], off);
        ASSERT_TRUE(seen.measurement.found) << "pose " << k << ": " << seen.measurement.points << " points, radius "
                                            << seen.measurement.fitted_radius_mm;
        errors.push_back((seen.measurement.centre - seen.truth).norm());
        EXPECT_NEAR(seen.measurement.fitted_radius_mm, kBallRadius, 0.5) << "pose " << k;
        EXPECT_LT(seen.measurement.rms_mm, 0.3) << "pose " << k;
    }
    std::sort(errors.begin(), errors.end());
    std::printf("ball centre error over %zu poses: median %.3f mm, worst %.3f mm\n", errors.size(),
                errors[errors.size() / 2], errors.back());
    EXPECT_LT(errors[errors.size() / 2], 0.3);
    EXPECT_LT(errors.back(), 0.6);
}

TEST(BallFinderSimulated, NoBallWhereThePredictionLooksIsNotFound) {
    // The tool is over the bin, the prediction 300 mm away over the floor
    // beside it: the floor, the walls and the parts are not the ball.
    const geom::Pose flange = flange_pose({600.0, 0.0, 280.0}, 0.0, 0.0);
    const Seen seen = scan_ball(flange, Vector3d(0.0, 300.0, 0.0));
    EXPECT_FALSE(seen.measurement.found);
}

TEST(BallFinderSimulated, APileWithoutTheToolHasNoBall) {
    const sim::SimScan scan = sim::scan_simulated(pile(), sim::precise_pattern_set());
    BallFinder finder(scan.camera_cloud.width, scan.camera_cloud.height);
    BallSearch search;
    // Among the parts, where a tool would be if it were there.
    search.predicted_centre = pile().rig().T_base_camera.inverse() * Vector3d(600.0, 0.0, 120.0);
    search.search_radius_mm = 150.0;
    search.focal_px = pile().rig().camera.fx;
    const BallMeasurement m = finder.find(scan.camera_cloud, search, {});
    EXPECT_FALSE(m.found) << m.points << " points cover " << m.coverage << " of a ball there";
}

}  // namespace
}  // namespace binlight::calib
