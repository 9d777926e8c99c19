#pragma once
// The cell's one configuration file (firmware_config/sim-cell.toml is the
// default simulated cell, docs/configuration.md every key): the devices,
// the pattern set, the cycle budgets, the robot links, the diagnostic
// sockets, where the bin stands, the part and gripper models and how parts
// are looked for. Read strictly at start-up: every key has a default and a
// range, unknown keys are errors, and every error names the file and key.
// Reading goes on past a bad key, so that one ConfigError lists them all.
// Any key can be overridden on a command line as `section.key=value`.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cloud/bin_model.hpp"
#include "light/pattern.hpp"
#include "pick/part_finder.hpp"
#include "pick/pick_planner.hpp"
#include "pick/pose_format.hpp"

namespace binlight::cell {

struct CameraConfig {
    std::string driver = "sim";    // sim | replay | aravis
    std::filesystem::path replay;  // replay: the capture to play back
    double exposure_us = 8000.0;
    double gain_db = 0.0;
    double frame_timeout_ms = 1000.0;  // a frame later than this is a hardware fault
    // aravis: a GigE Vision / USB3 Vision camera
    std::filesystem::path calibration;   // the rig calibration (binlight TOML), absolute
    std::string device;                  // Aravis device id or address; empty: the first camera found
    std::string pixel_format = "mono8";  // mono8 | mono12 | mono16
    int width = 0;                       // region of interest; 0: the calibrated camera's size
    int height = 0;
    int offset_x = 0;
    int offset_y = 0;
    std::string trigger_source = "Line0";  // the camera's TriggerSource: "Software" or its input line
    int packet_size = 0;                   // GigE bytes per packet; 0: negotiated
    bool packet_resend = true;
    int stream_buffers = 8;
};

struct ProjectorConfig {
    std::string driver = "sim";  // sim | gpiod
    double ready_timeout_ms = 200.0;
    double trigger_pulse_us = 100.0;
    double frame_period_ms = 0.0;  // 0: as fast as the camera delivers
    // gpiod: lines on a GPIO chip, a DLP projector stepping its stored sequence
    std::string gpio_chip;  // gpiochip name, path, label or number
    int trigger_line = -1;  // to the camera's trigger input
    bool trigger_active_low = false;
    int advance_line = -1;  // to the projector's trigger input: next stored pattern
    bool advance_active_low = false;
    double advance_pulse_us = 20.0;
    std::string ready_signal = "line";  // line: wait for ready_line | none: settle_us only
    int ready_line = -1;
    bool ready_active_low = false;
    double settle_us = 0.0;   // after stepping, before the camera is triggered
    int stored_patterns = 0;  // patterns flashed into the projector
};

struct SimConfig {
    std::filesystem::path scene;               // the simulated scene, absolute
    std::vector<std::string> scene_overrides;  // "section.key=value" applied to the scene
    std::optional<std::uint64_t> seed;         // overrides the scene's
    // Fault tests: in these scans (counted from 1 at start-up) the camera
    // stops delivering after `stall_after_frames` frames.
    std::vector<std::uint32_t> stall_scans;
    std::uint32_t stall_after_frames = 5;
    // What the cell believes of the camera's pose is off from the truth by
    // this (x y z mm, then rotations about x y z in degrees, in the camera
    // frame): a camera knocked since its calibration, for CAL tests.
    std::array<double, 6> camera_pose_error{};
    // Where the calibration ball really sits on the simulated tool (flange
    // frame, mm): a little off the drawing's calibration.ball_offset.
    Eigen::Vector3d ball_offset{0.8, 78.9, 121.4};
    // How far the simulated robot stands its flange from the pose it
    // reports (standard deviation per axis, mm): a calibrated six-axis
    // robot's absolute accuracy is a few tenths of a millimetre.
    double robot_accuracy_mm = 0.2;
};

struct CycleConfig {
    double budget_ms = 10000.0;  // SCAN to published picks; over it: ERR 504
    int default_wait_ms = 0;     // NEXT without wait_ms
    int max_wait_ms = 30000;     // NEXT's wait_ms upper bound
};

struct RealtimeConfig {
    bool lock_memory = true;
    // 1..99: SCHED_FIFO, this priority for the I/O thread (robot requests)
    // and one less for acquisition; 0: normal scheduling.
    int fifo_priority = 0;
    int worker_nice = 10;   // niceness of processing (and acquisition without SCHED_FIFO)
    std::vector<int> cpus;  // pinning of the acquisition and processing threads; empty: any
};

enum class LinkType : std::uint8_t { tcp, serial, modbus_tcp, modbus_rtu, can };
enum class Dialect : std::uint8_t { text, ur };
enum class SerialParity : std::uint8_t { none, even, odd };

struct LinkConfig {
    std::string name;  // for logs and metrics
    LinkType type = LinkType::tcp;
    Dialect dialect = Dialect::text;  // tcp, serial
    pick::PoseFormat pose_format = pick::PoseFormat::zyx_deg;
    bool metres = false;  // units = "m"
    // tcp, modbus_tcp
    std::string bind = "127.0.0.1";
    int port = 50200;                // modbus_tcp: 502
    std::vector<std::string> allow;  // client addresses; empty: any
    int max_clients = 8;
    double idle_timeout_s = 600.0;  // tcp
    // serial, modbus_rtu
    std::string device;
    int baud = 9600;
    int data_bits = 8;
    SerialParity parity = SerialParity::none;
    int stop_bits = 1;
    bool rs485 = false;
    // modbus_tcp, modbus_rtu
    bool words_low_first = false;  // word_order = "low_first"
    int slave_id = 1;              // modbus_rtu
    // can
    std::string interface;
    std::uint32_t base_id = 0x120;
};
const char* link_type_name(LinkType type);

struct DiagnosticsConfig {
    // Empty: $RUNTIME_DIRECTORY (systemd), else $XDG_RUNTIME_DIR/binlight,
    // else /tmp/binlight-<uid>.
    std::filesystem::path run_dir;
    std::string group;  // may use the acting socket; empty: the daemon's own group
    // Where SAVE writes captures. Empty: $STATE_DIRECTORY/recordings
    // (systemd), else <run dir>/recordings.
    std::filesystem::path recordings;
    int kept_scans = 3;  // whole bursts kept in memory for SAVE; 0: SAVE is refused
};

// Hand-eye calibration with a ball on the robot's flange (CAL ADD, SOLVE).
struct CalibrationConfig {
    double ball_radius_mm = 25.0;                   // as made
    Eigen::Vector3d ball_offset{0.0, 80.0, 120.0};  // its centre on the flange, from the tool drawing: where to look
    double search_radius_mm = 100.0;                // how far from there the ball may be found
    // Where CAL SOLVE stores the camera's pose and start-up reads it back.
    // Empty: $STATE_DIRECTORY/hand-eye.toml (systemd), else
    // <run dir>/hand-eye.toml.
    std::filesystem::path hand_eye;
};

struct CellConfig {
    std::string file;  // where it was read from, for messages
    CameraConfig camera;
    ProjectorConfig projector;
    SimConfig sim;
    light::PatternSetSpec patterns;
    CycleConfig cycle;
    RealtimeConfig realtime;
    std::vector<LinkConfig> links;
    DiagnosticsConfig diagnostics;
    CalibrationConfig calibration;
    cloud::BinGeometry bin;
    std::filesystem::path parts_dir;     // absolute, resolved against the file's folder
    std::filesystem::path grippers_dir;  // absolute
    pick::PartFinderParams finder;
    pick::PickParams picks;
};

// `overrides`: "section.key=value" assignments applied before reading.
// Throws one ConfigError with every error in the file, one per line in file
// order (errors in --set values last); a TOML syntax error is the only one.
CellConfig parse_cell_config(std::string_view text, const std::string& file, const std::filesystem::path& base_dir,
                             const std::vector<std::string>& overrides = {});
CellConfig load_cell_config(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

}  // namespace binlight::cell
