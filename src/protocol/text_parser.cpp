#include "protocol/text_parser.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>

namespace binlight::protocol {

namespace {

// CAL ADD and SCAN <part> <pose> have the most tokens; one more tells
// "too many" apart.
constexpr std::size_t max_tokens = 8;

struct Tokens {
    std::array<std::string_view, max_tokens + 1> items;
    std::size_t count = 0;

    std::size_t arguments() const { return count - 1; }
    std::string_view operator[](std::size_t i) const { return items[i]; }
};

bool is_separator(char c) {
    return c == ' ' || c == '\t';
}
bool is_printable(char c) {
    const auto u = static_cast<unsigned char>(c);
    return u >= 0x20 && u <= 0x7E;
}
bool is_digit(char c) {
    return c >= '0' && c <= '9';
}
bool is_letter(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
}
bool is_word_char(char c) {
    return is_letter(c) || is_digit(c) || c == '_' || c == '-' || c == '.';
}
char to_upper(char c) {
    return c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c;
}

bool is_keyword(std::string_view token, std::string_view upper) {
    if (token.size() != upper.size()) {
        return false;
    }
    for (std::size_t i = 0; i < token.size(); ++i) {
        if (to_upper(token[i]) != upper[i]) {
            return false;
        }
    }
    return true;
}

Tokens split(std::string_view line) {
    Tokens tokens;
    std::size_t i = 0;
    while (tokens.count < tokens.items.size()) {
        while (i < line.size() && is_separator(line[i])) {
            ++i;
        }
        if (i == line.size()) {
            break;
        }
        const std::size_t start = i;
        while (i < line.size() && !is_separator(line[i])) {
            ++i;
        }
        tokens.items[tokens.count++] = line.substr(start, i - start);
    }
    return tokens;
}

// Digits only: from_chars alone would stop at the first non-digit.
bool parse_integer(std::string_view token, std::uint32_t& value) {
    if (token.empty()) {
        return false;
    }
    for (char c : token) {
        if (!is_digit(c)) {
            return false;
        }
    }
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    return ec == std::errc{} && end == token.data() + token.size();
}

// [-]digits[.digits] or [-].digits. Checked by hand because from_chars also
// takes inf, nan and hexadecimal-looking forms that no robot means.
bool parse_decimal(std::string_view token, double& value) {
    std::size_t i = token.empty() || token[0] != '-' ? 0 : 1;
    std::size_t digits = 0;
    bool point = false;
    for (; i < token.size(); ++i) {
        if (is_digit(token[i])) {
            ++digits;
        } else if (token[i] == '.' && !point) {
            point = true;
        } else {
            return false;
        }
    }
    if (digits == 0) {
        return false;
    }
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value, std::chars_format::fixed);
    return ec == std::errc{} && end == token.data() + token.size() && std::isfinite(value);
}

// A token that starts with a digit is a part number, anything else a name:
// a letter, then letters, digits, '_', '-' or '.'.
bool parse_part(std::string_view token, PartRef& part) {
    if (is_digit(token[0])) {
        std::uint32_t number = 0;
        if (!parse_integer(token, number) || number < 1 || number > max_part_number) {
            return false;
        }
        part.number = static_cast<std::uint8_t>(number);
        return true;
    }
    if (!is_letter(token[0])) {
        return false;
    }
    for (char c : token) {
        if (!is_word_char(c)) {
            return false;
        }
    }
    return part.name.assign(token);
}

bool parse_label(std::string_view token, SaveLabel& label) {
    return valid_save_label(token) && label.assign(token);
}

bool parse_pose(const Tokens& tokens, std::size_t first, FlangePose& pose) {
    for (std::size_t i = 0; i < pose.size(); ++i) {
        if (!parse_decimal(tokens[first + i], pose[i])) {
            return false;
        }
    }
    return true;
}

Expected<Request, ErrorCode> syntax_error() {
    return unexpected(ErrorCode::syntax);
}

Expected<Request, ErrorCode> parse_scan(const Tokens& tokens, Request& request) {
    const std::size_t n = tokens.arguments();
    if (n != 0 && n != 1 && n != 6 && n != 7) {
        return syntax_error();
    }
    if (n == 1 || n == 7) {
        if (!parse_part(tokens[1], request.part)) {
            return syntax_error();
        }
    }
    if (n >= 6) {
        FlangePose pose{};
        if (!parse_pose(tokens, n == 7 ? 2 : 1, pose)) {
            return syntax_error();
        }
        request.flange = pose;
    }
    return request;
}

Expected<Request, ErrorCode> parse_wait(const Tokens& tokens, Request& request) {
    if (tokens.arguments() > 1) {
        return syntax_error();
    }
    if (tokens.arguments() == 1) {
        std::uint32_t wait = 0;
        if (!parse_integer(tokens[1], wait)) {
            return syntax_error();
        }
        request.wait_ms = wait;
    }
    return request;
}

Expected<Request, ErrorCode> parse_done(const Tokens& tokens, Request& request) {
    if (tokens.arguments() != 2 || !parse_integer(tokens[1], request.pick) || request.pick < 1) {
        return syntax_error();
    }
    if (is_keyword(tokens[2], "OK")) {
        request.result = PickResult::ok;
    } else if (is_keyword(tokens[2], "FAIL")) {
        request.result = PickResult::fail;
    } else {
        return syntax_error();
    }
    return request;
}

Expected<Request, ErrorCode> parse_cal(const Tokens& tokens, Request& request) {
    if (tokens.arguments() == 0) {
        return syntax_error();
    }
    const std::string_view keyword = tokens[1];
    if (is_keyword(keyword, "ADD")) {
        FlangePose pose{};
        if (tokens.arguments() != 7 || !parse_pose(tokens, 2, pose)) {
            return syntax_error();
        }
        request.command = Command::cal_add;
        request.flange = pose;
        return request;
    }
    if (tokens.arguments() != 1) {
        return syntax_error();
    }
    if (is_keyword(keyword, "SOLVE")) {
        request.command = Command::cal_solve;
    } else if (is_keyword(keyword, "RESET")) {
        request.command = Command::cal_reset;
    } else {
        return syntax_error();
    }
    return request;
}

// Commands without arguments.
Expected<Request, ErrorCode> bare(const Tokens& tokens, Request& request) {
    if (tokens.arguments() != 0) {
        return syntax_error();
    }
    return request;
}

}  // namespace

