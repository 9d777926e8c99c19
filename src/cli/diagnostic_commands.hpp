#pragma once
// The technician's commands on a running binlightd (docs/diagnostics.md):
//
//   binlight status [--json] [--socket PATH]   the cell at a glance
//   binlight watch [--socket PATH]             the same, refreshed live until Ctrl-C
//   binlight scan | next [--socket PATH]       as a robot would ask (control socket)
//   binlight save [LABEL] [--wait]             keep the latest scan as a recording
//   binlight dump [--out DIR]                  save the latest scan, wait, copy it to DIR
//   binlight record N [--label L]              save each of the next N scans
//   binlight io pulse | ready                  pulse the trigger line, read the ready line
//   binlight replay CAPTURE                    the next scans see this recording, not the camera
//   binlight metrics [--socket PATH]           Prometheus text format
//   binlight config check FILE [--set k=v ...] offline: is this configuration valid?
//
// Each returns the exit code: 0 ok, 1 error or the daemon said no, 2 usage,
// 3 daemon not running, 4 permission denied.

#include <chrono>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace binlight::cli {

struct DiagnosticOptions {
    std::filesystem::path socket;  // empty: found by the run-directory rule
    bool json = false;             // status: the daemon's JSON as it came
};

int run_status(const DiagnosticOptions& options, std::ostream& out, std::ostream& err);
// Refreshes in place (ANSI clear and home) when `terminal`; one plain line
// per update otherwise. Ends on SIGINT or SIGTERM.
int run_watch(const DiagnosticOptions& options, bool terminal, std::ostream& out, std::ostream& err);
// `action`: "scan" or "next"; prints the robot protocol's answer line.
int run_act(const DiagnosticOptions& options, const std::string& action, std::ostream& out, std::ostream& err);
struct SaveOptions {
    std::string label;
    bool wait = false;          // until the folder is written
    std::filesystem::path out;  // dump: copy the folder here (implies wait)
    std::chrono::milliseconds timeout = std::chrono::seconds(60);
};
// Saves the latest finished scan (the robot's SAVE); prints the folder.
int run_save(const DiagnosticOptions& options, const SaveOptions& save, std::ostream& out, std::ostream& err);
// Saves each of the next `scans` finished scans; 0 stops recording.
int run_record(const DiagnosticOptions& options, int scans, const std::string& label, std::ostream& out,
               std::ostream& err);
// `action`: "pulse" (the trigger line) or "ready" (read the ready line).
int run_io(const DiagnosticOptions& options, const std::string& action, std::ostream& out, std::ostream& err);
// Plays a capture (or a folder of them) through the running cell: the next
// scans, one per capture, see it in place of the camera.
int run_replay(const DiagnosticOptions& options, const std::filesystem::path& capture, std::ostream& out,
               std::ostream& err);
int run_metrics(const DiagnosticOptions& options, std::ostream& out, std::ostream& err);
int run_config_check(const std::filesystem::path& file, const std::vector<std::string>& overrides, std::ostream& out,
                     std::ostream& err);

}  // namespace binlight::cli
