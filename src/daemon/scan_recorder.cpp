#include "daemon/scan_recorder.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "capture/capture.hpp"
#include "cli/process_command.hpp"
#include "protocol/request.hpp"

namespace binlight::daemon {

namespace fs = std::filesystem;

namespace {

const char* outcome_name(cell::ScanOutcome outcome) {
    switch (outcome) {
    case cell::ScanOutcome::none_yet:
        return "none_yet";
    case cell::ScanOutcome::picks:
        return "picks";
    case cell::ScanOutcome::empty:
        return "empty";
    case cell::ScanOutcome::no_pick:
        return "no_pick";
    case cell::ScanOutcome::fault:
        return "fault";
    case cell::ScanOutcome::aborted:
        return "aborted";
    case cell::ScanOutcome::ball:
        return "ball";
    }
    return "?";
}

nlohmann::json scan_json(const cell::ScanReport& r, const pick::PartLibrary& parts) {
    nlohmann::json picks = nlohmann::json::array();
    for (std::size_t k = 0; k < r.pick_count; ++k) {
        const cell::PublishedPick& p = r.picks[k];
        const pick::PartModel& part = parts.parts[static_cast<std::size_t>(p.part_index)];
        nlohmann::json T = nlohmann::json::array();
        for (int i = 0; i < 3; ++i) {
            T.push_back({p.rotation[static_cast<std::size_t>(3 * i)], p.rotation[static_cast<std::size_t>(3 * i + 1)],
                         p.rotation[static_cast<std::size_t>(3 * i + 2)], p.position[static_cast<std::size_t>(i)]});
        }
        T.push_back({0.0, 0.0, 0.0, 1.0});
        picks.push_back({{"pick", k + 1},
                         {"part", part.name},
                         {"part_number", p.part_number},
                         {"grasp", part.grasps[p.grasp].name},
                         {"T_base_tool", T},
                         {"part_centre", p.part_centre},
                         {"score", p.score}});
    }
    const cell::ScanTimings& t = r.timings;
    nlohmann::json document = {{"scan", r.scan},
                               {"outcome", outcome_name(r.outcome)},
                               {"detections", r.detections},
                               {"unknown_objects", r.unknown_objects},
                               {"valid_points", r.valid_points},
                               {"picks", picks},
                               {"timing_ms",
                                {{"capture", t.capture_ms},
                                 {"finish", t.finish_ms},
                                 {"decode", t.decode_ms},
                                 {"triangulate", t.triangulate_ms},
                                 {"find", t.find_ms},
                                 {"plan", t.plan_ms},
                                 {"cycle", t.cycle_ms}}}};
    if (r.outcome == cell::ScanOutcome::ball) {
        document["ball"] = {{"found", r.ball.found},
                            {"centre_camera", r.ball.centre_camera},
                            {"fitted_radius_mm", r.ball.fitted_radius_mm},
                            {"rms_mm", r.ball.rms_mm},
                            {"coverage", r.ball.coverage},
                            {"points", r.ball.points}};
    }
    return document;
}

}  // namespace

ScanRecorder::ScanRecorder(cell::ScanArchive& archive, const RecorderSetup& setup, const pick::PartLibrary& parts)
    : archive_(archive), setup_(setup), parts_(parts), bell_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
    if (bell_ < 0) {
        throw std::runtime_error("recorder: no eventfd");
    }
}

ScanRecorder::~ScanRecorder() {
    stop();
    ::close(bell_);
}

void ScanRecorder::start() {
    running_.store(true, std::memory_order_release);
    thread_ = std::thread([this] { loop(); });
}

void ScanRecorder::stop() {
    if (!thread_.joinable()) {
        return;
    }
    running_.store(false, std::memory_order_release);
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(bell_, &one, sizeof one);
    thread_.join();
}

std::optional<ScanRecorder::Saved> ScanRecorder::request_save(std::string_view label) {
    if (!protocol::valid_save_label(label)) {
        return std::nullopt;
    }
    const std::optional<int> slot = archive_.claim_latest();
    if (!slot) {
        return std::nullopt;
    }
    const std::uint16_t scan = static_cast<std::uint16_t>(archive_.scan(*slot).report.scan);
    Job job;
    job.slot = *slot;
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::tm local{};
    ::localtime_r(&now, &local);
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &local);
    const std::string name =
        std::string(stamp) + "-scan-" + std::to_string(scan) + (label.empty() ? "" : "-" + std::string(label));
    const std::string folder = (setup_.dir / name).string();
    if (folder.size() >= job.folder.size()) {
        archive_.release(*slot);
        return std::nullopt;
    }
    std::snprintf(job.folder.data(), job.folder.size(), "%s", folder.c_str());
    if (!jobs_.push(job)) {
        archive_.release(*slot);
        return std::nullopt;
    }
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(bell_, &one, sizeof one);
    last_ = Saved{scan, ++requested_, folder};
    return last_;
}

