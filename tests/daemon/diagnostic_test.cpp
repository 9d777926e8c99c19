// The diagnostic sockets: DiagnosticServer on real Unix sockets in a temp
// directory, fed by a stand-in for the daemon's data, and the binlight CLI
// (as a child process) against it, as a technician would use them.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/daemon_client.hpp"
#include "daemon/diagnostic_server.hpp"

namespace binlight::daemon {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// The daemon's data as a test sets it; the server reads it on its thread.
class FakeSource final : public DiagnosticSource {
public:
    FakeSource() {
        status_.state = cell::CellState::ready;
        status_.scan = 7;
        status_.picks_left = 5;
        status_.scans_done = 7;
        status_.faults = 1;
        status_.uptime_s = 12.5;
        status_.latency.count = 100;
        status_.latency.p50_us = 12.0;
        status_.latency.p99_us = 120.0;
        status_.latency.p999_us = 250.0;
        status_.latency.max_us = 300.0;
        status_.latency.buckets[11] = 90;
        status_.latency.buckets[20] = 10;
        status_.timings.capture_ms = 650.0f;
        status_.timings.cycle_ms = 812.5f;
        status_.detections = 4;
        status_.valid_points = 123456;
        status_.links = {{"robot \"main\"", "tcp", 1}};
    }
    void status(DiagnosticStatus& out) const override {
        std::lock_guard lock(mutex_);
        out = status_;
    }
    std::string act(DiagnosticAction action, std::string_view, int) override {
        std::lock_guard lock(mutex_);
        actions_.push_back(action);
        return action == DiagnosticAction::scan ? "OK SCAN 3" : "EMPTY 7";
    }
    void set_state(cell::CellState state, std::uint16_t scan) {
        std::lock_guard lock(mutex_);
        status_.state = state;
        status_.scan = scan;
    }
    std::vector<DiagnosticAction> actions() const {
        std::lock_guard lock(mutex_);
        return actions_;
    }

private:
    mutable std::mutex mutex_;
    DiagnosticStatus status_;
    std::vector<DiagnosticAction> actions_;
};

// The daemon's I/O loop in small: wait on poll_fd(), serve().
class ServerThread {
public:
    explicit ServerThread(DiagnosticServer& server)
        : thread_([this, &server] {
              while (!stop_) {
                  pollfd p{server.poll_fd(), POLLIN, 0};
                  if (::poll(&p, 1, 20) > 0) {
                      server.serve();
                  }
              }
          }) {}
    ~ServerThread() {
        stop_ = true;
        thread_.join();
    }

private:
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

class TempDir {
public:
    TempDir() {
        char name[] = "/tmp/binlight-diag-XXXXXX";
        path_ = ::mkdtemp(name);
        // A child running as nobody must reach the sockets.
        std::filesystem::permissions(path_, std::filesystem::perms(0755));
    }
    ~TempDir() { std::filesystem::remove_all(path_); }
    const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

// A raw client, to send what the CLI never would.
class RawClient {
public:
    explicit RawClient(const std::filesystem::path& path) {
        fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_un address{};
        address.sun_family = AF_UNIX;
        std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
        connected_ = ::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0;
    }
    ~RawClient() { ::close(fd_); }
    bool connected() const { return connected_; }
    void send(const std::string& line) { ASSERT_EQ(::send(fd_, line.data(), line.size(), MSG_NOSIGNAL), line.size()); }
    // The next line, "" at the timeout, "EOF" when the server closed.
    std::string line(std::chrono::milliseconds timeout = 2s) {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        while (true) {
            if (const auto end = pending_.find('\n'); end != std::string::npos) {
                std::string out = pending_.substr(0, end);
                pending_.erase(0, end + 1);
                return out;
            }
            const auto left =
                std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
            pollfd p{fd_, POLLIN, 0};
            if (left.count() <= 0 || ::poll(&p, 1, static_cast<int>(left.count())) <= 0) {
                return "";
            }
            char buffer[65536];
            const ssize_t n = ::read(fd_, buffer, sizeof buffer);
            if (n <= 0) {
                return "EOF";
            }
            pending_.append(buffer, static_cast<std::size_t>(n));
        }
    }
    json ask(const std::string& request) {
        send(request + "\n");
        const std::string reply = line();
        return json::parse(reply, nullptr, false);
    }

private:
    int fd_ = -1;
    bool connected_ = false;
    std::string pending_;
};

struct ChildRun {
    int code = -1;
    std::string out;
    std::string err;
};

std::string slurp(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// The built binlight as a child process; as `uid` when not -1, sent
// SIGINT after `interrupt_after` when that is not zero.
ChildRun run_binlight(const std::vector<std::string>& args, const std::filesystem::path& scratch, int uid = -1,
                      std::chrono::milliseconds interrupt_after = 0ms) {
    const std::filesystem::path out = scratch / "out.txt";
    const std::filesystem::path err = scratch / "err.txt";
    const int out_fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int err_fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    std::vector<char*> argv;
    std::string program = BINLIGHT_PATH;
    argv.push_back(program.data());
    std::vector<std::string> copies = args;
    for (std::string& a : copies) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::dup2(out_fd, STDOUT_FILENO);
        ::dup2(err_fd, STDERR_FILENO);
        if (uid >= 0 && (::setgid(static_cast<gid_t>(uid)) != 0 || ::setuid(static_cast<uid_t>(uid)) != 0)) {
            ::_exit(125);
        }
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    ::close(out_fd);
    ::close(err_fd);
    if (interrupt_after.count() > 0) {
        std::this_thread::sleep_for(interrupt_after);
        ::kill(pid, SIGINT);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

class DiagnosticServerTest : public ::testing::Test {
protected:
    void SetUp() override {
        std::string error;
        ASSERT_TRUE(server_.open(dir_.path() / "run", "", error)) << error;
    }
    std::filesystem::path look() const { return dir_.path() / "run" / diagnostic::kLookSocket; }
    std::filesystem::path control() const { return dir_.path() / "run" / diagnostic::kControlSocket; }

    TempDir dir_;
    FakeSource source_;
    DiagnosticServer server_{source_};
};

TEST_F(DiagnosticServerTest, SocketsAreMadeWithTheirModes) {
    struct stat st {};
    ASSERT_EQ(::stat((dir_.path() / "run").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0755u);
    ASSERT_EQ(::stat(look().c_str(), &st), 0);
    EXPECT_TRUE(S_ISSOCK(st.st_mode));
    EXPECT_EQ(st.st_mode & 07777, 0666u);
    ASSERT_EQ(::stat(control().c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0660u);
    EXPECT_EQ(server_.look_path(), look());
    EXPECT_EQ(server_.control_path(), control());
}

TEST_F(DiagnosticServerTest, StatusRoundTripEchoesTheSequenceNumber) {
    ServerThread thread(server_);
    RawClient client(look());
    ASSERT_TRUE(client.connected());
    for (const int seq : {42, 43}) {
        const json reply = client.ask(R"({"v": 1, "seq": )" + std::to_string(seq) + R"(, "cmd": "status"})");
        ASSERT_TRUE(reply.is_object());
        EXPECT_EQ(reply["v"], 1);
        EXPECT_EQ(reply["seq"], seq);
        EXPECT_EQ(reply["ok"], true);
        const json& status = reply["status"];
        EXPECT_EQ(status["state"], "READY");
        EXPECT_EQ(status["scan"], 7);
        EXPECT_EQ(status["picks_left"], 5);
        EXPECT_EQ(status["latency_us"]["count"], 100);
        EXPECT_EQ(status["latency_us"]["buckets"].size(), 21u);  // trailing empty buckets left off
        EXPECT_EQ(status["last_scan"]["valid_points"], 123456);
        EXPECT_EQ(status["links"][0]["name"], "robot \"main\"");
    }
}

TEST_F(DiagnosticServerTest, AnotherVersionIsToldTheOneSpoken) {
    ServerThread thread(server_);
    RawClient client(look());
    const json reply = client.ask(R"({"v": 2, "seq": 5, "cmd": "status"})");
    EXPECT_EQ(reply["ok"], false);
    EXPECT_EQ(reply["seq"], 5);
    EXPECT_NE(reply["error"].get<std::string>().find("speaks v 1"), std::string::npos) << reply.dump();
    // Not JSON, an unknown command: refused, the connection kept.
    EXPECT_EQ(client.ask("status please")["ok"], false);
    const json unknown = client.ask(R"({"v": 1, "seq": 6, "cmd": "dance"})");
    EXPECT_NE(unknown["error"].get<std::string>().find("unknown command 'dance'"), std::string::npos);
    EXPECT_EQ(client.ask(R"({"v": 1, "seq": 7, "cmd": "status"})")["ok"], true);
}

TEST_F(DiagnosticServerTest, ActingOnTheLookSocketIsRefused) {
    ServerThread thread(server_);
    RawClient client(look());
    const json reply = client.ask(R"({"v": 1, "seq": 1, "cmd": "scan"})");
    EXPECT_EQ(reply["ok"], false);
    EXPECT_EQ(reply["error"].get<std::string>().rfind("permission: scan needs the control socket (group ", 0), 0u)
        << reply.dump();
    EXPECT_TRUE(source_.actions().empty());
}

TEST_F(DiagnosticServerTest, ActingOnTheControlSocketReachesTheDaemon) {
    ServerThread thread(server_);
    RawClient client(control());
    const json scan = client.ask(R"({"v": 1, "seq": 9, "cmd": "scan"})");
    EXPECT_EQ(scan["ok"], true);
    EXPECT_EQ(scan["seq"], 9);
    EXPECT_EQ(scan["answer"], "OK SCAN 3");
    EXPECT_EQ(client.ask(R"({"v": 1, "seq": 10, "cmd": "next"})")["answer"], "EMPTY 7");
    EXPECT_EQ(source_.actions(), (std::vector{DiagnosticAction::scan, DiagnosticAction::next}));
}

// Text exposition format 0.0.4: every sample `name{labels} value`, its
// family's HELP and TYPE before it.
TEST_F(DiagnosticServerTest, MetricsAreValidPrometheusText) {
    ServerThread thread(server_);
    RawClient client(look());
    const json reply = client.ask(R"({"v": 1, "seq": 1, "cmd": "metrics"})");
    ASSERT_EQ(reply["ok"], true);
    const std::string text = reply["text"];
    const std::regex help(R"(# HELP ([a-zA-Z_:][a-zA-Z0-9_:]*) .+)");
    const std::regex type(R"(# TYPE ([a-zA-Z_:][a-zA-Z0-9_:]*) (counter|gauge|summary|histogram|untyped))");
    const std::regex sample(
        R"(([a-zA-Z_:][a-zA-Z0-9_:]*)(\{[a-zA-Z_][a-zA-Z0-9_]*="([^"\\\n]|\\.)*"(,[a-zA-Z_][a-zA-Z0-9_]*="([^"\\\n]|\\.)*")*\})? (-?[0-9.e+-]+|NaN|[+-]Inf))");
    std::set<std::string> helped;
    std::map<std::string, std::string> typed;
    std::istringstream lines(text);
    std::string line;
    int samples = 0;
    while (std::getline(lines, line)) {
        std::smatch m;
        if (std::regex_match(line, m, help)) {
            helped.insert(m[1]);
        } else if (std::regex_match(line, m, type)) {
            EXPECT_TRUE(helped.count(m[1])) << "TYPE before HELP: " << line;
            typed[m[1]] = m[2];
        } else {
            ASSERT_TRUE(std::regex_match(line, m, sample)) << "not a sample: " << line;
            std::string name = m[1];
            if (!typed.count(name) && name.size() > 6 && name.ends_with("_count")) {
                name.resize(name.size() - 6);  // a summary's count
            }
            EXPECT_TRUE(typed.count(name)) << "no TYPE for " << line;
            ++samples;
        }
    }
    EXPECT_EQ(typed["binlight_scans_total"], "counter");
    EXPECT_EQ(typed["binlight_cycle_ms"], "gauge");
    EXPECT_EQ(typed["binlight_request_latency_seconds"], "summary");
    EXPECT_NE(text.find("binlight_scans_total 7\n"), std::string::npos);
    EXPECT_NE(text.find("binlight_state{state=\"READY\"} 1\n"), std::string::npos);
    EXPECT_NE(text.find("binlight_state{state=\"IDLE\"} 0\n"), std::string::npos);
    EXPECT_NE(text.find("binlight_request_latency_seconds{quantile=\"0.99\"} 0.00012\n"), std::string::npos);
    EXPECT_NE(text.find("binlight_request_latency_seconds_count 100\n"), std::string::npos);
    EXPECT_NE(text.find("binlight_picks_left 5\n"), std::string::npos);
    EXPECT_NE(text.find("binlight_faults_total 1\n"), std::string::npos);
    EXPECT_NE(text.find(R"(binlight_link_clients{link="robot \"main\"",type="tcp"} 1)"), std::string::npos);
    EXPECT_GT(samples, 20);
}

TEST_F(DiagnosticServerTest, WatchPushesAChangeAtOnceAndTheStatusEverySecond) {
    ServerThread thread(server_);
    RawClient client(look());
    const json ack = client.ask(R"({"v": 1, "seq": 3, "cmd": "watch"})");
    ASSERT_EQ(ack["ok"], true);
    EXPECT_EQ(ack["status"]["state"], "READY");
    source_.set_state(cell::CellState::acquiring, 8);
    const auto changed = std::chrono::steady_clock::now();
    const json pushed = json::parse(client.line(700ms), nullptr, false);
    ASSERT_TRUE(pushed.is_object()) << "no push within 0.7 s of a change";
    EXPECT_LT(std::chrono::steady_clock::now() - changed, 500ms);
    EXPECT_EQ(pushed["seq"], 3);
    EXPECT_EQ(pushed["event"], "status");
    EXPECT_EQ(pushed["status"]["state"], "ACQUIRING");
    EXPECT_EQ(pushed["status"]["scan"], 8);
    // Nothing changes: the next line comes about a second later.
    const json again = json::parse(client.line(1500ms), nullptr, false);
    ASSERT_TRUE(again.is_object());
    EXPECT_EQ(again["status"]["state"], "ACQUIRING");
}

TEST_F(DiagnosticServerTest, TheSeventeenthClientIsRefusedCleanly) {
    ServerThread thread(server_);
    std::vector<std::unique_ptr<RawClient>> clients;
    for (int k = 0; k < DiagnosticServer::kMaxClients; ++k) {
        clients.push_back(std::make_unique<RawClient>(k % 2 == 0 ? look() : control()));
        // Answered: accepted into a slot.
        ASSERT_EQ(clients.back()->ask(R"({"v": 1, "seq": 1, "cmd": "status"})")["ok"], true) << k;
    }
    RawClient extra(look());
    const json refused = json::parse(extra.line(), nullptr, false);
    ASSERT_TRUE(refused.is_object());
    EXPECT_EQ(refused["ok"], false);
    EXPECT_EQ(refused["error"], "too many diagnostic clients (16)");
    EXPECT_EQ(extra.line(), "EOF");
    // The others are served still; one gone frees a slot.
    EXPECT_EQ(clients[3]->ask(R"({"v": 1, "seq": 2, "cmd": "status"})")["ok"], true);
    clients.pop_back();
    std::this_thread::sleep_for(100ms);
    RawClient next(look());
    EXPECT_EQ(next.ask(R"({"v": 1, "seq": 1, "cmd": "status"})")["ok"], true);
}

TEST_F(DiagnosticServerTest, AnOverlongRequestIsRefusedAndClosed) {
    ServerThread thread(server_);
    RawClient client(look());
    client.send(std::string(2000, 'x'));
    const json refused = json::parse(client.line(), nullptr, false);
    ASSERT_TRUE(refused.is_object());
    EXPECT_EQ(refused["error"], "request longer than 1024 bytes");
    EXPECT_EQ(client.line(), "EOF");
}

TEST(DiagnosticServerStart, AStaleSocketFileIsReplaced) {
    TempDir dir;
    // What a killed daemon leaves: a socket file nobody listens on.
    const std::filesystem::path path = dir.path() / diagnostic::kLookSocket;
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
    ::close(fd);
    ASSERT_TRUE(std::filesystem::exists(path));

    FakeSource source;
    DiagnosticServer server(source);
    std::string error;
    ASSERT_TRUE(server.open(dir.path(), "", error)) << error;
    ServerThread thread(server);
    RawClient client(path);
    EXPECT_EQ(client.ask(R"({"v": 1, "seq": 1, "cmd": "status"})")["ok"], true);
}

TEST(DiagnosticServerStart, ASecondServerOnTheSameRunDirectoryRefuses) {
    TempDir dir;
    FakeSource source;
    DiagnosticServer first(source);
    std::string error;
    ASSERT_TRUE(first.open(dir.path(), "", error)) << error;
    {
        DiagnosticServer second(source);
        EXPECT_FALSE(second.open(dir.path(), "", error));
        EXPECT_EQ(error, "another binlightd is running on " + (dir.path() / diagnostic::kLookSocket).native());
    }
    // The refused one left the first one's sockets alone.
    ServerThread thread(first);
    RawClient client(dir.path() / diagnostic::kLookSocket);
    EXPECT_EQ(client.ask(R"({"v": 1, "seq": 1, "cmd": "status"})")["ok"], true);
}

TEST(DiagnosticServerStart, AnUnknownGroupIsAnError) {
    TempDir dir;
    FakeSource source;
    DiagnosticServer server(source);
    std::string error;
    EXPECT_FALSE(server.open(dir.path(), "no-such-group-binlight", error));
    EXPECT_EQ(error, "[diagnostics] group: no group named no-such-group-binlight");
}

TEST(DiagnosticServerStart, TheRunDirectoryRule) {
    const char* saved_runtime = std::getenv("RUNTIME_DIRECTORY");
    const char* saved_xdg = std::getenv("XDG_RUNTIME_DIR");
    const std::string runtime = saved_runtime != nullptr ? saved_runtime : "";
    const std::string xdg = saved_xdg != nullptr ? saved_xdg : "";
    ::setenv("RUNTIME_DIRECTORY", "/run/binlight:/run/other", 1);
    ::setenv("XDG_RUNTIME_DIR", "/run/user/1000", 1);
    EXPECT_EQ(diagnostic::run_directory("/srv/cell"), "/srv/cell");
    EXPECT_EQ(diagnostic::run_directory(""), "/run/binlight");
    ::unsetenv("RUNTIME_DIRECTORY");
    EXPECT_EQ(diagnostic::run_directory(""), "/run/user/1000/binlight");
    ::unsetenv("XDG_RUNTIME_DIR");
    EXPECT_EQ(diagnostic::run_directory(""), "/tmp/binlight-" + std::to_string(::getuid()));
    if (saved_runtime != nullptr) {
        ::setenv("RUNTIME_DIRECTORY", runtime.c_str(), 1);
    }
    if (saved_xdg != nullptr) {
        ::setenv("XDG_RUNTIME_DIR", xdg.c_str(), 1);
    }
}

// The CLI against the server, as a technician runs it.
TEST_F(DiagnosticServerTest, TheCliShowsActsAndIsRefused) {
    ServerThread thread(server_);
    const ChildRun status = run_binlight({"status", "--socket", look().native()}, dir_.path());
    EXPECT_EQ(status.code, 0) << status.err;
    EXPECT_NE(status.out.find("READY"), std::string::npos) << status.out;
    EXPECT_NE(status.out.find("p99 120 us"), std::string::npos) << status.out;
    const ChildRun json_status = run_binlight({"status", "--json", "--socket", look().native()}, dir_.path());
    EXPECT_EQ(json::parse(json_status.out, nullptr, false)["scan"], 7) << json_status.out;

    const ChildRun refused = run_binlight({"scan", "--socket", look().native()}, dir_.path());
    EXPECT_EQ(refused.code, 1);
    EXPECT_NE(refused.err.find("permission: scan needs the control socket"), std::string::npos) << refused.err;
    const ChildRun scan = run_binlight({"scan", "--socket", control().native()}, dir_.path());
    EXPECT_EQ(scan.code, 0) << scan.err;
    EXPECT_EQ(scan.out, "OK SCAN 3\n");

    const ChildRun metrics = run_binlight({"metrics", "--socket", look().native()}, dir_.path());
    EXPECT_EQ(metrics.code, 0) << metrics.err;
    EXPECT_EQ(metrics.out.rfind("# HELP ", 0), 0u) << metrics.out;

    // Not a terminal: one plain line per update; Ctrl-C ends it cleanly.
    const ChildRun watch = run_binlight({"watch", "--socket", look().native()}, dir_.path(), -1, 1500ms);
    EXPECT_EQ(watch.code, 0) << watch.err;
    EXPECT_GE(std::count(watch.out.begin(), watch.out.end(), '\n'), 2) << watch.out;
    EXPECT_NE(watch.out.find(" READY scan 7 picks 5 cycle 812.5 ms fault none p99 120 us"), std::string::npos)
        << watch.out;
    EXPECT_EQ(watch.out.find("\x1b["), std::string::npos);

    const ChildRun usage = run_binlight({"watch", "--bogus"}, dir_.path());
    EXPECT_EQ(usage.code, 2);
}

TEST(DaemonClient, NoSocketMeansNotRunning) {
    TempDir dir;
    const std::filesystem::path path = dir.path() / diagnostic::kLookSocket;
    cli::DaemonClient client;
    std::string error;
    EXPECT_EQ(client.connect(path, error), cli::ClientResult::not_running);
    EXPECT_EQ(error, "binlightd is not running (no socket at " + path.native() + ")");

    const ChildRun run = run_binlight({"status", "--socket", path.native()}, dir.path());
    EXPECT_EQ(run.code, 3);
    EXPECT_EQ(run.err, "binlight: binlightd is not running (no socket at " + path.native() + ")\n");
}

TEST(DaemonClient, AForbiddenSocketSaysWhichGroup) {
    TempDir dir;
    FakeSource source;
    DiagnosticServer server(source);
    std::string error;
    ASSERT_TRUE(server.open(dir.path(), "", error)) << error;
    ::chmod(server.control_path().c_str(), 0);
    // chmod does not stop root: as root, ask as nobody (a child process).
    const int uid = ::geteuid() == 0 ? 65534 : -1;
    const ChildRun run = run_binlight({"scan", "--socket", server.control_path().native()}, dir.path(), uid);
    if (run.code == 125) {
        GTEST_SKIP() << "running as root and cannot become nobody (uid 65534) to be refused";
    }
    EXPECT_EQ(run.code, 4) << run.err;
    EXPECT_NE(run.err.find("permission denied on " + server.control_path().native() +
                           ": acting commands need membership of group "),
              std::string::npos)
        << run.err;
    EXPECT_NE(run.err.find("(or sudo)"), std::string::npos);
}

TEST(ConfigCheck, TheSimulatedCellIsValid) {
    TempDir dir;
    const std::string file = std::string(BINLIGHT_SOURCE_DIR) + "/firmware_config/sim-cell.toml";
    const ChildRun run = run_binlight({"config", "check", file}, dir.path());
    EXPECT_EQ(run.code, 0) << run.err;
    EXPECT_NE(run.out.find(file + ": configuration valid: "), std::string::npos) << run.out;
    EXPECT_NE(run.out.find(" part models, 1 links"), std::string::npos) << run.out;
}

TEST(ConfigCheck, ABadValueNamesFileKeyAndRange) {
    TempDir dir;
    const std::string file = std::string(BINLIGHT_SOURCE_DIR) + "/firmware_config/sim-cell.toml";
    const ChildRun run = run_binlight({"config", "check", file, "--set", "link.0.port=70000"}, dir.path());
    EXPECT_EQ(run.code, 1);
    EXPECT_NE(run.err.find(file), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("port"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("65535"), std::string::npos) << run.err;
    EXPECT_TRUE(run.out.empty());
}

TEST(ConfigCheck, EveryErrorOnItsOwnLineInFileOrder) {
    TempDir dir;
    const std::string file = (dir.path() / "cell.toml").native();
    std::ofstream(file) << "[camera]\ngain_db = 60\n\n"
                           "[patterns]\ncolumns = false\nrows = false\n\n"
                           "[cycle]\nbudget = 100\n\n"
                           "[[link]]\nport = 70000\n";
    const ChildRun run = run_binlight({"config", "check", file, "--set", "finder.stride=9"}, dir.path());
    EXPECT_EQ(run.code, 1);
    EXPECT_TRUE(run.out.empty()) << run.out;
    // In the file's order, the --set value (no line in the file) last.
    const std::string at = "binlight: " + file + ": ";
    EXPECT_EQ(run.err, at + "camera.gain_db: value 60 is outside the allowed range [0, 48]\n" +          //
                           at + "patterns.columns: at least one of columns and rows must be true\n" +    //
                           at + "cycle.budget: unknown key\n" +                                          //
                           at + "link[0].port: value 70000 is outside the allowed range [1, 65535]\n" +  //
                           at + "finder.stride: value 9 is outside the allowed range [1, 8]\n");
}

}  // namespace
}  // namespace binlight::daemon
