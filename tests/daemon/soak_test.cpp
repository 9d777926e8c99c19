// binlightd's memory and descriptors over many scan cycles. A cycle is what
// a robot does for each part: SCAN, NEXT (waiting for the picks), DONE.
// After a warm-up the daemon's resident set (VmRSS) may grow by at most
// 1 MiB to the end, and it holds as many descriptors.
//
// Two cells: the simulated cell, whose scans are rendered as they run (made
// cheaper by the scene: four parts, a 960 x 768 camera), and the replay
// cell playing back scans the simulated cell recorded itself (SAVE), full
// size: there every cycle is the whole pipeline and nothing renders, so
// 10,000 cycles take far less time.
//
// BINLIGHT_SOAK_CYCLES sets the number of cycles of each (10,000 by
// default; scan ids wrap at 9999 on the way).

#include <gtest/gtest.h>

#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "support/daemon_process.hpp"

namespace binlight::testing {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr long kMaxGrowthKiB = 1024;

int soak_cycles() {
    const char* text = std::getenv("BINLIGHT_SOAK_CYCLES");
    if (text == nullptr || *text == '\0') {
        return 10000;
    }
    char* end = nullptr;
    const long cycles = std::strtol(text, &end, 10);
    return *end == '\0' && cycles >= 1 && cycles <= 10'000'000 ? static_cast<int>(cycles) : -1;
}

// VmRSS of the process, KiB; -1 if it cannot be read.
long resident_kib(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("VmRSS:", 0) == 0) {
            return std::strtol(line.c_str() + 6, nullptr, 10);
        }
    }
    return -1;
}

// The open descriptors of the process, each as "fd -> what it is", in fd
// order; empty if they cannot be listed.
std::vector<std::string> descriptors(pid_t pid) {
    const std::string folder = "/proc/" + std::to_string(pid) + "/fd";
    std::vector<std::pair<int, std::string>> found;
    DIR* dir = ::opendir(folder.c_str());
    if (dir == nullptr) {
        return {};
    }
    while (const dirent* entry = ::readdir(dir)) {
        if (entry->d_name[0] == '.') {
            continue;
        }
        char target[512] = {};
        const ssize_t n = ::readlink((folder + "/" + entry->d_name).c_str(), target, sizeof target - 1);
        found.emplace_back(std::atoi(entry->d_name), n > 0 ? std::string(target, static_cast<std::size_t>(n)) : "?");
    }
    ::closedir(dir);
    std::sort(found.begin(), found.end());
    std::vector<std::string> lines;
    for (const auto& [fd, target] : found) {
        lines.push_back(std::to_string(fd) + " -> " + target);
    }
    return lines;
}

std::string joined(const std::vector<std::string>& lines) {
    std::string text;
    for (const std::string& line : lines) {
        text += "  " + line + "\n";
    }
    return text;
}

bool starts_with(const std::string& text, const std::string& prefix) {
    return text.rfind(prefix, 0) == 0;
}

std::string cell_config() {
    return std::string(BINLIGHT_SOURCE_DIR) + "/firmware_config/sim-cell.toml";
}

// `cycles` robot cycles on a started daemon, with VmRSS and descriptors
// compared from the end of the warm-up to the end.
void soak(DaemonProcess& daemon, int port, int cycles) {
    // Long enough for every buffer to be touched and the allocator to settle.
    const int warm_up = std::max(1, std::min(100, cycles / 10));
    ASSERT_TRUE(daemon.wait_for_notification("READY=1", 60s)) << daemon.log();
    RobotClient robot(port);
    ASSERT_TRUE(robot.connected());

    long warm_kib = -1;
    std::vector<std::string> warm_descriptors;
    long peak_kib = 0;
    int picks = 0;
    const Clock::time_point started = Clock::now();
    for (int n = 1; n <= cycles; ++n) {
        const std::string scan = std::to_string((n - 1) % 9999 + 1);
        const std::string started_scan = robot.ask("SCAN");
        ASSERT_EQ(started_scan, "OK SCAN " + scan) << "cycle " << n;
        const std::string next = robot.ask("NEXT 30000", 35s);
        if (starts_with(next, "PICK " + scan + " 1 ")) {
            ++picks;
            // DONE FAIL keeps the pile as it is: a held part would leave the
            // simulated bin, empty after a few cycles.
            ASSERT_EQ(robot.ask("DONE 1 FAIL"), "OK DONE 1") << "cycle " << n;
        } else {
            // Sensor noise may leave no pick in a scan now and then; anything
            // else is wrong.
            ASSERT_TRUE(starts_with(next, "NONE " + scan + " ") || next == "EMPTY " + scan)
                << "cycle " << n << ": " << next;
        }
        if (n == warm_up) {
            warm_kib = resident_kib(daemon.pid());
            warm_descriptors = descriptors(daemon.pid());
        }
        if (n % std::max(1, cycles / 10) == 0 || n == cycles) {
            const long kib = resident_kib(daemon.pid());
            peak_kib = std::max(peak_kib, kib);
            std::printf("cycle %d: VmRSS %ld KiB, %.2f s per cycle so far\n", n, kib,
                        std::chrono::duration<double>(Clock::now() - started).count() / n);
            std::fflush(stdout);
        }
    }
    const long end_kib = resident_kib(daemon.pid());
    const std::vector<std::string> end_descriptors = descriptors(daemon.pid());
    const double seconds = std::chrono::duration<double>(Clock::now() - started).count();
    std::printf(
        "%d cycles in %.0f s (%.3f s each), %d with a pick; VmRSS after %d warm-up cycles %ld KiB, at the "
        "end %ld KiB (%+ld KiB), peak sampled %ld KiB; %d descriptors, %d at the end\n",
        cycles, seconds, seconds / cycles, picks, warm_up, warm_kib, end_kib, end_kib - warm_kib, peak_kib,
        static_cast<int>(warm_descriptors.size()), static_cast<int>(end_descriptors.size()));
    ASSERT_GT(warm_kib, 0);
    EXPECT_LE(end_kib - warm_kib, kMaxGrowthKiB) << "resident memory grew";
    EXPECT_FALSE(warm_descriptors.empty());
    EXPECT_EQ(end_descriptors, warm_descriptors) << "descriptors changed: after the warm-up\n"
                                                 << joined(warm_descriptors) << "at the end\n"
                                                 << joined(end_descriptors);
    EXPECT_GE(picks, cycles * 9 / 10) << "most scans of an unchanged pile offer a pick";
    EXPECT_EQ(daemon.stop(), 0) << daemon.log();
}

