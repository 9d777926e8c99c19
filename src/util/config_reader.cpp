#include "util/config_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace binlight {

namespace {

std::string format_number(double value) {
    std::ostringstream out;
    out << value;
    return out.str();
}

std::string join(const std::vector<std::string>& items) {
    std::string joined;
    for (const auto& item : items) {
        if (!joined.empty()) {
            joined += ", ";
        }
        joined += "\"" + item + "\"";
    }
    return joined;
}

std::string join_lines(const std::vector<std::string>& lines) {
    std::string joined;
    for (const auto& line : lines) {
        if (!joined.empty()) {
            joined += '\n';
        }
        joined += line;
    }
    return joined;
}

}  // namespace

ConfigError::ConfigError(const std::string& message)
    : std::runtime_error(message), errors_(std::make_shared<const std::vector<std::string>>(1, message)) {}

ConfigError::ConfigError(std::vector<std::string> lines)
    : std::runtime_error(join_lines(lines)),
      errors_(std::make_shared<const std::vector<std::string>>(std::move(lines))) {}

void ConfigErrors::add(std::string dotted_key, std::string message, toml::source_position at) {
    entries_.push_back({std::move(dotted_key), std::move(message), at});
}

bool ConfigErrors::has(std::string_view dotted_key) const {
    return std::any_of(entries_.begin(), entries_.end(),
                       [dotted_key](const Entry& entry) { return entry.dotted_key == dotted_key; });
}

std::vector<std::string> ConfigErrors::messages() const {
    std::vector<const Entry*> order;
    for (const Entry& entry : entries_) {
        order.push_back(&entry);
    }
    // Reading follows the code's order of sections and finish() takes a
    // table's keys alphabetically; a technician fixes the file top down.
    std::stable_sort(order.begin(), order.end(), [](const Entry* a, const Entry* b) {
        const bool a_placed = static_cast<bool>(a->at);
        const bool b_placed = static_cast<bool>(b->at);
        if (a_placed != b_placed) {
            return a_placed;
        }
        return a_placed && a->at < b->at;
    });
    std::vector<std::string> lines;
    for (const Entry* entry : order) {
        lines.push_back(entry->message);
    }
    return lines;
}

void ConfigErrors::throw_if_any() const {
    if (!entries_.empty()) {
        throw ConfigError(messages());
    }
}

ConfigTable::ConfigTable(const toml::table* table, std::string file, std::string path, ConfigErrors* errors)
    : table_(table), file_(std::move(file)), path_(std::move(path)), errors_(errors) {}

ConfigTable ConfigTable::root(const toml::table& table, std::string file) {
    return ConfigTable(&table, std::move(file), "", nullptr);
}

ConfigTable ConfigTable::root(const toml::table& table, std::string file, ConfigErrors& errors) {
    return ConfigTable(&table, std::move(file), "", &errors);
}

