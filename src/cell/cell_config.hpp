#pragma once
// The cell's configuration file (firmware_config/cell.toml): where the bin
// stands, where the part and gripper models are, and how the part finder
// samples and segments. Read strictly at start-up (ConfigError names the
// file and key); every key has a default, the default simulated cell's.

#include <filesystem>
#include <string>

#include "cloud/bin_model.hpp"
#include "pick/part_finder.hpp"

namespace binlight::cell {

struct CellConfig {
    std::string file;  // where it was read from, for messages
    cloud::BinGeometry bin;
    std::filesystem::path parts_dir;     // absolute, resolved against the file's folder
    std::filesystem::path grippers_dir;  // absolute
    pick::PartFinderParams finder;
};

CellConfig parse_cell_config(std::string_view text, const std::string& file, const std::filesystem::path& base_dir);
CellConfig load_cell_config(const std::filesystem::path& file);

}  // namespace binlight::cell
