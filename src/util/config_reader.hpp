#pragma once
// Strict reading of TOML tables: every key has a type and an allowed range,
// unknown keys are errors, and every error names the file and the dotted key.
// A document is read either to its first error (scene and model files) or to
// the end, collecting every error (the cell configuration, so that a
// technician sees them all at once). Start-up code only (it throws
// ConfigError).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace binlight {

class ConfigError : public std::runtime_error {
public:
    // One error, "file: key: what was expected".
    explicit ConfigError(const std::string& message);
    // Several; what() has one per line.
    explicit ConfigError(std::vector<std::string> lines);

    // One "file: key: what was expected" each, as in what().
    const std::vector<std::string>& errors() const noexcept { return *errors_; }

private:
    // Shared, so that copying the exception cannot throw.
    std::shared_ptr<const std::vector<std::string>> errors_;
};

// The errors found in one document, shared by the tables read from it
// (ConfigTable::root with a ConfigErrors); it must outlive them.
class ConfigErrors {
public:
    // `at`: where in the file (line 0: nowhere, e.g. a --set value).
    void add(std::string dotted_key, std::string message, toml::source_position at);
    bool empty() const { return entries_.empty(); }
    std::size_t size() const { return entries_.size(); }
    // Whether an error was recorded on this key ("link[0].port").
    bool has(std::string_view dotted_key) const;
    // In file order; errors with no place in the file last, as found.
    std::vector<std::string> messages() const;
    // One ConfigError listing every error, unless there is none.
    void throw_if_any() const;

private:
    struct Entry {
        std::string dotted_key;
        std::string message;
        toml::source_position at;
    };
    std::vector<Entry> entries_;
};

// A view of one TOML table that records which keys were read, so that
// `finish()` can reject keys nobody asked for (usually typos).
//
// A bad value (wrong type, out of range, not an allowed string, wrong
// length) is `report`ed: read to the first error, that throws; collecting,
// the error is recorded and the reader returns the fallback (an empty list
// for the list readers, an empty table for `table`, no element for a bad
// `tables` element), so reading goes on with a valid value.
class ConfigTable {
public:
    // Read to the first error: every error throws ConfigError at once.
    // Empty tables are allowed: a missing section means "all defaults".
    static ConfigTable root(const toml::table& table, std::string file);
    // Read to the end: errors go to `errors`, and the caller throws them all
    // with `errors.throw_if_any()` when it has read everything.
    static ConfigTable root(const toml::table& table, std::string file, ConfigErrors& errors);

    double number(std::string_view key, double fallback, double min, double max);
    std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t min, std::int64_t max);
    bool boolean(std::string_view key, bool fallback);
    // One of `allowed` unless it is empty; a fallback outside `allowed`
    // makes the key required.
    std::string string(std::string_view key, std::string fallback, const std::vector<std::string>& allowed = {});
    // A fixed-length array of numbers, each within [min, max]; `fallback`
    // should have `count` of them too, since a bad value reads as it.
    std::vector<double> numbers(std::string_view key, std::vector<double> fallback, std::size_t count, double min,
                                double max);
    // An array of at most `max_count` strings, any text, possibly empty.
    std::vector<std::string> string_list(std::string_view key, std::size_t max_count);
    // An array of at most `max_count` integers, each within [min, max].
    std::vector<std::int64_t> integers(std::string_view key, std::size_t max_count, std::int64_t min, std::int64_t max);
    // An array of rows, each an array of `columns` numbers within [min, max].
    std::vector<std::vector<double>> number_rows(std::string_view key, std::size_t columns, double min, double max);
    // An array of 1 to `max_count` distinct strings, each one of `allowed`;
    // `fallback` when the key is absent.
    std::vector<std::string> strings(std::string_view key, std::vector<std::string> fallback,
                                     const std::vector<std::string>& allowed, std::size_t max_count);
    bool has(std::string_view key) const;

    ConfigTable table(std::string_view key);
    // An array of tables (`[[key]]`), possibly empty.
    std::vector<ConfigTable> tables(std::string_view key);

    // Reports every key that no reader asked for.
    void finish() const;

    // A bad key: throws when reading to the first error, else recorded.
    // Returns when collecting: the caller goes on with a valid value.
    void report(std::string_view key, const std::string& message) const;
    // An error after which reading on means nothing: throws, with every
    // error recorded so far when collecting.
    [[noreturn]] void fail(std::string_view key, const std::string& message) const;
    // Whether an error was recorded on `key` (only ever when collecting),
    // so that a check across keys can skip a value that is only a fallback.
    bool reported(std::string_view key) const;
    std::string where(std::string_view key) const;

private:
    ConfigTable(const toml::table* table, std::string file, std::string path, ConfigErrors* errors);
    const toml::node* lookup(std::string_view key);
    std::string dotted(std::string_view key) const;
    toml::source_position position(std::string_view key) const;

    const toml::table* table_;
    std::string file_;
    std::string path_;
    ConfigErrors* errors_;  // null: throw at the first error
    std::set<std::string, std::less<>> read_;
};

// Parses a TOML file or string; syntax errors become ConfigError with line
// and column.
toml::table parse_toml_file(const std::string& file);
toml::table parse_toml_string(std::string_view text, const std::string& name);

// Applies a command-line override "section.key=value" (value in TOML syntax;
// a bare word is taken as a string) to a parsed document.
void apply_override(toml::table& document, std::string_view assignment);

}  // namespace binlight
