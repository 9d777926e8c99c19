#include "support/daemon_process.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace binlight::testing {

namespace {

using Clock = std::chrono::steady_clock;

int remaining_ms(Clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    return left > 0 ? static_cast<int>(left) : 0;
}

}  // namespace

int free_tcp_port() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
    socklen_t length = sizeof address;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
    ::close(fd);
    return ntohs(address.sin_port);
}

std::string make_run_directory() {
    char pattern[] = "/tmp/binlightd-run-XXXXXX";
    return ::mkdtemp(pattern) != nullptr ? pattern : "/tmp";
}

std::vector<std::string> sim_cell_arguments(const std::string& config, int port, const std::string& run_dir, int pile,
                                            const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"--config", config,
                                     "--set",    "link.0.port=" + std::to_string(port),
                                     "--set",    "sim.set=[\"pile.count=" + std::to_string(pile) + "\"]",
                                     "--set",    "realtime.lock_memory=false",
                                     "--set",    "diagnostics.run_dir=\"" + run_dir + "\""};
#if defined(BINLIGHT_SANITIZED)
    args.push_back("--set");
    args.push_back("cycle.budget_ms=300000");
#endif
    for (const std::string& e : extra) {
        args.push_back("--set");
        args.push_back(e);
    }
    return args;
}

DaemonProcess::DaemonProcess(const std::string& program, const std::vector<std::string>& arguments,
                             std::chrono::microseconds watchdog) {
    char pattern[] = "/tmp/binlightd-test-XXXXXX";
    if (::mkdtemp(pattern) == nullptr) {
        throw std::runtime_error("mkdtemp failed");
    }
    directory_ = pattern;
    const std::string socket_path = directory_ + "/notify";
    notify_fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, socket_path.c_str(), sizeof address.sun_path - 1);
    if (::bind(notify_fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
        throw std::runtime_error("cannot bind the notify socket");
    }
    const std::string log_path = directory_ + "/log";
    pid_ = ::fork();
    if (pid_ == 0) {
        // A test killed mid-run takes its daemon with it.
        ::prctl(PR_SET_PDEATHSIG, SIGTERM);
        const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(log, STDERR_FILENO);
        ::dup2(log, STDOUT_FILENO);
        ::setenv("NOTIFY_SOCKET", socket_path.c_str(), 1);
        if (watchdog.count() > 0) {
            ::setenv("WATCHDOG_USEC", std::to_string(watchdog.count()).c_str(), 1);
            ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
        }
        std::vector<char*> argv;
        argv.push_back(const_cast<char*>(program.c_str()));
        for (const std::string& a : arguments) {
            argv.push_back(const_cast<char*>(a.c_str()));
        }
        argv.push_back(nullptr);
        ::execv(program.c_str(), argv.data());
        std::_Exit(127);
    }
    listener_ = std::thread([this] { receive_notifications(); });
}

DaemonProcess::~DaemonProcess() {
    if (pid_ > 0) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
    }
    listening_ = false;
    listener_.join();
    ::close(notify_fd_);
    std::remove((directory_ + "/notify").c_str());
    std::remove((directory_ + "/log").c_str());
    ::rmdir(directory_.c_str());
}

void DaemonProcess::receive_notifications() {
    while (listening_) {
        pollfd p{notify_fd_, POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0) {
            continue;
        }
        char buffer[4096];
        const ssize_t n = ::recv(notify_fd_, buffer, sizeof buffer, MSG_DONTWAIT);
        if (n > 0) {
            const std::lock_guard<std::mutex> lock(mutex_);
            notifications_.emplace_back(buffer, static_cast<std::size_t>(n));
        }
    }
}

std::vector<std::string> DaemonProcess::notifications() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return notifications_;
}

bool DaemonProcess::wait_for_notification(const std::string& text, std::chrono::milliseconds timeout) {
    const Clock::time_point deadline = Clock::now() + timeout;
    std::size_t checked = 0;
    bool exited = false;
    while (true) {
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            for (; checked < notifications_.size(); ++checked) {
                if (notifications_[checked].find(text) != std::string::npos) {
                    return true;
                }
            }
        }
        if (exited || Clock::now() >= deadline) {
            return false;
        }
        int status = 0;
        if (pid_ <= 0) {
            exited = true;
            continue;
        }
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {
            pid_ = -1;
            // What it sent before it exited is read once more.
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
            exited = true;
            continue;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(std::min(remaining_ms(deadline), 10)));
    }
}

int DaemonProcess::wait_exit(std::chrono::milliseconds timeout) {
    const Clock::time_point deadline = Clock::now() + timeout;
    while (pid_ > 0) {
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {
            pid_ = -1;
            std::this_thread::sleep_for(std::chrono::milliseconds(100));  // its last notifications
            return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        }
        if (Clock::now() >= deadline) {
            return -1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
}

int DaemonProcess::stop(std::chrono::milliseconds timeout) {
    if (pid_ <= 0) {
        return -1;
    }
    ::kill(pid_, SIGTERM);
    return wait_exit(timeout);
}

std::string DaemonProcess::log() const {
    std::ifstream in(directory_ + "/log");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

RobotClient::RobotClient(int port, std::chrono::milliseconds patience) {
    const Clock::time_point deadline = Clock::now() + patience;
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    while (true) {
        fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
        if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0) {
            const int one = 1;
            ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            return;
        }
        ::close(fd_);
        fd_ = -1;
        if (Clock::now() >= deadline) {
            return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
}

RobotClient::~RobotClient() {
    if (fd_ >= 0) {
        ::close(fd_);
    }
}

void RobotClient::send(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
        const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) {
            return;
        }
        sent += static_cast<std::size_t>(n);
    }
}

std::string RobotClient::read_line(std::chrono::milliseconds timeout) {
    const Clock::time_point deadline = Clock::now() + timeout;
    while (true) {
        const std::size_t end = pending_.find('\n');
        if (end != std::string::npos) {
            std::string line = pending_.substr(0, end);
            pending_.erase(0, end + 1);
            return line;
        }
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, remaining_ms(deadline)) <= 0) {
            return "";
        }
        char buffer[1024];
        const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
        if (n <= 0) {
            return "";
        }
        pending_.append(buffer, static_cast<std::size_t>(n));
    }
}

std::string RobotClient::ask(const std::string& request, std::chrono::milliseconds timeout) {
    send(request + "\n");
    return read_line(timeout);
}

bool RobotClient::closed_by_peer(std::chrono::milliseconds timeout) {
    const Clock::time_point deadline = Clock::now() + timeout;
    while (true) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, remaining_ms(deadline)) <= 0) {
            return false;
        }
        char buffer[1024];
        const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
        if (n <= 0) {
            return true;
        }
    }
}

std::string command_output(const std::string& command_line) {
    const std::string command = command_line + " 2>&1";
    std::string out;
    FILE* pipe = ::popen(command.c_str(), "r");
    char buffer[4096];
    while (pipe != nullptr && std::fgets(buffer, sizeof buffer, pipe) != nullptr) {
        out += buffer;
    }
    if (pipe != nullptr) {
        ::pclose(pipe);
    }
    return out;
}

}  // namespace binlight::testing
