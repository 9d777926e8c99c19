// binlightd: the cell daemon. Start-up order: read and validate the
// config, build the devices and the pipeline (every buffer of the cycle),
// bind the robot links, start the threads, lock memory, take signals as
// events, and only then tell systemd READY=1. The main thread then feeds
// the watchdog while every thread shows progress.
//
//   binlightd [--config FILE] [--set section.key=value ...] [--check]

#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <systemd/sd-daemon.h>
#include <CLI/CLI.hpp>

#include "capture/capture.hpp"
#include "cell/cell_config.hpp"
#include "cell/controller.hpp"
#include "cell/scan_archive.hpp"
#include "cell/scan_pipeline.hpp"
#include "daemon/cell_devices.hpp"
#include "daemon/cell_runtime.hpp"
#include "daemon/diagnostic_protocol.hpp"
#include "daemon/io_loop.hpp"
#include "daemon/replay_queue.hpp"
#include "daemon/scan_recorder.hpp"
#include "drivers/replay/replay_overlay.hpp"
#include "drivers/system/system_clock.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_model.hpp"
#include "util/config_reader.hpp"

namespace {

using namespace binlight;

std::string utc_now() {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
    return text;
}

// The controller's requests, passed to the runtime.
class RuntimeControl final : public cell::ScanControl {
public:
    RuntimeControl(daemon::CellRuntime& runtime, daemon::CellDevices& devices, daemon::ScanRecorder& recorder,
                   std::filesystem::path hand_eye_file)
        : runtime_(runtime), devices_(devices), recorder_(recorder), hand_eye_file_(std::move(hand_eye_file)) {}
    bool start_scan(std::uint32_t ticket, std::uint16_t scan, int part) override {
        return runtime_.request_scan({ticket, scan, static_cast<std::int16_t>(part)});
    }
    void abort_through(std::uint32_t ticket) override { runtime_.abort_through(ticket); }
    void picked(const cell::PublishedPick& pick, const cell::ScanReport& of) override {
        // A pick from a replayed recording is not of the parts in front
        // of the camera: the devices (the simulated world) never hear of it.
        if (!of.replayed) {
            devices_.picked(pick);
        }
    }
    std::optional<std::uint16_t> save(std::string_view label) override {
        const std::optional<daemon::ScanRecorder::Saved> saved = recorder_.request_save(label);
        return saved ? std::optional<std::uint16_t>(saved->scan) : std::nullopt;
    }
    bool start_calibration(std::uint32_t ticket, std::uint16_t scan, const geom::Pose& T_base_flange) override {
        return runtime_.request_scan(
            {.ticket = ticket, .scan = scan, .calibration = true, .T_base_flange = geom::to_rows(T_base_flange)});
    }
    // On the I/O thread: a file of a few hundred bytes, once per CAL SOLVE.
    bool store_hand_eye(const calib::HandEyeSolution& solution, std::size_t samples) override {
        capture::HandEye record{.T_base_camera = solution.T_base_camera,
                                .ball_flange = solution.ball_flange,
                                .samples = static_cast<int>(samples),
                                .rms_mm = solution.rms_mm,
                                .worst_mm = solution.worst_mm,
                                .solved = utc_now()};
        try {
            std::filesystem::create_directories(hand_eye_file_.parent_path());
            capture::write_hand_eye(hand_eye_file_, record);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "binlightd: CAL SOLVE: %s\n", e.what());
            return false;
        }
        if (!runtime_.set_base_camera(solution.T_base_camera)) {
            std::fprintf(stderr, "binlightd: CAL SOLVE: stored, but the pipeline has not taken the last ones yet\n");
            return false;
        }
        const Eigen::Vector3d t = solution.T_base_camera.translation();
        std::fprintf(stderr,
                     "binlightd: CAL SOLVE: %zu samples, rms %.3f mm, worst %.3f mm (sample %zu); camera at %.2f %.2f "
                     "%.2f mm; ball on the flange at %.2f %.2f %.2f mm; stored in %s\n",
                     samples, solution.rms_mm, solution.worst_mm, solution.worst_sample + 1, t.x(), t.y(), t.z(),
                     solution.ball_flange.x(), solution.ball_flange.y(), solution.ball_flange.z(),
                     hand_eye_file_.string().c_str());
        return true;
    }

private:
    daemon::CellRuntime& runtime_;
    daemon::CellDevices& devices_;
    daemon::ScanRecorder& recorder_;
    std::filesystem::path hand_eye_file_;
};

