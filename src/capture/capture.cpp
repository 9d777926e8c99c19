#include "capture/capture.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/config_reader.hpp"
#include "util/toml_writer.hpp"

namespace binlight::capture {

namespace fs = std::filesystem;

namespace {

constexpr double kBig = 1e9;

void write_text(const fs::path& file, const std::string& text) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) {
        throw CaptureError(file.string() + ": cannot write");
    }
}

// Reader errors are ConfigErrors; to the caller they are capture errors.
template <typename Fn>
auto rethrowing(Fn&& fn) {
    try {
        return fn();
    } catch (const ConfigError& error) {
        throw CaptureError(error.what());
    }
}

void write_lens(TomlWriter& out, const char* section, const geom::LensModel& lens) {
    out.table(section);
    out.key("width", lens.width);
    out.key("height", lens.height);
    out.key("fx", lens.fx);
    out.key("fy", lens.fy);
    out.key("cx", lens.cx);
    out.key("cy", lens.cy);
    out.key("k1", lens.k1);
    out.key("k2", lens.k2);
    out.key("p1", lens.p1);
    out.key("p2", lens.p2);
    out.key("k3", lens.k3);
}

geom::LensModel read_lens(ConfigTable table) {
    geom::LensModel lens;
    if (!table.has("width")) {
        table.fail("width", "missing: a lens needs width, height, fx, fy, cx, cy");
    }
    lens.width = static_cast<int>(table.integer("width", 0, 1, 65535));
    lens.height = static_cast<int>(table.integer("height", 0, 1, 65535));
    for (const char* key : {"fx", "fy", "cx", "cy"}) {
        if (!table.has(key)) {
            table.fail(key, "missing");
        }
    }
    lens.fx = table.number("fx", 0.0, 1e-3, kBig);
    lens.fy = table.number("fy", 0.0, 1e-3, kBig);
    lens.cx = table.number("cx", 0.0, -kBig, kBig);
    lens.cy = table.number("cy", 0.0, -kBig, kBig);
    lens.k1 = table.number("k1", 0.0, -1e3, 1e3);
    lens.k2 = table.number("k2", 0.0, -1e3, 1e3);
    lens.p1 = table.number("p1", 0.0, -1e3, 1e3);
    lens.p2 = table.number("p2", 0.0, -1e3, 1e3);
    lens.k3 = table.number("k3", 0.0, -1e3, 1e3);
    table.finish();
    return lens;
}

TomlArray matrix_array(const geom::Pose& pose) {
    TomlArray rows;
    for (const auto& row : geom::to_rows(pose)) {
        rows.push_back(TomlArray{row[0], row[1], row[2], row[3]});
    }
    return rows;
}

geom::Pose read_matrix(ConfigTable& table, const char* key) {
    const auto rows = table.number_rows(key, 4, -kBig, kBig);
    if (rows.size() != 4) {
        table.fail(key, "expected a 4x4 matrix as 4 rows of 4 numbers");
    }
    geom::Matrix4Rows m{};
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            m[r][c] = rows[r][c];
        }
    }
    geom::Pose pose;
    if (!geom::from_rows(m, pose)) {
        table.fail(key, "not a rigid transform (rotation not orthonormal or last row not 0 0 0 1)");
    }
    return pose;
}

const char* kind_name(light::PatternKind kind) {
    switch (kind) {
    case light::PatternKind::white:
        return "white";
    case light::PatternKind::black:
        return "black";
    case light::PatternKind::gray:
        return "gray";
    case light::PatternKind::phase:
        return "phase";
    case light::PatternKind::line:
        return "line";
    }
    return "";
}

