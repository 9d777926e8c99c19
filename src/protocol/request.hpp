#pragma once
// One robot request, as every transport (text, Modbus, CAN) decodes it:
// fixed size, no heap, so the request path never allocates.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "protocol/fixed_string.hpp"

namespace binlight::protocol {

enum class Command : std::uint8_t {
    ping,
    status,
    scan,
    captured,
    next,
    done,
    part,
    cal_add,
    cal_solve,
    cal_reset,
    save,
    abort,
};

inline constexpr std::uint8_t max_part_number = 99;
inline constexpr std::size_t max_part_name = 31;
inline constexpr std::size_t max_save_label = 32;

using PartName = FixedString<max_part_name>;
using SaveLabel = FixedString<max_save_label>;

// A SAVE label names a folder in the recordings: at most 32 of
// [A-Za-z0-9_.-], not starting with '.'; empty is allowed (no label).
bool valid_save_label(std::string_view label);

// "Wherever a request takes a part, either [name or number] is accepted":
// at most one of the two is set; neither when the request named no part.
// Whether the part exists is the caller's question (ERR 404).
struct PartRef {
    std::uint8_t number = 0;  // 1..99, or 0
    PartName name;

    bool given() const { return number != 0 || !name.empty(); }
};

enum class PickResult : std::uint8_t { ok, fail };

// x y z a b c of the robot flange at capture time (SCAN, CAL ADD), in the
// link's units and pose_format, as the robot sent them.
using FlangePose = std::array<double, 6>;

struct Request {
    Command command = Command::ping;
    PartRef part;                          // SCAN, PART
    std::optional<FlangePose> flange;      // SCAN (optional), CAL ADD (always)
    std::optional<std::uint32_t> wait_ms;  // CAPTURED, NEXT; the caller bounds it by the config
    std::uint32_t pick = 0;                // DONE: >= 1
    PickResult result = PickResult::ok;    // DONE
    SaveLabel label;                       // SAVE; empty when none was given
};

}  // namespace binlight::protocol
