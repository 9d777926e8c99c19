// Hardware-in-the-loop replay: simulated captures, written here as the
// simulator records them, played through binlightd by the replay camera
// while robots ask for picks over a real TCP socket, a pseudo-terminal and
// Modbus TCP. Every pick a robot reports done is judged by the daemon
// against the capture's truth, and must hold.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cell/cell_config.hpp"
#include "daemon/sim_cell.hpp"
#include "drivers/sim/sim_capture.hpp"
#include "support/daemon_process.hpp"
#include "support/modbus_client.hpp"
#include "support/pty.hpp"

namespace binlight::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Saving a scan: a second or two of CPU, at the lowest priority.
constexpr auto kSaveWait = 10 * kScanWait;

std::string config_file() {
    return std::string(BINLIGHT_SOURCE_DIR) + "/firmware_config/sim-cell.toml";
}

const std::vector<std::string> kScene = {"sim.set=[\"pile.count=8\"]"};
constexpr std::uint64_t kSeeds[] = {21, 22, 23};

std::vector<std::string> words(const std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> out;
    for (std::string w; in >> w;) {
        out.push_back(w);
    }
    return out;
}

bool starts_with(const std::string& text, const std::string& prefix) {
    return text.rfind(prefix, 0) == 0;
}

// The captures are rendered as the simulated cell would render its scans:
// its scene, its patterns, other seeds; each only once a test needs it.
class ReplayCellTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        char pattern[] = "/tmp/binlight-hil-XXXXXX";
        ASSERT_NE(::mkdtemp(pattern), nullptr);
        captures_ = pattern;
    }
    static void TearDownTestSuite() { fs::remove_all(captures_); }

    // The folder holding the first `count` captures.
    static fs::path captures(std::size_t count) {
        for (std::size_t k = 0; k < count; ++k) {
            const fs::path folder = captures_ / ("scan-" + std::to_string(k + 1));
            if (fs::exists(folder)) {
                continue;
            }
            std::vector<std::string> overrides = kScene;
            overrides.push_back("sim.seed=" + std::to_string(kSeeds[k]));
            const cell::CellConfig config = cell::load_cell_config(config_file(), overrides);
            const sim::SimWorld world(daemon::simulated_scene(config));
            sim::write_simulated_capture(world, folder, "replay_test");
        }
        return captures_;
    }

    // The replay cell on `replay`; with `replay` empty, the simulated cell.
    void start(const std::vector<std::string>& extra, const fs::path& replay) {
        char run[] = "/tmp/binlightd-run-XXXXXX";
        ASSERT_NE(::mkdtemp(run), nullptr);
        run_dir_ = run;
        port_ = free_tcp_port();
        std::vector<std::string> args = {"--config", config_file(),
                                         "--set",    "link.0.port=" + std::to_string(port_),
                                         "--set",    "realtime.lock_memory=false",
                                         "--set",    "diagnostics.run_dir=\"" + std::string(run) + "\""};
        if (replay.empty()) {
            args.insert(args.end(), {"--set", kScene.front()});
        } else {
            args.insert(args.end(),
                        {"--set", "camera.driver=\"replay\"", "--set", "camera.replay=\"" + replay.string() + "\""});
        }
#if defined(BINLIGHT_SANITIZED)
        // Sanitized scans take minutes: the budget and NEXT's longest wait with them.
        args.insert(args.end(), {"--set", "cycle.budget_ms=300000", "--set", "cycle.max_wait_ms=300000"});
#endif
        for (const std::string& e : extra) {
            args.insert(args.end(), {"--set", e});
        }
        daemon_ = std::make_unique<DaemonProcess>(BINLIGHTD_PATH, args);
    }
    void TearDown() override {
        if (daemon_ && HasFailure()) {
            std::fprintf(stderr, "binlightd log:\n%s\n", daemon_->log().c_str());
        }
    }

    static fs::path captures_;
    fs::path run_dir_;
    int port_ = 0;
    std::unique_ptr<DaemonProcess> daemon_;
};

fs::path ReplayCellTest::captures_;

// A robot on a text link: SCAN, then every pick reported done until the
// scan has none left. The PICK lines it was given.
template <typename Ask>
std::vector<std::string> take_every_pick(Ask ask, int scan) {
    const std::string id = std::to_string(scan);
    EXPECT_EQ(ask("SCAN"), "OK SCAN " + id);
    std::vector<std::string> picks;
    std::string line = ask("NEXT " + kWaitMs);
    while (starts_with(line, "PICK " + id + " ")) {
        picks.push_back(line);
        const std::string pick = words(line)[2];
        EXPECT_EQ(ask("DONE " + pick + " OK"), "OK DONE " + pick);
        line = ask("NEXT");
    }
    EXPECT_TRUE(starts_with(line, "NONE " + id + " ") || line == "EMPTY " + id) << line;
    return picks;
}

