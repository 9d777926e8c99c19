// binlightd end to end on the simulated cell: started as systemd would
// start it (NOTIFY_SOCKET, WATCHDOG_USEC), driven by a robot over a real
// TCP socket, following ROBOT-PROTOCOL.md.

#include <gtest/gtest.h>

#include <modbus/modbus.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/daemon_process.hpp"
#include "support/modbus_client.hpp"
#include "support/pty.hpp"

namespace binlight::testing {
namespace {

using namespace std::chrono_literals;

std::string config_file() {
    return std::string(BINLIGHT_SOURCE_DIR) + "/firmware_config/sim-cell.toml";
}

// A small pile keeps each start-up and scan short; everything else is the
// default simulated cell.
std::vector<std::string> arguments(int port, const std::vector<std::string>& extra = {}) {
    return sim_cell_arguments(config_file(), port, make_run_directory(), 4, extra);
}

// Five frames rendered, then the frame timeout: seconds at most, several
// times that under a sanitizer.
#if defined(BINLIGHT_SANITIZED)
constexpr auto kStallBound = 60s;
#else
constexpr auto kStallBound = 5s;
#endif

// The words of a response line.
std::vector<std::string> words(const std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> out;
    for (std::string w; in >> w;) {
        out.push_back(w);
    }
    return out;
}

bool is_unsigned(const std::string& w) {
    return !w.empty() && w.find_first_not_of("0123456789") == std::string::npos;
}

// A number with exactly two decimals, as the page prints positions.
bool two_decimals(const std::string& w) {
    const std::size_t dot = w.find('.');
    const std::string whole = w.substr(w[0] == '-' ? 1 : 0, dot - (w[0] == '-' ? 1 : 0));
    return dot != std::string::npos && is_unsigned(whole) && w.size() - dot - 1 == 2 && is_unsigned(w.substr(dot + 1));
}

// PICK <scan> <pick> <part> <x> <y> <z> <a> <b> <c> <score> <left> (zyx_deg).
bool is_pick_line(const std::string& line, const std::string& scan, const std::string& pick) {
    const std::vector<std::string> w = words(line);
    if (w.size() != 12 || w[0] != "PICK" || w[1] != scan || w[2] != pick || !is_unsigned(w[3]) || std::stoi(w[3]) < 1 ||
        std::stoi(w[3]) > 99 || !is_unsigned(w[11])) {
        return false;
    }
    for (std::size_t k = 4; k <= 10; ++k) {
        if (!two_decimals(w[k])) {
            return false;
        }
    }
    const double score = std::stod(w[10]);
    return score >= 0.0 && score <= 1.0;
}

// OK <state> <scan> <left> <cycle_ms> <fault>, with left and cycle_ms as
// given or, where empty, any number.
bool is_status(const std::string& line, const std::string& state, const std::string& scan, const std::string& left,
               const std::string& cycle, const std::string& fault) {
    const std::vector<std::string> w = words(line);
    return w.size() == 6 && w[0] == "OK" && w[1] == state && w[2] == scan && is_unsigned(w[3]) &&
           (left.empty() || w[3] == left) && is_unsigned(w[4]) && (cycle.empty() || w[4] == cycle) && w[5] == fault;
}

bool starts_with(const std::string& text, const std::string& prefix) {
    return text.rfind(prefix, 0) == 0;
}

class DaemonTest : public ::testing::Test {
protected:
    void start(const std::vector<std::string>& extra = {}, std::chrono::microseconds watchdog = 0us) {
        port_ = free_tcp_port();
        daemon_ = std::make_unique<DaemonProcess>(BINLIGHTD_PATH, arguments(port_, extra), watchdog);
        ASSERT_TRUE(daemon_->wait_for_notification("READY=1", 60s)) << daemon_->log();
    }
    void TearDown() override {
        if (daemon_ && HasFailure()) {
            std::fprintf(stderr, "binlightd log:\n%s\n", daemon_->log().c_str());
        }
    }

