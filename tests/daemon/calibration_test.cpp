// Hand-eye calibration end to end on the simulated cell: the cell is told
// a camera pose some millimetres and a degree off the truth (a camera
// knocked since its calibration), a robot over TCP shows it the ball on its
// tool at twelve flange poses (CAL ADD) and solves (CAL SOLVE); one pose
// comes over a serial line and one over a UR-dialect link in metres and
// rotation vectors. The stored
// pose is held against the simulator's truth, the picks after it against
// the simulated world, and a restarted daemon reads the pose back.

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "capture/capture.hpp"
#include "drivers/sim/scene.hpp"
#include "pick/pose_format.hpp"
#include "support/daemon_process.hpp"
#include "support/pty.hpp"

namespace binlight::testing {
namespace {

using namespace std::chrono_literals;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

std::string source_dir() {
    return BINLIGHT_SOURCE_DIR;
}

// The knock: 6, -4, 3 mm and 0.8, -0.6, 0.5 degrees in the camera frame.
const char* const kKnock = "sim.camera_pose_error=[6.0, -4.0, 3.0, 0.8, -0.6, 0.5]";

std::vector<std::string> arguments(int port, const std::string& run_dir, std::vector<std::string> extra = {}) {
    extra.push_back(kKnock);
    return sim_cell_arguments(source_dir() + "/firmware_config/sim-cell.toml", port, run_dir, 6, extra);
}

// A flange pose a robot program would teach: the tool pointing down,
// tilted and turned, placed so that the ball (by the tool drawing, 80 mm
// to the side and 120 mm down the tool) is over the bin.
struct Teach {
    Vector3d ball;  // base frame, mm
    double tilt_x_deg;
    double tilt_y_deg;
    double turn_deg;
};

geom::Pose flange_for(const Teach& t) {
    const double d = kPi / 180.0;
    geom::Pose pose = geom::Pose::Identity();
    pose.linear() =
        (Eigen::AngleAxisd(t.turn_deg * d, Vector3d::UnitZ()) * Eigen::AngleAxisd(t.tilt_y_deg * d, Vector3d::UnitY()) *
         Eigen::AngleAxisd(t.tilt_x_deg * d, Vector3d::UnitX()) * Eigen::AngleAxisd(kPi, Vector3d::UnitX()))
            .toRotationMatrix();
    pose.translation() = t.ball - pose.linear() * Vector3d(0.0, 80.0, 120.0);
    return pose;
}

// CAL ADD x y z A B C (the link's default pose_format, zyx_deg, in mm).
std::string cal_add(const geom::Pose& flange) {
    const Vector3d p = flange.translation();
    const Vector3d abc = pick::to_zyx_deg(flange.linear());
    char line[128];
    std::snprintf(line, sizeof line, "CAL ADD %.2f %.2f %.2f %.3f %.3f %.3f", p.x(), p.y(), p.z(), abc.x(), abc.y(),
                  abc.z());
    return line;
}

// As a UR robot sends it: metres and a rotation vector in radians.
std::string cal_add_ur(const geom::Pose& flange) {
    const Vector3d p = flange.translation() * 1e-3;
    const Vector3d r = pick::to_rotvec(flange.linear());
    char line[128];
    std::snprintf(line, sizeof line, "CAL ADD %.6f %.6f %.6f %.6f %.6f %.6f", p.x(), p.y(), p.z(), r.x(), r.y(), r.z());
    return line;
}

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / kPi;
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

TEST(CalibrationCell, CalSolvePutsAKnockedCameraRightAndThePicksHold) {
    const std::string run_dir = make_run_directory();
    const int port = free_tcp_port();
    const int ur_port = free_tcp_port();
    test::Pty pty;
    ASSERT_FALSE(pty.slave_path().empty());
    auto daemon = std::make_unique<DaemonProcess>(
        BINLIGHTD_PATH,
        arguments(port, run_dir,
                  {"link.1.type=\"serial\"", "link.1.name=\"serial\"", "link.1.device=\"" + pty.slave_path() + "\"",
                   "link.1.baud=115200", "link.2.type=\"tcp\"", "link.2.name=\"ur\"", "link.2.dialect=\"ur\"",
                   "link.2.pose_format=\"rotvec\"", "link.2.units=\"m\"", "link.2.port=" + std::to_string(ur_port)}));
    ASSERT_TRUE(daemon->wait_for_notification("READY=1", 60s)) << daemon->log();
    RobotClient robot(port);
    ASSERT_TRUE(robot.connected());
    RobotClient ur(ur_port);
    ASSERT_TRUE(ur.connected());

    EXPECT_EQ(robot.ask("CAL SOLVE"), "ERR 409 STATE") << "no samples yet";
    EXPECT_EQ(robot.ask("CAL ADD 400 0 600"), "ERR 400 SYNTAX") << "a CAL ADD without its rotation";
    // A ball nowhere near the camera's view: no sample, the count unchanged.
    EXPECT_EQ(robot.ask(cal_add(flange_for({{1600.0, 900.0, 300.0}, 0.0, 0.0, 0.0})) + "", kScanWait + 5s),
              "ERR 409 STATE");

    // Spread over the camera's view at the working height, tilted up to
    // 15 degrees about both axes and turned about the tool.
    std::vector<Teach> teach = {
        {{600.0, 0.0, 260.0}, 0.0, 0.0, 0.0},         {{480.0, 80.0, 200.0}, 12.0, -8.0, 30.0},
        {{720.0, -80.0, 320.0}, -10.0, 12.0, -40.0},  {{500.0, -90.0, 180.0}, 8.0, 10.0, 60.0},
        {{710.0, 90.0, 300.0}, -12.0, -6.0, -70.0},   {{600.0, 60.0, 350.0}, 15.0, 0.0, 90.0},
        {{470.0, -10.0, 320.0}, 0.0, 15.0, -90.0},    {{730.0, 10.0, 210.0}, -15.0, -10.0, 15.0},
        {{620.0, -100.0, 250.0}, 10.0, -12.0, -20.0}, {{560.0, 100.0, 290.0}, -8.0, 14.0, 45.0},
        {{660.0, 30.0, 190.0}, 14.0, 8.0, -60.0},     {{540.0, -50.0, 340.0}, -14.0, -12.0, 75.0},
    };
#if defined(BINLIGHT_SANITIZED)
    teach.resize(9);  // a sanitized burst takes half a minute; nine poses still pin the pose down
#endif
    const std::size_t by_serial = teach.size() - 2;
    const std::size_t by_ur = teach.size() - 1;
    for (std::size_t k = 0; k < teach.size(); ++k) {
        const geom::Pose flange = flange_for(teach[k]);
        const std::string kept = "OK CAL " + std::to_string(k + 1);
        if (k == by_serial) {
            pty.send(cal_add(flange) + "\r\n");
            EXPECT_EQ(pty.read_line(kScanWait + 5s), kept) << "pose " << k << " over the serial line";
        } else if (k == by_ur) {
            // The UR dialect answers OK with code 0 and no numbers.
            EXPECT_EQ(ur.ask(cal_add_ur(flange), kScanWait + 5s), "(0,0,0,0,0,0,0,0,0,0)") << "pose " << k;
        } else {
            EXPECT_EQ(robot.ask(cal_add(flange), kScanWait + 5s), kept) << "pose " << k;
        }
    }
    EXPECT_EQ(robot.ask("NEXT"), "ERR 409 STATE") << "the latest scan measured the ball, not parts";

    const std::string solved = robot.ask("CAL SOLVE");
    std::istringstream words(solved);
    std::string ok;
    std::string cal;
    int samples = 0;
    double rms = -1.0;
    words >> ok >> cal >> samples >> rms;
    ASSERT_EQ(ok + " " + cal + " " + std::to_string(samples), "OK CAL " + std::to_string(teach.size())) << solved;
    // The robot stands its flange within 0.2 mm per axis of what it says.
    EXPECT_GT(rms, 0.05) << solved;
    EXPECT_LT(rms, 0.6) << solved;

    // The stored pose against the simulator's truth.
    const capture::HandEye stored = capture::read_hand_eye(run_dir + "/hand-eye.toml");
    const geom::Pose truth =
        sim::rig_calibration(sim::load_scene_file(source_dir() + "/firmware_config/scenes/default.toml")).T_base_camera;
    const double position_error = (stored.T_base_camera.translation() - truth.translation()).norm();
    const double rotation_error = angle_deg(stored.T_base_camera.linear(), truth.linear());
    // What a pick at the bin floor's centre is then off by.
    const Vector3d floor(600.0, 0.0, 50.0);
    const double floor_error = (stored.T_base_camera * (truth.inverse() * floor) - floor).norm();
    std::printf(
        "CAL SOLVE over %zu samples: rms %.3f mm; camera off the truth by %.3f mm and %.4f deg, %.3f mm at "
        "the bin floor (it was told 7.8 mm and 1.1 deg off)\n",
        teach.size(), rms, position_error, rotation_error, floor_error);
    // Within what the robot's 0.2 mm allows over this spread of poses:
    // the pose is off most far from the samples, at the camera itself.
    EXPECT_LT(position_error, 2.0);
    EXPECT_LT(rotation_error, 0.15);
    EXPECT_LT(floor_error, 0.6);
    EXPECT_EQ(stored.samples, static_cast<int>(teach.size()));

    // Picks measured with the solved pose hold in the simulated world.
    // Sanitized builds scan several times slower: no picks there.
    int done = 0;
#if defined(BINLIGHT_SANITIZED)
    const int pick_scans = 0;
#else
    const int pick_scans = 6;
#endif
    for (int scan = 0; scan < pick_scans && done < 3; ++scan) {
        ASSERT_TRUE(robot.ask("SCAN").rfind("OK SCAN ", 0) == 0);
        const std::string pick = robot.ask("NEXT " + kWaitMs, kScanWait + 5s);
        if (pick.rfind("PICK ", 0) != 0) {
            continue;
        }
        std::istringstream fields(pick);
        std::string word;
        std::string scan_id;
        std::string pick_id;
        fields >> word >> scan_id >> pick_id;
        EXPECT_EQ(robot.ask("DONE " + pick_id + " OK"), "OK DONE " + pick_id);
        ++done;
    }
    if (pick_scans > 0) {
        EXPECT_GE(done, 2);
        // The simulated world takes each part away before the next burst.
        ASSERT_TRUE(robot.ask("SCAN").rfind("OK SCAN ", 0) == 0);
        ASSERT_TRUE(robot.ask("CAPTURED " + kWaitMs, kScanWait + 5s).rfind("OK CAPTURED ", 0) == 0);
    }
    pty.send("CAL RESET\n");
    EXPECT_EQ(pty.read_line(2s), "OK CAL 0");
    EXPECT_EQ(ur.ask("CAL SOLVE"), "(409,0,0,0,0,0,0,0,0,0)") << "the samples are gone";
    ASSERT_EQ(daemon->stop(), 0) << daemon->log();
    const std::string log = daemon->log();
    EXPECT_TRUE(contains(log, "sim: " + std::to_string(done) + " picks held, 0 not held or wrong")) << log;

    // Started again, the cell measures with the stored pose.
    const int port2 = free_tcp_port();
    daemon = std::make_unique<DaemonProcess>(BINLIGHTD_PATH, arguments(port2, run_dir));
    ASSERT_TRUE(daemon->wait_for_notification("READY=1", 60s)) << daemon->log();
    EXPECT_TRUE(contains(daemon->log(), "binlightd: camera pose from " + run_dir + "/hand-eye.toml")) << daemon->log();
    EXPECT_EQ(daemon->stop(), 0);
    std::filesystem::remove_all(run_dir);
}

}  // namespace
}  // namespace binlight::testing