bool valid_save_label(std::string_view label) {
    if (label.size() > max_save_label || (!label.empty() && label.front() == '.')) {
        return false;
    }
    for (const char c : label) {
        if (!is_word_char(c)) {
            return false;
        }
    }
    return true;
}

Expected<Request, ErrorCode> parse_request(std::string_view line) {
    if (line.size() > max_request_line) {
        return unexpected(ErrorCode::line);
    }
    for (char c : line) {
        if (!is_printable(c) && c != '\t') {
            return syntax_error();
        }
    }
    const Tokens tokens = split(line);
    if (tokens.count == 0) {
        return syntax_error();
    }

    Request request;
    const std::string_view command = tokens[0];
    if (is_keyword(command, "PING")) {
        request.command = Command::ping;
        return bare(tokens, request);
    }
    if (is_keyword(command, "STATUS")) {
        request.command = Command::status;
        return bare(tokens, request);
    }
    if (is_keyword(command, "SCAN")) {
        request.command = Command::scan;
        return parse_scan(tokens, request);
    }
    if (is_keyword(command, "CAPTURED")) {
        request.command = Command::captured;
        return parse_wait(tokens, request);
    }
    if (is_keyword(command, "NEXT")) {
        request.command = Command::next;
        return parse_wait(tokens, request);
    }
    if (is_keyword(command, "DONE")) {
        request.command = Command::done;
        return parse_done(tokens, request);
    }
    if (is_keyword(command, "PART")) {
        request.command = Command::part;
        if (tokens.arguments() != 1 || !parse_part(tokens[1], request.part)) {
            return syntax_error();
        }
        return request;
    }
    if (is_keyword(command, "CAL")) {
        return parse_cal(tokens, request);
    }
    if (is_keyword(command, "SAVE")) {
        request.command = Command::save;
        if (tokens.arguments() > 1 || (tokens.arguments() == 1 && !parse_label(tokens[1], request.label))) {
            return syntax_error();
        }
        return request;
    }
    if (is_keyword(command, "ABORT")) {
        request.command = Command::abort;
        return bare(tokens, request);
    }
    return unexpected(ErrorCode::unknown);
}

}  // namespace binlight::protocol