// Where CAL SOLVE stores the camera's pose: the configured file, else
// systemd's state directory, else beside the diagnostic sockets.
std::filesystem::path hand_eye_file(const cell::CellConfig& config) {
    if (!config.calibration.hand_eye.empty()) {
        return config.calibration.hand_eye;
    }
    if (const char* state = std::getenv("STATE_DIRECTORY"); state != nullptr && *state != '\0') {
        return std::filesystem::path(std::string(state, std::strcspn(state, ":"))) / "hand-eye.toml";
    }
    return daemon::diagnostic::run_directory(config.diagnostics.run_dir) / "hand-eye.toml";
}

// Where SAVE writes: the configured folder, else systemd's state
// directory, else beside the diagnostic sockets.
std::filesystem::path recordings_directory(const cell::CellConfig& config) {
    if (!config.diagnostics.recordings.empty()) {
        return config.diagnostics.recordings;
    }
    if (const char* state = std::getenv("STATE_DIRECTORY"); state != nullptr && *state != '\0') {
        // systemd may list several, separated by ':'; ours is the first.
        const std::string first(state, std::strcspn(state, ":"));
        return std::filesystem::path(first) / "recordings";
    }
    return daemon::diagnostic::run_directory(config.diagnostics.run_dir) / "recordings";
}

