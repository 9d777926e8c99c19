#include "daemon/diagnostic_server.hpp"

#include <grp.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/timerfd.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <nlohmann/json.hpp>

namespace binlight::daemon {

namespace {

using nlohmann::json;

// Watchers are checked for news this often; a line goes out on a change,
// and after kTicksPerPush ticks without one.
constexpr long kTickNs = 100'000'000;
constexpr int kTicksPerPush = 10;

// epoll tags of the server's own set.
constexpr std::uint64_t kLookTag = 1ull << 32;
constexpr std::uint64_t kControlTag = 2ull << 32;
constexpr std::uint64_t kTimerTag = 3ull << 32;
constexpr std::uint64_t kClientTag = 4ull << 32;

std::string errno_text(const char* what) {
    return std::string(what) + ": " + std::strerror(errno);
}

bool make_address(const std::filesystem::path& path, sockaddr_un& address, std::string& error) {
    address = {};
    address.sun_family = AF_UNIX;
    const std::string& text = path.native();
    if (text.size() >= sizeof address.sun_path) {
        error = "socket path " + text + " is longer than " + std::to_string(sizeof address.sun_path - 1) + " bytes";
        return false;
    }
    std::memcpy(address.sun_path, text.c_str(), text.size() + 1);
    return true;
}

// Whether a daemon answers on `path` (connect succeeds).
bool someone_listens(const sockaddr_un& address) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const bool answered = fd >= 0 && ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0;
    if (fd >= 0) {
        ::close(fd);
    }
    return answered;
}

bool prepare_run_dir(const std::filesystem::path& dir, std::string& error) {
    struct stat st {};
    if (::lstat(dir.c_str(), &st) != 0) {
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (ec) {
            error = "cannot create the run directory " + dir.native() + ": " + ec.message();
            return false;
        }
        // 0755 whatever the umask: the look socket is for everyone.
        ::chmod(dir.c_str(), 0755);
        if (::lstat(dir.c_str(), &st) != 0) {
            error = errno_text(("run directory " + dir.native()).c_str());
            return false;
        }
    }
    if (!S_ISDIR(st.st_mode)) {
        error = "run directory " + dir.native() + " is not a directory";
        return false;
    }
    // /tmp/binlight-<uid> could have been made by someone else to catch
    // our sockets; root's own directories cannot be planted.
    if (st.st_uid != ::geteuid() && st.st_uid != 0) {
        error = "run directory " + dir.native() + " belongs to uid " + std::to_string(st.st_uid) + ", not to us";
        return false;
    }
    return true;
}

std::string own_group_name() {
    const group* g = ::getgrgid(::getegid());
    return g != nullptr ? g->gr_name : std::to_string(::getegid());
}

void append(std::string& out, const char* format, auto... values) {
    char buffer[256];
    const int n = std::snprintf(buffer, sizeof buffer, format, values...);
    out.append(buffer, static_cast<std::size_t>(std::clamp(n, 0, static_cast<int>(sizeof buffer) - 1)));
}

void family(std::string& out, const char* name, const char* type, const char* help) {
    append(out, "# HELP %s %s\n# TYPE %s %s\n", name, help, name, type);
}

// Prometheus label values escape backslash, quote and newline.
std::string label_value(const std::string& text) {
    std::string out;
    for (const char c : text) {
        if (c == '\\' || c == '"') {
            out += '\\';
            out += c;
        } else if (c == '\n') {
            out += "\\n";
        } else {
            out += c;
        }
    }
    return out;
}

json status_json(const DiagnosticStatus& s) {
    const cell::ScanTimings& t = s.timings;
    json links = json::array();
    for (const LinkStatus& link : s.links) {
        links.push_back({{"name", link.name}, {"type", link.type}, {"clients", link.clients}});
    }
    std::size_t used = LatencySummary::kBuckets;
    while (used > 0 && s.latency.buckets[used - 1] == 0) {
        --used;
    }
    return {
        {"state", cell::cell_state_name(s.state)},
        {"scan", s.scan},
        {"picks_left", s.picks_left},
        {"cycle_ms", t.cycle_ms},
        {"fault", s.fault},
        {"scans_done", s.scans_done},
        {"faults", s.faults},
        {"uptime_s", s.uptime_s},
        {"latency_us",
         {{"count", s.latency.count},
          {"p50", s.latency.p50_us},
          {"p99", s.latency.p99_us},
          {"p999", s.latency.p999_us},
          {"max", s.latency.max_us},
          // Trailing empty buckets left off; bucket b ends at 10^((b+1)/10) us.
          {"buckets", std::vector<std::uint64_t>(s.latency.buckets.begin(),
                                                 s.latency.buckets.begin() + static_cast<std::ptrdiff_t>(used))}}},
        {"last_scan",
         {{"capture_ms", t.capture_ms},
          {"finish_ms", t.finish_ms},
          {"decode_ms", t.decode_ms},
          {"triangulate_ms", t.triangulate_ms},
          {"find_ms", t.find_ms},
          {"plan_ms", t.plan_ms},
          {"cycle_ms", t.cycle_ms},
          {"detections", s.detections},
          {"unknown_objects", s.unknown_objects},
          {"valid_points", s.valid_points}}},
        {"recording",
         {{"dir", s.recording.dir},
          {"kept_scans", s.recording.kept_scans},
          {"requested", s.recording.requested},
          {"written", s.recording.written},
          {"failed", s.recording.failed},
          {"record_left", s.recording.record_left},
          {"last_folder", s.recording.last_folder}}},
        {"io", {{"served", s.lines.served}, {"status", s.lines.status}, {"ready", s.lines.ready}}},
        {"replay",
         {{"served", s.replay.served},
          {"accepted", s.replay.accepted},
          {"captures", s.replay.captures},
          {"message", s.replay.message}}},
        {"links", std::move(links)},
    };
}

std::string reply(std::uint64_t seq, json body) {
    json out = {{"v", diagnostic::kVersion}, {"seq", seq}, {"ok", true}};
    out.update(body);
    return out.dump() + '\n';
}

std::string refusal(std::uint64_t seq, const std::string& error) {
    return json{{"v", diagnostic::kVersion}, {"seq", seq}, {"ok", false}, {"error", error}}.dump() + '\n';
}

}  // namespace

