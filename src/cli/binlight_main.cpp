// binlight: the technician's command.
//
//   binlight decode CAPTURE --out DIR [--json] [--method auto|column|row|both|linear]
//                   [--shadow-threshold N] [--bit-threshold N] [--min-modulation N]
//                   [--line-threshold N] [--line-fraction F] [--line-max-run N]
//   binlight process CAPTURE [--config FILE] [--part NAME] [--json] [--png OUT.png] [--out DIR]
//   binlight status [--json] | watch | scan | next | save | dump | record | io | replay | metrics  [--socket PATH]
//   binlight config check FILE [--set section.key=value ...]
//   binlight patterns CONFIG --out DIR [--width W --height H] [--set section.key=value ...]
//
// Exit codes: 0 ok, 1 error or the daemon said no, 2 usage, 3 binlightd not
// running, 4 permission denied (docs/diagnostics.md).

#include <unistd.h>

#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/daemon_client.hpp"
#include "cli/decode_command.hpp"
#include "cli/diagnostic_commands.hpp"
#include "cli/patterns_command.hpp"
#include "cli/process_command.hpp"

int main(int argc, char** argv) {
    CLI::App app{"binlight: look at and test a structured-light bin-picking cell"};
    app.require_subcommand(1);

    binlight::cli::DecodeCommandOptions decode;
    CLI::App* decode_command =
        app.add_subcommand("decode", "decode a capture into projector coordinates, depth and a point cloud");
    decode_command->add_option("capture", decode.capture, "capture folder or manifest file")->required();
    decode_command->add_option("--out", decode.out, "folder for the results")->required();
    decode_command->add_flag("--json", decode.json, "print a JSON summary with stage timings");
    decode_command
        ->add_option("--method", decode.method,
                     "triangulation: auto, column, row, both (rays' midpoint) or linear (SVD)")
        ->check(CLI::IsMember({"auto", "column", "row", "both", "linear"}));
    decode_command
        ->add_option("--shadow-threshold", decode.thresholds.shadow, "least white - black (8-bit codes) of a lit pixel")
        ->check(CLI::Range(0.0, 255.0));
    decode_command
        ->add_option("--bit-threshold", decode.thresholds.bit_contrast,
                     "least normal - inverse difference (8-bit codes) of a readable bit")
        ->check(CLI::Range(0.0, 255.0));
    decode_command
        ->add_option("--min-modulation", decode.min_modulation, "least fringe amplitude (8-bit codes) of a phase pixel")
        ->check(CLI::Range(0.0, 255.0));
    decode_command
        ->add_option("--line-threshold", decode.line.peak,
                     "line scans: least peak (8-bit codes, black subtracted) of a row's line")
        ->check(CLI::Range(0.0, 255.0));
    decode_command
        ->add_option("--line-fraction", decode.line.run_fraction,
                     "line scans: the line's run is the pixels above this fraction of its peak")
        ->check(CLI::Range(0.0, 0.99));
    decode_command
        ->add_option("--line-max-run", decode.line.max_run_px, "line scans: widest run (camera pixels) taken as a line")
        ->check(CLI::Range(1, 4096));

    binlight::cli::ProcessCommandOptions process;
    process.config = BINLIGHT_DEFAULT_CELL_CONFIG;
    CLI::App* process_command =
        app.add_subcommand("process", "find the parts in a capture and list the picks, as the cell would");
    process_command->add_option("capture", process.capture, "capture folder or manifest file")->required();
    process_command->add_option("--config", process.config, "cell configuration (default: the simulated cell's)");
    process_command->add_option("--part", process.part, "look for this part model only (name or number)");
    process_command->add_flag("--json", process.json, "print the detections, picks and timings as JSON");
    process_command->add_option("--png", process.png, "also draw what was found onto the white frame");
    process_command->add_option("--out", process.out, "also write what binlight decode writes into this folder");

    binlight::cli::DiagnosticOptions diagnostic;
    const auto add_socket = [&diagnostic](CLI::App* command) {
        command->add_option("--socket", diagnostic.socket,
                            "binlightd's socket (default: found in the run directory, docs/diagnostics.md)");
    };
    CLI::App* status_command = app.add_subcommand("status", "the running cell at a glance");
    status_command->add_flag("--json", diagnostic.json, "print the daemon's status as JSON");
    add_socket(status_command);
    CLI::App* watch_command = app.add_subcommand("watch", "live state, cycle times and request latency until Ctrl-C");
    add_socket(watch_command);
    CLI::App* scan_command = app.add_subcommand("scan", "start a scan as a robot's SCAN would (control socket)");
    add_socket(scan_command);
    CLI::App* next_command = app.add_subcommand("next", "take the next pick as a robot's NEXT would (control socket)");
    add_socket(next_command);
    binlight::cli::SaveOptions save;
    CLI::App* save_command =
        app.add_subcommand("save", "keep the latest scan as a recording, as a robot's SAVE would (control socket)");
    save_command->add_option("label", save.label, "ends the recording's folder name ([A-Za-z0-9_.-])");
    save_command->add_flag("--wait", save.wait, "wait until the folder is written");
    add_socket(save_command);
    CLI::App* dump_command = app.add_subcommand(
        "dump", "save the latest scan and wait: frames, depth PNG, cloud PLY, detections JSON (control socket)");
    dump_command->add_option("--out", save.out, "copy the folder here");
    dump_command->add_option("--label", save.label, "ends the recording's folder name");
    int save_timeout_s = 60;
    for (CLI::App* command : {save_command, dump_command}) {
        command->add_option("--timeout", save_timeout_s, "seconds to wait for the folder (default 60)")
            ->check(CLI::Range(1, 3600));
    }
    add_socket(dump_command);
    int record_scans = 0;
    CLI::App* record_command = app.add_subcommand("record", "save each of the next N scans (control socket)");
    record_command->add_option("scans", record_scans, "how many scans; 0 stops recording")
        ->required()
        ->check(CLI::Range(0, 9999));
    record_command->add_option("--label", save.label, "ends each recording's folder name");
    add_socket(record_command);
    std::string line_action;
    CLI::App* io_command =
        app.add_subcommand("io", "pulse the projector trigger line, or read the ready line (control socket)");
    io_command->add_option("action", line_action, "pulse | ready")
        ->required()
        ->check(CLI::IsMember({"pulse", "ready"}));
    add_socket(io_command);
    std::filesystem::path replay_capture;
    CLI::App* replay_command = app.add_subcommand(
        "replay", "play a recording through the running cell: the next scans see it, not the camera (control socket)");
    replay_command->add_option("capture", replay_capture, "a capture folder, its manifest, or a folder of captures")
        ->required();
    add_socket(replay_command);
    CLI::App* metrics_command = app.add_subcommand("metrics", "the daemon's metrics in Prometheus text format");
    add_socket(metrics_command);

    std::string config_file;
    std::vector<std::string> overrides;
    CLI::App* config_command = app.add_subcommand("config", "cell configuration files");
    config_command->require_subcommand(1);
    CLI::App* check_command =
        config_command->add_subcommand("check", "check a cell configuration as binlightd would read it");
    check_command->add_option("file", config_file, "the cell configuration")->required();
    check_command->add_option("--set", overrides, "override a key: section.key=value (link.0.port=50300)");

    binlight::cli::PatternsCommandOptions patterns;
    CLI::App* patterns_command =
        app.add_subcommand("patterns", "write the cell's pattern sequence as the images to flash into a DLP projector");
    patterns_command->add_option("config", patterns.config, "the cell configuration")->required();
    patterns_command->add_option("--out", patterns.out, "folder for the images and patterns.toml")->required();
    patterns_command
        ->add_option("--width", patterns.width, "the projector's width (default: camera.calibration's projector)")
        ->check(CLI::Range(1, 16384));
    patterns_command->add_option("--height", patterns.height, "the projector's height")->check(CLI::Range(1, 16384));
    patterns_command->add_option("--set", patterns.overrides, "override a key: section.key=value");

    // Usage errors exit 2, whatever CLI11's own code for them.
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : binlight::cli::kExitUsage;
    }
    if (decode_command->parsed()) {
        return binlight::cli::run_decode(decode, std::cout, std::cerr);
    }
    if (process_command->parsed()) {
        return binlight::cli::run_process(process, std::cout, std::cerr);
    }
    if (status_command->parsed()) {
        return binlight::cli::run_status(diagnostic, std::cout, std::cerr);
    }
    if (watch_command->parsed()) {
        return binlight::cli::run_watch(diagnostic, ::isatty(STDOUT_FILENO) == 1, std::cout, std::cerr);
    }
    if (scan_command->parsed() || next_command->parsed()) {
        return binlight::cli::run_act(diagnostic, scan_command->parsed() ? "scan" : "next", std::cout, std::cerr);
    }
    if (save_command->parsed() || dump_command->parsed()) {
        save.wait = save.wait || dump_command->parsed();
        save.timeout = std::chrono::seconds(save_timeout_s);
        return binlight::cli::run_save(diagnostic, save, std::cout, std::cerr);
    }
    if (record_command->parsed()) {
        return binlight::cli::run_record(diagnostic, record_scans, save.label, std::cout, std::cerr);
    }
    if (io_command->parsed()) {
        return binlight::cli::run_io(diagnostic, line_action, std::cout, std::cerr);
    }
    if (replay_command->parsed()) {
        return binlight::cli::run_replay(diagnostic, replay_capture, std::cout, std::cerr);
    }
    if (metrics_command->parsed()) {
        return binlight::cli::run_metrics(diagnostic, std::cout, std::cerr);
    }
    if (patterns_command->parsed()) {
        if ((patterns.width > 0) != (patterns.height > 0)) {
            std::cerr << "binlight: patterns: give both --width and --height, or neither\n";
            return binlight::cli::kExitUsage;
        }
        return binlight::cli::run_patterns(patterns, std::cout, std::cerr);
    }
    if (check_command->parsed()) {
        return binlight::cli::run_config_check(config_file, overrides, std::cout, std::cerr);
    }
    return binlight::cli::kExitUsage;
}
