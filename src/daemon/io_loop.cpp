#include "daemon/io_loop.hpp"

#include <poll.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "daemon/cell_runtime.hpp"
#include "protocol/text_format.hpp"
#include "protocol/text_parser.hpp"

namespace binlight::daemon {

namespace {

constexpr hal::Nanoseconds kTick = hal::milliseconds(10);
constexpr hal::Nanoseconds kRequestLimit = hal::milliseconds(10000);  // a request's bytes, first to LF

// epoll tags: the kind in the high word, the index in the low one.
enum Tag : std::uint64_t {
    kStop = 1,
    kTimer = 2,
    kRuntime = 3,
    kListener = 4,
    kConnection = 5,
    kModbus = 6,
    kCan = 7,
    kDiagnostics = 8,
};
std::uint64_t tag(Tag kind, std::size_t index = 0) {
    return (static_cast<std::uint64_t>(kind) << 32) | index;
}

drivers::SerialSettings serial_settings(const cell::LinkConfig& link) {
    drivers::SerialSettings s;
    s.device = link.device;
    s.baud = link.baud;
    s.data_bits = link.data_bits;
    s.parity = link.parity == cell::SerialParity::even  ? drivers::Parity::even
               : link.parity == cell::SerialParity::odd ? drivers::Parity::odd
                                                        : drivers::Parity::none;
    s.stop_bits = link.stop_bits;
    s.rs485 = link.rs485;
    return s;
}

void add_fd(int epoll, int fd, std::uint32_t events, std::uint64_t data) {
    epoll_event event{events, {.u64 = data}};
    ::epoll_ctl(epoll, EPOLL_CTL_ADD, fd, &event);
}

}  // namespace

void LatencyHistogram::add(hal::Nanoseconds latency) {
    const double us = std::max(1.0, static_cast<double>(latency) * 1e-3);
    const int bucket = std::min(kBuckets - 1, static_cast<int>(std::floor(10.0 * std::log10(us))));
    ++buckets_[static_cast<std::size_t>(bucket)];
    ++count_;
    max_ = std::max(max_, latency);
}

double LatencyHistogram::bucket_upper_us(int bucket) {
    return std::pow(10.0, (bucket + 1) / 10.0);
}

double LatencyHistogram::quantile_us(double q) const {
    if (count_ == 0) {
        return 0.0;
    }
    const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (int b = 0; b < kBuckets; ++b) {
        seen += buckets_[static_cast<std::size_t>(b)];
        if (seen >= target) {
            return std::min(bucket_upper_us(b), max_us());
        }
    }
    return max_us();
}

IoLoop::IoLoop(const cell::CellConfig& config, cell::Controller& controller, CellRuntime& runtime, hal::Clock& clock,
               ScanRecorder* recorder, ReplayQueue* replays)
    : config_(config),
      controller_(controller),
      runtime_(runtime),
      clock_(clock),
      links_(config.links.size()),
      recorder_(recorder),
      replays_(replays),
      kept_scans_(config.diagnostics.kept_scans) {
    std::size_t capacity = 0;
    for (std::size_t k = 0; k < links_.size(); ++k) {
        links_[k].config = config.links[k];
        links_[k].style = {config.links[k].pose_format, config.links[k].metres};
        if (config.links[k].type == cell::LinkType::tcp) {
            capacity += static_cast<std::size_t>(config.links[k].max_clients);
        } else if (config.links[k].type == cell::LinkType::serial) {
            ++capacity;
        }
    }
    connections_.resize(capacity);
    epoll_ = ::epoll_create1(EPOLL_CLOEXEC);
    timer_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
    stop_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
}

IoLoop::~IoLoop() {
    for (std::size_t k = 0; k < connections_.size(); ++k) {
        if (connections_[k].open) {
            close_connection(k);
        }
    }
    ::close(epoll_);
    ::close(timer_);
    ::close(stop_fd_);
}

bool IoLoop::open_link(std::size_t index, std::string& error) {
    Link& link = links_[index];
    const cell::LinkConfig& c = link.config;
    switch (c.type) {
    case cell::LinkType::tcp:
        if (!link.listener.open(c.bind, c.port, error)) {
            return false;
        }
        add_fd(epoll_, link.listener.fd(), EPOLLIN, tag(kListener, index));
        return true;
    case cell::LinkType::serial: {
        link.serial = std::make_unique<drivers::SerialPort>();
        if (!link.serial->open(serial_settings(c), error)) {
            return false;
        }
        // The port is one connection that never closes.
        const auto slot =
            std::find_if(connections_.begin(), connections_.end(), [](const Connection& x) { return !x.open; });
        const auto k = static_cast<std::size_t>(slot - connections_.begin());
        slot->open = true;
        slot->link = static_cast<int>(index);
        slot->stream = link.serial.get();
        slot->last_activity = clock_.now();
        add_fd(epoll_, link.serial->poll_fd(), EPOLLIN, tag(kConnection, k));
        return true;
    }
    case cell::LinkType::modbus_tcp:
    case cell::LinkType::modbus_rtu: {
        link.modbus = std::make_unique<drivers::ModbusServer>();
        bool opened = false;
        if (c.type == cell::LinkType::modbus_tcp) {
            drivers::ModbusTcpSettings settings;
            settings.address = c.bind;
            settings.port = c.port;
            settings.max_clients = c.max_clients;
            settings.allow = c.allow;
            opened = link.modbus->open_tcp(settings, error);
        } else {
            drivers::ModbusRtuSettings settings;
            settings.serial = serial_settings(c);
            settings.slave_id = c.slave_id;
            opened = link.modbus->open_rtu(settings, error);
        }
        if (!opened) {
            return false;
        }
        add_fd(epoll_, link.modbus->poll_fd(), EPOLLIN, tag(kModbus, index));
        return true;
    }
    case cell::LinkType::can:
        link.can = std::make_unique<drivers::CanSocket>();
        if (!link.can->open({c.interface, c.base_id, true}, error)) {
            return false;
        }
        link.can_requests = std::make_unique<protocol::can::RequestAssembler>(c.base_id);
        add_fd(epoll_, link.can->poll_fd(), EPOLLIN, tag(kCan, index));
        return true;
    }
    return false;
}

bool IoLoop::open(std::string& error) {
    started_ = clock_.now();
    for (std::size_t k = 0; k < links_.size(); ++k) {
        std::string why;
        if (!open_link(k, why)) {
            error = config_.file + ": link " + links_[k].config.name + ": " + why;
            return false;
        }
    }
    if (!diagnostics_.open(diagnostic::run_directory(config_.diagnostics.run_dir), config_.diagnostics.group, error)) {
        error = config_.file + ": diagnostics: " + error;
        return false;
    }
    add_fd(epoll_, diagnostics_.poll_fd(), EPOLLIN, tag(kDiagnostics));
    epoll_event stop{EPOLLIN, {.u64 = tag(kStop)}};
    ::epoll_ctl(epoll_, EPOLL_CTL_ADD, stop_fd_, &stop);
    epoll_event runtime{EPOLLIN, {.u64 = tag(kRuntime)}};
    ::epoll_ctl(epoll_, EPOLL_CTL_ADD, runtime_.event_fd(), &runtime);
    itimerspec period{};
    period.it_interval.tv_nsec = kTick;
    period.it_value.tv_nsec = kTick;
    ::timerfd_settime(timer_, 0, &period, nullptr);
    epoll_event timer{EPOLLIN, {.u64 = tag(kTimer)}};
    ::epoll_ctl(epoll_, EPOLL_CTL_ADD, timer_, &timer);
    return true;
}

int IoLoop::port(std::size_t link) const {
    return links_[link].modbus ? links_[link].modbus->port() : links_[link].listener.port();
}

void IoLoop::stop() {
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(stop_fd_, &one, sizeof one);
}

void IoLoop::run() {
    std::array<epoll_event, 64> events{};
    while (true) {
        beats_.fetch_add(1, std::memory_order_relaxed);
        state_.store(controller_.state(), std::memory_order_relaxed);
        const int n = ::epoll_wait(epoll_, events.data(), static_cast<int>(events.size()), 100);
        for (int k = 0; k < n; ++k) {
            const std::uint64_t t = events[static_cast<std::size_t>(k)].data.u64;
            const auto index = static_cast<std::size_t>(t & 0xffffffffu);
            switch (static_cast<Tag>(t >> 32)) {
            case kStop:
                return;
            case kTimer: {
                std::uint64_t expirations = 0;
                [[maybe_unused]] const ssize_t r = ::read(timer_, &expirations, sizeof expirations);
                on_tick();
                break;
            }
            case kRuntime:
                on_runtime_event();
                break;
            case kListener:
                accept_on(index);
                break;
            case kConnection:
                if (connections_[index].open) {
                    serve(index);
                }
                break;
            case kModbus:
                serve_modbus(links_[index]);
                break;
            case kCan:
                serve_can(links_[index]);
                break;
            case kDiagnostics:
                diagnostics_.serve();
                break;
            }
        }
    }
}

void IoLoop::accept_on(std::size_t link_index) {
    Link& link = links_[link_index];
    while (true) {
        drivers::Accepted accepted = link.listener.accept();
        if (accepted.out_of_descriptors) {
            std::fprintf(stderr, "binlightd: link %s: refused %s (out of file descriptors: raise LimitNOFILE)\n",
                         link.config.name.c_str(), accepted.peer.c_str());
            continue;
        }
        if (accepted.fd < 0) {
            return;
        }
        drivers::TcpStream stream(accepted.fd);
        const bool allowed = link.config.allow.empty() || std::find(link.config.allow.begin(), link.config.allow.end(),
                                                                    accepted.peer) != link.config.allow.end();
        const auto slot =
            std::find_if(connections_.begin(), connections_.end(), [](const Connection& c) { return !c.open; });
        if (!allowed || link.clients >= link.config.max_clients || slot == connections_.end()) {
            std::fprintf(stderr, "binlightd: link %s: refused %s (%s)\n", link.config.name.c_str(),
                         accepted.peer.c_str(), allowed ? "too many clients" : "not in allow");
            continue;  // the stream closes as it goes out of scope
        }
        const auto index = static_cast<std::size_t>(slot - connections_.begin());
        Connection& c = *slot;
        c.open = true;
        c.link = static_cast<int>(link_index);
        c.tcp = std::move(stream);
        c.stream = &c.tcp;
        c.lines = protocol::LineAssembler{};
        c.input_size = 0;
        c.output_size = 0;
        c.last_activity = clock_.now();
        c.partial_since = 0;
        c.parked.reset();
        ++link.clients;
        add_fd(epoll_, c.stream->poll_fd(), EPOLLIN, tag(kConnection, index));
    }
}

void IoLoop::serve(std::size_t index) {
    Connection& c = connections_[index];
    flush(c, index);
    if (!c.open || c.parked) {
        return;
    }
    while (c.input_size < c.input.size()) {
        const hal::Result<std::size_t> got = c.stream->read(
            std::as_writable_bytes(std::span(c.input.data() + c.input_size, c.input.size() - c.input_size)));
        if (!got) {
            if (got.error() == hal::Status::disconnected) {
                close_connection(index);
                return;
            }
            break;
        }
        c.input_size += *got;
        c.last_activity = clock_.now();
        if (*got == 0) {
            break;
        }
    }
    process_input(c, index);
}

void IoLoop::process_input(Connection& c, std::size_t index) {
    std::string_view rest(c.input.data(), c.input_size);
    while (c.open && !c.parked) {
        const std::optional<protocol::LineAssembler::Event> event = c.lines.next(rest);
        if (!event) {
            break;
        }
        c.request_start = clock_.now();
        if (event->kind == protocol::LineAssembler::Event::Kind::too_long) {
            answer(c, index, protocol::Response::failure(protocol::ErrorCode::line));
            continue;
        }
        const Expected<protocol::Request, protocol::ErrorCode> request = protocol::parse_request(event->line);
        if (!request) {
            answer(c, index, protocol::Response::failure(request.error()));
            continue;
        }
        const Link& link = links_[static_cast<std::size_t>(c.link)];
        const cell::Controller::Answer result = controller_.handle(*request, link.style, c.request_start);
        if (result.response) {
            answer(c, index, *result.response);
        } else {
            c.parked = *request;
            c.parked_until = result.deadline;
        }
    }
    // Keep what was not framed yet (a parked connection's later requests).
    const std::size_t consumed = c.input_size - rest.size();
    if (consumed > 0 && c.open) {
        std::memmove(c.input.data(), c.input.data() + consumed, rest.size());
        c.input_size = rest.size();
    }
    if (c.open) {
        const hal::Nanoseconds now = clock_.now();
        c.partial_since = c.lines.has_partial() ? (c.partial_since != 0 ? c.partial_since : now) : 0;
        // The answers to all the requests of this read in one write.
        if (c.output_size > 0) {
            flush(c, index);
        } else {
            update_interest(c, index);
        }
    }
}

void IoLoop::answer(Connection& c, std::size_t index, const protocol::Response& response) {
    const Link& link = links_[static_cast<std::size_t>(c.link)];
    const std::optional<protocol::ResponseLine> line =
        link.config.dialect == cell::Dialect::ur ? protocol::format_ur(response) : protocol::format_text(response);
    if (!line) {
        // Only a value outside the page's limits gets here (a pose beyond 10 m).
        std::fprintf(stderr, "binlightd: link %s: a response outside the protocol's limits was not sent\n",
                     link.config.name.c_str());
        close_connection(index);
        return;
    }
    if (c.output_size + line->size > c.output.size()) {
        flush(c, index);
        if (!c.open) {
            return;
        }
    }
    if (c.output_size + line->size > c.output.size()) {
        // The client stopped reading: it is closed rather than let it hold
        // memory or time of the others.
        std::fprintf(stderr, "binlightd: link %s: a client that does not read was closed\n", link.config.name.c_str());
        close_connection(index);
        return;
    }
    // Written by process_input once the requests of this read are answered:
    // a send per answer would let one client that sends requests by the
    // thousand hold the loop for milliseconds.
    std::memcpy(c.output.data() + c.output_size, line->bytes.data(), line->size);
    c.output_size += line->size;
    latency_.add(clock_.now() - c.request_start);
}

void IoLoop::flush(Connection& c, std::size_t index) {
    if (!c.open || c.output_size == 0) {
        return;
    }
    const hal::Result<std::size_t> sent = c.stream->write(std::as_bytes(std::span(c.output.data(), c.output_size)));
    if (!sent) {
        close_connection(index);
        return;
    }
    std::memmove(c.output.data(), c.output.data() + *sent, c.output_size - *sent);
    c.output_size -= *sent;
    update_interest(c, index);
}

void IoLoop::update_interest(Connection& c, std::size_t index) {
    // No reading while a request is parked: its answer must come before
    // those of the requests after it.
    std::uint32_t events = c.parked ? 0u : static_cast<std::uint32_t>(EPOLLIN);
    if (c.output_size > 0) {
        events |= EPOLLOUT;
    }
    epoll_event event{events, {.u64 = tag(kConnection, index)}};
    ::epoll_ctl(epoll_, EPOLL_CTL_MOD, c.stream->poll_fd(), &event);
}

void IoLoop::close_connection(std::size_t index) {
    Connection& c = connections_[index];
    if (!c.open) {
        return;
    }
    ::epoll_ctl(epoll_, EPOLL_CTL_DEL, c.stream->poll_fd(), nullptr);
    c.stream->close();
    c.open = false;
    c.parked.reset();
    Link& link = links_[static_cast<std::size_t>(c.link)];
    if (link.serial) {
        std::fprintf(stderr, "binlightd: link %s: %s went away; restart binlightd once it is back\n",
                     link.config.name.c_str(), link.config.device.c_str());
    } else {
        --link.clients;
    }
}

void IoLoop::on_runtime_event() {
    runtime_.clear_events();
    const ScanProgress progress = runtime_.progress();
    const bool newer = runtime_.update_report();
    controller_.observe(progress.ticket, progress.state, newer ? &runtime_.report() : nullptr);
    if (newer) {
        const cell::ScanReport& report = runtime_.report();
        ++scans_done_;
        faults_ += report.outcome == cell::ScanOutcome::fault ? 1 : 0;
        if (report.outcome == cell::ScanOutcome::no_pick) {
            const auto refused = [&](pick::RejectReason reason) {
                return static_cast<unsigned>(report.rejected[static_cast<std::size_t>(reason)]);
            };
            std::fprintf(stderr,
                         "binlightd: scan %u: %u parts, %u unknown objects, no pick: candidates refused as "
                         "incomplete %u, reach %u, bin %u, part %u, cloud %u\n",
                         report.scan, report.detections, report.unknown_objects,
                         refused(pick::RejectReason::incomplete), refused(pick::RejectReason::reach),
                         refused(pick::RejectReason::collision_bin), refused(pick::RejectReason::collision_part),
                         refused(pick::RejectReason::collision_cloud));
        }
        if (report.outcome == cell::ScanOutcome::ball) {
            const cell::BallReport& ball = report.ball;
            std::fprintf(stderr,
                         "binlightd: scan %u: calibration ball %s at %.2f %.2f %.2f mm in the camera frame: free-fit "
                         "radius %.2f mm, %u points over %.0f%% of its image, rms %.3f mm\n",
                         report.scan, ball.found ? "found" : "NOT found", ball.centre_camera[0], ball.centre_camera[1],
                         ball.centre_camera[2], static_cast<double>(ball.fitted_radius_mm), ball.points,
                         100.0 * static_cast<double>(ball.coverage), static_cast<double>(ball.rms_mm));
        }
        if (report.outcome == cell::ScanOutcome::fault) {
            std::fprintf(stderr, "binlightd: scan %u: ERR %u (%s)\n", report.scan, report.fault_code,
                         report.fault_code == 504
                             ? "over the cycle budget"
                             : cell::burst_result_name(static_cast<cell::BurstResult>(report.fault_detail)));
        } else if (record_left_ > 0 && report.outcome != cell::ScanOutcome::aborted && recorder_ != nullptr) {
            // `record`: every finished scan, while the writer keeps up.
            if (recorder_->request_save(record_label_)) {
                --record_left_;
            } else {
                std::fprintf(stderr, "binlightd: record: scan %u not saved (the writer is behind)\n", report.scan);
            }
        }
    }
    resume_parked(false);
}

void IoLoop::on_tick() {
    const hal::Nanoseconds now = clock_.now();
    for (std::size_t k = 0; k < connections_.size(); ++k) {
        Connection& c = connections_[k];
        if (!c.open) {
            continue;
        }
        const Link& link = links_[static_cast<std::size_t>(c.link)];
        const bool half_line_too_old = c.partial_since != 0 && now - c.partial_since > kRequestLimit;
        if (half_line_too_old && link.serial) {
            // A serial line is not closed: the half request is dropped.
            c.lines = protocol::LineAssembler{};
            c.partial_since = 0;
            continue;
        }
        const bool idle = !c.parked && !link.serial &&
                          now - c.last_activity > static_cast<hal::Nanoseconds>(link.config.idle_timeout_s * 1e9);
        if (half_line_too_old || idle) {
            close_connection(k);
        }
    }
    update_modbus_state(now);
    resume_parked(true);
}

void IoLoop::resume_parked(bool only_expired) {
    const hal::Nanoseconds now = clock_.now();
    for (Link& link : links_) {
        if (!link.can_parked || (only_expired && now < link.can_parked_until)) {
            continue;
        }
        const std::optional<protocol::Response> response =
            controller_.resume(*link.can_parked, link.style, now >= link.can_parked_until);
        if (response) {
            link.can_parked.reset();
            answer_can(link, *response, now);
        }
    }
    for (std::size_t k = 0; k < connections_.size(); ++k) {
        Connection& c = connections_[k];
        if (!c.open || !c.parked) {
            continue;
        }
        const bool expired = now >= c.parked_until;
        if (only_expired && !expired) {
            continue;
        }
        const Link& link = links_[static_cast<std::size_t>(c.link)];
        const std::optional<protocol::Response> response = controller_.resume(*c.parked, link.style, expired);
        if (!response) {
            continue;
        }
        c.parked.reset();
        c.request_start = now;  // the wait was asked for; the latency counts from its end
        answer(c, k, *response);
        if (c.open) {
            process_input(c, k);  // the requests that came while it waited
        }
    }
}

void IoLoop::serve_modbus(Link& link) {
    // Each request on its own: poll_once returns after one that wrote
    // registers, and is called again while its descriptor stays readable.
    for (int turn = 0; turn < 64; ++turn) {
        if (link.modbus->poll_once() == hal::Status::disconnected) {
            std::fprintf(stderr, "binlightd: link %s: %s went away; restart binlightd once it is back\n",
                         link.config.name.c_str(), link.config.device.c_str());
            ::epoll_ctl(epoll_, EPOLL_CTL_DEL, link.modbus->poll_fd(), nullptr);
            return;
        }
        if (link.modbus->master_writes() != link.master_writes) {
            link.master_writes = link.modbus->master_writes();
            const hal::Nanoseconds start = clock_.now();
            std::array<std::uint16_t, protocol::modbus::register_count> registers{};
            (void)link.modbus->read(0, registers);
            const std::uint16_t counter = registers[protocol::modbus::request_counter_register];
            if (link.counter.accept(counter)) {
                Expected<protocol::Request, protocol::ErrorCode> request =
                    protocol::modbus::decode_request(protocol::modbus::ConstRegisters(registers));
                if (!request) {
                    answer_modbus(link, protocol::Response::failure(request.error()), start);
                } else {
                    request->wait_ms = 0;  // a PLC polls: NEXT answers BUSY while a scan runs
                    const cell::Controller::Answer result = controller_.handle(*request, link.style, start);
                    answer_modbus(link, result.response ? *result.response : protocol::Response::busy(0), start);
                }
            }
        }
        pollfd p{link.modbus->poll_fd(), POLLIN, 0};
        if (::poll(&p, 1, 0) <= 0) {
            return;
        }
    }
}

void IoLoop::answer_modbus(Link& link, const protocol::Response& response, hal::Nanoseconds start) {
    namespace mb = protocol::modbus;
    std::array<std::uint16_t, mb::register_count> registers{};
    (void)link.modbus->read(0, registers);
    const mb::WordOrder order = link.config.words_low_first ? mb::WordOrder::low_first : mb::WordOrder::high_first;
    const std::uint16_t counter = registers[mb::request_counter_register];
    if (!mb::encode_response(response, counter, order, mb::Registers(registers))) {
        // Only a pose beyond the float range gets here.
        (void)mb::encode_response(protocol::Response::failure(protocol::ErrorCode::syntax), counter, order,
                                  mb::Registers(registers));
    }
    mb::write_state(mb::Registers(registers), cell::protocol_state(controller_.state()));
    // Every response register before register 10: a master that sees its
    // counter there reads a whole response.
    const std::size_t first = mb::response_counter_register + 1;
    (void)link.modbus->write(first, std::span(registers).subspan(first, mb::heartbeat_register - first));
    (void)link.modbus->write(mb::response_counter_register,
                             std::span(registers).subspan(mb::response_counter_register, 1));
    latency_.add(clock_.now() - start);
}

void IoLoop::update_modbus_state(hal::Nanoseconds now) {
    namespace mb = protocol::modbus;
    for (Link& link : links_) {
        if (!link.modbus) {
            continue;
        }
        std::array<std::uint16_t, mb::register_count> registers{};
        mb::write_state(mb::Registers(registers), cell::protocol_state(controller_.state()));
        mb::write_heartbeat(mb::Registers(registers), std::chrono::milliseconds((now - started_) / 1'000'000));
        (void)link.modbus->write(mb::state_register, std::span(registers).subspan(mb::state_register, 1));
        (void)link.modbus->write(mb::heartbeat_register, std::span(registers).subspan(mb::heartbeat_register, 1));
        link.modbus->close_stalled(std::chrono::steady_clock::now());
    }
}

void IoLoop::serve_can(Link& link) {
    for (int turn = 0; turn < 64; ++turn) {
        const hal::Result<protocol::can::CanFrame> frame = link.can->read();
        if (!frame) {
            if (frame.error() == hal::Status::disconnected) {
                std::fprintf(stderr, "binlightd: link %s: %s went away\n", link.config.name.c_str(),
                             link.config.interface.c_str());
                ::epoll_ctl(epoll_, EPOLL_CTL_DEL, link.can->poll_fd(), nullptr);
            }
            return;
        }
        std::optional<protocol::can::DecodedRequest> decoded = link.can_requests->feed(*frame);
        if (!decoded) {
            continue;
        }
        const hal::Nanoseconds start = clock_.now();
        link.can_counter = decoded->counter;
        // A new request replaces one that waited: the bus has one robot.
        link.can_parked.reset();
        if (!decoded->request) {
            answer_can(link, protocol::Response::failure(decoded->request.error()), start);
            continue;
        }
        const cell::Controller::Answer result = controller_.handle(*decoded->request, link.style, start);
        if (result.response) {
            answer_can(link, *result.response, start);
        } else {
            link.can_parked = *decoded->request;
            link.can_parked_until = result.deadline;
        }
    }
}

void IoLoop::answer_can(Link& link, const protocol::Response& response, hal::Nanoseconds start) {
    const protocol::can::ResponseFrames frames = protocol::can::encode_response(
        response, link.can_counter, cell::protocol_state(controller_.state()), link.config.base_id);
    for (std::size_t k = 0; k < frames.count; ++k) {
        if (link.can->write(frames.frames[k]) != hal::Status::ok) {
            std::fprintf(stderr, "binlightd: link %s: transmit queue full, a response was lost\n",
                         link.config.name.c_str());
            return;
        }
    }
    latency_.add(clock_.now() - start);
}

void IoLoop::status(DiagnosticStatus& out) const {
    out.state = controller_.state();
    out.scan = controller_.latest_scan();
    out.picks_left = controller_.picks_left();
    const cell::ScanReport* report = controller_.report();
    out.fault = report != nullptr ? report->fault_code : 0;
    out.scans_done = scans_done_;
    out.faults = faults_;
    out.uptime_s = static_cast<double>(clock_.now() - started_) * 1e-9;
    out.latency.count = latency_.count();
    out.latency.p50_us = latency_.quantile_us(0.5);
    out.latency.p99_us = latency_.quantile_us(0.99);
    out.latency.p999_us = latency_.quantile_us(0.999);
    out.latency.max_us = latency_.max_us();
    out.latency.buckets = latency_.buckets();
    if (report != nullptr) {
        out.timings = report->timings;
        out.detections = report->detections;
        out.unknown_objects = report->unknown_objects;
        out.valid_points = report->valid_points;
    }
    RecordingStatus& rec = out.recording;
    rec.kept_scans = recorder_ != nullptr ? kept_scans_ : 0;
    rec.record_left = record_left_;
    if (recorder_ != nullptr) {
        rec.dir = recorder_->dir().string();
        rec.requested = recorder_->requested();
        rec.written = recorder_->written();
        rec.failed = recorder_->failed();
        rec.last_folder = recorder_->last() ? recorder_->last()->folder.string() : "";
    }
    if (replays_ != nullptr) {
        const ReplayQueue::Outcome replay = replays_->outcome();
        out.replay.served = replay.served;
        out.replay.accepted = replay.accepted;
        out.replay.captures = replay.captures;
        out.replay.message = replay.message;
    }
    const LineResult line = runtime_.line_result();
    out.lines.served = line.request;
    out.lines.status = hal::to_string(line.status);
    out.lines.ready = line.ready;
    out.links.resize(links_.size());
    for (std::size_t k = 0; k < links_.size(); ++k) {
        const Link& link = links_[k];
        out.links[k].name = link.config.name;
        out.links[k].type = cell::link_type_name(link.config.type);
        out.links[k].clients = link.modbus   ? static_cast<int>(link.modbus->client_count())
                               : link.serial ? 1
                                             : link.clients;
    }
}

std::string IoLoop::act(DiagnosticAction action, std::string_view label, int count) {
    if (action == DiagnosticAction::io) {
        if (label != "pulse" && label != "ready") {
            return "ERR 400 SYNTAX";
        }
        const std::uint32_t number =
            runtime_.request_line(label == "pulse" ? LineAction::pulse_trigger : LineAction::read_ready);
        return number == 0 ? "ERR 409 STATE" : "OK IO " + std::to_string(number);
    }
    if (action == DiagnosticAction::replay) {
        const std::uint32_t number = replays_ != nullptr ? replays_->request(label) : 0;
        return number == 0 ? "ERR 409 STATE" : "OK REPLAY " + std::to_string(number);
    }
    if (action == DiagnosticAction::record) {
        if (recorder_ == nullptr || kept_scans_ == 0) {
            return "ERR 409 STATE";
        }
        if (count < 0 || !protocol::valid_save_label(label)) {
            return "ERR 400 SYNTAX";
        }
        record_left_ = count;
        record_label_ = label;
        return "OK RECORD " + std::to_string(count);
    }
    protocol::Request request;
    request.command = action == DiagnosticAction::scan   ? protocol::Command::scan
                      : action == DiagnosticAction::next ? protocol::Command::next
                                                         : protocol::Command::save;
    if (action == DiagnosticAction::save && (!protocol::valid_save_label(label) || !request.label.assign(label))) {
        return "ERR 400 SYNTAX";
    }
    request.wait_ms = 0;  // the technician's NEXT never waits
    const cell::Controller::Answer answer = controller_.handle(request, cell::PoseStyle{}, clock_.now());
    const std::optional<protocol::ResponseLine> line =
        protocol::format_text(answer.response ? *answer.response : protocol::Response::busy(controller_.latest_scan()));
    if (!line) {
        return "ERR 400 SYNTAX";
    }
    std::string text(line->view());
    if (!text.empty() && text.back() == '\n') {
        text.pop_back();
    }
    return text;
}

}  // namespace binlight::daemon