DiagnosticServer::DiagnosticServer(DiagnosticSource& source) : source_(source), clients_(kMaxClients) {}

DiagnosticServer::~DiagnosticServer() {
    for (std::size_t k = 0; k < clients_.size(); ++k) {
        if (clients_[k].fd >= 0) {
            close_client(k);
        }
    }
    for (int fd : {look_fd_, control_fd_, timer_, epoll_}) {
        if (fd >= 0) {
            ::close(fd);
        }
    }
    // Only the files this server made: a refused open() leaves another
    // daemon's sockets alone.
    if (look_fd_ >= 0) {
        ::unlink(look_path_.c_str());
    }
    if (control_fd_ >= 0) {
        ::unlink(control_path_.c_str());
    }
}

bool DiagnosticServer::listen_on(const std::filesystem::path& path, int mode, int gid, int& fd, std::string& error) {
    sockaddr_un address{};
    if (!make_address(path, address, error)) {
        return false;
    }
    struct stat st {};
    if (::lstat(path.c_str(), &st) == 0) {
        if (!S_ISSOCK(st.st_mode)) {
            error = path.native() + " exists and is not a socket";
            return false;
        }
        if (someone_listens(address)) {
            error = "another binlightd is running on " + path.native();
            return false;
        }
        ::unlink(path.c_str());  // left by a daemon that did not stop cleanly
    }
    const int s = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (s < 0) {
        error = errno_text("socket");
        return false;
    }
    if (::bind(s, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0 || ::listen(s, kMaxClients) != 0) {
        error = errno_text(path.c_str());
        ::close(s);
        return false;
    }
    fd = s;
    // Access to a Unix socket is write permission on its file.
    if (::chmod(path.c_str(), static_cast<mode_t>(mode)) != 0 ||
        (gid >= 0 && ::chown(path.c_str(), static_cast<uid_t>(-1), static_cast<gid_t>(gid)) != 0)) {
        error = errno_text(path.c_str());
        return false;
    }
    return true;
}

bool DiagnosticServer::open(const std::filesystem::path& run_dir, const std::string& group, std::string& error) {
    int gid = -1;
    group_name_ = group.empty() ? own_group_name() : group;
    if (!group.empty()) {
        const ::group* g = ::getgrnam(group.c_str());
        if (g == nullptr) {
            error = "[diagnostics] group: no group named " + group;
            return false;
        }
        gid = static_cast<int>(g->gr_gid);
    }
    if (!prepare_run_dir(run_dir, error)) {
        return false;
    }
    epoll_ = ::epoll_create1(EPOLL_CLOEXEC);
    timer_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
    if (epoll_ < 0 || timer_ < 0) {
        error = errno_text("diagnostic server");
        return false;
    }
    look_path_ = run_dir / diagnostic::kLookSocket;
    control_path_ = run_dir / diagnostic::kControlSocket;
    if (!listen_on(look_path_, 0666, -1, look_fd_, error) || !listen_on(control_path_, 0660, gid, control_fd_, error)) {
        return false;
    }
    epoll_event look{EPOLLIN, {.u64 = kLookTag}};
    epoll_event control{EPOLLIN, {.u64 = kControlTag}};
    epoll_event timer{EPOLLIN, {.u64 = kTimerTag}};
    ::epoll_ctl(epoll_, EPOLL_CTL_ADD, look_fd_, &look);
    ::epoll_ctl(epoll_, EPOLL_CTL_ADD, control_fd_, &control);
    ::epoll_ctl(epoll_, EPOLL_CTL_ADD, timer_, &timer);
    return true;
}

void DiagnosticServer::serve() {
    std::array<epoll_event, kMaxClients + 3> events{};
    const int n = ::epoll_wait(epoll_, events.data(), static_cast<int>(events.size()), 0);
    for (int k = 0; k < n; ++k) {
        const epoll_event& event = events[static_cast<std::size_t>(k)];
        const std::uint64_t tag = event.data.u64 & ~0xffffffffull;
        const auto index = static_cast<std::size_t>(event.data.u64 & 0xffffffffu);
        if (tag == kLookTag) {
            accept_on(look_fd_, false);
        } else if (tag == kControlTag) {
            accept_on(control_fd_, true);
        } else if (tag == kTimerTag) {
            on_timer();
        } else if (clients_[index].fd >= 0) {
            if ((event.events & EPOLLOUT) != 0) {
                flush(index);
            }
            if (clients_[index].fd >= 0 && (event.events & (EPOLLIN | EPOLLHUP | EPOLLERR)) != 0) {
                read_from(index);
            }
        }
    }
}

void DiagnosticServer::accept_on(int listener, bool control) {
    while (true) {
        bool refused = false;
        const int fd = spare_.accept(listener, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC, refused);
        if (refused) {
            std::fprintf(stderr,
                         "binlightd: diagnostics: refused a client (out of file descriptors: raise LimitNOFILE)\n");
            continue;
        }
        if (fd < 0) {
            return;
        }
        const auto slot = std::find_if(clients_.begin(), clients_.end(), [](const Client& c) { return c.fd < 0; });
        if (slot == clients_.end()) {
            // Told why, then closed: the line fits any socket buffer.
            const std::string line = refusal(0, "too many diagnostic clients (" + std::to_string(kMaxClients) + ")");
            [[maybe_unused]] const ssize_t w = ::send(fd, line.data(), line.size(), MSG_NOSIGNAL);
            ::close(fd);
            continue;
        }
        Client& client = *slot;
        client.fd = fd;
        client.control = control;
        client.watching = false;
        client.want_write = false;
        client.input_size = 0;
        client.output_size = 0;
        const auto index = static_cast<std::size_t>(slot - clients_.begin());
        epoll_event event{EPOLLIN, {.u64 = kClientTag | index}};
        ::epoll_ctl(epoll_, EPOLL_CTL_ADD, fd, &event);
    }
}

void DiagnosticServer::read_from(std::size_t index) {
    Client& client = clients_[index];
    const ssize_t n =
        ::read(client.fd, client.input.data() + client.input_size, client.input.size() - client.input_size);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
        close_client(index);
        return;
    }
    if (n < 0) {
        return;
    }
    client.input_size += static_cast<std::size_t>(n);
    std::size_t start = 0;
    for (std::size_t k = 0; k < client.input_size; ++k) {
        if (client.input[k] == '\n') {
            handle_line(client, std::string_view(client.input.data() + start, k - start));
            start = k + 1;
            if (client.fd < 0) {
                return;
            }
        }
    }
    std::memmove(client.input.data(), client.input.data() + start, client.input_size - start);
    client.input_size -= start;
    if (client.input_size == client.input.size()) {
        queue(client, refusal(0, "request longer than " + std::to_string(diagnostic::kMaxRequest) + " bytes"));
        flush(index);
        close_client(index);
        return;
    }
    flush(index);
}

