#pragma once
// Writes kept scans (cell::ScanArchive) to disk as capture folders, on a
// thread of its own at the lowest priority, so a SAVE never delays a robot
// or a scan. A folder holds what the robot was offered and everything to
// look at or replay it (docs/recordings.md):
//
//   manifest.toml, calibration.toml, frames/*.png   a capture (docs/capture-format.md)
//   scan.json        the scan's outcome, picks as offered, counts, timings
//   decoded/         the frames decoded offline: depth.tiff, depth.png, cloud.ply, mask.png, ...
//   detections.json  `binlight process` on the capture: detections and picks
//
// The I/O thread asks (request_save); the folder name is chosen then, so
// the asker can be told it at once; the writer reports by counters.

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include "cell/cell_config.hpp"
#include "cell/scan_archive.hpp"
#include "cell/spsc_ring.hpp"
#include "geom/rig.hpp"
#include "light/pattern.hpp"
#include "pick/part_model.hpp"

namespace binlight::daemon {

struct RecorderSetup {
    std::filesystem::path dir;     // where the folders go, created when needed
    std::filesystem::path config;  // the cell config, for detections.json
    geom::RigCalibration rig;
    light::PatternSetSpec patterns;
    std::vector<light::PatternSpec> sequence;
    int bit_depth = 8;
};

class ScanRecorder {
public:
    ScanRecorder(cell::ScanArchive& archive, const RecorderSetup& setup, const pick::PartLibrary& parts);
    ~ScanRecorder();
    ScanRecorder(const ScanRecorder&) = delete;
    ScanRecorder& operator=(const ScanRecorder&) = delete;

    void start();
    void stop();

    struct Saved {
        std::uint16_t scan = 0;
        std::uint64_t sequence = 0;  // the request's number: done once written() + failed() reaches it
        std::filesystem::path folder;
    };
    // I/O thread: hands the latest kept scan to the writer. Nothing when no
    // complete scan is kept (none yet, already being written, or recording
    // is off), the writer's queue is full, or `label` is not a valid SAVE label.
    std::optional<Saved> request_save(std::string_view label);

    // I/O thread: the latest save handed to the writer.
    const std::optional<Saved>& last() const { return last_; }
    std::uint64_t requested() const { return requested_; }
    std::uint64_t written() const { return written_.load(std::memory_order_acquire); }
    std::uint64_t failed() const { return failed_.load(std::memory_order_acquire); }
    const std::filesystem::path& dir() const { return setup_.dir; }

private:
    struct Job {
        int slot = -1;
        std::array<char, 512> folder{};
    };
    void loop();
    // `products`: also the decoded images and detections (skipped when
    // stopping, to stop promptly).
    void write(const Job& job, bool products);

    cell::ScanArchive& archive_;
    RecorderSetup setup_;
    const pick::PartLibrary& parts_;
    cell::SpscRing<Job, 4> jobs_;
    std::uint64_t requested_ = 0;
    std::optional<Saved> last_;
    std::atomic<std::uint64_t> written_{0};
    std::atomic<std::uint64_t> failed_{0};
    std::atomic<bool> running_{false};
    int bell_ = -1;
    std::thread thread_;
};

}  // namespace binlight::daemon
