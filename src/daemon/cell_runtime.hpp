#pragma once
// The cell's two real-time threads and the hand-off between them and the
// I/O thread:
//
//   I/O thread --scan requests (ring + doorbell)--> acquisition thread
//   acquisition --frames (slot indices, ring)--> processing worker
//   processing --free slots (ring)--> acquisition
//   processing --ScanReport (triple buffer) + eventfd--> I/O thread
//
// Nothing on these edges takes a lock; each ring has one producer and one
// consumer. Every buffer is allocated in the constructor. The threads wake
// at least every 100 ms, so their heartbeats show they are alive.

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "cell/scan_archive.hpp"
#include "cell/scan_pipeline.hpp"
#include "cell/scan_report.hpp"
#include "cell/sequencer.hpp"
#include "cell/spsc_ring.hpp"
#include "cell/triple_buffer.hpp"
#include "geom/pose.hpp"
#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/projector.hpp"

namespace binlight::daemon {

struct ScanRequest {
    std::uint32_t ticket = 0;  // increases by one per SCAN, never wraps in practice
    std::uint32_t scan = 0;    // the protocol's id, 1..9999
    std::int16_t part = -1;    // library index, -1: every part
    // A calibration capture (CAL ADD): the ball is measured instead of
    // parts looked for, with the robot's flange at T_base_flange.
    bool calibration = false;
    geom::Matrix4Rows T_base_flange{};
};

// The newest scan the cell has worked on and where it stands, in one word.
struct ScanProgress {
    std::uint32_t ticket = 0;
    cell::CellState state = cell::CellState::idle;
};

struct RuntimeParams {
    cell::SequencerParams sequencer;
    hal::Nanoseconds cycle_budget = hal::milliseconds(10000);
    int frame_slots = 8;                // frame buffers between acquisition and processing
    int fifo_priority = 0;              // the acquisition thread's SCHED_FIFO priority; 0: normal scheduling
    bool acquisition_computes = false;  // it renders (the simulated camera) rather than waits on a device
    // Niceness of the processing thread (and of acquisition without
    // SCHED_FIFO): above the I/O thread's, so a robot's request preempts
    // the number crunching at once. The computing threads also run as
    // SCHED_BATCH, so that their own wake-ups never preempt the I/O thread.
    int worker_nice = 10;
    std::vector<int> cpus;
    // Called on the acquisition thread before each burst (the simulated
    // cell applies the robot's picks to its world there, and puts the
    // calibration tool in for a calibration capture).
    std::function<void(const ScanRequest& request)> before_burst;
    // Where the processing worker keeps the frames of each scan for a
    // later SAVE; null: none are kept.
    cell::ScanArchive* archive = nullptr;
    // Called on the acquisition thread at every turn of its loop, between
    // bursts (binlight replay loads its captures there).
    std::function<void()> between_bursts;
    // Asked on the acquisition thread after each burst: were its frames a
    // recording rather than the camera's?
    std::function<bool()> burst_replayed;
};

// A technician's test of the trigger wiring (`binlight io`), done by the
// acquisition thread between bursts: it owns the lines.
enum class LineAction : std::uint8_t { pulse_trigger, read_ready };

struct LineResult {
    std::uint32_t request = 0;  // the latest request served; 0: none yet
    hal::Status status = hal::Status::ok;
    bool ready = false;  // read_ready: the level read
};

class CellRuntime {
public:
    // The devices, clock and pipeline must outlive the runtime. The
    // projector must hold the pipeline's sequence, the camera be configured.
    CellRuntime(hal::Camera& camera, hal::PatternProjector& projector, hal::TriggerLines& lines, hal::Clock& clock,
                cell::ScanPipeline& pipeline, const RuntimeParams& params);
    ~CellRuntime();
    CellRuntime(const CellRuntime&) = delete;
    CellRuntime& operator=(const CellRuntime&) = delete;

    void start();
    void stop();