void DiagnosticServer::respond(Client& client, const std::string& line) {
    // A client whose answers pile up unread is not a terminal any more.
    if (!queue(client, line)) {
        close_client(static_cast<std::size_t>(&client - clients_.data()));
    }
}

void DiagnosticServer::handle_line(Client& client, std::string_view line) {
    const json request = json::parse(line.begin(), line.end(), nullptr, false);
    if (request.is_discarded() || !request.is_object()) {
        respond(client, refusal(0, "a request is one JSON object per line"));
        return;
    }
    const auto seq_field = request.find("seq");
    const std::uint64_t seq =
        seq_field != request.end() && seq_field->is_number_unsigned() ? seq_field->get<std::uint64_t>() : 0;
    const auto version = request.find("v");
    if (version == request.end() || !version->is_number_integer() || version->get<int>() != diagnostic::kVersion) {
        respond(client,
                refusal(seq, "unsupported request version " + (version == request.end() ? "(none)" : version->dump()) +
                                 ": this binlightd speaks v " + std::to_string(diagnostic::kVersion)));
        return;
    }
    const auto cmd_field = request.find("cmd");
    const std::string cmd = cmd_field != request.end() && cmd_field->is_string() ? cmd_field->get<std::string>() : "";
    if (cmd == "status") {
        source_.status(status_);
        respond(client, reply(seq, {{"status", status_json(status_)}}));
    } else if (cmd == "metrics") {
        respond(client, reply(seq, {{"text", metrics_text()}}));
    } else if (cmd == "watch") {
        if (!client.watching && watchers_ >= kMaxWatchers) {
            respond(client, refusal(seq, "too many watchers (" + std::to_string(kMaxWatchers) + ")"));
            return;
        }
        source_.status(status_);  // before set_watching: the first watcher starts from it
        set_watching(client, true);
        client.watch_seq = seq;
        respond(client, reply(seq, {{"watching", true}, {"status", status_json(status_)}}));
    } else if (cmd == "scan" || cmd == "next" || cmd == "save" || cmd == "record" || cmd == "io" || cmd == "replay") {
        if (!client.control) {
            respond(client,
                    refusal(seq, "permission: " + cmd + " needs the control socket (group " + group_name_ + ")"));
            return;
        }
        const auto label = request.find(cmd == "replay" ? "path" : "label");
        const auto count = request.find("count");
        if ((label != request.end() && !label->is_string()) ||
            (cmd == "record" && (count == request.end() || !count->is_number_unsigned()))) {
            respond(client, refusal(seq, cmd == "record" ? "record needs \"count\": a whole number of scans"
                                                         : "\"label\" and \"path\" must be strings"));
            return;
        }
        const std::string text = label != request.end() ? label->get<std::string>() : "";
        const DiagnosticAction action = cmd == "scan"     ? DiagnosticAction::scan
                                        : cmd == "next"   ? DiagnosticAction::next
                                        : cmd == "save"   ? DiagnosticAction::save
                                        : cmd == "record" ? DiagnosticAction::record
                                        : cmd == "io"     ? DiagnosticAction::io
                                                          : DiagnosticAction::replay;
        const int scans =
            cmd == "record" ? static_cast<int>(std::min<std::uint64_t>(count->get<std::uint64_t>(), 9999)) : 0;
        const std::string answer = source_.act(action, text, scans);
        json fields = {{"answer", answer}};
        if (action == DiagnosticAction::save && answer.rfind("OK SAVE", 0) == 0) {
            source_.status(status_);
            fields["folder"] = status_.recording.last_folder;
            fields["sequence"] = status_.recording.requested;
        }
        respond(client, reply(seq, fields));
    } else {
        respond(client,
                refusal(seq, "unknown command '" + cmd + "' (status, watch, metrics, scan, next, save, record)"));
    }
}

