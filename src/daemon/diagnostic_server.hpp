#pragma once
// The technician's diagnostic channel (docs/diagnostics.md): two Unix
// stream sockets in the run directory, binlightd.sock (0666: anyone may
// look) and binlightd-control.sock (0660, the configured group: acting),
// as linuxptp keeps a read-only and a privileged address. Requests are one
// JSON object per line, versioned and sequence-numbered as chrony's
// candm.h does, answered by one line each; `watch` makes the server push a
// status line on every change and once a second.
//
// The server runs on the daemon's I/O thread: it never blocks, and it
// shows its caller one fd (an epoll set of its own sockets and a timer),
// readable whenever serve() has something to do. Its clients, their
// buffers and the number of watchers are fixed; this is not the robot's
// real-time path, but a technician's terminal must never slow it down.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "cell/scan_report.hpp"
#include "daemon/diagnostic_protocol.hpp"
#include "drivers/net/spare_descriptor.hpp"

namespace binlight::daemon {

// Request latency as the daemon measures it (daemon::LatencyHistogram).
struct LatencySummary {
    static constexpr int kBuckets = 64;  // bucket b ends at 10^((b+1)/10) us, as LatencyHistogram's
    std::uint64_t count = 0;
    double p50_us = 0.0;
    double p99_us = 0.0;
    double p999_us = 0.0;
    double max_us = 0.0;
    std::array<std::uint64_t, kBuckets> buckets{};
};

struct LinkStatus {
    std::string name;
    std::string type;  // cell::link_type_name
    int clients = 0;
};

// Scans saved to disk (SAVE, `binlight save`, `record`, `dump`).
struct RecordingStatus {
    std::string dir;
    int kept_scans = 0;           // 0: saving is off
    std::uint64_t requested = 0;  // saves handed to the writer
    std::uint64_t written = 0;
    std::uint64_t failed = 0;
    int record_left = 0;  // scans `record` will still save
    std::string last_folder;
};

// The latest `binlight io` request the acquisition thread served.
struct LineStatus {
    std::uint32_t served = 0;
    std::string status = "ok";  // hal::to_string
    bool ready = false;
};

// The latest `binlight replay` request the acquisition thread served.
struct ReplayStatus {
    std::uint32_t served = 0;
    bool accepted = false;
    std::size_t captures = 0;  // accepted: the next scans that replay them
    std::string message;       // refused: why
};

struct DiagnosticStatus {
    cell::CellState state = cell::CellState::idle;
    std::uint16_t scan = 0;  // the latest scan id, 0 before the first
    int picks_left = 0;
    std::uint16_t fault = 0;  // the latest scan's fault code, 0: none
    std::uint64_t scans_done = 0;
    std::uint64_t faults = 0;
    double uptime_s = 0.0;
    LatencySummary latency;
    // The latest finished scan (cycle_ms is its SCAN to picks published).
    cell::ScanTimings timings;
    std::uint16_t detections = 0;
    std::uint16_t unknown_objects = 0;
    std::uint32_t valid_points = 0;
    std::vector<LinkStatus> links;
    RecordingStatus recording;
    LineStatus lines;
    ReplayStatus replay;
};

enum class DiagnosticAction : std::uint8_t {
    scan,    // as the robot's SCAN
    next,    // as the robot's NEXT, never waiting
    save,    // as the robot's SAVE <label>
    record,  // save each of the next `count` scans, labelled
    io,      // label "pulse": pulse the trigger line; "ready": read the ready line
    replay,  // label: a capture or folder of captures the next scans play
};

// The daemon's side, called on the server's (the I/O) thread only.
class DiagnosticSource {
public:
    virtual ~DiagnosticSource() = default;
    // Fills `out`, whose storage (links) is reused from call to call.
    virtual void status(DiagnosticStatus& out) const = 0;
    // As if a robot had sent SCAN, NEXT (without waiting) or SAVE: the
    // robot protocol's answer line without its line end, e.g. "OK SCAN 3".
    // record: "OK RECORD <count>"; io: "OK IO <request>", replay: "OK
    // REPLAY <request>" (served later, see DiagnosticStatus::lines and
    // ::replay); or an ERR line.
    virtual std::string act(DiagnosticAction action, std::string_view label, int count) = 0;
};

class DiagnosticServer {
public:
    static constexpr int kMaxClients = 16;
    static constexpr int kMaxWatchers = 8;
    static constexpr std::size_t kOutputBytes = 32 * 1024;

    explicit DiagnosticServer(DiagnosticSource& source);
    ~DiagnosticServer();  // closes and removes its sockets
    DiagnosticServer(const DiagnosticServer&) = delete;
    DiagnosticServer& operator=(const DiagnosticServer&) = delete;

    // Creates `run_dir` (0755) if missing, replaces stale socket files and
    // listens on both sockets; false with the reason (another binlightd
    // on them, an unknown group, ...). `group` empty: the daemon's own.
    bool open(const std::filesystem::path& run_dir, const std::string& group, std::string& error);
    // Readable (EPOLLIN) when serve() has work; add it to the I/O loop.
    int poll_fd() const { return epoll_; }
    // Accepts, reads, answers, pushes to watchers; never blocks.
    void serve();

    const std::filesystem::path& look_path() const { return look_path_; }
    const std::filesystem::path& control_path() const { return control_path_; }
    // Status lines not pushed because a watcher was not reading.
    std::uint64_t watch_lines_dropped() const { return watch_lines_dropped_; }

private:
    struct Client {
        int fd = -1;
        bool control = false;
        bool watching = false;
        bool want_write = false;
        std::uint64_t watch_seq = 0;
        std::array<char, diagnostic::kMaxRequest> input{};
        std::size_t input_size = 0;
        std::array<char, kOutputBytes> output{};
        std::size_t output_size = 0;
    };

    bool listen_on(const std::filesystem::path& path, int mode, int gid, int& fd, std::string& error);
    void accept_on(int listener, bool control);
    void read_from(std::size_t index);
    void handle_line(Client& client, std::string_view line);
    void respond(Client& client, const std::string& line);
    // False when the line does not fit the client's output (it is not reading).
    bool queue(Client& client, const std::string& line);
    void flush(std::size_t index);
    void close_client(std::size_t index);
    void set_watching(Client& client, bool watching);
    void on_timer();
    std::string metrics_text();

    DiagnosticSource& source_;
    int epoll_ = -1;
    int timer_ = -1;
    int look_fd_ = -1;
    int control_fd_ = -1;
    drivers::SpareDescriptor spare_;
    std::filesystem::path look_path_;
    std::filesystem::path control_path_;
    std::string group_name_;  // for the permission message
    std::vector<Client> clients_;
    int watchers_ = 0;
    DiagnosticStatus status_;  // reused by every status and metrics answer
    // What the watchers last saw: a change in any of these pushes a line.
    cell::CellState pushed_state_ = cell::CellState::idle;
    std::uint16_t pushed_scan_ = 0;
    std::uint64_t pushed_scans_done_ = 0;
    std::uint64_t pushed_faults_ = 0;
    int ticks_since_push_ = 0;
    std::uint64_t watch_lines_dropped_ = 0;
};

}  // namespace binlight::daemon
