#include "cli/diagnostic_commands.hpp"

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <deque>
#include <ostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "cell/cell_config.hpp"
#include "cli/daemon_client.hpp"
#include "daemon/diagnostic_protocol.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_model.hpp"
#include "util/config_reader.hpp"

namespace binlight::cli {

namespace {

using nlohmann::json;
namespace diagnostic = daemon::diagnostic;

volatile sig_atomic_t stop_requested = 0;

void on_stop_signal(int) {
    stop_requested = 1;
}

template <typename... Values>
std::string format(const char* pattern, Values... values) {
    char buffer[512];
    const int n = std::snprintf(buffer, sizeof buffer, pattern, values...);
    return std::string(buffer, static_cast<std::size_t>(std::clamp(n, 0, static_cast<int>(sizeof buffer) - 1)));
}

// One request on a fresh connection; the reply's JSON in `reply`.
int ask(const DiagnosticOptions& options, const char* socket_name, const std::string& cmd, json& reply,
        std::ostream& err, const json& fields = json::object()) {
    DaemonClient client;
    std::string error;
    ClientResult result = client.connect(find_socket(options.socket, socket_name), error);
    std::string line;
    if (result == ClientResult::ok) {
        result = client.request(cmd, line, error, std::chrono::seconds(10), fields);
    }
    if (result != ClientResult::ok) {
        err << "binlight: " << error << '\n';
        return exit_code(result);
    }
    reply = json::parse(line);
    if (!reply.value("ok", false)) {
        err << "binlight: binlightd says: " << reply.value("error", std::string("(no reason given)")) << '\n';
        return kExitError;
    }
    return kExitOk;
}

double number(const json& object, const char* key) {
    const auto it = object.find(key);
    return it != object.end() && it->is_number() ? it->get<double>() : 0.0;
}

std::string fault_text(const json& status) {
    const auto fault = static_cast<int>(number(status, "fault"));
    return fault == 0 ? "none" : format("ERR %d", fault);
}

std::string latency_text(const json& latency) {
    return format("p50 %.0f us  p99 %.0f us  p99.9 %.0f us  max %.0f us  (%.0f requests)", number(latency, "p50"),
                  number(latency, "p99"), number(latency, "p999"), number(latency, "max"), number(latency, "count"));
}

std::string stages_text(const json& scan) {
    return format("capture %.1f  finish %.1f  decode %.1f  triangulate %.1f  find %.1f  plan %.1f ms",
                  number(scan, "capture_ms"), number(scan, "finish_ms"), number(scan, "decode_ms"),
                  number(scan, "triangulate_ms"), number(scan, "find_ms"), number(scan, "plan_ms"));
}

void print_table(const json& status, std::ostream& out) {
    const json& scan = status["last_scan"];
    out << format("%-12s %s\n", "state", status.value("state", std::string("?")).c_str());
    out << format("%-12s %.0f\n", "scan", number(status, "scan"));
    out << format("%-12s %.0f\n", "picks left", number(status, "picks_left"));
    out << format("%-12s %.1f ms\n", "last cycle", number(status, "cycle_ms"));
    out << format("%-12s %s\n", "fault", fault_text(status).c_str());
    out << format("%-12s %.0f done, %.0f faults\n", "scans", number(status, "scans_done"), number(status, "faults"));
    out << format("%-12s %.0f s\n", "uptime", number(status, "uptime_s"));
    out << format("%-12s %s\n", "latency", latency_text(status["latency_us"]).c_str());
    out << format("%-12s %s\n", "last scan", stages_text(scan).c_str());
    out << format("%-12s %.0f parts, %.0f unknown objects, %.0f points\n", "", number(scan, "detections"),
                  number(scan, "unknown_objects"), number(scan, "valid_points"));
    for (const json& link : status["links"]) {
        out << format("%-12s %s (%s): %.0f clients\n", "link", link.value("name", std::string()).c_str(),
                      link.value("type", std::string()).c_str(), number(link, "clients"));
    }
}

// The latency histogram as bars, one per occupied bucket, bucket b ending
// at 10^((b+1)/10) us (daemon::LatencySummary).
void print_histogram(const json& latency, std::ostream& out) {
    const json& buckets = latency["buckets"];
    double most = 0.0;
    for (const json& b : buckets) {
        most = std::max(most, b.get<double>());
    }
    if (most == 0.0) {
        out << "  (no robot requests yet)\n";
        return;
    }
    for (std::size_t b = 0; b < buckets.size(); ++b) {
        const double count = buckets[b].get<double>();
        if (count == 0.0) {
            continue;
        }
        const double upper = std::pow(10.0, static_cast<double>(b + 1) / 10.0);
        const auto width = static_cast<std::size_t>(std::ceil(40.0 * count / most));
        out << format("  <= %9.0f us %8.0f ", upper, count) << std::string(width, '#') << '\n';
    }
}

void draw(const json& status, const std::deque<double>& cycles, std::ostream& out) {
    out << "\x1b[H\x1b[2J";  // home, clear: the display stays put
    out << "binlight watch (Ctrl-C ends)\n\n";
    print_table(status, out);
    out << "\ncycle times, newest last (ms):";
    for (const double ms : cycles) {
        out << format(" %.0f", ms);
    }
    out << "\n\nrequest latency:\n";
    print_histogram(status["latency_us"], out);
    out << std::flush;
}

void print_line(const json& status, std::ostream& out) {
    const std::time_t now = std::time(nullptr);
    char clock[16];
    std::strftime(clock, sizeof clock, "%H:%M:%S", std::localtime(&now));
    const json& latency = status["latency_us"];
    out << format("%s %s scan %.0f picks %.0f cycle %.1f ms fault %s p99 %.0f us max %.0f us\n", clock,
                  status.value("state", std::string("?")).c_str(), number(status, "scan"), number(status, "picks_left"),
                  number(status, "cycle_ms"), fault_text(status).c_str(), number(latency, "p99"),
                  number(latency, "max"))
        << std::flush;
}

}  // namespace

int run_status(const DiagnosticOptions& options, std::ostream& out, std::ostream& err) {
    json reply;
    if (const int code = ask(options, diagnostic::kLookSocket, "status", reply, err); code != kExitOk) {
        return code;
    }
    if (options.json) {
        out << reply["status"].dump(2) << '\n';
    } else {
        print_table(reply["status"], out);
    }
    return kExitOk;
}

int run_watch(const DiagnosticOptions& options, bool terminal, std::ostream& out, std::ostream& err) {
    // No SA_RESTART: Ctrl-C wakes the wait, and watch ends cleanly.
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);