TEST_F(ReplayCellTest, RobotsOnEveryLinkTakePicksThatHoldAgainstTheTruth) {
    test::Pty pty;
    ASSERT_FALSE(pty.slave_path().empty());
    const int modbus_port = free_tcp_port();
    start({"link.1.type=\"serial\"", "link.1.name=\"serial\"", "link.1.device=\"" + pty.slave_path() + "\"",
           "link.2.type=\"modbus_tcp\"", "link.2.name=\"plc\"", "link.2.port=" + std::to_string(modbus_port)},
          captures(std::size(kSeeds)));
    ASSERT_TRUE(daemon_->wait_for_notification("READY=1", 120s)) << daemon_->log();

    // Scan 1 (capture 1) over TCP, scan 2 (capture 2) over the serial line.
    RobotClient robot(port_);
    const std::vector<std::string> first =
        take_every_pick([&robot](const std::string& r) { return robot.ask(r, kScanWait + 5s); }, 1);
    const std::vector<std::string> second = take_every_pick(
        [&pty](const std::string& r) {
            pty.send(r + "\n");
            return pty.read_line(kScanWait + 5s);
        },
        2);

    // Scan 3 (capture 3) over Modbus: SCAN 1, NEXT 2 until not BUSY (4),
    // DONE OK 3 for every PICK (1), until NONE (3) or EMPTY (2).
    ModbusClient plc(modbus_port);
    ASSERT_TRUE(plc.connected());
    std::vector<std::uint16_t> r = plc.request(1, 0);
    ASSERT_EQ(r.size(), 31U);
    EXPECT_EQ(r[3], 3) << "scan 3";
    int third = 0;
    const auto deadline = std::chrono::steady_clock::now() + kScanWait;
    while (std::chrono::steady_clock::now() < deadline) {
        r = plc.request(2, 0);
        ASSERT_EQ(r.size(), 31U);
        if (r[1] == 4) {
            std::this_thread::sleep_for(20ms);
            continue;
        }
        if (r[1] != 1) {
            break;
        }
        ++third;
        const std::vector<std::uint16_t> done = plc.request(3, r[4]);
        ASSERT_EQ(done.size(), 31U);
        EXPECT_EQ(done[1], 0) << "DONE " << r[4] << " OK";
    }
    EXPECT_TRUE(r[1] == 3 || r[1] == 2) << "NONE or EMPTY at the end, not " << r[1];

    // Scan 4 plays capture 1 again: the same first pick, to the digit. Its
    // burst also has the picks of scan 3 judged.
    ASSERT_FALSE(first.empty()) << "capture 1 offered no pick";
    EXPECT_EQ(robot.ask("SCAN"), "OK SCAN 4");
    const std::string again = robot.ask("NEXT " + kWaitMs, kScanWait + 5s);
    EXPECT_EQ(again.substr(7), first.front().substr(7)) << again << " vs " << first.front();

    ASSERT_EQ(daemon_->stop(), 0);
    const int done = static_cast<int>(first.size() + second.size()) + third;
    std::fprintf(stderr, "picks per capture: %zu, %zu, %d\n", first.size(), second.size(), third);
    EXPECT_GE(second.size(), 1U);
    EXPECT_GE(third, 1);
    const std::string log = daemon_->log();
    const std::size_t summary = log.rfind("replay: ");
    int held = -1;
    int failed = -1;
    int unjudged = -1;
    ASSERT_NE(summary, std::string::npos) << log;
    ASSERT_EQ(std::sscanf(log.c_str() + summary, "replay: %d picks held, %d not held or wrong, %d", &held, &failed,
                          &unjudged),
              3)
        << log;
    EXPECT_EQ(held, done) << "every pick reported done held its part";
    EXPECT_EQ(failed, 0);
    EXPECT_EQ(unjudged, 0) << "every capture carried its truth";
    EXPECT_NE(log.find("replay: 3 capture(s)"), std::string::npos);
}

TEST_F(ReplayCellTest, RefusesCapturesOfAnotherPatternSequence) {
    start({"patterns.phase_steps=5"}, captures(1));
    EXPECT_EQ(daemon_->wait_exit(60s), 1);
    EXPECT_NE(daemon_->log().find("camera.replay: "), std::string::npos) << daemon_->log();
    EXPECT_NE(daemon_->log().find("[patterns]"), std::string::npos) << daemon_->log();
}

