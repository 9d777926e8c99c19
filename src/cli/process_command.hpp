#pragma once
// `binlight process CAPTURE [--config FILE] [--part NAME] [--json] [--png OUT.png] [--out DIR]`:
// the whole offline chain on one capture, decode -> cloud -> parts ->
// ordered picks, printed as one JSON document (docs/finding-parts.md gives
// its shape), and optionally a picture of what was found for a person.

#include <filesystem>
#include <iosfwd>
#include <string>

namespace binlight::cli {

struct ProcessCommandOptions {
    std::filesystem::path capture;  // a capture folder or its manifest file
    std::filesystem::path config;   // the cell configuration (firmware_config/sim-cell.toml)
    std::string part;               // a part name or number; empty: every part model
    bool json = false;
    std::filesystem::path png;  // empty: no picture
    std::filesystem::path out;  // not empty: also the decoded products `binlight decode` writes
};

// Returns the process exit status: 0 done, 2 bad input (the message says
// which file and why).
int run_process(const ProcessCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace binlight::cli