bool DiagnosticServer::queue(Client& client, const std::string& line) {
    if (line.size() > client.output.size() - client.output_size) {
        return false;
    }
    std::memcpy(client.output.data() + client.output_size, line.data(), line.size());
    client.output_size += line.size();
    return true;
}

void DiagnosticServer::flush(std::size_t index) {
    Client& client = clients_[index];
    std::size_t sent = 0;
    while (sent < client.output_size) {
        const ssize_t n = ::send(client.fd, client.output.data() + sent, client.output_size - sent, MSG_NOSIGNAL);
        if (n < 0) {
            if (errno == EAGAIN || errno == EINTR) {
                break;
            }
            close_client(index);
            return;
        }
        sent += static_cast<std::size_t>(n);
    }
    std::memmove(client.output.data(), client.output.data() + sent, client.output_size - sent);
    client.output_size -= sent;
    const bool want_write = client.output_size > 0;
    if (want_write != client.want_write) {
        client.want_write = want_write;
        epoll_event event{EPOLLIN | (want_write ? EPOLLOUT : 0u), {.u64 = kClientTag | index}};
        ::epoll_ctl(epoll_, EPOLL_CTL_MOD, client.fd, &event);
    }
}

void DiagnosticServer::close_client(std::size_t index) {
    Client& client = clients_[index];
    set_watching(client, false);
    ::epoll_ctl(epoll_, EPOLL_CTL_DEL, client.fd, nullptr);
    ::close(client.fd);
    client.fd = -1;
}