std::string ConfigTable::dotted(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string ConfigTable::where(std::string_view key) const {
    return file_ + ": " + dotted(key);
}

// The key's own place in the file, else its table's; none for what the
// file does not hold (a missing section, a --set value).
toml::source_position ConfigTable::position(std::string_view key) const {
    if (table_ == nullptr) {
        return toml::source_position{};
    }
    if (const toml::node* node = table_->get(key)) {
        return node->source().begin;
    }
    return table_->source().begin;
}

void ConfigTable::report(std::string_view key, const std::string& message) const {
    if (errors_ == nullptr) {
        throw ConfigError(where(key) + ": " + message);
    }
    errors_->add(dotted(key), where(key) + ": " + message, position(key));
}

void ConfigTable::fail(std::string_view key, const std::string& message) const {
    report(key, message);
    throw ConfigError(errors_->messages());
}

bool ConfigTable::reported(std::string_view key) const {
    return errors_ != nullptr && errors_->has(dotted(key));
}

bool ConfigTable::has(std::string_view key) const {
    return table_ != nullptr && table_->contains(key);
}

const toml::node* ConfigTable::lookup(std::string_view key) {
    read_.emplace(key);
    if (table_ == nullptr) {
        return nullptr;
    }
    return table_->get(key);
}

// Each reader reports a bad key once and then returns its fallback, so that
// what the caller goes on with is always valid.

double ConfigTable::number(std::string_view key, double fallback, double min, double max) {
    const toml::node* node = lookup(key);
    const std::string range = "[" + format_number(min) + ", " + format_number(max) + "]";
    double value = fallback;
    if (node != nullptr) {
        if (auto as_float = node->value_exact<double>()) {
            value = *as_float;
        } else if (auto as_int = node->value_exact<std::int64_t>()) {
            value = static_cast<double>(*as_int);
        } else {
            report(key, "expected a number in " + range);
            return fallback;
        }
    }
    if (!std::isfinite(value) || value < min || value > max) {
        report(key, "value " + format_number(value) + " is outside the allowed range " + range);
        return fallback;
    }
    return value;
}

std::int64_t ConfigTable::integer(std::string_view key, std::int64_t fallback, std::int64_t min, std::int64_t max) {
    const toml::node* node = lookup(key);
    const std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
    std::int64_t value = fallback;
    if (node != nullptr) {
        auto as_int = node->value_exact<std::int64_t>();
        if (!as_int) {
            report(key, "expected an integer in " + range);
            return fallback;
        }
        value = *as_int;
    }
    if (value < min || value > max) {
        report(key, "value " + std::to_string(value) + " is outside the allowed range " + range);
        return fallback;
    }
    return value;
}

bool ConfigTable::boolean(std::string_view key, bool fallback) {
    const toml::node* node = lookup(key);
    if (node == nullptr) {
        return fallback;
    }
    auto as_bool = node->value_exact<bool>();
    if (!as_bool) {
        report(key, "expected true or false");
        return fallback;
    }
    return *as_bool;
}

std::string ConfigTable::string(std::string_view key, std::string fallback, const std::vector<std::string>& allowed) {
    const toml::node* node = lookup(key);
    std::string value = fallback;
    if (node != nullptr) {
        auto as_string = node->value_exact<std::string>();
        if (!as_string) {
            report(key, allowed.empty() ? "expected a string" : "expected one of " + join(allowed));
            return fallback;
        }
        value = *as_string;
    }
    // An absent key is checked too: a fallback outside `allowed` makes the
    // key required.
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), value) == allowed.end()) {
        report(key, "\"" + value + "\" is not one of " + join(allowed));
        return fallback;
    }
    return value;
}

std::vector<double> ConfigTable::numbers(std::string_view key, std::vector<double> fallback, std::size_t count,
                                         double min, double max) {
    const toml::node* node = lookup(key);
    if (node == nullptr) {
        return fallback;
    }
    const toml::array* array = node->as_array();
    const std::string expected = "expected an array of " + std::to_string(count) + " numbers in [" +
                                 format_number(min) + ", " + format_number(max) + "]";
    if (array == nullptr || array->size() != count) {
        report(key, expected);
        return fallback;
    }
    std::vector<double> values;
    for (const toml::node& element : *array) {
        std::optional<double> value = element.value_exact<double>();
        if (!value) {
            if (auto as_int = element.value_exact<std::int64_t>()) {
                value = static_cast<double>(*as_int);
            }
        }
        if (!value || !std::isfinite(*value) || *value < min || *value > max) {
            report(key, expected);
            return fallback;
        }
        values.push_back(*value);
    }
    return values;
}