TomlInlineTable pattern_table(const light::PatternSpec& spec) {
    TomlInlineTable table{{"kind", kind_name(spec.kind)}};
    const char* axis = spec.axis == light::Axis::x ? "x" : "y";
    if (spec.kind == light::PatternKind::gray) {
        table.emplace_back("axis", axis);
        table.emplace_back("bit", spec.bit);
        table.emplace_back("inverted", spec.inverted);
        table.emplace_back("code", light::code_family_name(spec.code.family));
        table.emplace_back("code_bits", spec.code.bits);
        if (spec.code.family == light::CodeFamily::xor_base) {
            table.emplace_back("xor_base", spec.code.xor_base);
        }
        table.emplace_back("stripe_px", spec.stripe_px);
    } else if (spec.kind == light::PatternKind::phase) {
        table.emplace_back("axis", axis);
        table.emplace_back("period_px", spec.period_px);
        table.emplace_back("step", spec.step);
        table.emplace_back("steps", spec.steps);
    } else if (spec.kind == light::PatternKind::line) {
        table.emplace_back("axis", axis);
        table.emplace_back("line_px", spec.line_px);
        table.emplace_back("line_width_px", spec.line_width_px);
    }
    return table;
}

light::CodeFamily read_code_family(ConfigTable& table, const char* key) {
    return light::code_family_named(table.string(key, "reflected", light::code_family_names()));
}

light::PatternSpec read_pattern(ConfigTable table) {
    light::PatternSpec spec;
    const std::string kind = table.string("kind", "", {"white", "black", "gray", "phase", "line"});
    if (kind == "white") {
        spec.kind = light::PatternKind::white;
    } else if (kind == "black") {
        spec.kind = light::PatternKind::black;
    } else {
        spec.axis = table.string("axis", "x", {"x", "y"}) == "x" ? light::Axis::x : light::Axis::y;
        if (kind == "gray") {
            spec.kind = light::PatternKind::gray;
            spec.code.family = read_code_family(table, "code");
            spec.code.bits = static_cast<int>(table.integer("code_bits", 10, 1, 16));
            spec.bit = static_cast<int>(table.integer("bit", 0, 0, spec.code.bits - 1));
            spec.inverted = table.boolean("inverted", false);
            if (spec.code.family == light::CodeFamily::xor_base) {
                spec.code.xor_base = static_cast<int>(table.integer("xor_base", 0, 0, spec.code.bits - 1));
            }
            spec.stripe_px = static_cast<int>(table.integer("stripe_px", 1, 1, 65536));
        } else if (kind == "line") {
            spec.kind = light::PatternKind::line;
            if (!table.has("line_px")) {
                table.fail("line_px", "missing: a line frame needs the projector coordinate of its line");
            }
            spec.line_px = table.number("line_px", 0.0, 0.0, 65535.0);
            spec.line_width_px = table.number("line_width_px", spec.line_width_px, 0.1, 1024.0);
        } else {
            spec.kind = light::PatternKind::phase;
            spec.steps = static_cast<int>(table.integer("steps", 4, 3, 16));
            spec.step = static_cast<int>(table.integer("step", 0, 0, spec.steps - 1));
            spec.period_px = table.number("period_px", 16.0, 2.0, 65536.0);
        }
    }
    table.finish();
    return spec;
}

light::PatternSetSpec read_pattern_set(ConfigTable table) {
    light::PatternSetSpec set;
    set.codec = table.string("codec", set.codec, {"gray", "gray+phase", "line"});
    set.code = read_code_family(table, "code");
    set.xor_base = static_cast<int>(table.integer("xor_base", set.xor_base, 0, 15));
    set.columns = table.boolean("columns", set.columns);
    set.rows = table.boolean("rows", set.rows);
    set.gray_bits = static_cast<int>(table.integer("gray_bits", set.gray_bits, 0, 16));
    set.complements = table.boolean("complements", set.complements);
    set.references = table.boolean("references", set.references);
    set.phase_steps = static_cast<int>(table.integer("phase_steps", set.phase_steps, 3, 16));
    set.phase_period_px = table.number("phase_period_px", set.phase_period_px, 2.0, 65536.0);
    if (!set.columns && !set.rows) {
        table.fail("columns", "at least one of columns and rows must be true");
    }
    if (set.codec == "line") {
        set.line_first_px = table.number("line_first_px", set.line_first_px, 0.0, 65535.0);
        set.line_step_px = table.number("line_step_px", set.line_step_px, 0.1, 65536.0);
        set.line_width_px = table.number("line_width_px", set.line_width_px, 0.1, 1024.0);
        if (set.rows || !set.columns) {
            table.fail("rows", "the line codec sweeps vertical lines: columns = true, rows = false");
        }
    } else {
        for (const char* key : {"line_first_px", "line_step_px", "line_width_px"}) {
            if (table.has(key)) {
                table.fail(key, "only with codec = \"line\"");
            }
        }
    }
    table.finish();
    return set;
}

