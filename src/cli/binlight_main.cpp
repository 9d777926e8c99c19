// binlight: the technician's command.
//
//   binlight decode CAPTURE --out DIR [--json] [--method auto|column|row|both|linear]
//                   [--shadow-threshold N] [--bit-threshold N] [--min-modulation N]
//                   [--line-threshold N] [--line-fraction F] [--line-max-run N]
//   binlight process CAPTURE [--config FILE] [--part NAME] [--json] [--png OUT.png]

#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/decode_command.hpp"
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

    CLI11_PARSE(app, argc, argv);
    if (decode_command->parsed()) {
        return binlight::cli::run_decode(decode, std::cout, std::cerr);
    }
    if (process_command->parsed()) {
        return binlight::cli::run_process(process, std::cout, std::cerr);
    }
    return 2;
}