    DaemonClient client;
    std::string error;
    std::string line;
    ClientResult result = client.connect(find_socket(options.socket, diagnostic::kLookSocket), error);
    if (result == ClientResult::ok) {
        result = client.request("watch", line, error);
    }
    std::deque<double> cycles;
    double scans_seen = -1.0;
    while (result == ClientResult::ok && stop_requested == 0) {
        const json reply = json::parse(line, nullptr, false);
        if (reply.is_discarded() || !reply.value("ok", false)) {
            err << "binlight: binlightd says: "
                << (reply.is_discarded() ? line : reply.value("error", std::string("(no reason given)"))) << '\n';
            return kExitError;
        }
        const json& status = reply["status"];
        if (number(status, "scans_done") != scans_seen) {
            scans_seen = number(status, "scans_done");
            if (scans_seen > 0.0) {
                cycles.push_back(number(status, "cycle_ms"));
            }
            if (cycles.size() > 12) {
                cycles.pop_front();
            }
        }
        if (terminal) {
            draw(status, cycles, out);
        } else {
            print_line(status, out);
        }
        // The daemon pushes at least once a second; three silent seconds mean trouble.
        result = client.read_line(line, error, std::chrono::seconds(3));
    }
    if (result != ClientResult::ok && result != ClientResult::interrupted) {
        err << "binlight: " << error << '\n';
        return exit_code(result);
    }
    return kExitOk;
}