TEST_F(ReplayCellTest, RefusesAPlaceWithNoCapture) {
    start({}, captures_ / "scan-9");
    EXPECT_EQ(daemon_->wait_exit(60s), 1);
    EXPECT_NE(daemon_->log().find("camera.replay: "), std::string::npos) << daemon_->log();
    EXPECT_NE(daemon_->log().find("no capture there"), std::string::npos) << daemon_->log();
}

// The technician's command against the running daemon's control socket.
std::string run_cli(const std::string& arguments) {
    return command_output(std::string(BINLIGHT_PATH) + " " + arguments);
}

std::size_t files_in(const fs::path& folder) {
    std::size_t n = 0;
    for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
        n += e.is_regular_file() ? 1 : 0;
    }
    return n;
}

// SAVE keeps what the robot was offered; the recording replays to the
// same pick; `dump` and `record` write the same kind of folder.
TEST_F(ReplayCellTest, ASavedScanReplaysToThePickTheRobotWasOffered) {
    const fs::path recordings = captures_.parent_path() / (captures_.filename().string() + "-recordings");
    start({"diagnostics.recordings=\"" + recordings.string() + "\""}, captures(std::size(kSeeds)));
    ASSERT_TRUE(daemon_->wait_for_notification("READY=1", 120s)) << daemon_->log();
    RobotClient robot(port_);
    EXPECT_EQ(robot.ask("SAVE"), "ERR 409 STATE") << "nothing to save before a scan";
    EXPECT_EQ(robot.ask("SAVE .hidden"), "ERR 400 SYNTAX");
    EXPECT_EQ(robot.ask("SCAN"), "OK SCAN 1");
    const std::string offered = robot.ask("NEXT " + kWaitMs, kScanWait + 5s);
    ASSERT_TRUE(starts_with(offered, "PICK 1 1 ")) << offered;
    EXPECT_EQ(robot.ask("SAVE missed-pick"), "OK SAVE 1");
    EXPECT_EQ(robot.ask("SAVE again"), "ERR 409 STATE") << "the scan is already being saved";

    // dump: the next scan saved, waited for, copied where the technician says.
    const std::string control = "--socket " + (run_dir_ / "binlightd-control.sock").string();
    EXPECT_EQ(robot.ask("SCAN"), "OK SCAN 2");
    ASSERT_TRUE(starts_with(robot.ask("NEXT " + kWaitMs, kScanWait + 5s), "PICK 2 1 "));
    const fs::path dumped = recordings.parent_path() / (recordings.filename().string() + "-dump");
    const std::string dump =
        run_cli("dump --timeout " + std::to_string(kSaveWait.count()) + " --out " + dumped.string() + " " + control);
    EXPECT_NE(dump.find("OK SAVE 2"), std::string::npos) << dump;
    for (const char* file : {"manifest.toml", "calibration.toml", "scan.json", "detections.json", "decoded/depth.tiff",
                             "decoded/depth.png", "decoded/cloud.ply"}) {
        EXPECT_TRUE(fs::is_regular_file(dumped / file)) << file << "\n" << dump;
    }
    EXPECT_EQ(files_in(dumped / "frames"), files_in(captures_ / "scan-2" / "frames"));

    // record: the next scans, each in its own folder (two; one in the
    // sanitized builds, where a save takes half a minute of CPU).
#if defined(BINLIGHT_SANITIZED)
    const int recorded_scans = 1;
#else
    const int recorded_scans = 2;
#endif
    const std::string record = "record " + std::to_string(recorded_scans) + " --label rec " + control;
    EXPECT_NE(run_cli(record).find("OK RECORD " + std::to_string(recorded_scans)), std::string::npos);
    for (int k = 0; k < recorded_scans; ++k) {
        const std::string scan = std::to_string(3 + k);
        EXPECT_EQ(robot.ask("SCAN"), "OK SCAN " + scan);
        EXPECT_TRUE(starts_with(robot.ask("NEXT " + kWaitMs, kScanWait + 5s), "PICK " + scan + " "));
    }
    // The writer works at the lowest priority: wait for it.
    const std::string look = "--socket " + (run_dir_ / "binlightd.sock").string();
    const auto written = [&look] {
        const std::string status = run_cli("status --json " + look);
        const std::size_t at = status.find("\"written\":");
        return at == std::string::npos ? -1 : std::atoi(status.c_str() + at + 10);
    };
    const auto deadline = std::chrono::steady_clock::now() + kSaveWait;
    const int saved_scans = 2 + recorded_scans;
    while (written() < saved_scans && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(200ms);
    }
    EXPECT_EQ(written(), saved_scans) << run_cli("status --json " + look);
    ASSERT_EQ(daemon_->stop(), 0);
    for (std::istringstream log(daemon_->log()); !log.eof();) {
        std::string line;
        std::getline(log, line);
        if (line.find(" saved in ") != std::string::npos) {
            std::fprintf(stderr, "%s\n", line.c_str());  // how long the writer took
        }
    }
    std::vector<fs::path> folders;
    for (const fs::directory_entry& e : fs::directory_iterator(recordings)) {
        folders.push_back(e.path());
    }
    std::sort(folders.begin(), folders.end());
    ASSERT_EQ(folders.size(), static_cast<std::size_t>(saved_scans)) << daemon_->log();
    fs::path saved;
    int recorded = 0;
    for (const fs::path& folder : folders) {
        const std::string name = folder.filename().string();
        saved = name.find("-scan-1-missed-pick") != std::string::npos ? folder : saved;
        recorded += name.find("-rec") != std::string::npos ? 1 : 0;
    }
    EXPECT_EQ(recorded, recorded_scans);
    ASSERT_FALSE(saved.empty());

    // The saved scan, replayed alone: the very pick the robot was offered.
    start({}, saved);
    ASSERT_TRUE(daemon_->wait_for_notification("READY=1", 120s)) << daemon_->log();
    RobotClient again(port_);
    EXPECT_EQ(again.ask("SCAN"), "OK SCAN 1");
    EXPECT_EQ(again.ask("NEXT " + kWaitMs, kScanWait + 5s), offered);
    ASSERT_EQ(daemon_->stop(), 0);
    fs::remove_all(recordings);
    fs::remove_all(dumped);
}