nlohmann::json matrix_json(const geom::Pose& pose) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& row : geom::to_rows(pose)) {
        rows.push_back({row[0], row[1], row[2], row[3]});
    }
    return rows;
}

geom::Pose json_matrix(const nlohmann::json& value, const std::string& where) {
    geom::Matrix4Rows m{};
    if (!value.is_array() || value.size() != 4) {
        throw CaptureError(where + ": expected a 4x4 row-major matrix");
    }
    for (int r = 0; r < 4; ++r) {
        if (!value[r].is_array() || value[r].size() != 4) {
            throw CaptureError(where + ": expected a 4x4 row-major matrix");
        }
        for (int c = 0; c < 4; ++c) {
            if (!value[r][c].is_number()) {
                throw CaptureError(where + ": matrix entries must be numbers");
            }
            m[r][c] = value[r][c].get<double>();
        }
    }
    geom::Pose pose;
    if (!geom::from_rows(m, pose)) {
        throw CaptureError(where + ": not a rigid transform");
    }
    return pose;
}

}  // namespace

void write_pattern_set(TomlWriter& out, const light::PatternSetSpec& p) {
    out.table("pattern_set");
    out.key("codec", p.codec);
    out.key("code", light::code_family_name(p.code));
    out.key("xor_base", p.xor_base);
    out.key("columns", p.columns);
    out.key("rows", p.rows);
    out.key("gray_bits", p.gray_bits);
    out.key("complements", p.complements);
    out.key("references", p.references);
    out.key("phase_steps", p.phase_steps);
    out.key("phase_period_px", p.phase_period_px);
    if (p.codec == "line") {
        out.key("line_first_px", p.line_first_px);
        out.key("line_step_px", p.line_step_px);
        out.key("line_width_px", p.line_width_px);
    }
}

void write_manifest(const fs::path& file, const Manifest& manifest) {
    TomlWriter out;
    out.comment("binlight capture manifest (docs/capture-format.md)");
    out.key("format", "binlight-capture");
    out.key("version", kFormatVersion);
    out.key("source", manifest.source);
    out.key("created_by", manifest.created_by);
    out.key("calibration", manifest.calibration);
    out.key("truth", manifest.truth);
    out.key("frame_root", manifest.frame_root);
    out.table("camera");
    out.key("width", manifest.camera_width);
    out.key("height", manifest.camera_height);
    out.key("bit_depth", manifest.bit_depth);
    out.table("projector");
    out.key("width", manifest.projector_width);
    out.key("height", manifest.projector_height);
    write_pattern_set(out, manifest.pattern_set);
    for (const FrameRecord& frame : manifest.frames) {
        out.array_table("frames");
        out.key("file", frame.file);
        out.key("pattern", pattern_table(frame.pattern));
        out.key("frame_id", frame.frame_id);
        out.key("timestamp_ns", frame.timestamp_ns);
    }
    write_text(file, out.str());
}