int run_act(const DiagnosticOptions& options, const std::string& action, std::ostream& out, std::ostream& err) {
    json reply;
    if (const int code = ask(options, diagnostic::kControlSocket, action, reply, err); code != kExitOk) {
        return code;
    }
    const std::string answer = reply.value("answer", std::string());
    out << answer << '\n';
    // The robot protocol says no with ERR (busy, fault, bad state).
    return answer.rfind("ERR", 0) == 0 ? kExitError : kExitOk;
}

int run_save(const DiagnosticOptions& options, const SaveOptions& save, std::ostream& out, std::ostream& err) {
    json reply;
    if (const int code = ask(options, diagnostic::kControlSocket, "save", reply, err, {{"label", save.label}});
        code != kExitOk) {
        return code;
    }
    const std::string answer = reply.value("answer", std::string());
    if (answer.rfind("OK SAVE", 0) != 0) {
        err << "binlight: binlightd says " << answer << ": no finished scan is kept to save (none yet, already "
            << "being saved, or diagnostics.kept_scans = 0)\n";
        return kExitError;
    }
    const std::filesystem::path folder = reply.value("folder", std::string());
    const auto sequence = reply.value("sequence", std::uint64_t{0});
    if (!save.wait && save.out.empty()) {
        out << answer << ": writing " << folder.string() << '\n';
        return kExitOk;
    }
    // The writer reports by counters: done once written + failed reach our request.
    const auto deadline = std::chrono::steady_clock::now() + save.timeout;
    while (true) {
        json status;
        if (const int code = ask(options, diagnostic::kLookSocket, "status", status, err); code != kExitOk) {
            return code;
        }
        const json& rec = status["status"]["recording"];
        const auto written = rec.value("written", std::uint64_t{0});
        const auto failed = rec.value("failed", std::uint64_t{0});
        if (written + failed >= sequence) {
            if (!std::filesystem::is_regular_file(folder / "detections.json")) {
                err << "binlight: " << folder.string() << " was not written completely (see binlightd's log)\n";
                return kExitError;
            }
            break;
        }
        if (std::chrono::steady_clock::now() > deadline) {
            err << "binlight: " << folder.string() << " not written within "
                << std::chrono::duration_cast<std::chrono::seconds>(save.timeout).count() << " s\n";
            return kExitError;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (save.out.empty()) {
        out << answer << ": " << folder.string() << '\n';
        return kExitOk;
    }
    std::error_code ec;
    std::filesystem::create_directories(save.out, ec);
    std::filesystem::copy(folder, save.out,
                          std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing,
                          ec);
    if (ec) {
        err << "binlight: cannot copy " << folder.string() << " to " << save.out.string() << ": " << ec.message()
            << '\n';
        return kExitError;
    }
    out << answer << ": " << save.out.string() << " (from " << folder.string() << ")\n";
    return kExitOk;
}

int run_record(const DiagnosticOptions& options, int scans, const std::string& label, std::ostream& out,
               std::ostream& err) {
    json reply;
    if (const int code =
            ask(options, diagnostic::kControlSocket, "record", reply, err, {{"count", scans}, {"label", label}});
        code != kExitOk) {
        return code;
    }
    const std::string answer = reply.value("answer", std::string());
    out << answer << '\n';
    return answer.rfind("ERR", 0) == 0 ? kExitError : kExitOk;
}

int run_io(const DiagnosticOptions& options, const std::string& action, std::ostream& out, std::ostream& err) {
    json reply;
    if (const int code = ask(options, diagnostic::kControlSocket, "io", reply, err, {{"label", action}});
        code != kExitOk) {
        return code;
    }
    const std::string answer = reply.value("answer", std::string());
    if (answer.rfind("OK IO ", 0) != 0) {
        err << "binlight: binlightd says " << answer << '\n';
        return kExitError;
    }
    const auto request = std::stoull(answer.substr(6));
    // The acquisition thread serves it between bursts: within one scan.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
        json status;
        if (const int code = ask(options, diagnostic::kLookSocket, "status", status, err); code != kExitOk) {
            return code;
        }
        const json& io = status["status"]["io"];
        if (io.value("served", std::uint64_t{0}) >= request) {
            const std::string result = io.value("status", std::string("?"));
            if (result != "ok") {
                err << "binlight: the " << (action == "pulse" ? "trigger pulse" : "ready line read")
                    << " failed: " << result << '\n';
                return kExitError;
            }
            out << (action == "pulse" ? std::string("trigger line pulsed")
                                      : std::string("ready line ") + (io.value("ready", false) ? "high" : "low"))
                << '\n';
            return kExitOk;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    err << "binlight: the acquisition thread did not serve the request within 30 s\n";
    return kExitError;
}

int run_replay(const DiagnosticOptions& options, const std::filesystem::path& capture, std::ostream& out,
               std::ostream& err) {
    json reply;
    // The daemon runs elsewhere: it is given the whole path.
    const std::string path = std::filesystem::absolute(capture).lexically_normal().string();
    if (const int code = ask(options, diagnostic::kControlSocket, "replay", reply, err, {{"path", path}});
        code != kExitOk) {
        return code;
    }
    const std::string answer = reply.value("answer", std::string());
    if (answer.rfind("OK REPLAY ", 0) != 0) {
        err << "binlight: binlightd says " << answer << ": an earlier replay is still being loaded\n";
        return kExitError;
    }
    const auto request = std::stoull(answer.substr(10));
    // Loading every frame waits for the acquisition thread's next turn
    // between bursts.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
        json status;
        if (const int code = ask(options, diagnostic::kLookSocket, "status", status, err); code != kExitOk) {
            return code;
        }
        const json& replay = status["status"]["replay"];
        if (replay.value("served", std::uint64_t{0}) >= request) {
            if (!replay.value("accepted", false)) {
                err << "binlight: " << path << ": " << replay.value("message", std::string()) << '\n';
                return kExitError;
            }
            const auto captures = replay.value("captures", std::uint64_t{0});
            out << "replaying " << path << ": the next " << captures << " scan(s) see its capture(s)\n";
            return kExitOk;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    err << "binlight: " << path << " was not loaded within 120 s\n";
    return kExitError;
}

int run_metrics(const DiagnosticOptions& options, std::ostream& out, std::ostream& err) {
    json reply;
    if (const int code = ask(options, diagnostic::kLookSocket, "metrics", reply, err); code != kExitOk) {
        return code;
    }
    out << reply.value("text", std::string());
    return kExitOk;
}

int run_config_check(const std::filesystem::path& file, const std::vector<std::string>& overrides, std::ostream& out,
                     std::ostream& err) {
    // What binlightd --check reads, in the same order, so both agree.
    try {
        const cell::CellConfig config = cell::load_cell_config(file, overrides);
        const pick::GripperLibrary grippers = pick::load_gripper_library(config.grippers_dir);
        const pick::PartLibrary parts = pick::load_part_library(config.parts_dir, grippers);
        if (config.links.empty()) {
            throw ConfigError(config.file + ": link: at least one robot link is needed");
        }
        out << config.file << ": configuration valid: " << parts.parts.size() << " part models, " << config.links.size()
            << " links\n";
        return kExitOk;
    } catch (const ConfigError& e) {
        // Every error in the file, one per line.
        for (const std::string& error : e.errors()) {
            err << "binlight: " << error << '\n';
        }
        return kExitError;
    } catch (const std::exception& e) {
        err << "binlight: " << e.what() << '\n';
        return kExitError;
    }
}

}  // namespace binlight::cli
