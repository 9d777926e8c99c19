#include "pick/gripper_model.hpp"

#include <algorithm>
#include <array>

#include "pick/model_files.hpp"
#include "util/config_reader.hpp"

namespace binlight::pick {

namespace {

constexpr std::array<const char*, 7> kSuctionKeys{"cup_radius_mm",      "cup_height_mm",  "bellows_compliance_mm",
                                                  "body_radius_mm",     "body_length_mm", "max_tilt_deg",
                                                  "min_patch_radius_mm"};
constexpr std::array<const char*, 8> kParallelKeys{"finger_width_mm", "finger_thickness_mm", "finger_length_mm",
                                                   "opening_min_mm",  "opening_max_mm",      "palm_size_mm",
                                                   "tip_depth_mm",    "open_clearance_mm"};

template <std::size_t N>
void reject_keys_of_other_kind(const ConfigTable& table, const std::array<const char*, N>& keys,
                               const char* other_kind) {
    for (const char* key : keys) {
        if (table.has(key)) {
            table.fail(key, std::string("is a key of ") + other_kind + " grippers");
        }
    }
}

SuctionGeometry read_suction(ConfigTable& table) {
    SuctionGeometry s;
    s.cup_radius_mm = detail::required_number(table, "cup_radius_mm", 0.5, 200.0);
    s.cup_height_mm = detail::required_number(table, "cup_height_mm", 0.5, 500.0);
    s.bellows_compliance_mm = table.number("bellows_compliance_mm", 0.0, 0.0, s.cup_height_mm);
    s.body_radius_mm = detail::required_number(table, "body_radius_mm", 0.0, 1000.0);
    s.body_length_mm = detail::required_number(table, "body_length_mm", 0.0, 5000.0);
    s.max_tilt_deg = table.number("max_tilt_deg", 15.0, 0.0, 90.0);
    s.min_patch_radius_mm = table.number("min_patch_radius_mm", s.cup_radius_mm, 0.0, s.cup_radius_mm);
    reject_keys_of_other_kind(table, kParallelKeys, "parallel");
    return s;
}

ParallelGeometry read_parallel(ConfigTable& table) {
    ParallelGeometry p;
    p.finger_width_mm = detail::required_number(table, "finger_width_mm", 0.5, 500.0);
    p.finger_thickness_mm = detail::required_number(table, "finger_thickness_mm", 0.5, 500.0);
    p.finger_length_mm = detail::required_number(table, "finger_length_mm", 0.5, 1000.0);
    p.opening_min_mm = table.number("opening_min_mm", 0.0, 0.0, 2000.0);
    p.opening_max_mm = detail::required_number(table, "opening_max_mm", p.opening_min_mm, 2000.0);
    if (!table.has("palm_size_mm")) {
        table.fail("palm_size_mm", "required: [x, y, z] in mm, each in [0, 5000]");
    }
    const auto palm = table.numbers("palm_size_mm", {}, 3, 0.0, 5000.0);
    p.palm_size_mm = {palm[0], palm[1], palm[2]};
    p.tip_depth_mm = table.number("tip_depth_mm", 0.0, 0.0, p.finger_length_mm);
    p.open_clearance_mm = table.number("open_clearance_mm", 5.0, 0.0, 100.0);
    reject_keys_of_other_kind(table, kSuctionKeys, "suction");
    return p;
}

GripperModel read_gripper(ConfigTable& table, const std::string& file) {
    GripperModel gripper;
    gripper.file = file;
    gripper.name = detail::read_model_name(table, file);
    if (!table.has("kind")) {
        table.fail("kind", "required: \"suction\" or \"parallel\"");
    }
    const std::string kind = table.string("kind", "", {"suction", "parallel"});
    gripper.kind = kind == "suction" ? GripperKind::suction : GripperKind::parallel;
    gripper.max_approach_angle_deg = table.number("max_approach_angle_deg", 45.0, 0.0, 90.0);
    gripper.position_tolerance_mm = table.number("position_tolerance_mm", 2.0, 0.0, 100.0);
    gripper.angle_tolerance_deg = table.number("angle_tolerance_deg", 5.0, 0.0, 90.0);
    if (gripper.kind == GripperKind::suction) {
        gripper.suction = read_suction(table);
    } else {
        gripper.parallel = read_parallel(table);
    }
    table.finish();
    return gripper;
}

}  // namespace

const char* gripper_kind_name(GripperKind kind) {
    return kind == GripperKind::suction ? "suction" : "parallel";
}

const GripperModel* GripperLibrary::find(std::string_view name) const {
    const std::size_t index = index_of(name);
    return index < grippers.size() ? &grippers[index] : nullptr;
}

std::size_t GripperLibrary::index_of(std::string_view name) const {
    for (std::size_t i = 0; i < grippers.size(); ++i) {
        if (grippers[i].name == name) {
            return i;
        }
    }
    return grippers.size();
}

GripperModel parse_gripper_model(std::string_view text, const std::string& file) {
    const toml::table document = parse_toml_string(text, file);
    ConfigTable root = ConfigTable::root(document, file);
    return read_gripper(root, file);
}

GripperModel load_gripper_model(const std::filesystem::path& file) {
    const toml::table document = parse_toml_file(file.string());
    ConfigTable root = ConfigTable::root(document, file.string());
    return read_gripper(root, file.string());
}

GripperLibrary load_gripper_library(const std::filesystem::path& dir) {
    GripperLibrary library;
    for (const auto& file : detail::model_files(dir, "gripper")) {
        library.grippers.push_back(load_gripper_model(file));
    }
    std::sort(library.grippers.begin(), library.grippers.end(),
              [](const GripperModel& a, const GripperModel& b) { return a.name < b.name; });
    return library;
}

}  // namespace binlight::pick