void ScanRecorder::loop() {
    // Lowest priority: writing PNGs and decoding may take a second or two,
    // on whatever CPU time the cell leaves over.
    ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 19);
    while (running_.load(std::memory_order_acquire)) {
        pollfd p{bell_, POLLIN, 0};
        if (::poll(&p, 1, 100) > 0) {
            std::uint64_t value = 0;
            [[maybe_unused]] const ssize_t n = ::read(bell_, &value, sizeof value);
        }
        Job job;
        while (jobs_.pop(job)) {
            write(job, running_.load(std::memory_order_acquire));
            archive_.release(job.slot);
        }
    }
    // Stopping: what was asked for is still written, as captures only (the
    // decoded products can be made again with binlight decode / process).
    Job job;
    while (jobs_.pop(job)) {
        write(job, false);
        archive_.release(job.slot);
    }
}

void ScanRecorder::write(const Job& job, bool products) {
    const fs::path folder(job.folder.data());
    const cell::ScanArchive::Scan& scan = archive_.scan(job.slot);
    const auto start = std::chrono::steady_clock::now();
    const auto seconds = [&start] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    const auto cpu_seconds = [] {
        rusage usage{};
        ::getrusage(RUSAGE_THREAD, &usage);
        return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
               1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    };
    const double cpu_start = cpu_seconds();
    try {
        fs::create_directories(folder / "frames");
        capture::Manifest manifest;
        manifest.source = "recorded";
        manifest.created_by = "binlightd";
        manifest.calibration = "calibration.toml";
        manifest.camera_width = setup_.rig.camera.width;
        manifest.camera_height = setup_.rig.camera.height;
        manifest.bit_depth = setup_.bit_depth;
        manifest.projector_width = setup_.rig.projector.width;
        manifest.projector_height = setup_.rig.projector.height;
        manifest.pattern_set = setup_.patterns;
        const int type = setup_.bit_depth > 8 ? CV_16U : CV_8U;
        for (std::size_t k = 0; k < scan.frames.size(); ++k) {
            char name[48];
            std::snprintf(name, sizeof name, "frames/frame_%03zu.png", k);
            const cv::Mat frame(manifest.camera_height, manifest.camera_width, type,
                                const_cast<std::byte*>(scan.pixels.data() + k * archive_.frame_bytes()));
            capture::write_frame(folder / name, frame);
            manifest.frames.push_back({.file = name,
                                       .pattern = setup_.sequence[k],
                                       .frame_id = scan.frames[k].frame_id,
                                       .timestamp_ns = scan.frames[k].timestamp});
        }
        capture::write_manifest(folder / "manifest.toml", manifest);
        // The camera's pose as this scan was measured (CAL SOLVE changes it).
        geom::RigCalibration rig = setup_.rig;
        rig.T_base_camera = geom::pose_of_rows(scan.report.T_base_camera);
        capture::write_calibration(folder / "calibration.toml", rig);
        std::ofstream(folder / "scan.json") << scan_json(scan.report, parts_).dump(2) << '\n';
        if (!products) {
            written_.fetch_add(1, std::memory_order_release);
            std::fprintf(stderr, "binlightd: scan %u saved in %s (capture only: stopping)\n", scan.report.scan,
                         folder.string().c_str());
            return;
        }

        // What a person looks at: the frames decoded, and the parts found,
        // by the same code the offline tools run (one decode for both).
        std::ostringstream err;
        cli::ProcessCommandOptions process;
        process.capture = folder;
        process.config = setup_.config;
        process.json = true;
        process.out = folder / "decoded";
        std::ostringstream detections;
        if (cli::run_process(process, detections, err) != 0) {
            throw std::runtime_error("process: " + err.str());
        }
        std::ofstream(folder / "detections.json") << detections.str();
        written_.fetch_add(1, std::memory_order_release);
        std::fprintf(stderr, "binlightd: scan %u saved in %s (%.1f s, %.1f s of CPU)\n", scan.report.scan,
                     folder.string().c_str(), seconds(), cpu_seconds() - cpu_start);
    } catch (const std::exception& e) {
        failed_.fetch_add(1, std::memory_order_release);
        std::fprintf(stderr, "binlightd: scan %u not saved in %s: %s\n", scan.report.scan, folder.string().c_str(),
                     e.what());
    }
}

}  // namespace binlight::daemon
