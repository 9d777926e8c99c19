#include "daemon/cell_runtime.hpp"

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace binlight::daemon {

namespace {

constexpr int kBeatMs = 100;

int make_eventfd() {
    const int fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (fd < 0) {
        throw std::runtime_error(std::string("eventfd: ") + std::strerror(errno));
    }
    return fd;
}

void ring(int fd) {
    const std::uint64_t one = 1;
    // A full counter only means the reader has not looked yet.
    [[maybe_unused]] const ssize_t n = ::write(fd, &one, sizeof one);
}

void drain(int fd) {
    std::uint64_t value = 0;
    [[maybe_unused]] const ssize_t n = ::read(fd, &value, sizeof value);
}

// Sleeps until `fd` rings or a beat passes; false on a beat.
bool wait_bell(int fd) {
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, kBeatMs);
    if (n > 0) {
        drain(fd);
        return true;
    }
    return false;
}

std::uint64_t pack(std::uint32_t ticket, cell::CellState state) {
    return (static_cast<std::uint64_t>(ticket) << 8) | static_cast<std::uint64_t>(state);
}

float ms(hal::Nanoseconds ns) {
    return static_cast<float>(static_cast<double>(ns) * 1e-6);
}

}  // namespace

// The acquisition thread's view of the frame pool.
class CellRuntime::Sink final : public cell::FrameSink {
public:
    Sink(CellRuntime& runtime, const FrameMessage& burst) : runtime_(runtime), burst_(burst) {}

    int acquire(hal::FrameBuffer& buffer, hal::Nanoseconds deadline) override {
        std::int16_t slot = -1;
        while (!runtime_.free_slots_.pop(slot)) {
            if (runtime_.clock_.now() >= deadline) {
                return -1;
            }
            runtime_.clock_.sleep_until(runtime_.clock_.now() + hal::microseconds(200));
        }
        buffer.data = runtime_.pool_.data() + static_cast<std::size_t>(slot) * runtime_.slot_bytes_;
        buffer.capacity = runtime_.slot_bytes_;
        return slot;
    }

    void deliver(int slot, std::uint32_t k, const hal::FrameInfo& info) override {
        FrameMessage message = burst_;
        message.kind = MessageKind::frame;
        message.slot = static_cast<std::int16_t>(slot);
        message.index = k;
        message.format = info.format;
        message.frame_id = info.frame_id;
        message.exposed = info.timestamp;
        if (!runtime_.frames_.push(message)) {
            // Cannot happen with at most frame_slots frames in flight; counted
            // and the slot returned so the burst fails rather than leaks.
            runtime_.frames_dropped_.fetch_add(1, std::memory_order_relaxed);
            release(slot);
            return;
        }
        ring(runtime_.processing_bell_);
    }

    void release(int slot) override { (void)runtime_.free_slots_.push(static_cast<std::int16_t>(slot)); }

private:
    CellRuntime& runtime_;
    const FrameMessage& burst_;
};

CellRuntime::CellRuntime(hal::Camera& camera, hal::PatternProjector& projector, hal::TriggerLines& lines,
                         hal::Clock& clock, cell::ScanPipeline& pipeline, const RuntimeParams& params)
    : camera_(camera),
      lines_(lines),
      clock_(clock),
      pipeline_(pipeline),
      params_(params),
      sequencer_(camera, projector, lines, clock, params.sequencer) {
    if (params.frame_slots < 1 || params.frame_slots > 255) {
        throw std::invalid_argument("frame_slots must be 1..255");
    }
    slot_bytes_ = camera.frame_bytes();
    pool_.assign(slot_bytes_ * static_cast<std::size_t>(params.frame_slots), std::byte{0});
    for (int k = 0; k < params.frame_slots; ++k) {
        (void)free_slots_.push(static_cast<std::int16_t>(k));
    }
    acquisition_bell_ = make_eventfd();
    processing_bell_ = make_eventfd();
    event_fd_ = make_eventfd();
}

CellRuntime::~CellRuntime() {
    stop();
    ::close(acquisition_bell_);
    ::close(processing_bell_);
    ::close(event_fd_);
}

void CellRuntime::start() {
    if (running_.exchange(true)) {
        return;
    }
    acquisition_ = std::thread([this] { acquisition_loop(); });
    processing_ = std::thread([this] { processing_loop(); });
}

void CellRuntime::stop() {
    if (!running_.exchange(false)) {
        return;
    }
    abort_through(UINT32_MAX);
    ring(acquisition_bell_);
    ring(processing_bell_);
    acquisition_.join();
    processing_.join();
}

bool CellRuntime::request_scan(const ScanRequest& request) {
    if (!requests_.push(request)) {
        return false;
    }
    ring(acquisition_bell_);
    return true;
}