Manifest read_manifest(const fs::path& file) {
    return rethrowing([&] {
        const toml::table document = parse_toml_file(file.string());
        ConfigTable root = ConfigTable::root(document, file.string());
        if (root.string("format", "") != "binlight-capture") {
            root.fail("format", "expected \"binlight-capture\": not a binlight capture manifest");
        }
        root.integer("version", kFormatVersion, kFormatVersion, kFormatVersion);
        Manifest manifest;
        manifest.source = root.string("source", manifest.source, {"simulated", "recorded", "imported"});
        manifest.created_by = root.string("created_by", "");
        manifest.calibration = root.string("calibration", "");
        manifest.truth = root.string("truth", "");
        manifest.frame_root = root.string("frame_root", ".");

        ConfigTable camera = root.table("camera");
        manifest.camera_width = static_cast<int>(camera.integer("width", 0, 1, 65535));
        manifest.camera_height = static_cast<int>(camera.integer("height", 0, 1, 65535));
        manifest.bit_depth = static_cast<int>(camera.integer("bit_depth", 8, 8, 16));
        camera.finish();
        ConfigTable projector = root.table("projector");
        manifest.projector_width = static_cast<int>(projector.integer("width", 0, 1, 65535));
        manifest.projector_height = static_cast<int>(projector.integer("height", 0, 1, 65535));
        projector.finish();
        manifest.pattern_set = read_pattern_set(root.table("pattern_set"));

        for (ConfigTable& entry : root.tables("frames")) {
            FrameRecord frame;
            frame.file = entry.string("file", "");
            if (frame.file.empty()) {
                entry.fail("file", "missing: every frame names its image file");
            }
            frame.pattern = read_pattern(entry.table("pattern"));
            frame.frame_id = static_cast<std::uint64_t>(entry.integer("frame_id", 0, 0, INT64_MAX));
            frame.timestamp_ns = entry.integer("timestamp_ns", 0, 0, INT64_MAX);
            entry.finish();
            manifest.frames.push_back(std::move(frame));
        }
        if (manifest.frames.empty()) {
            root.fail("frames", "a capture needs at least one frame");
        }
        root.finish();
        return manifest;
    });
}

void write_calibration(const fs::path& file, const geom::RigCalibration& rig) {
    TomlWriter out;
    out.comment("binlight rig calibration (docs/capture-format.md). T_a_b maps frame b into frame a; mm; base z up.");
    out.key("format", "binlight-calibration");
    out.key("version", kFormatVersion);
    out.key("units", "mm");
    write_lens(out, "camera", rig.camera);
    write_lens(out, "projector", rig.projector);
    out.table("extrinsics");
    out.key("T_camera_projector", matrix_array(rig.T_camera_projector));
    out.key("T_base_camera", matrix_array(rig.T_base_camera));
    write_text(file, out.str());
}

geom::RigCalibration read_calibration(const fs::path& file) {
    return rethrowing([&] {
        const toml::table document = parse_toml_file(file.string());
        ConfigTable root = ConfigTable::root(document, file.string());
        if (root.string("format", "") != "binlight-calibration") {
            root.fail("format", "expected \"binlight-calibration\"");
        }
        root.integer("version", kFormatVersion, kFormatVersion, kFormatVersion);
        root.string("units", "mm", {"mm"});
        geom::RigCalibration rig;
        rig.camera = read_lens(root.table("camera"));
        rig.projector = read_lens(root.table("projector"));
        ConfigTable extrinsics = root.table("extrinsics");
        rig.T_camera_projector = read_matrix(extrinsics, "T_camera_projector");
        rig.T_base_camera = read_matrix(extrinsics, "T_base_camera");
        extrinsics.finish();
        root.finish();
        return rig;
    });
}

void write_hand_eye(const fs::path& file, const HandEye& hand_eye) {
    TomlWriter out;
    out.comment("binlight hand-eye calibration (docs/calibration.md): the camera's pose in the robot base frame,");
    out.comment("as CAL SOLVE found it. binlightd reads it at start-up in place of the rig's T_base_camera.");
    out.key("format", "binlight-hand-eye");
    out.key("version", kFormatVersion);
    out.key("units", "mm");
    out.key("solved", hand_eye.solved);
    out.key("samples", hand_eye.samples);
    out.key("rms_mm", hand_eye.rms_mm);
    out.key("worst_mm", hand_eye.worst_mm);
    out.key("ball_flange", TomlArray{hand_eye.ball_flange.x(), hand_eye.ball_flange.y(), hand_eye.ball_flange.z()});
    out.key("T_base_camera", matrix_array(hand_eye.T_base_camera));
    fs::path temporary = file;
    temporary += ".new";
    write_text(temporary, out.str());
    std::error_code error;
    fs::rename(temporary, file, error);
    if (error) {
        throw CaptureError(file.string() + ": cannot write (" + error.message() + ")");
    }
}

