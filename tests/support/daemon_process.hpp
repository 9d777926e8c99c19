#pragma once
// binlightd as a child process for the hardware-in-the-loop tests: started
// with a config and overrides, its systemd notifications received on a
// test socket (NOTIFY_SOCKET) by a thread of their own, as systemd would
// (a notify socket nobody reads blocks the daemon's main thread in
// sd_notify once ten are queued), its log kept in a file, stopped by
// SIGTERM.
// And a robot client speaking the text dialect over a real TCP socket.

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace binlight::testing {

// How long a robot waits for a scan of the simulated cell: sanitized
// builds scan several times slower.
#if defined(BINLIGHT_SANITIZED)
inline constexpr std::chrono::seconds kScanWait{240};
#else
inline constexpr std::chrono::seconds kScanWait{30};
#endif
// The same as NEXT's wait_ms argument.
inline const std::string kWaitMs = std::to_string(std::chrono::milliseconds(kScanWait).count());

// A free TCP port on 127.0.0.1 (bound and released: good enough for tests
// that run in one process each).
int free_tcp_port();

// A run directory of its own under /tmp (the diagnostic sockets,
// recordings, hand-eye.toml), so the daemons of tests running in parallel
// do not meet.
std::string make_run_directory();

// binlightd's arguments for the simulated cell `config` with a pile of
// `pile` parts: the robot link on `port`, `run_dir`, memory unlocked, and in
// sanitized builds a cycle budget their slower scans fit in; then
// "--set e" for each of `extra`.
std::vector<std::string> sim_cell_arguments(const std::string& config, int port, const std::string& run_dir, int pile,
                                            const std::vector<std::string>& extra = {});

// Runs a shell command line; what it printed on stdout and stderr.
std::string command_output(const std::string& command_line);

class DaemonProcess {
public:
    // `arguments` after the program name. Starts at once.
    DaemonProcess(const std::string& program, const std::vector<std::string>& arguments,
                  std::chrono::microseconds watchdog = std::chrono::microseconds(0));
    ~DaemonProcess();

    // Waits for a notification containing `text` (e.g. "READY=1"); false at
    // the timeout or when the daemon exited.
    bool wait_for_notification(const std::string& text, std::chrono::milliseconds timeout);
    // Every notification so far, in order.
    std::vector<std::string> notifications() const;
    // SIGTERM, then the exit status (-1 if it did not exit within the timeout).
    int stop(std::chrono::milliseconds timeout = std::chrono::seconds(20));
    // Waits for it to exit by itself; its exit status or -1.
    int wait_exit(std::chrono::milliseconds timeout);
    std::string log() const;
    pid_t pid() const { return pid_; }

private:
    void receive_notifications();

    pid_t pid_ = -1;
    int notify_fd_ = -1;
    std::string directory_;
    mutable std::mutex mutex_;
    std::vector<std::string> notifications_;
    std::atomic<bool> listening_{true};
    std::thread listener_;
};

class RobotClient {
public:
    // Connects to 127.0.0.1:port, retrying for `patience`.
    RobotClient(int port, std::chrono::milliseconds patience = std::chrono::seconds(5));
    ~RobotClient();
    bool connected() const { return fd_ >= 0; }

    // Sends raw bytes.
    void send(const std::string& bytes);
    // One response line without its LF; "" at the timeout or when closed.
    std::string read_line(std::chrono::milliseconds timeout = std::chrono::seconds(30));
    // send(request + "\n"), then read_line().
    std::string ask(const std::string& request, std::chrono::milliseconds timeout = std::chrono::seconds(30));
    // True when the daemon closed the connection within the timeout.
    bool closed_by_peer(std::chrono::milliseconds timeout);
    int fd() const { return fd_; }

private:
    int fd_ = -1;
    std::string pending_;
};

}  // namespace binlight::testing