std::uint32_t CellRuntime::request_line(LineAction action) {
    const std::uint32_t number = line_requests_made_ + 1;
    if (!line_requests_.push({number, action})) {
        return 0;
    }
    line_requests_made_ = number;
    ring(acquisition_bell_);
    return number;
}

LineResult CellRuntime::line_result() const {
    const std::uint64_t packed = line_result_.load(std::memory_order_acquire);
    return {static_cast<std::uint32_t>(packed >> 16), static_cast<hal::Status>((packed >> 8) & 0xff),
            (packed & 1) != 0};
}

void CellRuntime::serve_line_requests() {
    LineRequest request;
    while (line_requests_.pop(request)) {
        hal::Status status = hal::Status::ok;
        bool ready = false;
        if (request.action == LineAction::pulse_trigger) {
            status = lines_.pulse_trigger(params_.sequencer.trigger_pulse);
        } else if (const hal::Result<bool> level = lines_.ready()) {
            ready = *level;
        } else {
            status = level.error();
        }
        line_result_.store((static_cast<std::uint64_t>(request.number) << 16) |
                               (static_cast<std::uint64_t>(status) << 8) | (ready ? 1U : 0U),
                           std::memory_order_release);
    }
}

bool CellRuntime::set_base_camera(const geom::Pose& T_base_camera) {
    return base_camera_updates_.push(geom::to_rows(T_base_camera));
}

void CellRuntime::abort_through(std::uint32_t ticket) {
    std::uint32_t current = abort_through_.load(std::memory_order_relaxed);
    while (current < ticket && !abort_through_.compare_exchange_weak(current, ticket, std::memory_order_acq_rel)) {
    }
}

ScanProgress CellRuntime::progress() const {
    const std::uint64_t word = progress_.load(std::memory_order_acquire);
    return {static_cast<std::uint32_t>(word >> 8), static_cast<cell::CellState>(word & 0xff)};
}

void CellRuntime::clear_events() {
    drain(event_fd_);
}

void CellRuntime::set_progress(std::uint32_t ticket, cell::CellState state) {
    progress_.store(pack(ticket, state), std::memory_order_release);
    signal_io();
}

void CellRuntime::signal_io() {
    ring(event_fd_);
}

void CellRuntime::configure_thread(bool acquisition) {
    if (!params_.cpus.empty()) {
        cpu_set_t set;
        CPU_ZERO(&set);
        for (const int cpu : params_.cpus) {
            CPU_SET(cpu, &set);
        }
        if (::pthread_setaffinity_np(::pthread_self(), sizeof set, &set) != 0) {
            std::fprintf(stderr, "binlightd: cannot pin a thread to the configured CPUs\n");
        }
    }
    if (acquisition && params_.fifo_priority > 0) {
        sched_param param{};
        param.sched_priority = params_.fifo_priority;
        if (::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &param) == 0) {
            return;
        }
        std::fprintf(stderr, "binlightd: SCHED_FIFO %d refused (CAP_SYS_NICE or LimitRTPRIO needed)\n",
                     params_.fifo_priority);
    }
    // Under CFS a woken thread preempts the running one; a batch thread
    // waits for the next tick instead, and a robot's answer being written
    // is not cut short by a frame arriving for processing. Neither this nor
    // raising one's own niceness needs a privilege.
    if (!acquisition || params_.acquisition_computes) {
        sched_param param{};
        if (::pthread_setschedparam(::pthread_self(), SCHED_BATCH, &param) != 0) {
            std::fprintf(stderr, "binlightd: cannot run a computing thread as SCHED_BATCH\n");
        }
    }
    if (params_.worker_nice != 0 &&
        ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), params_.worker_nice) != 0) {
        std::fprintf(stderr, "binlightd: cannot set the niceness of a worker thread to %d\n", params_.worker_nice);
    }
}

void CellRuntime::acquisition_loop() {
    configure_thread(true);
    while (running_.load(std::memory_order_acquire)) {
        acquisition_beats_.fetch_add(1, std::memory_order_relaxed);
        serve_line_requests();
        if (params_.between_bursts) {
            params_.between_bursts();
        }
        ScanRequest request;
        if (!requests_.pop(request)) {
            wait_bell(acquisition_bell_);
            continue;
        }
        FrameMessage burst;
        burst.kind = MessageKind::begin;
        burst.ticket = request.ticket;
        burst.scan = request.scan;
        burst.part = request.part;
        burst.calibration = request.calibration;
        if (abort_through_.load(std::memory_order_acquire) >= request.ticket) {
            burst.kind = MessageKind::end;
            burst.result = cell::BurstResult::aborted;
            (void)frames_.push(burst);
            ring(processing_bell_);
            continue;
        }
        set_progress(request.ticket, cell::CellState::acquiring);
        if (params_.before_burst) {
            params_.before_burst(request);
        }
        // At most one calibration capture is asked for at a time (the
        // controller refuses CAL ADD while a scan runs): the ring never fills.
        if (request.calibration && !flanges_.push(request.T_base_flange)) {
            burst.calibration = false;
        }
        burst.requested = clock_.now();  // the cycle starts with the burst
        (void)frames_.push(burst);
        ring(processing_bell_);
        Sink sink(*this, burst);
        burst.result = sequencer_.run(pipeline_.frame_count(), sink, abort_through_, request.ticket);
        burst.kind = MessageKind::end;
        burst.first_exposure = sequencer_.first_exposure();
        burst.last_frame = sequencer_.last_frame();
        burst.replayed = params_.burst_replayed && params_.burst_replayed();
        if (burst.result == cell::BurstResult::complete) {
            set_progress(request.ticket, cell::CellState::processing);
        }
        (void)frames_.push(burst);
        ring(processing_bell_);
    }
}