// `binlight replay`: a recording through the running simulated cell. The
// next scan sees it instead of the simulated camera, gives the pick the
// replay cell gives for it, and its DONE does not touch the world; then
// the camera is back.
TEST_F(ReplayCellTest, ARecordingPlaysThroughTheRunningSimulatedCell) {
    start({}, captures(1) / "scan-1");
    ASSERT_TRUE(daemon_->wait_for_notification("READY=1", 120s)) << daemon_->log();
    std::string expected;
    {
        RobotClient robot(port_);
        EXPECT_EQ(robot.ask("SCAN"), "OK SCAN 1");
        expected = robot.ask("NEXT " + kWaitMs, kScanWait + 5s);
    }
    ASSERT_TRUE(starts_with(expected, "PICK 1 1 ")) << expected;
    ASSERT_EQ(daemon_->stop(), 0);

    start({"sim.seed=99"}, "");
    ASSERT_TRUE(daemon_->wait_for_notification("READY=1", 120s)) << daemon_->log();
    const std::string control = "--socket " + (run_dir_ / "binlightd-control.sock").string();
    const std::string refused = run_cli("replay " + (captures_ / "scan-9").string() + " " + control);
    EXPECT_NE(refused.find("no capture there"), std::string::npos) << refused;
    const std::string queued = run_cli("replay " + (captures_ / "scan-1").string() + " " + control);
    EXPECT_NE(queued.find("the next 1 scan(s)"), std::string::npos) << queued;
    RobotClient robot(port_);
    EXPECT_EQ(robot.ask("SCAN"), "OK SCAN 1");
    EXPECT_EQ(robot.ask("NEXT " + kWaitMs, kScanWait + 5s), expected) << "the recording, not the simulated bin";
    EXPECT_EQ(robot.ask("DONE 1 OK"), "OK DONE 1");
    EXPECT_EQ(robot.ask("SCAN"), "OK SCAN 2");
    const std::string live = robot.ask("NEXT " + kWaitMs, kScanWait + 5s);
    EXPECT_TRUE(starts_with(live, "PICK 2 1 ")) << live;
    EXPECT_NE(live.substr(7), expected.substr(7)) << "the simulated camera again";
    ASSERT_EQ(daemon_->stop(), 0);
    EXPECT_NE(daemon_->log().find("sim: 0 picks held, 0 not held or wrong, 8 parts left"), std::string::npos)
        << "the replayed pick did not reach the simulated world\n"
        << daemon_->log();
}

}  // namespace
}  // namespace binlight::testing