void DiagnosticServer::set_watching(Client& client, bool watching) {
    if (client.watching == watching) {
        return;
    }
    client.watching = watching;
    watchers_ += watching ? 1 : -1;
    // The timer runs only while someone watches.
    if (watchers_ == (watching ? 1 : 0)) {
        itimerspec period{};
        if (watching) {
            period.it_interval.tv_nsec = kTickNs;
            period.it_value.tv_nsec = kTickNs;
            ticks_since_push_ = 0;
            pushed_state_ = status_.state;
            pushed_scan_ = status_.scan;
            pushed_scans_done_ = status_.scans_done;
            pushed_faults_ = status_.faults;
        }
        ::timerfd_settime(timer_, 0, &period, nullptr);
    }
}

void DiagnosticServer::on_timer() {
    std::uint64_t expirations = 0;
    [[maybe_unused]] const ssize_t r = ::read(timer_, &expirations, sizeof expirations);
    if (watchers_ == 0) {
        return;
    }
    source_.status(status_);
    const bool changed = status_.state != pushed_state_ || status_.scan != pushed_scan_ ||
                         status_.scans_done != pushed_scans_done_ || status_.faults != pushed_faults_;
    if (!changed && ++ticks_since_push_ < kTicksPerPush) {
        return;
    }
    ticks_since_push_ = 0;
    pushed_state_ = status_.state;
    pushed_scan_ = status_.scan;
    pushed_scans_done_ = status_.scans_done;
    pushed_faults_ = status_.faults;
    const json status = status_json(status_);
    for (std::size_t k = 0; k < clients_.size(); ++k) {
        Client& client = clients_[k];
        if (client.fd < 0 || !client.watching) {
            continue;
        }
        // A watcher that stops reading misses lines, never slows the loop.
        if (!queue(client, reply(client.watch_seq, {{"event", "status"}, {"status", status}}))) {
            ++watch_lines_dropped_;
            continue;
        }
        flush(k);
    }
}

