// Text requests: every command of ROBOT-PROTOCOL.md, its argument forms,
// and the malformed and hostile lines that must get 400, 404 or 413.

#include "protocol/text_parser.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "protocol/line_assembler.hpp"

namespace binlight::protocol {
namespace {

Request parsed(std::string_view line) {
    const auto result = parse_request(line);
    EXPECT_TRUE(result.has_value()) << "'" << line << "' -> " << (result ? 0 : static_cast<int>(result.error()));
    return result ? *result : Request{};
}

ErrorCode error_of(std::string_view line) {
    const auto result = parse_request(line);
    EXPECT_FALSE(result.has_value()) << "'" << line << "' parsed";
    return result ? ErrorCode::syntax : result.error();
}

TEST(TextParser, BareCommands) {
    EXPECT_EQ(parsed("PING").command, Command::ping);
    EXPECT_EQ(parsed("STATUS").command, Command::status);
    EXPECT_EQ(parsed("ABORT").command, Command::abort);
    EXPECT_EQ(parsed("CAL SOLVE").command, Command::cal_solve);
    EXPECT_EQ(parsed("CAL RESET").command, Command::cal_reset);
    for (const char* line : {"PING 1", "STATUS x", "ABORT now", "CAL SOLVE 3", "CAL RESET all"}) {
        EXPECT_EQ(error_of(line), ErrorCode::syntax) << line;
    }
}

TEST(TextParser, CaseInsensitiveCommandsAndKeywords) {
    EXPECT_EQ(parsed("ping").command, Command::ping);
    EXPECT_EQ(parsed("Status").command, Command::status);
    EXPECT_EQ(parsed("cal add 1 2 3 4 5 6").command, Command::cal_add);
    EXPECT_EQ(parsed("Cal Solve").command, Command::cal_solve);
    EXPECT_EQ(parsed("done 3 fail").result, PickResult::fail);
    EXPECT_EQ(parsed("DONE 3 Ok").result, PickResult::ok);
}

TEST(TextParser, ScanForms) {
    const Request plain = parsed("SCAN");
    EXPECT_EQ(plain.command, Command::scan);
    EXPECT_FALSE(plain.part.given());
    EXPECT_FALSE(plain.flange.has_value());

    const Request numbered = parsed("SCAN 7");
    EXPECT_EQ(numbered.part.number, 7);
    EXPECT_TRUE(numbered.part.name.empty());

    const Request named = parsed("SCAN bracket_A");
    EXPECT_EQ(named.part.number, 0);
    EXPECT_EQ(named.part.name.view(), "bracket_A");  // as sent; matching is the caller's

    const Request posed = parsed("SCAN 100.5 -200 300.25 -90 0.5 180");
    EXPECT_FALSE(posed.part.given());
    ASSERT_TRUE(posed.flange.has_value());
    EXPECT_EQ(*posed.flange, (FlangePose{100.5, -200.0, 300.25, -90.0, 0.5, 180.0}));

    const Request both = parsed("SCAN 12 1 2 3 4 5 6");
    EXPECT_EQ(both.part.number, 12);
    ASSERT_TRUE(both.flange.has_value());
    EXPECT_EQ((*both.flange)[5], 6.0);

    for (const char* line : {"SCAN 1 2", "SCAN 1 2 3", "SCAN 1 2 3 4 5", "SCAN a 1 2 3 4 5 6 7", "SCAN 0", "SCAN 100",
                             "SCAN _x", "SCAN a/b", "SCAN x 1 2 3 4 5 y"}) {
        EXPECT_EQ(error_of(line), ErrorCode::syntax) << line;
    }
}

TEST(TextParser, PartNamesUpToThirtyOneCharacters) {
    const std::string longest(31, 'p');
    EXPECT_EQ(parsed("PART " + longest).part.name.view(), longest);
    EXPECT_EQ(error_of("PART " + longest + "p"), ErrorCode::syntax);
    EXPECT_EQ(parsed("PART 99").part.number, 99);
    EXPECT_EQ(parsed("PART 01").part.number, 1);
    EXPECT_EQ(parsed("PART gear-2.b").part.name.view(), "gear-2.b");
    for (const char* line : {"PART", "PART 0", "PART 100", "PART -1", "PART 1.5", "PART 3x", "PART a b"}) {
        EXPECT_EQ(error_of(line), ErrorCode::syntax) << line;
    }
}

TEST(TextParser, WaitMilliseconds) {
    EXPECT_FALSE(parsed("NEXT").wait_ms.has_value());
    EXPECT_EQ(parsed("NEXT 2000").wait_ms, 2000u);
    EXPECT_EQ(parsed("NEXT 0").wait_ms, 0u);
    EXPECT_EQ(parsed("CAPTURED 500").command, Command::captured);
    EXPECT_EQ(parsed("CAPTURED 500").wait_ms, 500u);
    EXPECT_FALSE(parsed("CAPTURED").wait_ms.has_value());
    EXPECT_EQ(parsed("NEXT 4294967295").wait_ms, 4294967295u);
    for (const char* line :
         {"NEXT -1", "NEXT 1.5", "NEXT 1,5", "NEXT 4294967296", "NEXT 1 2", "NEXT +5", "NEXT 5ms", "CAPTURED x"}) {
        EXPECT_EQ(error_of(line), ErrorCode::syntax) << line;
    }
}

TEST(TextParser, Done) {
    const Request ok = parsed("DONE 17 OK");
    EXPECT_EQ(ok.command, Command::done);
    EXPECT_EQ(ok.pick, 17u);
    EXPECT_EQ(ok.result, PickResult::ok);
    EXPECT_EQ(parsed("DONE 1 FAIL").result, PickResult::fail);
    for (const char* line : {"DONE", "DONE 3", "DONE OK", "DONE 0 OK", "DONE -3 OK", "DONE 3.0 OK", "DONE 3 MAYBE",
                             "DONE 3 OK now", "DONE 99999999999999999999 OK"}) {
        EXPECT_EQ(error_of(line), ErrorCode::syntax) << line;
    }
}

TEST(TextParser, CalAdd) {
    const Request r = parsed("CAL ADD 1.25 -2.5 3 .5 -0.75 5.");
    EXPECT_EQ(r.command, Command::cal_add);
    ASSERT_TRUE(r.flange.has_value());
    EXPECT_EQ(*r.flange, (FlangePose{1.25, -2.5, 3.0, 0.5, -0.75, 5.0}));
    for (const char* line : {"CAL", "CAL ADD", "CAL ADD 1 2 3 4 5", "CAL ADD 1 2 3 4 5 6 7", "CAL FOO", "CAL SOLVEX"}) {
        EXPECT_EQ(error_of(line), ErrorCode::syntax) << line;
    }
}

TEST(TextParser, Save) {
    EXPECT_TRUE(parsed("SAVE").label.empty());
    EXPECT_EQ(parsed("SAVE failed_grip-3").label.view(), "failed_grip-3");
    EXPECT_EQ(parsed("save 2024-05-01.a").label.view(), "2024-05-01.a");
    const std::string longest(32, 'L');
    EXPECT_EQ(parsed("SAVE " + longest).label.view(), longest);
    for (std::string line : {"SAVE " + longest + "L", std::string("SAVE ../etc"), std::string("SAVE a/b"),
                             std::string("SAVE .hidden"), std::string("SAVE a b"), std::string("SAVE x*")}) {
        EXPECT_EQ(error_of(line), ErrorCode::syntax) << line;
    }
}

TEST(TextParser, UnknownCommandIs404) {
    EXPECT_EQ(error_of("HELLO"), ErrorCode::unknown);
    EXPECT_EQ(error_of("PINGX"), ErrorCode::unknown);
    EXPECT_EQ(error_of("SCAN2"), ErrorCode::unknown);
    EXPECT_EQ(error_of("FOO 1 2 3 4 5 6 7 8 9 10"), ErrorCode::unknown);
}

TEST(TextParser, SeparatorsAndCr) {
    const Request r = parsed(" \t SCAN\t\t3   1 2 3\t4 5 6 \t");
    EXPECT_EQ(r.part.number, 3);
    EXPECT_EQ((*r.flange)[3], 4.0);
    // The line end's CR is LineAssembler's: any CR that reaches the parser
    // is a second one (PING CR CR LF), a byte outside printable ASCII.
    EXPECT_EQ(error_of("PING\r"), ErrorCode::syntax);
    EXPECT_EQ(error_of("PI\rNG"), ErrorCode::syntax);
    LineAssembler lines;
    std::string_view input = "PING\r\r\nPING\r\n";
    std::optional<LineAssembler::Event> event = lines.next(input);
    ASSERT_TRUE(event && event->kind == LineAssembler::Event::Kind::line);
    EXPECT_EQ(error_of(event->line), ErrorCode::syntax);
    event = lines.next(input);
    ASSERT_TRUE(event && event->kind == LineAssembler::Event::Kind::line);
    EXPECT_EQ(parsed(event->line).command, Command::ping);
}

TEST(TextParser, NonAsciiBytesAre400) {
    for (std::string line :
         {std::string("PING\x80"), std::string("P\xC3\xA9NG"), std::string("PING\x7F"), std::string("PING\x01"),
          std::string("\xEF\xBB\xBFPING"), std::string("PING\v"), std::string("NEXT 1\n")}) {
        EXPECT_EQ(error_of(line), ErrorCode::syntax);
    }
    EXPECT_EQ(error_of(std::string("PING\0", 5)), ErrorCode::syntax);
    EXPECT_EQ(error_of(std::string("\0PING", 5)), ErrorCode::syntax);
    // A non-ASCII byte outranks an unknown command: the line is malformed.
    EXPECT_EQ(error_of("HELLO\xFF"), ErrorCode::syntax);
}

TEST(TextParser, Numbers) {
    auto first = [](std::string_view value) {
        const auto r = parse_request("CAL ADD " + std::string(value) + " 0 0 0 0 0");
        return r ? (*r->flange)[0] : -12345.0;
    };
    EXPECT_EQ(first("0"), 0.0);
    EXPECT_EQ(first("-0.125"), -0.125);
    EXPECT_EQ(first("1234.5678"), 1234.5678);
    EXPECT_EQ(first("007.50"), 7.5);
    // A number far beyond any pose still reads; the caller judges its range.
    EXPECT_EQ(first("123456789012345678901234567890"), 123456789012345678901234567890.0);
    for (const char* bad : {"1,5", "1.5.2", "1e3", "1E3", "inf", "-inf", "nan", "NaN", "0x10", "+1", "--1", "-", ".",
                            "1.5x", "12-3", "", "1 .5"}) {
        EXPECT_EQ(first(bad), -12345.0) << "'" << bad << "'";
    }
    // No double overflows in 128 bytes; the largest that fit still read.
    EXPECT_EQ(first("1" + std::string(100, '0')), 1e100);
}

TEST(TextParser, BlankAndOverlongLines) {
    EXPECT_EQ(error_of(""), ErrorCode::syntax);
    EXPECT_EQ(error_of(" \t "), ErrorCode::syntax);
    EXPECT_EQ(error_of("\r"), ErrorCode::syntax);

    std::string longest = "SAVE " + std::string(32, 'a');
    longest += std::string(128 - longest.size(), ' ');
    ASSERT_EQ(longest.size(), 128u);
    EXPECT_EQ(parsed(longest).label.size(), 32u);
    EXPECT_EQ(error_of(longest + "\r"), ErrorCode::line);  // LineAssembler takes the CR off first
    EXPECT_EQ(error_of(longest + " "), ErrorCode::line);
}

}  // namespace
}  // namespace binlight::protocol
