#pragma once
// The I/O thread: one epoll loop for every robot link (TCP and serial
// text, Modbus TCP and RTU, CAN) and the scanning side's events. Requests are answered from the controller at once, or
// parked with a deadline (NEXT wait_ms) without blocking anyone; a slow,
// silent or hostile client is closed by its own limits and never delays
// another: a request line unfinished 10 s after its first byte, a
// connection idle past the link's timeout, a client that stops reading
// until its output backs up, connections past the link's max_clients.
// All connection state is allocated at start-up.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "cell/cell_config.hpp"
#include "cell/controller.hpp"
#include "daemon/diagnostic_server.hpp"
#include "daemon/replay_queue.hpp"
#include "daemon/scan_recorder.hpp"
#include "drivers/can/can_socket.hpp"
#include "drivers/modbus/modbus_server.hpp"
#include "drivers/net/tcp_socket.hpp"
#include "drivers/serial/serial_port.hpp"
#include "hal/clock.hpp"
#include "protocol/can_framing.hpp"
#include "protocol/line_assembler.hpp"
#include "protocol/modbus_map.hpp"
#include "protocol/request.hpp"

namespace binlight::daemon {

class CellRuntime;

// Request latency, from the read that completed a request to its answer
// queued for the socket (written with the other answers to the same read),
// in a fixed log-spaced histogram.
class LatencyHistogram {
public:
    static constexpr int kBuckets = 64;  // 10 per decade from 1 us
    void add(hal::Nanoseconds latency);
    std::uint64_t count() const { return count_; }
    // The upper edge of the bucket holding quantile q (0..1), us.
    double quantile_us(double q) const;
    double max_us() const { return static_cast<double>(max_) * 1e-3; }
    static double bucket_upper_us(int bucket);
    const std::array<std::uint64_t, kBuckets>& buckets() const { return buckets_; }

private:
    std::array<std::uint64_t, kBuckets> buckets_{};
    std::uint64_t count_ = 0;
    hal::Nanoseconds max_ = 0;
};

class IoLoop final : private DiagnosticSource {
public:
    // `recorder` (may be null: saving off) writes what SAVE and `record`
    // keep; `replays` (may be null) takes `binlight replay`'s recordings.
    IoLoop(const cell::CellConfig& config, cell::Controller& controller, CellRuntime& runtime, hal::Clock& clock,
           ScanRecorder* recorder, ReplayQueue* replays);
    ~IoLoop();
    IoLoop(const IoLoop&) = delete;
    IoLoop& operator=(const IoLoop&) = delete;

    // Binds every link and the diagnostic sockets; false with the reason on
    // the first that fails.
    bool open(std::string& error);
    // The port a link listens on (after open; tests bind port 0).
    int port(std::size_t link) const;
    // Serves until stop() (from any thread).
    void run();
    void stop();
    // Increases with every turn of the loop (for the watchdog).
    std::uint64_t beats() const { return beats_.load(std::memory_order_relaxed); }
    const LatencyHistogram& latency() const { return latency_; }
    // The controller's state as of the loop's last turn, for other threads
    // (systemd's STATUS=): the controller itself is the I/O thread's alone.
    cell::CellState state() const { return state_.load(std::memory_order_relaxed); }

private:
    struct Link {
        cell::LinkConfig config;
        cell::PoseStyle style;
        drivers::TcpListener listener;  // tcp
        int clients = 0;
        std::unique_ptr<drivers::SerialPort> serial;  // serial: its one connection
        std::unique_ptr<drivers::ModbusServer> modbus;
        protocol::modbus::RequestCounter counter;
        std::uint64_t master_writes = 0;
        std::unique_ptr<drivers::CanSocket> can;
        std::unique_ptr<protocol::can::RequestAssembler> can_requests;
        // A CAN request waiting for a scan (one at a time: one bus, one robot).
        std::optional<protocol::Request> can_parked;
        std::uint8_t can_counter = 0;
        hal::Nanoseconds can_parked_until = 0;
    };
    struct Connection {
        bool open = false;
        int link = -1;
        drivers::TcpStream tcp;
        hal::ByteStream* stream = nullptr;  // &tcp, or the serial link's port
        protocol::LineAssembler lines;
        std::array<char, 4096> input{};  // read, not yet framed (kept while parked)
        std::size_t input_size = 0;
        std::array<char, 4096> output{};
        std::size_t output_size = 0;
        hal::Nanoseconds last_activity = 0;
        hal::Nanoseconds partial_since = 0;  // 0: no partial line
        hal::Nanoseconds request_start = 0;  // when the request being answered completed
        std::optional<protocol::Request> parked;
        hal::Nanoseconds parked_until = 0;
    };

    bool open_link(std::size_t index, std::string& error);
    void accept_on(std::size_t link);
    void serve_modbus(Link& link);
    void answer_modbus(Link& link, const protocol::Response& response, hal::Nanoseconds start);
    void update_modbus_state(hal::Nanoseconds now);
    void serve_can(Link& link);
    void answer_can(Link& link, const protocol::Response& response, hal::Nanoseconds start);
    void serve(std::size_t index);
    void process_input(Connection& c, std::size_t index);
    void answer(Connection& c, std::size_t index, const protocol::Response& response);
    void flush(Connection& c, std::size_t index);
    void close_connection(std::size_t index);
    void update_interest(Connection& c, std::size_t index);
    void on_runtime_event();
    void on_tick();
    void resume_parked(bool only_expired);
    // The diagnostic sockets' view of the cell (DiagnosticSource).
    void status(DiagnosticStatus& out) const override;
    std::string act(DiagnosticAction action, std::string_view label, int count) override;

    const cell::CellConfig& config_;
    cell::Controller& controller_;
    CellRuntime& runtime_;
    hal::Clock& clock_;
    std::vector<Link> links_;  // sized once: a listener does not move
    std::vector<Connection> connections_;
    int epoll_ = -1;
    int timer_ = -1;
    int stop_fd_ = -1;
    hal::Nanoseconds started_ = 0;
    std::atomic<std::uint64_t> beats_{0};
    std::atomic<cell::CellState> state_{cell::CellState::idle};
    LatencyHistogram latency_;
    DiagnosticServer diagnostics_{*this};
    std::uint64_t scans_done_ = 0;
    std::uint64_t faults_ = 0;
    ScanRecorder* recorder_ = nullptr;
    ReplayQueue* replays_ = nullptr;
    int kept_scans_ = 0;
    int record_left_ = 0;
    std::string record_label_;
};

}  // namespace binlight::daemon
