#pragma once
// The CLI's end of binlightd's diagnostic sockets (docs/diagnostics.md):
// connect, send one versioned request with a sequence number, read the
// response carrying that number; for `watch`, keep reading what the
// daemon pushes. Failures to reach the daemon come back as a kind the
// command turns into its exit code, with a message a technician can act on.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace binlight::cli {

// binlight's exit codes (docs/diagnostics.md).
enum ExitCode : int { kExitOk = 0, kExitError = 1, kExitUsage = 2, kExitNotRunning = 3, kExitPermission = 4 };

enum class ClientResult : std::uint8_t { ok, not_running, permission, failed, timeout, interrupted };
int exit_code(ClientResult result);

// The socket to use: `explicit_path` if given, else `name` in the first of
// diagnostic::client_run_directories() that holds it (or in the first of
// them, for the message, when none does).
std::filesystem::path find_socket(const std::filesystem::path& explicit_path, const char* name);

class DaemonClient {
public:
    DaemonClient() = default;
    ~DaemonClient();
    DaemonClient(const DaemonClient&) = delete;
    DaemonClient& operator=(const DaemonClient&) = delete;

    ClientResult connect(const std::filesystem::path& socket, std::string& error);
    // Sends {"v":1,"seq":N,"cmd":cmd} plus `fields` (a JSON object, e.g.
    // {"label":"x"}) and reads lines until the one with seq N: `response`
    // is that raw JSON line.
    ClientResult request(const std::string& cmd, std::string& response, std::string& error,
                         std::chrono::milliseconds timeout = std::chrono::seconds(10),
                         const nlohmann::json& fields = nlohmann::json::object());
    // The next line the daemon sends (watch), waiting up to `timeout`;
    // `interrupted` when a signal arrived meanwhile.
    ClientResult read_line(std::string& line, std::string& error, std::chrono::milliseconds timeout);

private:
    int fd_ = -1;
    std::filesystem::path path_;
    std::uint64_t next_seq_ = 1;
    std::string pending_;  // read, not yet a whole line
};

}  // namespace binlight::cli
