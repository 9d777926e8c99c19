#include "cell/cell_config.hpp"

#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <utility>

#include "light/code_table.hpp"
#include "util/config_reader.hpp"

namespace binlight::cell {

namespace fs = std::filesystem;

namespace {

void read_devices(ConfigTable& root, const fs::path& base_dir, CellConfig& config) {
    ConfigTable camera = root.table("camera");
    CameraConfig& c = config.camera;
    c.driver = camera.string("driver", c.driver, {"sim", "replay", "aravis"});
    const std::string replay = camera.string("replay", "");
    if (c.driver == "replay" && replay.empty()) {
        camera.report("replay", "the replay camera needs the capture to play back");
    }
    c.replay = replay.empty() ? fs::path() : base_dir / replay;
    c.exposure_us = camera.number("exposure_us", c.exposure_us, 1.0, 1e7);
    c.gain_db = camera.number("gain_db", c.gain_db, 0.0, 48.0);
    c.frame_timeout_ms = camera.number("frame_timeout_ms", c.frame_timeout_ms, 1.0, 60000.0);
    const std::string calibration = camera.string("calibration", "");
    if (c.driver == "aravis" && calibration.empty() && !camera.reported("calibration")) {
        camera.report("calibration", "the aravis camera needs the rig calibration to triangulate with");
    }
    c.calibration = calibration.empty() ? fs::path() : base_dir / calibration;
    c.device = camera.string("device", c.device);
    c.pixel_format = camera.string("pixel_format", c.pixel_format, {"mono8", "mono12", "mono16"});
    c.width = static_cast<int>(camera.integer("width", c.width, 0, 65535));
    c.height = static_cast<int>(camera.integer("height", c.height, 0, 65535));
    c.offset_x = static_cast<int>(camera.integer("offset_x", c.offset_x, 0, 65535));
    c.offset_y = static_cast<int>(camera.integer("offset_y", c.offset_y, 0, 65535));
    c.trigger_source = camera.string("trigger_source", c.trigger_source);
    if (c.trigger_source.empty() && !camera.reported("trigger_source")) {
        camera.report("trigger_source", "expected \"Software\" or the camera's trigger input, e.g. \"Line0\"");
    }
    c.packet_size = static_cast<int>(camera.integer("packet_size", c.packet_size, 0, 16384));
    // The smallest packet a GigE Vision camera must take (GigE Vision 2.0).
    if (c.packet_size > 0 && c.packet_size < 576) {
        camera.report("packet_size", "0 (negotiated) or 576 .. 16384 bytes");
    }
    c.packet_resend = camera.boolean("packet_resend", c.packet_resend);
    c.stream_buffers = static_cast<int>(camera.integer("stream_buffers", c.stream_buffers, 2, 64));
    camera.finish();

    ConfigTable projector = root.table("projector");
    ProjectorConfig& p = config.projector;
    p.driver = projector.string("driver", p.driver, {"sim", "gpiod"});
    p.ready_timeout_ms = projector.number("ready_timeout_ms", p.ready_timeout_ms, 0.1, 10000.0);
    p.trigger_pulse_us = projector.number("trigger_pulse_us", p.trigger_pulse_us, 1.0, 100000.0);
    p.frame_period_ms = projector.number("frame_period_ms", p.frame_period_ms, 0.0, 10000.0);
    p.gpio_chip = projector.string("gpio_chip", p.gpio_chip);
    p.trigger_line = static_cast<int>(projector.integer("trigger_line", p.trigger_line, -1, 1023));
    p.trigger_active_low = projector.boolean("trigger_active_low", p.trigger_active_low);
    p.advance_line = static_cast<int>(projector.integer("advance_line", p.advance_line, -1, 1023));
    p.advance_active_low = projector.boolean("advance_active_low", p.advance_active_low);
    p.advance_pulse_us = projector.number("advance_pulse_us", p.advance_pulse_us, 1.0, 100000.0);
    p.ready_signal = projector.string("ready_signal", p.ready_signal, {"line", "none"});
    p.ready_line = static_cast<int>(projector.integer("ready_line", p.ready_line, -1, 1023));
    p.ready_active_low = projector.boolean("ready_active_low", p.ready_active_low);
    p.settle_us = projector.number("settle_us", p.settle_us, 0.0, 1e6);
    p.stored_patterns = static_cast<int>(projector.integer("stored_patterns", p.stored_patterns, 0, 4096));
    if (p.driver == "gpiod") {
        const auto require = [&projector](const char* key, bool missing, const char* what) {
            if (missing && !projector.reported(key)) {
                projector.report(key, what);
            }
        };
        require("gpio_chip", p.gpio_chip.empty(), "the gpiod projector needs its GPIO chip, e.g. \"gpiochip0\"");
        require("trigger_line", p.trigger_line < 0, "the gpiod projector needs the camera's trigger line (0 .. 1023)");
        require("advance_line", p.advance_line < 0,
                "the gpiod projector needs the line that steps its stored sequence (0 .. 1023)");
        require("ready_line", p.ready_signal == "line" && p.ready_line < 0 && !projector.reported("ready_signal"),
                "ready_signal = \"line\" needs the projector's ready line (0 .. 1023), or set ready_signal = "
                "\"none\"");
        require("stored_patterns", p.stored_patterns < 1,
                "the gpiod projector needs the number of patterns flashed into it (binlight patterns)");
        // Each line is one wire: two roles on one line is a wiring mistake.
        const std::pair<const char*, int> lines[] = {{"trigger_line", p.trigger_line},
                                                     {"advance_line", p.advance_line},
                                                     {"ready_line", p.ready_signal == "line" ? p.ready_line : -1}};
        for (std::size_t a = 0; a < std::size(lines); ++a) {
            for (std::size_t b = 0; b < a; ++b) {
                if (lines[a].second >= 0 && lines[a].second == lines[b].second && !projector.reported(lines[a].first) &&
                    !projector.reported(lines[b].first)) {
                    projector.report(lines[a].first,
                                     "line " + std::to_string(lines[a].second) + " is already the " + lines[b].first);
                }
            }
        }
    }
    // The real cell is both: a camera that waits on a trigger line and a
    // projector that drives it.
    if (!camera.reported("driver") && !projector.reported("driver") &&
        (c.driver == "aravis") != (p.driver == "gpiod")) {
        projector.report("driver", c.driver == "aravis"
                                       ? "the aravis camera goes with the gpiod projector: set driver = \"gpiod\""
                                       : "the gpiod projector goes with the aravis camera: set camera.driver = "
                                         "\"aravis\"");
    }
    projector.finish();

    ConfigTable sim = root.table("sim");
    config.sim.scene = base_dir / sim.string("scene", "scenes/default.toml");
    // Scene keys changed for this cell (e.g. "pile.count=5"), as
    // binlight-sim --set takes them.
    config.sim.scene_overrides = sim.string_list("set", 64);
    for (const std::int64_t scan : sim.integers("stall_scans", 64, 1, INT32_MAX)) {
        config.sim.stall_scans.push_back(static_cast<std::uint32_t>(scan));
    }
    config.sim.stall_after_frames = static_cast<std::uint32_t>(sim.integer("stall_after_frames", 5, 0, 1000));
    if (sim.has("seed")) {
        config.sim.seed = static_cast<std::uint64_t>(sim.integer("seed", 0, 0, INT64_MAX));
    }
    const std::vector<double> error = sim.numbers("camera_pose_error", {0, 0, 0, 0, 0, 0}, 6, -100.0, 100.0);
    std::copy(error.begin(), error.end(), config.sim.camera_pose_error.begin());
    for (std::size_t k = 3; k < 6; ++k) {
        if (std::abs(error[k]) > 20.0) {
            sim.report("camera_pose_error", "rotations are at most 20 degrees");
            break;
        }
    }
    const std::vector<double> ball = sim.numbers("ball_offset", {0.8, 78.9, 121.4}, 3, -1000.0, 1000.0);
    config.sim.ball_offset = {ball[0], ball[1], ball[2]};
    config.sim.robot_accuracy_mm = sim.number("robot_accuracy_mm", config.sim.robot_accuracy_mm, 0.0, 10.0);
    sim.finish();
}

void read_patterns(ConfigTable& root, light::PatternSetSpec& p) {
    ConfigTable patterns = root.table("patterns");
    p.codec = patterns.string("codec", p.codec, {"gray", "gray+phase"});
    p.code =
        light::code_family_named(patterns.string("code", light::code_family_name(p.code), light::code_family_names()));
    p.xor_base = static_cast<int>(patterns.integer("xor_base", p.xor_base, 0, 15));
    p.columns = patterns.boolean("columns", p.columns);
    p.rows = patterns.boolean("rows", p.rows);
    if (!p.columns && !p.rows) {
        patterns.report("columns", "at least one of columns and rows must be true");
    }
    p.gray_bits = static_cast<int>(patterns.integer("gray_bits", p.gray_bits, 0, 16));
    p.complements = patterns.boolean("complements", p.complements);
    p.references = patterns.boolean("references", p.references);
    p.phase_steps = static_cast<int>(patterns.integer("phase_steps", p.phase_steps, 3, 16));
    p.phase_period_px = patterns.number("phase_period_px", p.phase_period_px, 2.0, 4096.0);
    patterns.finish();
}

LinkType link_type_named(const std::string& name) {
    for (const LinkType type :
         {LinkType::tcp, LinkType::serial, LinkType::modbus_tcp, LinkType::modbus_rtu, LinkType::can}) {
        if (name == link_type_name(type)) {
            return type;
        }
    }
    return LinkType::tcp;
}

std::vector<LinkConfig> read_links(ConfigTable& root) {
    std::vector<ConfigTable> tables = root.tables("link");
    std::vector<LinkConfig> links;
    std::vector<bool> ports_known;  // per link read: an IP link whose type, bind and port were good
    for (std::size_t k = 0; k < tables.size(); ++k) {
        ConfigTable& t = tables[k];
        LinkConfig link;
        link.name = t.string("name", "link" + std::to_string(k + 1));
        link.type = link_type_named(t.string("type", "tcp", {"tcp", "serial", "modbus_tcp", "modbus_rtu", "can"}));
        const bool text = link.type == LinkType::tcp || link.type == LinkType::serial;
        const bool modbus = link.type == LinkType::modbus_tcp || link.type == LinkType::modbus_rtu;
        const bool on_serial = link.type == LinkType::serial || link.type == LinkType::modbus_rtu;
        const bool on_ip = link.type == LinkType::tcp || link.type == LinkType::modbus_tcp;
        link.dialect = t.string("dialect", "text", {"text", "ur"}) == "ur" ? Dialect::ur : Dialect::text;
        if (!text && link.dialect == Dialect::ur) {
            t.report("dialect", "the UR dialect is a text dialect: tcp or serial links only");
        }
        link.pose_format =
            *pick::parse_pose_format(t.string("pose_format", "zyx_deg", {"zyx_deg", "xyz_deg", "quat", "rotvec"}));
        // Before the UR dialect sets it, so that a Modbus link with both
        // errors hears of both.
        if (modbus && link.pose_format == pick::PoseFormat::quat) {
            t.report("pose_format", "the Modbus map holds six pose numbers: zyx_deg, xyz_deg or rotvec");
        }
        link.metres = t.string("units", "mm", {"mm", "m"}) == "m";
        if (link.dialect == Dialect::ur) {
            // The UR tuple is metres and a rotation vector by definition.
            link.metres = true;
            link.pose_format = pick::PoseFormat::rotvec;
        }
        if (on_ip) {
            link.bind = t.string("bind", link.bind);
            link.port = static_cast<int>(t.integer("port", modbus ? 502 : link.port, 1, 65535));
            link.allow = t.string_list("allow", 64);
            link.max_clients = static_cast<int>(t.integer("max_clients", modbus ? 4 : link.max_clients, 1, 1024));
        }
        if (link.type == LinkType::tcp) {
            link.idle_timeout_s = t.number("idle_timeout_s", link.idle_timeout_s, 1.0, 86400.0);
        }
        if (on_serial) {
            link.device = t.string("device", "");
            if (link.device.empty() && !t.reported("device")) {
                t.report("device", "a serial link needs its device, e.g. /dev/ttyS0");
            }
            link.baud = static_cast<int>(t.integer("baud", link.baud, 1200, 921600));
            link.data_bits = static_cast<int>(t.integer("data_bits", link.data_bits, 7, 8));
            const std::string parity = t.string("parity", "none", {"none", "even", "odd"});
            link.parity = parity == "even"  ? SerialParity::even
                          : parity == "odd" ? SerialParity::odd
                                            : SerialParity::none;
            link.stop_bits = static_cast<int>(t.integer("stop_bits", link.stop_bits, 1, 2));
            link.rs485 = t.boolean("rs485", link.rs485);
        }
        if (modbus) {
            link.words_low_first = t.string("word_order", "high_first", {"high_first", "low_first"}) == "low_first";
        }
        if (link.type == LinkType::modbus_rtu) {
            link.slave_id = static_cast<int>(t.integer("slave_id", link.slave_id, 1, 247));
        }
        if (link.type == LinkType::can) {
            link.interface = t.string("interface", "");
            if (link.interface.empty() && !t.reported("interface")) {
                t.report("interface", "a CAN link needs its interface, e.g. can0");
            }
            link.base_id = static_cast<std::uint32_t>(t.integer("base_id", link.base_id, 0, 0x7F6));
        }
        t.finish();
        // A bad type, bind or port reads as its default: no clash to report.
        const bool port_known = on_ip && !t.reported("type") && !t.reported("bind") && !t.reported("port");
        const bool device_known = on_serial && !link.device.empty();
        for (std::size_t j = 0; j < links.size(); ++j) {
            const LinkConfig& other = links[j];
            if (port_known && ports_known[j] && other.port == link.port && other.bind == link.bind) {
                t.report("port", "port " + std::to_string(link.port) + " is already used by link " + other.name);
            }
            if (device_known && other.device == link.device) {
                t.report("device", link.device + " is already used by link " + other.name);
            }
        }
        ports_known.push_back(port_known);
        links.push_back(std::move(link));
    }
    return links;
}

void read_finder(ConfigTable& root, const fs::path& base_dir, CellConfig& config) {
    ConfigTable bin = root.table("bin");
    const std::vector<double> centre = bin.numbers("floor_centre", {600.0, 0.0, 50.0}, 3, -1e6, 1e6);
    config.bin.T_base_bin.translation() = Eigen::Vector3d(centre[0], centre[1], centre[2]);
    // A bin turned about the vertical, degrees; a tilted floor is found
    // from the data.
    const double yaw = bin.number("yaw_deg", 0.0, -180.0, 180.0) * M_PI / 180.0;
    config.bin.T_base_bin.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    config.bin.inner_x = bin.number("inner_x", 320.0, 20.0, 5000.0);
    config.bin.inner_y = bin.number("inner_y", 240.0, 20.0, 5000.0);
    config.bin.wall_height = bin.number("wall_height", 150.0, 0.0, 2000.0);
    bin.finish();

    ConfigTable models = root.table("models");
    config.parts_dir = base_dir / models.string("parts", "parts");
    config.grippers_dir = base_dir / models.string("grippers", "grippers");
    models.finish();

    ConfigTable finder = root.table("finder");
    pick::PartFinderParams& f = config.finder;
    f.stride = static_cast<int>(finder.integer("stride", f.stride, 1, 8));
    f.max_segments = static_cast<int>(finder.integer("max_segments", f.max_segments, 1, 4096));
    f.max_detections = static_cast<int>(finder.integer("max_detections", f.max_detections, 1, 1024));
    f.segmentation.max_step_mm =
        static_cast<float>(finder.number("max_step_mm", f.segmentation.max_step_mm, 0.1, 100.0));
    f.segmentation.fold_angle_deg =
        static_cast<float>(finder.number("fold_angle_deg", f.segmentation.fold_angle_deg, 1.0, 90.0));
    f.segmentation.min_points =
        static_cast<int>(finder.integer("min_segment_points", f.segmentation.min_points, 1, 1000000));
    f.ransac.max_iterations = static_cast<int>(finder.integer("ransac_iterations", f.ransac.max_iterations, 1, 100000));
    f.ransac.distance_threshold_mm = finder.number("inlier_mm", f.ransac.distance_threshold_mm, 0.01, 50.0);
    f.unknown_min_points = static_cast<int>(finder.integer("unknown_min_points", f.unknown_min_points, 1, 1000000));
    f.max_rms_over_noise = finder.number("max_rms_over_noise", f.max_rms_over_noise, 1.0, 100.0);
    finder.finish();

    ConfigTable picks = root.table("picks");
    pick::PickParams& p = config.picks;
    const std::string order = picks.string("order", "highest", {"highest", "bin_centre", "score"});
    p.order = order == "highest"      ? pick::PickOrder::highest
              : order == "bin_centre" ? pick::PickOrder::bin_centre
                                      : pick::PickOrder::score;
    p.clearance_mm = picks.number("clearance_mm", p.clearance_mm, 0.0, 100.0);
    p.max_colliding_points = static_cast<int>(picks.integer("max_colliding_points", p.max_colliding_points, 0, 1000));
    p.disturbed_radius_mm = picks.number("disturbed_radius_mm", p.disturbed_radius_mm, 0.0, 5000.0);
    picks.finish();
}

}  // namespace

const char* link_type_name(LinkType type) {
    switch (type) {
    case LinkType::tcp:
        return "tcp";
    case LinkType::serial:
        return "serial";
    case LinkType::modbus_tcp:
        return "modbus_tcp";
    case LinkType::modbus_rtu:
        return "modbus_rtu";
    case LinkType::can:
        return "can";
    }
    return "tcp";
}

CellConfig parse_cell_config(std::string_view text, const std::string& file, const fs::path& base_dir,
                             const std::vector<std::string>& overrides) {
    toml::table document = parse_toml_string(text, file);
    for (const std::string& assignment : overrides) {
        apply_override(document, assignment);
    }
    // Every bad key is collected, so that one attempt shows them all.
    ConfigErrors errors;
    ConfigTable root = ConfigTable::root(document, file, errors);
    CellConfig config;
    config.file = file;
    read_devices(root, base_dir, config);
    read_patterns(root, config.patterns);

    ConfigTable cycle = root.table("cycle");
    config.cycle.budget_ms = cycle.number("budget_ms", config.cycle.budget_ms, 10.0, 600000.0);
    config.cycle.max_wait_ms = static_cast<int>(cycle.integer("max_wait_ms", config.cycle.max_wait_ms, 0, 600000));
    // A bad max_wait_ms reads as its default, which is no bound to hold
    // default_wait_ms to.
    const int wait_bound = cycle.reported("max_wait_ms") ? 600000 : config.cycle.max_wait_ms;
    config.cycle.default_wait_ms =
        static_cast<int>(cycle.integer("default_wait_ms", config.cycle.default_wait_ms, 0, wait_bound));
    cycle.finish();

    ConfigTable realtime = root.table("realtime");
    config.realtime.lock_memory = realtime.boolean("lock_memory", config.realtime.lock_memory);
    config.realtime.fifo_priority =
        static_cast<int>(realtime.integer("fifo_priority", config.realtime.fifo_priority, 0, 99));
    config.realtime.worker_nice = static_cast<int>(realtime.integer("worker_nice", config.realtime.worker_nice, 0, 19));
    for (const std::int64_t cpu : realtime.integers("cpus", 64, 0, 1023)) {
        config.realtime.cpus.push_back(static_cast<int>(cpu));
    }
    realtime.finish();

    config.links = read_links(root);

    ConfigTable diagnostics = root.table("diagnostics");
    const std::string run_dir = diagnostics.string("run_dir", "");
    config.diagnostics.run_dir = run_dir.empty() ? fs::path() : base_dir / run_dir;
    config.diagnostics.group = diagnostics.string("group", "");
    const std::string recordings = diagnostics.string("recordings", "");
    config.diagnostics.recordings = recordings.empty() ? fs::path() : base_dir / recordings;
    config.diagnostics.kept_scans =
        static_cast<int>(diagnostics.integer("kept_scans", config.diagnostics.kept_scans, 0, 8));
    diagnostics.finish();

    ConfigTable calibration = root.table("calibration");
    CalibrationConfig& cal = config.calibration;
    cal.ball_radius_mm = calibration.number("ball_radius_mm", cal.ball_radius_mm, 5.0, 100.0);
    const std::vector<double> offset = calibration.numbers("ball_offset", {0.0, 80.0, 120.0}, 3, -1000.0, 1000.0);
    cal.ball_offset = {offset[0], offset[1], offset[2]};
    cal.search_radius_mm = calibration.number("search_radius_mm", cal.search_radius_mm, 10.0, 500.0);
    const std::string hand_eye = calibration.string("hand_eye", "");
    cal.hand_eye = hand_eye.empty() ? fs::path() : base_dir / hand_eye;
    calibration.finish();

    read_finder(root, base_dir, config);
    root.finish();
    errors.throw_if_any();
    return config;
}

CellConfig load_cell_config(const fs::path& file, const std::vector<std::string>& overrides) {
    std::ifstream in(file);
    if (!in) {
        throw ConfigError(file.string() + ": cannot read the cell configuration");
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parse_cell_config(text.str(), file.string(), file.parent_path(), overrides);
}

}  // namespace binlight::cell