// Says so at start-up when the descriptor limit is below what the links
// may hold at once: past it, connections are refused (through the spare
// descriptor) before max_clients is reached.
void check_descriptor_limit(const cell::CellConfig& config) {
    long needed = 64;  // devices, eventfds, the recorder's files, Aravis's sockets
    needed += 2 * 16;  // the diagnostic sockets' clients
    for (const cell::LinkConfig& link : config.links) {
        const bool listens = link.type == cell::LinkType::tcp || link.type == cell::LinkType::modbus_tcp;
        needed += listens ? link.max_clients + 1 : 1;
    }
    rlimit limit{};
    if (getrlimit(RLIMIT_NOFILE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
        static_cast<long>(limit.rlim_cur) < needed) {
        std::fprintf(stderr,
                     "binlightd: the descriptor limit %ld is below the %ld the links may need at once "
                     "(raise LimitNOFILE=, or lower link.max_clients)\n",
                     static_cast<long>(limit.rlim_cur), needed);
    }
}

void notify_status(const char* state) {
    sd_notifyf(0, "STATUS=%s", state);
}

int run(const std::string& config_file, const std::vector<std::string>& overrides, bool check_only) {
    const cell::CellConfig config = cell::load_cell_config(config_file, overrides);
    const pick::GripperLibrary grippers = pick::load_gripper_library(config.grippers_dir);
    const pick::PartLibrary parts = pick::load_part_library(config.parts_dir, grippers);
    if (config.links.empty()) {
        throw ConfigError(config.file + ": link: at least one robot link is needed");
    }
    if (check_only) {
        std::printf("%s: configuration valid: %zu part models, %zu robot link(s)\n", config.file.c_str(),
                    parts.parts.size(), config.links.size());
        return 0;
    }

    check_descriptor_limit(config);
    drivers::SystemClock clock;
    notify_status("building the cell's devices");
    const std::unique_ptr<daemon::CellDevices> device_set = daemon::make_cell_devices(config, parts, grippers, clock);
    daemon::CellDevices& devices = *device_set;

    cell::ScanPipelineConfig pipeline_config;
    pipeline_config.rig = devices.rig();
    // A hand-eye calibration stored by CAL SOLVE overrides the rig's pose.
    const std::filesystem::path hand_eye = hand_eye_file(config);
    if (std::filesystem::exists(hand_eye)) {
        const capture::HandEye stored = capture::read_hand_eye(hand_eye);
        pipeline_config.rig.T_base_camera = stored.T_base_camera;
        std::fprintf(stderr, "binlightd: camera pose from %s (CAL SOLVE %s: %d samples, rms %.3f mm)\n",
                     hand_eye.string().c_str(), stored.solved.c_str(), stored.samples, stored.rms_mm);
    }
    pipeline_config.ball = {.radius_mm = config.calibration.ball_radius_mm,
                            .flange_offset = config.calibration.ball_offset,
                            .search_radius_mm = config.calibration.search_radius_mm};
    pipeline_config.patterns = config.patterns;
    pipeline_config.bit_depth = devices.bit_depth();
    pipeline_config.bin = config.bin;
    pipeline_config.finder = config.finder;
    pipeline_config.picks = config.picks;
    cell::ScanPipeline pipeline(pipeline_config, parts, grippers);

    daemon::RuntimeParams runtime_params;
    runtime_params.sequencer.ready_timeout = static_cast<hal::Nanoseconds>(config.projector.ready_timeout_ms * 1e6);
    runtime_params.sequencer.frame_timeout = static_cast<hal::Nanoseconds>(config.camera.frame_timeout_ms * 1e6);
    runtime_params.sequencer.trigger_pulse = static_cast<hal::Nanoseconds>(config.projector.trigger_pulse_us * 1e3);
    runtime_params.sequencer.frame_period = static_cast<hal::Nanoseconds>(config.projector.frame_period_ms * 1e6);
    runtime_params.cycle_budget = static_cast<hal::Nanoseconds>(config.cycle.budget_ms * 1e6);
    // The simulated camera renders its frames on the acquisition thread: at
    // SCHED_FIFO it would starve the machine, so only an acquisition that
    // waits on a device runs at real-time priority.
    runtime_params.acquisition_computes = devices.acquisition_computes();
    runtime_params.fifo_priority = devices.acquisition_computes() ? 0 : std::max(0, config.realtime.fifo_priority - 1);
    runtime_params.worker_nice = config.realtime.worker_nice;
    runtime_params.cpus = config.realtime.cpus;
    runtime_params.before_burst = [&devices](const daemon::ScanRequest& request) {
        const geom::Pose flange = geom::pose_of_rows(request.T_base_flange);
        devices.before_burst(request.ticket, request.calibration ? &flange : nullptr);
    };
    cell::ScanArchive archive(config.diagnostics.kept_scans, devices.camera().frame_bytes(), pipeline.frame_count());
    runtime_params.archive = &archive;
    // `binlight replay`: recordings in place of the camera, for the next scans.
    replay::ReplayOverlay camera(devices.camera(), devices.projector(), clock);
    daemon::ReplayQueue replays(camera, {.width = devices.rig().camera.width,
                                         .height = devices.rig().camera.height,
                                         .bit_depth = devices.bit_depth(),
                                         .sequence = pipeline.sequence(),
                                         .rig = devices.rig()});
    runtime_params.between_bursts = [&replays] { replays.serve(); };
    runtime_params.burst_replayed = [&camera] { return camera.replayed_last_burst(); };
    daemon::CellRuntime runtime(camera, devices.projector(), devices.lines(), clock, pipeline, runtime_params);
    daemon::RecorderSetup recorder_setup;
    recorder_setup.dir = recordings_directory(config);
    recorder_setup.config = config.file;
    recorder_setup.rig = pipeline_config.rig;
    recorder_setup.patterns = config.patterns;
    recorder_setup.sequence = pipeline.sequence();
    recorder_setup.bit_depth = devices.bit_depth();
    daemon::ScanRecorder recorder(archive, recorder_setup, parts);

    RuntimeControl control(runtime, devices, recorder, hand_eye);
    cell::ControllerParams controller_params;
    controller_params.default_wait_ms = config.cycle.default_wait_ms;
    controller_params.max_wait_ms = config.cycle.max_wait_ms;
    controller_params.disturbed_radius_mm = config.picks.disturbed_radius_mm;
    cell::Controller controller(parts, control, controller_params);

    daemon::IoLoop io(config, controller, runtime, clock, &recorder, &replays);
    std::string error;
    if (!io.open(error)) {
        std::fprintf(stderr, "binlightd: %s\n", error.c_str());
        return 1;
    }

    // Signals as events: blocked here, before any thread starts, so every
    // thread inherits the mask and only the signalfd sees them.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    const int signal_fd = signalfd(-1, &signals, SFD_CLOEXEC);

    runtime.start();
    recorder.start();
    std::thread io_thread([&io, &config] {
        if (config.realtime.fifo_priority > 0) {
            sched_param param{};
            param.sched_priority = config.realtime.fifo_priority;
            if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) != 0) {
                std::fprintf(stderr, "binlightd: SCHED_FIFO %d refused for the I/O thread\n",
                             config.realtime.fifo_priority);
            }
        }
        io.run();
    });
    if (config.realtime.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
        std::fprintf(stderr, "binlightd: memory not locked (mlockall: %s); raise LimitMEMLOCK\n", std::strerror(errno));
    }
    for (std::size_t k = 0; k < config.links.size(); ++k) {
        std::fprintf(stderr, "binlightd: link %s: %s on %s:%d\n", config.links[k].name.c_str(),
                     config.links[k].dialect == cell::Dialect::ur ? "ur" : "text", config.links[k].bind.c_str(),
                     io.port(k));
    }
    sd_notify(0, "READY=1\nSTATUS=ready for SCAN");
    std::fprintf(stderr, "binlightd: ready (%zu part models, %u patterns per scan)\n", parts.parts.size(),
                 pipeline.frame_count());

    std::uint64_t watchdog_usec = 0;
    const bool watchdog = sd_watchdog_enabled(0, &watchdog_usec) > 0;
    const int beat_ms = watchdog ? static_cast<int>(watchdog_usec / 2000) : 1000;
    std::uint64_t beats[3] = {io.beats(), runtime.acquisition_beats(), runtime.processing_beats()};
    while (true) {
        pollfd p{signal_fd, POLLIN, 0};
        if (poll(&p, 1, beat_ms) > 0) {
            signalfd_siginfo info{};
            [[maybe_unused]] const ssize_t n = read(signal_fd, &info, sizeof info);
            std::fprintf(stderr, "binlightd: signal %u, stopping\n", info.ssi_signo);
            break;
        }
        const std::uint64_t now[3] = {io.beats(), runtime.acquisition_beats(), runtime.processing_beats()};
        const bool alive = now[0] != beats[0] && now[1] != beats[1] && now[2] != beats[2];
        if (watchdog && alive) {
            sd_notify(0, "WATCHDOG=1");
        }
        for (int k = 0; k < 3; ++k) {
            beats[k] = now[k];
        }
        notify_status(cell::cell_state_name(io.state()));
    }
    sd_notify(0, "STOPPING=1");
    io.stop();
    io_thread.join();
    runtime.stop();
    recorder.stop();
    const daemon::LatencyHistogram& latency = io.latency();
    std::fprintf(stderr, "binlightd: %llu requests, latency p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.0f us\n",
                 static_cast<unsigned long long>(latency.count()), latency.quantile_us(0.5), latency.quantile_us(0.99),
                 latency.quantile_us(0.999), latency.max_us());
    devices.print_summary(stderr);
    close(signal_fd);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"binlightd: the structured-light bin-picking cell daemon"};
    std::string config_file = BINLIGHT_DEFAULT_CELL_CONFIG;
    std::vector<std::string> overrides;
    bool check_only = false;
    app.add_option("--config", config_file, "the cell configuration (default: the simulated cell)");
    app.add_option("--set", overrides, "override a config key: section.key=value (link.0.port=50300)");
    app.add_flag("--check", check_only, "check the configuration and exit");
    CLI11_PARSE(app, argc, argv);
    try {
        return run(config_file, overrides, check_only);
    } catch (const ConfigError& e) {
        // Every error of the file, each on its own line.
        for (const std::string& line : e.errors()) {
            std::fprintf(stderr, "binlightd: %s\n", line.c_str());
        }
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "binlightd: %s\n", e.what());
        return 1;
    }
}