TEST(DaemonSoak, MemoryAndDescriptorsStayFlatOverManyScanCycles) {
    const int cycles = soak_cycles();
    ASSERT_GT(cycles, 0) << "BINLIGHT_SOAK_CYCLES must be a whole number from 1";
    const int port = free_tcp_port();
    // worker_nice 0 lets the renderer keep up on a shared machine.
    DaemonProcess daemon(
        BINLIGHTD_PATH,
        {"--config", cell_config(), "--set", "link.0.port=" + std::to_string(port), "--set",
         R"(sim.set=["pile.count=4", "camera.width=960", "camera.height=768"])", "--set", "realtime.lock_memory=false",
         "--set", "realtime.worker_nice=0", "--set", "diagnostics.run_dir=\"" + make_run_directory() + "\""});
    soak(daemon, port, cycles);
}

TEST(DaemonSoak, MemoryAndDescriptorsStayFlatOverManyReplayedScans) {
    const int cycles = soak_cycles();
    ASSERT_GT(cycles, 0) << "BINLIGHT_SOAK_CYCLES must be a whole number from 1";
    // Three scans of the default simulated cell, a part taken after each,
    // recorded by the daemon itself.
    const std::filesystem::path recordings = make_run_directory();
    {
        const std::string run_dir = make_run_directory();
        const int port = free_tcp_port();
        DaemonProcess recorder(
            BINLIGHTD_PATH, {"--config", cell_config(), "--set", "link.0.port=" + std::to_string(port), "--set",
                             "realtime.lock_memory=false", "--set", "diagnostics.run_dir=\"" + run_dir + "\"", "--set",
                             "diagnostics.recordings=\"" + recordings.string() + "\""});
        ASSERT_TRUE(recorder.wait_for_notification("READY=1", 60s)) << recorder.log();
        RobotClient robot(port);
        for (int scan = 1; scan <= 3; ++scan) {
            ASSERT_EQ(robot.ask("SCAN"), "OK SCAN " + std::to_string(scan));
            const std::string pick = robot.ask("NEXT 30000", 35s);
            ASSERT_TRUE(starts_with(pick, "PICK ")) << pick;
            ASSERT_EQ(robot.ask("SAVE soak"), "OK SAVE " + std::to_string(scan));
            // The capture is whole once scan.json is there (the decoded
            // products follow at the writer's lowest priority: not needed).
            const Clock::time_point deadline = Clock::now() + 600s;
            const auto saved = [&] {
                int folders = 0;
                for (const auto& entry : std::filesystem::directory_iterator(recordings)) {
                    folders += std::filesystem::exists(entry.path() / "scan.json") ? 1 : 0;
                }
                return folders;
            };
            while (saved() < scan && Clock::now() < deadline) {
                std::this_thread::sleep_for(200ms);
            }
            ASSERT_EQ(saved(), scan) << recorder.log();
            ASSERT_EQ(robot.ask("DONE 1 OK"), "OK DONE 1");
        }
        ASSERT_EQ(recorder.stop(), 0) << recorder.log();
    }
    const int port = free_tcp_port();
    DaemonProcess daemon(
        BINLIGHTD_PATH,
        {"--config", cell_config(), "--set", "link.0.port=" + std::to_string(port), "--set", "camera.driver=\"replay\"",
         "--set", "camera.replay=\"" + recordings.string() + "\"", "--set", "realtime.lock_memory=false", "--set",
         "diagnostics.run_dir=\"" + make_run_directory() + "\""});
    soak(daemon, port, cycles);
    std::filesystem::remove_all(recordings);
}

}  // namespace
}  // namespace binlight::testing