    // The I/O thread's side. False when the request ring is full.
    bool request_scan(const ScanRequest& request);
    // Stops every scan asked for up to `ticket`.
    void abort_through(std::uint32_t ticket);
    // The camera's pose in the robot base frame for the scans that begin
    // after (CAL SOLVE). False when updates are queued faster than scans
    // begin.
    bool set_base_camera(const geom::Pose& T_base_camera);
    // The I/O thread's side of `binlight io`: the request's number (its
    // result shows in line_result() once served), or 0 when the queue is full.
    std::uint32_t request_line(LineAction action);
    LineResult line_result() const;
    ScanProgress progress() const;
    // Readable when a report was published or the progress changed.
    int event_fd() const { return event_fd_; }
    void clear_events();
    // True when a newer report arrived; report() is then the newest.
    bool update_report() { return reports_.update(); }
    const cell::ScanReport& report() const { return reports_.front(); }

    // For the watchdog: each increases while its thread is alive.
    std::uint64_t acquisition_beats() const { return acquisition_beats_.load(std::memory_order_relaxed); }
    std::uint64_t processing_beats() const { return processing_beats_.load(std::memory_order_relaxed); }
    std::uint64_t frames_dropped() const { return frames_dropped_.load(std::memory_order_relaxed); }

private:
    enum class MessageKind : std::uint8_t { begin, frame, end };
    struct FrameMessage {
        MessageKind kind = MessageKind::frame;
        std::uint32_t ticket = 0;
        std::uint32_t scan = 0;
        std::int16_t part = -1;
        bool calibration = false;
        std::int16_t slot = -1;
        std::uint32_t index = 0;
        cell::BurstResult result = cell::BurstResult::complete;
        hal::Nanoseconds requested = 0;  // begin: when the scan started
        hal::Nanoseconds first_exposure = 0;
        hal::Nanoseconds last_frame = 0;
        hal::PixelFormat format = hal::PixelFormat::mono8;
        bool replayed = false;       // end: the frames were a recording
        std::uint64_t frame_id = 0;  // frame: the camera's
        hal::Nanoseconds exposed = 0;
    };
    class Sink;

    void acquisition_loop();
    void processing_loop();
    void handle(const FrameMessage& message);
    void set_progress(std::uint32_t ticket, cell::CellState state);
    void signal_io();
    void configure_thread(bool acquisition);

    void serve_line_requests();

    hal::Camera& camera_;
    hal::TriggerLines& lines_;
    hal::Clock& clock_;
    cell::ScanPipeline& pipeline_;
    RuntimeParams params_;
    cell::Sequencer sequencer_;
    std::size_t slot_bytes_ = 0;
    std::vector<std::byte> pool_;

    cell::SpscRing<ScanRequest, 16> requests_;
    cell::SpscRing<geom::Matrix4Rows, 4> base_camera_updates_;  // I/O thread to processing
    struct LineRequest {
        std::uint32_t number = 0;
        LineAction action = LineAction::read_ready;
    };
    cell::SpscRing<LineRequest, 4> line_requests_;
    std::uint32_t line_requests_made_ = 0;       // the I/O thread's
    std::atomic<std::uint64_t> line_result_{0};  // request << 16 | status << 8 | ready
    cell::SpscRing<FrameMessage, 256> frames_;
    cell::SpscRing<std::int16_t, 256> free_slots_;
    cell::TripleBuffer<cell::ScanReport> reports_;
    std::atomic<std::uint64_t> progress_{0};
    std::atomic<std::uint32_t> abort_through_{0};
    std::atomic<std::uint64_t> acquisition_beats_{0};
    std::atomic<std::uint64_t> processing_beats_{0};
    std::atomic<std::uint64_t> frames_dropped_{0};
    std::atomic<bool> running_{false};
    int acquisition_bell_ = -1;  // eventfd: a scan request
    int processing_bell_ = -1;   // eventfd: frames
    int event_fd_ = -1;          // eventfd: to the I/O thread

    // The processing worker's scan in progress, and its flange pose when
    // it is a calibration capture.
    FrameMessage current_{};
    geom::Matrix4Rows current_flange_{};
    cell::SpscRing<geom::Matrix4Rows, 16> flanges_;  // acquisition to processing, one per calibration capture
    bool current_ok_ = false;
    std::thread acquisition_;
    std::thread processing_;
};

}  // namespace binlight::daemon
