#pragma once
// The frames and report of the latest scans, kept so that a SAVE (or a
// technician's `binlight save`) can write what the robot was offered after
// the fact. Fixed memory: `slots` whole bursts, allocated once. Each slot
// is free, filling (the processing worker copies frames in as it folds
// them), complete (a finished scan), or writing (the recorder owns it).
// The worker fills, the I/O thread claims the latest complete scan for the
// recorder, the recorder releases it; slot states are atomics, so none of
// them waits on another. A scan that finds no free slot (every slot
// complete or being written) is simply not kept.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "cell/scan_report.hpp"
#include "hal/frame.hpp"

namespace binlight::cell {

class ScanArchive {
public:
    struct Scan {
        ScanReport report;
        std::vector<hal::FrameInfo> frames;  // per pattern of the sequence
        std::vector<std::byte> pixels;       // the burst, frame after frame
        std::uint32_t kept = 0;              // frames copied in
    };

    // `slots` = 0 keeps nothing.
    ScanArchive(int slots, std::size_t frame_bytes, std::uint32_t frames_per_scan);

    int slots() const { return static_cast<int>(scans_.size()); }
    std::size_t frame_bytes() const { return frame_bytes_; }

    // Processing worker. begin() takes a free slot for a new burst (false:
    // this scan is not kept); keep() copies frame `index` in; complete()
    // makes it the latest scan once every frame is in (else it is dropped);
    // drop() gives the slot back.
    bool begin();
    void keep(std::uint32_t index, const hal::FrameInfo& info, std::span<const std::byte> frame);
    void complete(const ScanReport& report);
    void drop();

    // I/O thread: the slot of the latest complete scan, now owned by the
    // caller (writing), or nothing when no scan is kept.
    std::optional<int> claim_latest();
    // Recorder: the claimed scan, and its release once written.
    const Scan& scan(int slot) const { return *scans_[static_cast<std::size_t>(slot)]; }
    void release(int slot);

private:
    enum State : std::uint8_t { free_slot, filling, complete_scan, writing };

    std::size_t frame_bytes_;
    std::vector<std::unique_ptr<Scan>> scans_;
    std::unique_ptr<std::atomic<std::uint8_t>[]> state_;
    std::atomic<int> latest_{-1};
    int filling_ = -1;  // the worker's own
};

}  // namespace binlight::cell
