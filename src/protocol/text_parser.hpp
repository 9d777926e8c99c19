#pragma once
// The text dialect's requests (ROBOT-PROTOCOL.md, section 1): one complete
// line in, one Request or the error code to answer with out. No allocation,
// no locale: numbers are read with std::from_chars.

#include <string_view>

#include "protocol/error_code.hpp"
#include "protocol/request.hpp"
#include "util/expected.hpp"

namespace binlight::protocol {

inline constexpr std::size_t max_request_line = 128;

// `line` is one line as LineAssembler gives it: without its LF and the CR
// before it. Any other CR is a byte outside printable ASCII. Errors:
//   413 LINE     more than 128 bytes (LineAssembler reports these first)
//   404 UNKNOWN  the first token is no command
//   400 SYNTAX   everything else that is malformed: a byte outside printable
//                ASCII (TAB separates), a wrong argument count, a bad number
//                or keyword, a number out of range, a blank line
// Blank lines never reach here from a LineAssembler: they get no answer.
Expected<Request, ErrorCode> parse_request(std::string_view line);

}  // namespace binlight::protocol
