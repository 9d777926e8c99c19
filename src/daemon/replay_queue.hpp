#pragma once
// `binlight replay CAPTURE`: recordings played through the running cell.
// The I/O thread queues a path; the acquisition thread, between bursts,
// reads every frame, checks the captures fit this cell (frame size and
// depth, the pattern sequence, the same rig calibration) and queues them
// on the replay overlay, so the next scans, one per capture, see them in
// place of the camera. The outcome comes back in one atomic word and a
// message.

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cell/spsc_ring.hpp"
#include "drivers/replay/replay_overlay.hpp"
#include "geom/rig.hpp"
#include "light/pattern.hpp"

namespace binlight::daemon {

struct ReplayFit {
    int width = 0;
    int height = 0;
    int bit_depth = 8;
    std::vector<light::PatternSpec> sequence;
    geom::RigCalibration rig;
};

class ReplayQueue {
public:
    ReplayQueue(replay::ReplayOverlay& overlay, ReplayFit fit) : overlay_(overlay), fit_(std::move(fit)) {}

    // I/O thread: the request's number, or 0 (one is still being served,
    // or the path is longer than 500 bytes).
    std::uint32_t request(std::string_view path);
    struct Outcome {
        std::uint32_t served = 0;  // the latest request served
        bool accepted = false;
        std::size_t captures = 0;  // accepted: how many will play
        std::string message;       // refused: why (empty while a newer request is being served)
    };
    // I/O thread.
    Outcome outcome() const;
    // Acquisition thread, between bursts.
    void serve();
    // Acquisition thread: captures still to play.
    std::size_t queued() const { return overlay_.queued(); }

private:
    struct Request {
        std::uint32_t number = 0;
        std::array<char, 512> path{};
    };
    replay::ReplayOverlay& overlay_;
    ReplayFit fit_;
    cell::SpscRing<Request, 2> requests_;
    std::uint32_t made_ = 0;                // I/O thread
    std::atomic<std::uint64_t> served_{0};  // number << 32 | captures << 1 | accepted
    std::array<char, 512> message_{};       // written before served_, read only when made_ is served
};

}  // namespace binlight::daemon
