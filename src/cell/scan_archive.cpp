#include "cell/scan_archive.hpp"

#include <cstring>

namespace binlight::cell {

ScanArchive::ScanArchive(int slots, std::size_t frame_bytes, std::uint32_t frames_per_scan)
    : frame_bytes_(frame_bytes),
      state_(std::make_unique<std::atomic<std::uint8_t>[]>(static_cast<std::size_t>(slots))) {
    for (int k = 0; k < slots; ++k) {
        auto scan = std::make_unique<Scan>();
        scan->frames.resize(frames_per_scan);
        scan->pixels.resize(frame_bytes * frames_per_scan);
        scans_.push_back(std::move(scan));
        state_[static_cast<std::size_t>(k)].store(free_slot, std::memory_order_relaxed);
    }
}

bool ScanArchive::begin() {
    drop();
    for (int k = 0; k < slots(); ++k) {
        std::uint8_t expected = free_slot;
        if (state_[static_cast<std::size_t>(k)].compare_exchange_strong(expected, filling, std::memory_order_acquire)) {
            filling_ = k;
            scans_[static_cast<std::size_t>(k)]->kept = 0;
            return true;
        }
    }
    return false;
}

void ScanArchive::keep(std::uint32_t index, const hal::FrameInfo& info, std::span<const std::byte> frame) {
    if (filling_ < 0) {
        return;
    }
    Scan& scan = *scans_[static_cast<std::size_t>(filling_)];
    if (index >= scan.frames.size() || frame.size() != frame_bytes_) {
        return;
    }
    std::memcpy(scan.pixels.data() + index * frame_bytes_, frame.data(), frame_bytes_);
    scan.frames[index] = info;
    ++scan.kept;
}

void ScanArchive::complete(const ScanReport& report) {
    if (filling_ < 0) {
        return;
    }
    Scan& scan = *scans_[static_cast<std::size_t>(filling_)];
    if (scan.kept != scan.frames.size()) {
        drop();
        return;
    }
    scan.report = report;
    state_[static_cast<std::size_t>(filling_)].store(complete_scan, std::memory_order_release);
    const int previous = latest_.exchange(filling_, std::memory_order_acq_rel);
    if (previous >= 0) {
        // Unless the recorder claimed it meanwhile, the older scan's slot is free.
        std::uint8_t expected = complete_scan;
        state_[static_cast<std::size_t>(previous)].compare_exchange_strong(expected, free_slot,
                                                                           std::memory_order_acq_rel);
    }
    filling_ = -1;
}

void ScanArchive::drop() {
    if (filling_ >= 0) {
        state_[static_cast<std::size_t>(filling_)].store(free_slot, std::memory_order_release);
        filling_ = -1;
    }
}

std::optional<int> ScanArchive::claim_latest() {
    // The worker may free the slot just read as latest when a newer scan
    // completes: then the newer one is read on the next turn.
    for (int attempt = 0; attempt < 4; ++attempt) {
        const int latest = latest_.load(std::memory_order_acquire);
        if (latest < 0) {
            return std::nullopt;
        }
        std::uint8_t expected = complete_scan;
        if (state_[static_cast<std::size_t>(latest)].compare_exchange_strong(expected, writing,
                                                                             std::memory_order_acq_rel)) {
            int still = latest;
            latest_.compare_exchange_strong(still, -1, std::memory_order_acq_rel);
            return latest;
        }
        if (expected == writing) {
            return std::nullopt;  // already being written
        }
    }
    return std::nullopt;
}

void ScanArchive::release(int slot) {
    state_[static_cast<std::size_t>(slot)].store(free_slot, std::memory_order_release);
}

}  // namespace binlight::cell
