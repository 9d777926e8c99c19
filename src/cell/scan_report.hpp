#pragma once
// What one scan produced, as the processing worker publishes it and the
// robot links read it: fixed size, copied whole through a triple buffer,
// so a link never sees half of a scan.

#include <array>
#include <cstdint>

#include "geom/pose.hpp"

namespace binlight::cell {

// The numbers are the protocol's (protocol::CellState, Modbus register 12).
enum class CellState : std::uint8_t { idle, acquiring, processing, ready, fault };
const char* cell_state_name(CellState state);  // as STATUS spells it: IDLE, ...

enum class ScanOutcome : std::uint8_t {
    none_yet,  // no scan has finished since start-up
    picks,     // at least one pick
    empty,     // the bin holds no part
    no_pick,   // parts seen, none pickable: see NoPickReason
    fault,     // abandoned: see fault_code
    aborted,
    ball,  // a calibration capture (CAL ADD): see ScanReport::ball
};

// Why parts were seen but nothing is pickable (NONE <scan> <reason>).
enum class NoPickReason : std::uint8_t { collision, reach, unsure };

inline constexpr std::size_t kMaxPublishedPicks = 64;

struct PublishedPick {
    std::uint16_t part_number = 0;        // the part model's number, 1..99
    std::int16_t part_index = -1;         // into the part library
    std::uint8_t grasp = 0;               // into that part model's grasps
    std::array<double, 3> position{};     // tool centre point, base frame, mm
    std::array<double, 9> rotation{};     // tool frame in the base frame, row-major; z along the approach
    std::array<double, 3> part_centre{};  // the detected part's origin, base frame, mm
    float score = 0.0f;                   // 0..1
};

struct ScanTimings {
    float capture_ms = 0.0f;  // first trigger to last frame
    float finish_ms = 0.0f;   // last frame to the published pick list
    float decode_ms = 0.0f;   // folds (CPU, summed) + finish
    float triangulate_ms = 0.0f;
    float find_ms = 0.0f;
    float plan_ms = 0.0f;
    float cycle_ms = 0.0f;  // SCAN to picks published
};

// The calibration ball as a calibration capture measured it.
struct BallReport {
    bool found = false;
    std::array<double, 3> centre_camera{};  // mm
    float fitted_radius_mm = 0.0f;          // the free fit, a check
    float rms_mm = 0.0f;
    float coverage = 0.0f;  // of the ball's image
    std::uint32_t points = 0;
};

struct ScanReport {
    std::uint32_t ticket = 0;  // the cell's own count of scans, never wraps
    std::uint32_t scan = 0;    // 1..9999, 0 before the first
    ScanOutcome outcome = ScanOutcome::none_yet;
    NoPickReason no_pick_reason = NoPickReason::unsure;
    std::uint16_t fault_code = 0;   // 503 or 504 with outcome fault
    std::uint8_t fault_detail = 0;  // the acquisition's cell::BurstResult, for the log
    std::int16_t part_filter = -1;  // the library index the scan looked for, -1: all
    bool replayed = false;          // frames from a recording (binlight replay), not the camera
    std::uint16_t detections = 0;
    // Refused grasp candidates by pick::RejectReason (index 0 unused).
    std::array<std::uint16_t, 6> rejected{};
    std::uint16_t unknown_objects = 0;
    std::uint32_t valid_points = 0;
    ScanTimings timings;
    std::uint16_t pick_count = 0;
    std::array<PublishedPick, kMaxPublishedPicks> picks{};
    BallReport ball;  // outcome ball
    // The camera's pose in the robot base frame the scan was measured with
    // (it changes with CAL SOLVE).
    geom::Matrix4Rows T_base_camera{};
};

}  // namespace binlight::cell