HandEye read_hand_eye(const fs::path& file) {
    return rethrowing([&] {
        const toml::table document = parse_toml_file(file.string());
        ConfigTable root = ConfigTable::root(document, file.string());
        if (root.string("format", "") != "binlight-hand-eye") {
            root.fail("format", "expected \"binlight-hand-eye\"");
        }
        root.integer("version", kFormatVersion, kFormatVersion, kFormatVersion);
        root.string("units", "mm", {"mm"});
        HandEye hand_eye;
        hand_eye.solved = root.string("solved", "");
        hand_eye.samples = static_cast<int>(root.integer("samples", 0, 0, 100000));
        hand_eye.rms_mm = root.number("rms_mm", 0.0, 0.0, kBig);
        hand_eye.worst_mm = root.number("worst_mm", 0.0, 0.0, kBig);
        const std::vector<double> ball = root.numbers("ball_flange", {0.0, 0.0, 0.0}, 3, -kBig, kBig);
        hand_eye.ball_flange = {ball[0], ball[1], ball[2]};
        hand_eye.T_base_camera = read_matrix(root, "T_base_camera");
        root.finish();
        return hand_eye;
    });
}

void write_truth(const fs::path& file, const Truth& truth) {
    nlohmann::json document;
    document["units"] = "mm";
    document["T_base_camera"] = matrix_json(truth.T_base_camera);
    document["T_base_projector"] = matrix_json(truth.T_base_projector);
    document["parts"] = nlohmann::json::array();
    for (const TruthPart& part : truth.parts) {
        nlohmann::json entry;
        entry["id"] = part.id;
        entry["type"] = part.type;
        entry["model"] = part.model;
        nlohmann::json dims = nlohmann::json::object();
        for (const auto& [name, value] : part.dims) {
            dims[name] = value;
        }
        if (!part.sections.empty()) {
            nlohmann::json sections = nlohmann::json::array();
            for (const auto& section : part.sections) {
                sections.push_back({section[0], section[1]});
            }
            dims["sections"] = sections;
        }
        entry["dims"] = dims;
        entry["T_base_part"] = matrix_json(part.T_base_part);
        entry["visible_fraction"] = part.visible_fraction;
        entry["lit_fraction"] = part.lit_fraction;
        document["parts"].push_back(entry);
    }
    write_text(file, document.dump(1) + "\n");
}

Truth read_truth(const fs::path& file) {
    std::ifstream in(file);
    if (!in) {
        throw CaptureError(file.string() + ": cannot open file");
    }
    nlohmann::json document;
    try {
        document = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& error) {
        throw CaptureError(file.string() + ": " + error.what());
    }
    const std::string name = file.string();
    if (!document.is_object() || document.value("units", "") != "mm") {
        throw CaptureError(name + ": units: expected \"mm\"");
    }
    auto reject_unknown = [](const nlohmann::json& object, std::initializer_list<const char*> known,
                             const std::string& where) {
        for (const auto& [key, value] : object.items()) {
            bool found = false;
            for (const char* k : known) {
                found = found || key == k;
            }
            if (!found) {
                throw CaptureError(where + "." + key + ": unknown key");
            }
        }
    };
    reject_unknown(document, {"units", "T_base_camera", "T_base_projector", "parts"}, name + ": truth");
    Truth truth;
    truth.T_base_camera = json_matrix(document["T_base_camera"], name + ": T_base_camera");
    truth.T_base_projector = json_matrix(document["T_base_projector"], name + ": T_base_projector");
    if (!document["parts"].is_array()) {
        throw CaptureError(name + ": parts: expected an array");
    }
    for (std::size_t i = 0; i < document["parts"].size(); ++i) {
        const nlohmann::json& entry = document["parts"][i];
        const std::string where = name + ": parts[" + std::to_string(i) + "]";
        try {
            if (!entry.is_object()) {
                throw CaptureError(where + ": expected an object");
            }
            reject_unknown(entry, {"id", "type", "model", "dims", "T_base_part", "visible_fraction", "lit_fraction"},
                           where);
            TruthPart part;
            part.id = entry.at("id").get<int>();
            part.type = entry.at("type").get<std::string>();
            part.model = entry.value("model", "");
            for (const auto& [key, value] : entry.at("dims").items()) {
                if (key == "sections") {
                    for (const auto& section : value) {
                        part.sections.push_back({section.at(0).get<double>(), section.at(1).get<double>()});
                    }
                } else {
                    part.dims.emplace_back(key, value.get<double>());
                }
            }
            part.T_base_part = json_matrix(entry.at("T_base_part"), where + ".T_base_part");
            part.visible_fraction = entry.at("visible_fraction").get<double>();
            part.lit_fraction = entry.value("lit_fraction", 0.0);
            truth.parts.push_back(std::move(part));
        } catch (const nlohmann::json::exception& error) {
            throw CaptureError(where + ": " + error.what());
        }
    }
    return truth;
}