std::string DiagnosticServer::metrics_text() {
    source_.status(status_);
    const DiagnosticStatus& s = status_;
    std::string out;
    out.reserve(4096);
    family(out, "binlight_up", "gauge", "1 while binlightd answers.");
    out += "binlight_up 1\n";
    family(out, "binlight_uptime_seconds", "gauge", "Seconds since binlightd started.");
    append(out, "binlight_uptime_seconds %.3f\n", s.uptime_s);
    family(out, "binlight_state", "gauge", "The cell's state: 1 for the current one, 0 for the others.");
    for (const cell::CellState state : {cell::CellState::idle, cell::CellState::acquiring, cell::CellState::processing,
                                        cell::CellState::ready, cell::CellState::fault}) {
        append(out, "binlight_state{state=\"%s\"} %d\n", cell::cell_state_name(state), state == s.state ? 1 : 0);
    }
    family(out, "binlight_scan", "gauge", "The latest scan's id, 0 before the first.");
    append(out, "binlight_scan %u\n", static_cast<unsigned>(s.scan));
    family(out, "binlight_scans_total", "counter", "Scans finished since start-up.");
    append(out, "binlight_scans_total %llu\n", static_cast<unsigned long long>(s.scans_done));
    family(out, "binlight_faults_total", "counter", "Scans abandoned with a fault since start-up.");
    append(out, "binlight_faults_total %llu\n", static_cast<unsigned long long>(s.faults));
    family(out, "binlight_fault_code", "gauge", "The latest scan's fault code (503, 504), 0 for none.");
    append(out, "binlight_fault_code %u\n", static_cast<unsigned>(s.fault));
    family(out, "binlight_picks_left", "gauge", "Picks of the latest scan not yet handed out.");
    append(out, "binlight_picks_left %d\n", s.picks_left);
    family(out, "binlight_cycle_ms", "gauge", "The latest scan's cycle, SCAN to picks published, milliseconds.");
    append(out, "binlight_cycle_ms %.3f\n", static_cast<double>(s.timings.cycle_ms));
    family(out, "binlight_stage_ms", "gauge", "The latest scan's stage times, milliseconds.");
    const std::pair<const char*, float> stages[] = {
        {"capture", s.timings.capture_ms},         {"finish", s.timings.finish_ms}, {"decode", s.timings.decode_ms},
        {"triangulate", s.timings.triangulate_ms}, {"find", s.timings.find_ms},     {"plan", s.timings.plan_ms},
    };
    for (const auto& [stage, ms] : stages) {
        append(out, "binlight_stage_ms{stage=\"%s\"} %.3f\n", stage, static_cast<double>(ms));
    }
    family(out, "binlight_detections", "gauge", "Parts found in the latest scan.");
    append(out, "binlight_detections %u\n", static_cast<unsigned>(s.detections));
    family(out, "binlight_unknown_objects", "gauge", "Objects in the latest scan that match no part model.");
    append(out, "binlight_unknown_objects %u\n", static_cast<unsigned>(s.unknown_objects));
    family(out, "binlight_valid_points", "gauge", "Points the latest scan triangulated.");
    append(out, "binlight_valid_points %u\n", static_cast<unsigned>(s.valid_points));
    // A summary without _sum: the daemon's histogram keeps counts per
    // bucket, not the total time.
    family(out, "binlight_request_latency_seconds", "summary",
           "Robot request latency, request read to answer written, seconds.");
    const std::pair<const char*, double> quantiles[] = {
        {"0.5", s.latency.p50_us}, {"0.99", s.latency.p99_us}, {"0.999", s.latency.p999_us}};
    for (const auto& [q, us] : quantiles) {
        append(out, "binlight_request_latency_seconds{quantile=\"%s\"} %.9g\n", q, us * 1e-6);
    }
    append(out, "binlight_request_latency_seconds_count %llu\n", static_cast<unsigned long long>(s.latency.count));
    family(out, "binlight_request_latency_max_seconds", "gauge", "The slowest robot request answer, seconds.");
    append(out, "binlight_request_latency_max_seconds %.9g\n", s.latency.max_us * 1e-6);
    family(out, "binlight_link_clients", "gauge", "Clients connected to each robot link.");
    for (const LinkStatus& link : s.links) {
        out += "binlight_link_clients{link=\"" + label_value(link.name) + "\",type=\"" + label_value(link.type) +
               "\"} " + std::to_string(link.clients) + '\n';
    }
    return out;
}

}  // namespace binlight::daemon