std::vector<std::string> ConfigTable::string_list(std::string_view key, std::size_t max_count) {
    const toml::node* node = lookup(key);
    if (node == nullptr) {
        return {};
    }
    const std::string expected = "expected an array of at most " + std::to_string(max_count) + " strings";
    const toml::array* array = node->as_array();
    if (array == nullptr || array->size() > max_count) {
        report(key, expected);
        return {};
    }
    std::vector<std::string> values;
    for (const toml::node& element : *array) {
        const std::optional<std::string> value = element.value_exact<std::string>();
        if (!value) {
            report(key, expected);
            return {};
        }
        values.push_back(*value);
    }
    return values;
}

std::vector<std::int64_t> ConfigTable::integers(std::string_view key, std::size_t max_count, std::int64_t min,
                                                std::int64_t max) {
    const toml::node* node = lookup(key);
    if (node == nullptr) {
        return {};
    }
    const toml::array* array = node->as_array();
    const std::string expected = "expected an array of at most " + std::to_string(max_count) + " integers in [" +
                                 std::to_string(min) + ", " + std::to_string(max) + "]";
    if (array == nullptr || array->size() > max_count) {
        report(key, expected);
        return {};
    }
    std::vector<std::int64_t> values;
    for (const toml::node& element : *array) {
        const std::optional<std::int64_t> value = element.value_exact<std::int64_t>();
        if (!value || *value < min || *value > max) {
            report(key, expected);
            return {};
        }
        values.push_back(*value);
    }
    return values;
}

std::vector<std::vector<double>> ConfigTable::number_rows(std::string_view key, std::size_t columns, double min,
                                                          double max) {
    const toml::node* node = lookup(key);
    if (node == nullptr) {
        return {};
    }
    const std::string expected = "expected an array of [" + std::to_string(columns) + " numbers] rows, each in [" +
                                 format_number(min) + ", " + format_number(max) + "]";
    const toml::array* array = node->as_array();
    if (array == nullptr || array->empty()) {
        report(key, expected);
        return {};
    }
    std::vector<std::vector<double>> rows;
    for (const toml::node& row_node : *array) {
        const toml::array* row = row_node.as_array();
        if (row == nullptr || row->size() != columns) {
            report(key, expected);
            return {};
        }
        std::vector<double> values;
        for (const toml::node& element : *row) {
            std::optional<double> value = element.value<double>();
            if (!value || !std::isfinite(*value) || *value < min || *value > max) {
                report(key, expected);
                return {};
            }
            values.push_back(*value);
        }
        rows.push_back(std::move(values));
    }
    return rows;
}

std::vector<std::string> ConfigTable::strings(std::string_view key, std::vector<std::string> fallback,
                                              const std::vector<std::string>& allowed, std::size_t max_count) {
    const toml::node* node = lookup(key);
    if (node == nullptr) {
        return fallback;
    }
    const std::string expected =
        "expected an array of 1 to " + std::to_string(max_count) + " distinct strings from " + join(allowed);
    const toml::array* array = node->as_array();
    if (array == nullptr || array->empty() || array->size() > max_count) {
        report(key, expected);
        return fallback;
    }
    std::vector<std::string> values;
    for (const toml::node& element : *array) {
        auto value = element.value_exact<std::string>();
        if (!value) {
            report(key, expected);
            return fallback;
        }
        if (std::find(allowed.begin(), allowed.end(), *value) == allowed.end()) {
            report(key, "\"" + *value + "\" is not one of " + join(allowed));
            return fallback;
        }
        if (std::find(values.begin(), values.end(), *value) != values.end()) {
            report(key, "\"" + *value + "\" is listed twice");
            return fallback;
        }
        values.push_back(*value);
    }
    return values;
}

ConfigTable ConfigTable::table(std::string_view key) {
    const toml::node* node = lookup(key);
    const toml::table* child = node == nullptr ? nullptr : node->as_table();
    if (node != nullptr && child == nullptr) {
        report(key, "expected a table");
    }
    // Absent or bad: a table of defaults.
    return ConfigTable(child, file_, dotted(key), errors_);
}