    int port_ = 0;
    std::unique_ptr<DaemonProcess> daemon_;
};

TEST_F(DaemonTest, ScansAndOffersPicksThroughTheTextDialect) {
    start();
    RobotClient robot(port_);
    ASSERT_TRUE(robot.connected());
    EXPECT_EQ(robot.ask("PING"), "OK PONG 1");
    EXPECT_EQ(robot.ask("STATUS"), "OK IDLE 0 0 0 0");
    EXPECT_EQ(robot.ask("NEXT"), "ERR 409 STATE") << "NEXT before any SCAN";
    EXPECT_EQ(robot.ask("DONE 1 OK"), "ERR 409 STATE");
    EXPECT_EQ(robot.ask("SCAN"), "OK SCAN 1");
    EXPECT_EQ(robot.ask("SCAN"), "OK SCAN 1") << "while a scan runs, SCAN answers its id";
    const std::string running = robot.ask("STATUS");
    EXPECT_TRUE(running == "OK ACQUIRING 1 0 0 0" || running == "OK PROCESSING 1 0 0 0") << running;
    EXPECT_EQ(robot.ask("CAPTURED " + kWaitMs, kScanWait + 5s), "OK CAPTURED 1");
    const std::string pick = robot.ask("NEXT " + kWaitMs, kScanWait + 5s);
    ASSERT_TRUE(is_pick_line(pick, "1", "1")) << pick;
    EXPECT_EQ(robot.ask("NEXT"), pick) << "NEXT again before DONE returns the same pick";
    const std::string status = robot.ask("STATUS");
    EXPECT_TRUE(is_status(status, "READY", "1", "", "", "0") && words(status)[3] != "0" && words(status)[4] != "0")
        << status;
    EXPECT_EQ(robot.ask("DONE 1 OK"), "OK DONE 1");
    EXPECT_EQ(robot.ask("DONE 1 OK"), "OK DONE 1") << "a repeated DONE is answered and changes nothing";
    EXPECT_EQ(robot.ask("DONE 77 OK"), "ERR 404 UNKNOWN");
    const std::string second = robot.ask("NEXT");
    EXPECT_TRUE(starts_with(second, "PICK 1 ") || second == "NONE 1 USED") << second;
    EXPECT_NE(second, pick);

    EXPECT_EQ(daemon_->stop(), 0) << daemon_->log();
    bool stopping = false;
    bool status_sent = false;
    for (const std::string& n : daemon_->notifications()) {
        stopping = stopping || n.find("STOPPING=1") != std::string::npos;
        status_sent = status_sent || n.find("STATUS=") != std::string::npos;
    }
    EXPECT_TRUE(stopping);
    EXPECT_TRUE(status_sent);
}

TEST_F(DaemonTest, AnswersEveryBadRequestAndKeepsServing) {
    start();
    RobotClient robot(port_);
    ASSERT_TRUE(robot.connected());
    EXPECT_EQ(robot.ask("HELLO"), "ERR 404 UNKNOWN");
    EXPECT_EQ(robot.ask("NEXT soon"), "ERR 400 SYNTAX");
    EXPECT_EQ(robot.ask("DONE 1 MAYBE"), "ERR 400 SYNTAX");
    EXPECT_EQ(robot.ask("PART nothing_like_it"), "ERR 404 UNKNOWN");
    EXPECT_EQ(robot.ask("PART 98"), "ERR 404 UNKNOWN");
    EXPECT_EQ(robot.ask("ping\xe9"), "ERR 400 SYNTAX") << "a byte that is not ASCII";
    EXPECT_EQ(robot.ask("ping"), "OK PONG 1") << "commands are case-insensitive";
    robot.send("PI");
    EXPECT_EQ(robot.ask("NG\r"), "OK PONG 1") << "a line in two pieces, ended by CR LF";
    // One megabyte without an LF, then its LF: one ERR 413, then service.
    robot.send(std::string(1 << 20, 'A'));
    EXPECT_EQ(robot.ask(""), "ERR 413 LINE");
    EXPECT_EQ(robot.ask("PING"), "OK PONG 1");
    EXPECT_EQ(robot.ask("PART pin"), "OK PART PIN");
    EXPECT_EQ(robot.ask("ABORT"), "OK ABORT");
    // Several requests in one write are answered in order.
    robot.send("PING\nSTATUS\nPING\n");
    EXPECT_EQ(robot.read_line(), "OK PONG 1");
    EXPECT_TRUE(starts_with(robot.read_line(), "OK IDLE"));
    EXPECT_EQ(robot.read_line(), "OK PONG 1");
}

TEST_F(DaemonTest, AClientThatNeverReadsIsClosedAndDelaysNoOne) {
    start();
    RobotClient deaf(port_);
    ASSERT_TRUE(deaf.connected());
    const int small = 4096;
    ::setsockopt(deaf.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    RobotClient robot(port_);
    ASSERT_TRUE(robot.connected());
    // Requests by the hundred thousand, their answers never read: more than
    // any socket buffer holds.
    std::thread flood([&deaf] {
        std::string requests;
        for (int k = 0; k < 1000; ++k) {
            requests += "STATUS\n";
        }
        for (int k = 0; k < 600; ++k) {
            deaf.send(requests);
        }
    });
    const auto start_time = std::chrono::steady_clock::now();
    for (int k = 0; k < 200; ++k) {
        ASSERT_EQ(robot.ask("PING", 1s), "OK PONG 1");
    }
    EXPECT_LT(std::chrono::steady_clock::now() - start_time, 2s);
    flood.join();
    EXPECT_TRUE(deaf.closed_by_peer(5s)) << "a client that does not read is closed";
    EXPECT_EQ(robot.ask("PING", 1s), "OK PONG 1");
}

TEST_F(DaemonTest, ClientsPastTheLimitAndIdleOnesAreClosed) {
    start({"link.0.max_clients=4", "link.0.idle_timeout_s=2"});
    std::vector<std::unique_ptr<RobotClient>> idle;
    for (int k = 0; k < 4; ++k) {
        idle.push_back(std::make_unique<RobotClient>(port_));
        ASSERT_TRUE(idle.back()->connected());
    }
    RobotClient one_too_many(port_);
    EXPECT_TRUE(one_too_many.closed_by_peer(1s)) << "past max_clients a connection is closed at once";
    EXPECT_EQ(idle.front()->ask("PING", 1s), "OK PONG 1") << "the clients within the limit are served";
    for (const auto& client : idle) {
        EXPECT_TRUE(client->closed_by_peer(4s)) << "idle past idle_timeout_s";
    }
    RobotClient later(port_);
    EXPECT_EQ(later.ask("PING", 1s), "OK PONG 1") << "their places are free again";
}

TEST_F(DaemonTest, AHalfLineIsClosedTenSecondsAfterItsFirstByte) {
    start();
    RobotClient half(port_);
    half.send("PIN");
    const auto sent = std::chrono::steady_clock::now();
    EXPECT_TRUE(half.closed_by_peer(12s));
    const auto waited = std::chrono::steady_clock::now() - sent;
    EXPECT_GE(waited, 10s);
    EXPECT_LT(waited, 11s);
}

TEST_F(DaemonTest, ACameraThatStopsMidBurstFaultsAndTheCellRecovers) {
    start({"sim.stall_scans=[1]", "sim.stall_after_frames=5", "camera.frame_timeout_ms=300"});
    RobotClient robot(port_);
    ASSERT_TRUE(robot.connected());
    EXPECT_EQ(robot.ask("SCAN"), "OK SCAN 1");
    const auto asked = std::chrono::steady_clock::now();
    EXPECT_EQ(robot.ask("NEXT " + kWaitMs, kScanWait + 5s), "ERR 503 HARDWARE");
    // Five frames rendered, then the 300 ms frame timeout.
    EXPECT_LT(std::chrono::steady_clock::now() - asked, kStallBound);
    const std::string fault = robot.ask("STATUS");
    EXPECT_TRUE(is_status(fault, "FAULT", "1", "0", "", "503")) << fault;
    EXPECT_EQ(robot.ask("CAPTURED"), "ERR 503 HARDWARE");
    EXPECT_EQ(robot.ask("SCAN"), "OK SCAN 2");
    const std::string pick = robot.ask("NEXT " + kWaitMs, kScanWait + 5s);
    EXPECT_TRUE(starts_with(pick, "PICK 2 1 ")) << pick;
    EXPECT_TRUE(starts_with(robot.ask("STATUS"), "OK READY 2 "));
}

TEST_F(DaemonTest, FeedsTheWatchdogWhileEveryThreadRuns) {
    start({}, 400000us);
    const std::size_t before = daemon_->notifications().size();
    EXPECT_TRUE(daemon_->wait_for_notification("WATCHDOG=1", 3s));
    EXPECT_GT(daemon_->notifications().size(), before);
}

TEST(Daemon, RefusesABadConfigNamingTheFileAndKey) {
    DaemonProcess daemon(BINLIGHTD_PATH, {"--config", config_file(), "--set", "link.0.port=70000"});
    EXPECT_EQ(daemon.wait_exit(30s), 1);
    const std::string log = daemon.log();
    EXPECT_NE(log.find("sim-cell.toml"), std::string::npos) << log;
    EXPECT_NE(log.find("port"), std::string::npos) << log;
    EXPECT_NE(log.find("65535"), std::string::npos) << log;
    DaemonProcess check(BINLIGHTD_PATH, {"--config", config_file(), "--check"});
    EXPECT_EQ(check.wait_exit(30s), 0) << check.log();
}

}  // namespace
}  // namespace binlight::testing

namespace binlight::testing {
namespace {

// One line from a pty master, without its LF; "" at the timeout.
TEST_F(DaemonTest, ServesTheTextDialectOnASerialLine) {
    test::Pty pty;
    ASSERT_FALSE(pty.slave_path().empty());
    start({"link.1.type=\"serial\"", "link.1.name=\"serial\"", "link.1.device=\"" + pty.slave_path() + "\"",
           "link.1.baud=115200"});
    pty.send("PING\r\n");
    EXPECT_EQ(pty.read_line(2s), "OK PONG 1");
    pty.send("SCAN\n");
    EXPECT_EQ(pty.read_line(2s), "OK SCAN 1");
    pty.send("NEXT " + kWaitMs + "\n");
    const std::string pick = pty.read_line(kScanWait + 5s);
    EXPECT_TRUE(starts_with(pick, "PICK 1 1 ")) << pick;
    // The TCP link sees the same pick book: the same pick again.
    RobotClient robot(port_);
    EXPECT_EQ(robot.ask("NEXT"), pick);
    pty.send("DONE 1 OK\n");
    EXPECT_EQ(pty.read_line(2s), "OK DONE 1");
    pty.send("NEXT\x80\n");
    EXPECT_EQ(pty.read_line(2s), "ERR 400 SYNTAX");
}

TEST_F(DaemonTest, ServesTheRegisterMapOverModbusTcp) {
    const int modbus_port = free_tcp_port();
    start({"link.1.type=\"modbus_tcp\"", "link.1.name=\"plc\"", "link.1.port=" + std::to_string(modbus_port)});
    ModbusClient plc(modbus_port);
    ASSERT_TRUE(plc.connected());
    // SCAN (1): status 0, scan id in register 13.
    std::vector<std::uint16_t> r = plc.request(1, 0);
    ASSERT_EQ(r.size(), 31U);
    EXPECT_EQ(r[1], 0) << "status OK";
    EXPECT_EQ(r[3], 1) << "scan 1";
    // NEXT (2) answers BUSY (4) until the picks land, then PICK (1).
    std::vector<std::uint16_t> pick;
    const auto deadline = std::chrono::steady_clock::now() + kScanWait;
    while (std::chrono::steady_clock::now() < deadline) {
        pick = plc.request(2, 0);
        ASSERT_EQ(pick.size(), 31U);
        if (pick[1] != 4) {
            break;
        }
        std::this_thread::sleep_for(50ms);
    }
    ASSERT_EQ(pick[1], 1) << "PICK";
    EXPECT_EQ(pick[2], 3) << "state READY";
    EXPECT_EQ(pick[3], 1);
    EXPECT_EQ(pick[4], 1) << "pick 1";
    EXPECT_GE(pick[5], 1);
    EXPECT_LE(pick[5], 99);
    // The pose as float32, high word first: the same numbers as the text link.
    RobotClient robot(port_);
    const std::string line = robot.ask("NEXT");
    std::istringstream in(line);
    std::string word;
    in >> word >> word >> word >> word;  // PICK scan pick part
    for (int k = 0; k < 6; ++k) {
        double expected = 0.0;
        in >> expected;
        const float value = modbus_get_float_abcd(&pick[static_cast<std::size_t>(10 + 2 * k)]);
        EXPECT_NEAR(value, expected, 0.006) << "pose number " << k;
    }
    // A counter that did not change is not executed twice.
    const std::uint16_t same[3] = {3, plc.counter(), 1};
    ASSERT_EQ(modbus_write_registers(plc.context(), 0, 3, same), 3);
    std::this_thread::sleep_for(100ms);
    EXPECT_EQ(robot.ask("NEXT"), line) << "DONE with a stale counter did nothing";
    // DONE OK (3) with the pick id.
    r = plc.request(3, 1);
    ASSERT_EQ(r.size(), 31U);
    EXPECT_EQ(r[1], 0);
    EXPECT_EQ(r[4], 1);
    // An unknown command is 404; the heartbeat moves.
    r = plc.request(42, 0);
    ASSERT_EQ(r.size(), 31U);
    EXPECT_EQ(r[1], 404);
    std::uint16_t beat[2] = {};
    ASSERT_EQ(modbus_read_registers(plc.context(), 40, 1, &beat[0]), 1);
    std::this_thread::sleep_for(250ms);
    ASSERT_EQ(modbus_read_registers(plc.context(), 40, 1, &beat[1]), 1);
    EXPECT_NE(beat[0], beat[1]) << "register 40 increments every 100 ms";
}

TEST(Daemon, RefusesACanLinkWithoutItsInterface) {
    std::vector<std::string> args = arguments(free_tcp_port(), {"sim.set=[\"pile.count=1\"]"});
    for (const char* extra : {"link.1.type=\"can\"", "link.1.interface=\"binlight-can-none\""}) {
        args.push_back("--set");
        args.push_back(extra);
    }
    DaemonProcess daemon(BINLIGHTD_PATH, args);
    EXPECT_EQ(daemon.wait_exit(60s), 1);
    EXPECT_NE(daemon.log().find("binlight-can-none"), std::string::npos) << daemon.log();
}

}  // namespace
}  // namespace binlight::testing

namespace binlight::testing {
namespace {

// The technician's command against the running daemon's sockets.
std::string run_cli(const std::string& arguments) {
    return command_output(std::string(BINLIGHT_PATH) + " " + arguments);
}

TEST_F(DaemonTest, TheTechniciansCommandsSeeAndActOnTheRunningCell) {
    const std::string run_dir = make_run_directory();
    start({"diagnostics.run_dir=\"" + run_dir + "\""});
    const std::string look = "--socket " + run_dir + "/binlightd.sock";
    const std::string control = "--socket " + run_dir + "/binlightd-control.sock";
    EXPECT_NE(run_cli("status " + look).find("IDLE"), std::string::npos) << run_cli("status " + look);
    EXPECT_NE(run_cli("scan " + look).find("control socket"), std::string::npos) << "acting needs the control socket";
    EXPECT_NE(run_cli("scan " + control).find("OK SCAN 1"), std::string::npos);
    RobotClient robot(port_);
    const std::string pick = robot.ask("NEXT " + kWaitMs, kScanWait + 5s);
    ASSERT_TRUE(starts_with(pick, "PICK 1 1 ")) << pick;
    EXPECT_NE(run_cli("next " + control).find(pick), std::string::npos) << "the same pick book";
    const std::string metrics = run_cli("metrics " + look);
    EXPECT_NE(metrics.find("binlight_scans_total 1"), std::string::npos) << metrics;
    EXPECT_NE(metrics.find("binlight_state{state=\"READY\"} 1"), std::string::npos) << metrics;
    // The trigger wiring, tested by the acquisition thread between scans:
    // the simulated projector is dark after the burst, so not ready.
    EXPECT_NE(run_cli("io ready " + look).find("control socket"), std::string::npos);
    EXPECT_EQ(run_cli("io ready " + control), "ready line low\n");
    EXPECT_EQ(run_cli("io pulse " + control), "trigger line pulsed\n");
    EXPECT_NE(run_cli("io blink " + control).find("pulse"), std::string::npos) << "usage names the actions";
}

}  // namespace
}  // namespace binlight::testing