void CellRuntime::processing_loop() {
    configure_thread(false);
    while (running_.load(std::memory_order_acquire)) {
        processing_beats_.fetch_add(1, std::memory_order_relaxed);
        FrameMessage message;
        if (!frames_.pop(message)) {
            wait_bell(processing_bell_);
            continue;
        }
        handle(message);
    }
}

void CellRuntime::handle(const FrameMessage& message) {
    switch (message.kind) {
    case MessageKind::begin: {
        current_ = message;
        current_ok_ = true;
        if (message.calibration) {
            current_ok_ = flanges_.pop(current_flange_);
        }
        geom::Matrix4Rows T_base_camera;
        while (base_camera_updates_.pop(T_base_camera)) {
            pipeline_.set_base_camera(geom::pose_of_rows(T_base_camera));
        }
        pipeline_.begin();
        if (params_.archive != nullptr) {
            (void)params_.archive->begin();  // a scan that finds no room is not kept
        }
        return;
    }
    case MessageKind::frame: {
        if (current_ok_ && message.ticket == current_.ticket) {
            const std::byte* data = pool_.data() + static_cast<std::size_t>(message.slot) * slot_bytes_;
            const std::size_t pixels = static_cast<std::size_t>(pipeline_.width()) * pipeline_.height();
            current_ok_ = message.format == hal::PixelFormat::mono8
                              ? pipeline_.fold(message.index, {reinterpret_cast<const std::uint8_t*>(data), pixels})
                              : pipeline_.fold(message.index, {reinterpret_cast<const std::uint16_t*>(data), pixels});
            if (current_ok_ && params_.archive != nullptr) {
                hal::FrameInfo info;
                info.frame_id = message.frame_id;
                info.timestamp = message.exposed;
                info.burst_index = message.index;
                info.format = message.format;
                params_.archive->keep(message.index, info, {data, slot_bytes_});
            }
        }
        (void)free_slots_.push(message.slot);
        return;
    }
    case MessageKind::end:
        break;
    }

    cell::ScanReport& report = reports_.back();
    report = cell::ScanReport{};
    report.ticket = message.ticket;
    report.scan = message.scan;
    report.replayed = message.replayed;
    report.T_base_camera = geom::to_rows(pipeline_.base_camera());
    cell::CellState state = cell::CellState::ready;
    const bool aborted = [&] {
        return message.result == cell::BurstResult::aborted ||
               abort_through_.load(std::memory_order_acquire) >= message.ticket;
    }();
    if (aborted) {
        report.outcome = cell::ScanOutcome::aborted;
        state = cell::CellState::idle;
    } else if (message.result != cell::BurstResult::complete || !current_ok_ || message.ticket != current_.ticket ||
               !(message.calibration ? pipeline_.finish_calibration(geom::pose_of_rows(current_flange_), report)
                                     : pipeline_.finish(message.part, report))) {
        report.outcome = cell::ScanOutcome::fault;
        report.fault_code = 503;
        report.fault_detail = static_cast<std::uint8_t>(message.result);
        state = cell::CellState::fault;
    }
    const hal::Nanoseconds now = clock_.now();
    report.timings.capture_ms = ms(message.last_frame - message.requested);
    report.timings.finish_ms = ms(now - message.last_frame);
    report.timings.cycle_ms = ms(now - message.requested);
    if (state == cell::CellState::ready && now - message.requested > params_.cycle_budget) {
        // Abandoned: a pick computed this late may describe a bin that changed.
        report.outcome = cell::ScanOutcome::fault;
        report.fault_code = 504;
        report.pick_count = 0;
        state = cell::CellState::fault;
    }
    if (params_.archive != nullptr) {
        if (state == cell::CellState::ready) {
            params_.archive->complete(report);
        } else {
            params_.archive->drop();
        }
    }
    reports_.publish();
    set_progress(message.ticket, state);
}

}  // namespace binlight::daemon