std::vector<ConfigTable> ConfigTable::tables(std::string_view key) {
    const toml::node* node = lookup(key);
    std::vector<ConfigTable> children;
    if (node == nullptr) {
        return children;
    }
    const toml::array* array = node->as_array();
    if (array == nullptr) {
        report(key, "expected an array of tables ([[" + std::string(key) + "]])");
        return children;
    }
    for (std::size_t i = 0; i < array->size(); ++i) {
        const toml::table* child = array->get(i)->as_table();
        if (child == nullptr) {
            report(key, "element " + std::to_string(i) + " is not a table");
            continue;
        }
        children.push_back(ConfigTable(child, file_, dotted(key) + "[" + std::to_string(i) + "]", errors_));
    }
    return children;
}

void ConfigTable::finish() const {
    if (table_ == nullptr) {
        return;
    }
    for (const auto& [key, node] : *table_) {
        if (read_.find(key.str()) == read_.end()) {
            report(key.str(), "unknown key");
        }
    }
}

toml::table parse_toml_string(std::string_view text, const std::string& name) {
    try {
        return toml::parse(text, name);
    } catch (const toml::parse_error& error) {
        std::ostringstream message;
        message << name << ":" << error.source().begin.line << ":" << error.source().begin.column << ": "
                << error.description();
        throw ConfigError(message.str());
    }
}

toml::table parse_toml_file(const std::string& file) {
    std::ifstream in(file);
    if (!in) {
        throw ConfigError(file + ": cannot open file");
    }
    std::stringstream buffer;
    buffer << in.rdbuf();
    return parse_toml_string(buffer.str(), file);
}

void apply_override(toml::table& document, std::string_view assignment) {
    const std::size_t equals = assignment.find('=');
    if (equals == std::string_view::npos || equals == 0) {
        throw ConfigError("--set " + std::string(assignment) + ": expected section.key=value");
    }
    const std::string path(assignment.substr(0, equals));
    const std::string text(assignment.substr(equals + 1));
    toml::table parsed;
    try {
        parsed = toml::parse("value = " + text);
    } catch (const toml::parse_error&) {
        // Not a TOML value: take it as a string.
        parsed = toml::table{{"value", text}};
    }
    toml::table* table = &document;
    std::size_t start = 0;
    while (true) {
        const std::size_t dot = path.find('.', start);
        const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (key.empty()) {
            throw ConfigError("--set " + std::string(assignment) + ": empty key in \"" + path + "\"");
        }
        if (dot == std::string::npos) {
            table->insert_or_assign(key, *parsed.get("value"));
            return;
        }
        toml::node* child = table->get(key);
        if (child == nullptr) {
            table->insert(key, toml::table{});
            child = table->get(key);
        }
        start = dot + 1;
        // An array of tables ([[link]]) takes its element's index next:
        // link.0.port.
        if (toml::array* array = child->as_array()) {
            const std::size_t next_dot = path.find('.', start);
            const std::string index_text =
                path.substr(start, next_dot == std::string::npos ? next_dot : next_dot - start);
            std::size_t index = 0;
            const auto [end, error] = std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
            if (error == std::errc() && end == index_text.data() + index_text.size() && index == array->size()) {
                array->push_back(toml::table{});  // one past the last: a new table (link.1.type=serial)
            }
            if (error != std::errc() || end != index_text.data() + index_text.size() || index >= array->size() ||
                next_dot == std::string::npos || !(*array)[index].is_table()) {
                throw ConfigError("--set " + std::string(assignment) + ": \"" + key + "\" is a list of " +
                                  std::to_string(array->size()) + " tables: expected " + key + ".<0.." +
                                  std::to_string(array->size()) + ">.<key> (" + std::to_string(array->size()) +
                                  " adds one)");
            }
            child = &(*array)[index];
            start = next_dot + 1;
        }
        if (!child->is_table()) {
            throw ConfigError("--set " + std::string(assignment) + ": \"" + key + "\" is not a table");
        }
        table = child->as_table();
    }
}

}  // namespace binlight
