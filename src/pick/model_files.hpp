#pragma once
// What reading part and gripper files have in common: names, required keys,
// the files of a folder. Start-up code only (throws ConfigError).

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "util/config_reader.hpp"

namespace binlight::pick::detail {

inline constexpr std::size_t kMaxNameLength = 24;

// A model's `name`: 1..24 characters of a-z, 0-9 and _, a letter first (so a
// name never reads as a part number and fits the robot protocol's short
// lines), equal to the file's stem.
std::string read_model_name(ConfigTable& table, const std::string& file);

// A number that has no default: missing is an error naming the key.
double required_number(ConfigTable& table, std::string_view key, double min, double max);

// The *.toml files directly in `dir`, sorted; ConfigError when the folder is
// missing or holds none. `what` names them in the message ("part", "gripper").
std::vector<std::filesystem::path> model_files(const std::filesystem::path& dir, std::string_view what);

}  // namespace binlight::pick::detail