void write_frame(const fs::path& file, const cv::Mat& frame) {
    if (frame.type() != CV_8U && frame.type() != CV_16U) {
        throw CaptureError(file.string() + ": frames must be 8-bit or 16-bit single channel");
    }
    if (!cv::imwrite(file.string(), frame, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
        throw CaptureError(file.string() + ": cannot write PNG");
    }
}

cv::Mat read_frame(const fs::path& file, const Manifest& manifest) {
    if (!fs::exists(file)) {
        throw CaptureError(file.string() + ": frame file missing");
    }
    cv::Mat frame = cv::imread(file.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
    if (frame.empty()) {
        throw CaptureError(file.string() + ": not a readable image (corrupt or unsupported)");
    }
    if (frame.cols != manifest.camera_width || frame.rows != manifest.camera_height) {
        throw CaptureError(file.string() + ": image is " + std::to_string(frame.cols) + "x" +
                           std::to_string(frame.rows) + ", the manifest says " + std::to_string(manifest.camera_width) +
                           "x" + std::to_string(manifest.camera_height));
    }
    const int expected = manifest.bit_depth > 8 ? CV_16U : CV_8U;
    if (frame.depth() != expected) {
        throw CaptureError(file.string() + ": image depth does not match bit_depth " +
                           std::to_string(manifest.bit_depth));
    }
    return frame;
}

fs::path frame_path(const fs::path& manifest_file, const Manifest& manifest, const FrameRecord& frame) {
    return (manifest_file.parent_path() / manifest.frame_root / frame.file).lexically_normal();
}

std::vector<cv::Mat> read_frames(const fs::path& manifest_file, const Manifest& manifest) {
    std::vector<cv::Mat> frames;
    for (const FrameRecord& frame : manifest.frames) {
        frames.push_back(read_frame(frame_path(manifest_file, manifest, frame), manifest));
    }
    return frames;
}

std::vector<light::PatternSpec> pattern_sequence(const Manifest& manifest) {
    std::vector<light::PatternSpec> sequence;
    for (const FrameRecord& frame : manifest.frames) {
        sequence.push_back(frame.pattern);
    }
    return sequence;
}

void write_float_tiff(const fs::path& file, const cv::Mat& image) {
    if (image.type() != CV_32F) {
        throw CaptureError(file.string() + ": expected a 32-bit float image");
    }
    if (!cv::imwrite(file.string(), image)) {
        throw CaptureError(file.string() + ": cannot write TIFF");
    }
}

void write_depth_preview(const fs::path& file, const cv::Mat& depth) {
    // Colour spans the 2nd to 98th percentile, so a few far or near pixels
    // do not flatten the parts.
    std::vector<float> values;
    for (int r = 0; r < depth.rows; r += 2) {
        const float* row = depth.ptr<float>(r);
        for (int c = 0; c < depth.cols; c += 2) {
            if (std::isfinite(row[c])) {
                values.push_back(row[c]);
            }
        }
    }
    double lo = 0.0;
    double hi = 1.0;
    if (!values.empty()) {
        std::sort(values.begin(), values.end());
        lo = values[values.size() * 2 / 100];
        hi = values[values.size() * 98 / 100];
    }
    const double range = hi > lo ? hi - lo : 1.0;
    cv::Mat scaled;
    // Near is warm, far is cool.
    depth.convertTo(scaled, CV_8U, -255.0 / range, 255.0 * hi / range);
    cv::Mat colour;
    cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
    cv::Mat valid = depth == depth;  // false at NaN
    colour.setTo(cv::Scalar::all(0), ~valid);
    if (!cv::imwrite(file.string(), colour)) {
        throw CaptureError(file.string() + ": cannot write PNG");
    }
}

}  // namespace binlight::capture
