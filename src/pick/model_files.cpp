#include "pick/model_files.hpp"

#include <algorithm>
#include <sstream>
#include <system_error>

namespace binlight::pick::detail {

namespace {

bool valid_name(std::string_view name) {
    if (name.empty() || name.size() > kMaxNameLength || name[0] < 'a' || name[0] > 'z') {
        return false;
    }
    return std::all_of(name.begin(), name.end(),
                       [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

}  // namespace

std::string read_model_name(ConfigTable& table, const std::string& file) {
    if (!table.has("name")) {
        table.fail("name", "required: the model's name, equal to the file name without .toml");
    }
    const std::string name = table.string("name", "");
    if (!valid_name(name)) {
        table.fail("name", "\"" + name + "\" must be 1 to " + std::to_string(kMaxNameLength) +
                               " characters of a-z, 0-9 and _, starting with a letter");
    }
    const std::string stem = std::filesystem::path(file).stem().string();
    if (stem != name) {
        table.fail("name", "\"" + name + "\" differs from the file name \"" + stem + "\"");
    }
    return name;
}

double required_number(ConfigTable& table, std::string_view key, double min, double max) {
    if (!table.has(key)) {
        std::ostringstream range;
        range << "required: a number in [" << min << ", " << max << "]";
        table.fail(key, range.str());
    }
    return table.number(key, 0.0, min, max);
}

std::vector<std::filesystem::path> model_files(const std::filesystem::path& dir, std::string_view what) {
    std::error_code error;
    std::filesystem::directory_iterator entries(dir, error);
    if (error) {
        throw ConfigError(dir.string() + ": cannot read the " + std::string(what) + " folder: " + error.message());
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : entries) {
        if (entry.path().extension() == ".toml" && entry.is_regular_file()) {
            files.push_back(entry.path());
        }
    }
    if (files.empty()) {
        throw ConfigError(dir.string() + ": no " + std::string(what) + " files (*.toml)");
    }
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace binlight::pick::detail
