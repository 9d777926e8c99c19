#include "cli/daemon_client.hpp"

#include <grp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <nlohmann/json.hpp>

#include "daemon/diagnostic_protocol.hpp"

namespace binlight::cli {

namespace {

// The group that owns the socket (or, unreadable, its directory): the one
// a technician must join.
std::string group_of(const std::filesystem::path& socket) {
    struct stat st {};
    if (::stat(socket.c_str(), &st) != 0 && ::stat(socket.parent_path().c_str(), &st) != 0) {
        return "binlight";
    }
    const group* g = ::getgrgid(st.st_gid);
    return g != nullptr ? g->gr_name : std::to_string(st.st_gid);
}

}  // namespace

int exit_code(ClientResult result) {
    switch (result) {
    case ClientResult::ok:
    case ClientResult::interrupted:
        return kExitOk;
    case ClientResult::not_running:
        return kExitNotRunning;
    case ClientResult::permission:
        return kExitPermission;
    case ClientResult::failed:
    case ClientResult::timeout:
        return kExitError;
    }
    return kExitError;
}

std::filesystem::path find_socket(const std::filesystem::path& explicit_path, const char* name) {
    if (!explicit_path.empty()) {
        return explicit_path;
    }
    const auto dirs = daemon::diagnostic::client_run_directories();
    for (const std::filesystem::path& dir : dirs) {
        std::error_code ec;
        if (std::filesystem::exists(dir / name, ec)) {
            return dir / name;
        }
    }
    return dirs.front() / name;
}

DaemonClient::~DaemonClient() {
    if (fd_ >= 0) {
        ::close(fd_);
    }
}

ClientResult DaemonClient::connect(const std::filesystem::path& socket, std::string& error) {
    path_ = socket;
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    if (socket.native().size() >= sizeof address.sun_path) {
        error = "socket path " + socket.native() + " is too long";
        return ClientResult::failed;
    }
    std::memcpy(address.sun_path, socket.c_str(), socket.native().size() + 1);
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) {
        error = std::string("socket: ") + std::strerror(errno);
        return ClientResult::failed;
    }
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0) {
        return ClientResult::ok;
    }
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    if (e == ENOENT || e == ECONNREFUSED || e == ENOTDIR) {
        error = "binlightd is not running (no socket at " + socket.native() + ")";
        return ClientResult::not_running;
    }
    if (e == EACCES || e == EPERM) {
        const bool acting = socket.filename() == daemon::diagnostic::kControlSocket;
        error = "permission denied on " + socket.native() + ": " + (acting ? "acting commands" : "looking") + " need" +
                (acting ? "" : "s") + " membership of group " + group_of(socket) + " (or sudo)";
        return ClientResult::permission;
    }
    error = socket.native() + ": " + std::strerror(e);
    return ClientResult::failed;
}

ClientResult DaemonClient::request(const std::string& cmd, std::string& response, std::string& error,
                                   std::chrono::milliseconds timeout, const nlohmann::json& fields) {
    const std::uint64_t seq = next_seq_++;
    nlohmann::json request = fields;
    request["v"] = daemon::diagnostic::kVersion;
    request["seq"] = seq;
    request["cmd"] = cmd;
    const std::string line = request.dump() + '\n';
    if (::send(fd_, line.data(), line.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(line.size())) {
        error = "binlightd closed " + path_.native() + ": " + std::strerror(errno);
        return ClientResult::failed;
    }
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        const ClientResult result = read_line(response, error, std::max(left, std::chrono::milliseconds(0)));
        if (result != ClientResult::ok) {
            return result;
        }
        const nlohmann::json reply = nlohmann::json::parse(response, nullptr, false);
        if (reply.is_discarded() || !reply.is_object()) {
            error = "binlightd sent something that is not JSON: " + response;
            return ClientResult::failed;
        }
        // seq 0: the daemon could not read our request (or refused us
        // before reading it), so that answer is ours too.
        const std::uint64_t got = reply.value("seq", std::uint64_t{0});
        if (got == seq || got == 0) {
            return ClientResult::ok;
        }
    }
}

ClientResult DaemonClient::read_line(std::string& line, std::string& error, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
        if (const auto end = pending_.find('\n'); end != std::string::npos) {
            line = pending_.substr(0, end);
            pending_.erase(0, end + 1);
            return ClientResult::ok;
        }
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) {
            error =
                "no answer from binlightd on " + path_.native() + " within " + std::to_string(timeout.count()) + " ms";
            return ClientResult::timeout;
        }
        pollfd p{fd_, POLLIN, 0};
        const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
        if (ready < 0) {
            if (errno == EINTR) {
                return ClientResult::interrupted;
            }
            error = std::string("poll: ") + std::strerror(errno);
            return ClientResult::failed;
        }
        if (ready == 0) {
            continue;
        }
        char buffer[4096];
        const ssize_t n = ::read(fd_, buffer, sizeof buffer);
        if (n < 0 && errno == EINTR) {
            return ClientResult::interrupted;
        }
        if (n <= 0) {
            error = "binlightd closed the connection on " + path_.native();
            return ClientResult::failed;
        }
        pending_.append(buffer, static_cast<std::size_t>(n));
    }
}

}  // namespace binlight::cli
