#include "pick/part_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include "pick/model_files.hpp"
#include "util/config_reader.hpp"

namespace binlight::pick {

namespace {

constexpr double kMaxCoordinateMm = 5000.0;
// A pinch's closing direction may be this far from normal to the approach
// (cosine, about 0.6 degrees) before it is an error; within it, it is made
// exactly normal.
constexpr double kMaxClosingCosine = 0.01;

constexpr std::array<const char*, 6> kFaceNames{"+x", "-x", "+y", "-y", "+z", "-z"};

// 16.25, not 16.250000.
std::string mm(double value) {
    std::ostringstream out;
    out << value;
    return out.str();
}

char lower(char c) {
    return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

bool equal_ignoring_case(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (lower(a[i]) != lower(b[i])) {
            return false;
        }
    }
    return true;
}

// Faces a primitive has that a suction cup can sit on.
std::vector<PartFace> flat_faces(PartPrimitive primitive) {
    switch (primitive) {
    case PartPrimitive::box:
        return {PartFace::pos_x, PartFace::neg_x, PartFace::pos_y, PartFace::neg_y, PartFace::pos_z, PartFace::neg_z};
    case PartPrimitive::cylinder:
    case PartPrimitive::shaft:
        return {PartFace::pos_z, PartFace::neg_z};
    case PartPrimitive::cone:
        return {PartFace::neg_z};
    case PartPrimitive::sphere:
        return {};
    }
    return {};
}

// The symmetries a primitive actually has; a file may claim less, not more.
std::vector<Symmetry> possible_symmetries(PartPrimitive primitive) {
    switch (primitive) {
    case PartPrimitive::box:
        return {Symmetry::none, Symmetry::half_turns};
    case PartPrimitive::cylinder:
        return {Symmetry::none, Symmetry::half_turns, Symmetry::axial, Symmetry::axial_flip};
    case PartPrimitive::sphere:
        return {Symmetry::none, Symmetry::half_turns, Symmetry::axial, Symmetry::axial_flip, Symmetry::full};
    case PartPrimitive::cone:
    case PartPrimitive::shaft:
        return {Symmetry::none, Symmetry::axial};
    }
    return {Symmetry::none};
}

PartShape read_shape(ConfigTable& table, PartPrimitive primitive) {
    switch (primitive) {
    case PartPrimitive::box: {
        if (!table.has("size")) {
            table.fail("size", "required for a box: [x, y, z] in mm, each in [0.1, 5000]");
        }
        const auto size = table.numbers("size", {}, 3, 0.1, 5000.0);
        return PartShape::box(size[0], size[1], size[2]);
    }
    case PartPrimitive::cylinder: {
        const double radius = detail::required_number(table, "radius", 0.1, 2000.0);
        return PartShape::cylinder(radius, detail::required_number(table, "length", 0.1, 5000.0));
    }
    case PartPrimitive::sphere:
        return PartShape::sphere(detail::required_number(table, "radius", 0.1, 2000.0));
    case PartPrimitive::cone: {
        const double radius = detail::required_number(table, "radius", 0.1, 2000.0);
        return PartShape::cone(radius, detail::required_number(table, "length", 0.1, 5000.0));
    }
    case PartPrimitive::shaft: {
        const auto rows = table.number_rows("sections", 2, 0.1, 5000.0);
        if (rows.empty() || rows.size() > kMaxShaftSections) {
            table.fail("sections", "a shaft needs 1 to " + std::to_string(kMaxShaftSections) +
                                       " sections = [[radius, length], ...] in mm");
        }
        std::vector<ShaftSection> sections;
        for (const auto& row : rows) {
            sections.push_back({row[0], row[1]});
        }
        return PartShape::shaft(sections);
    }
    }
    return {};
}

Eigen::Vector3d read_direction(ConfigTable& table, const char* key) {
    if (!table.has(key)) {
        table.fail(key, "required: a direction [x, y, z] in the part frame");
    }
    const auto v = table.numbers(key, {}, 3, -1e6, 1e6);
    const Eigen::Vector3d direction(v[0], v[1], v[2]);
    if (direction.norm() < 1e-9) {
        table.fail(key, "must not be zero");
    }
    return direction.normalized();
}

void reject_unless(const ConfigTable& table, bool allowed, const char* key, const std::string& why) {
    if (!allowed && table.has(key)) {
        table.fail(key, why);
    }
}

void check_width(ConfigTable& table, const char* key, double min_width, double max_width, const GripperModel& gripper) {
    const ParallelGeometry& p = gripper.parallel;
    if (min_width < p.opening_min_mm || max_width > p.opening_max_mm) {
        const std::string width = min_width == max_width ? mm(min_width) : mm(min_width) + " to " + mm(max_width);
        table.fail(key, "the part is " + width + " mm wide there; gripper \"" + gripper.name + "\" opens " +
                            mm(p.opening_min_mm) + " to " + mm(p.opening_max_mm) + " mm");
    }
}

void read_side(ConfigTable& table, const PartShape& shape, GraspModel& grasp, const GripperModel& gripper) {
    if (shape.primitive != PartPrimitive::cylinder && shape.primitive != PartPrimitive::cone &&
        shape.primitive != PartPrimitive::shaft) {
        table.fail("region",
                   "\"side\" needs a cylinder, cone or shaft, not a " + std::string(primitive_name(shape.primitive)));
    }
    if (!table.has("z_range")) {
        table.fail("z_range", "required for region = \"side\": [z_min, z_max] along part z, mm");
    }
    const double half = 0.5 * shape.length;
    const auto range = table.numbers("z_range", {}, 2, -half, half);
    grasp.z_min = range[0];
    grasp.z_max = range[1];
    if (grasp.z_min > grasp.z_max) {
        table.fail("z_range", "z_min must not exceed z_max");
    }
    const SideProfile low = *side_profile(shape, grasp.z_min);
    const SideProfile high = *side_profile(shape, grasp.z_max);
    if (shape.primitive == PartPrimitive::shaft) {
        // A step between sections is no surface to suck on or pinch.
        const AxisSpan span = shaft_section_span(shape, low.section);
        if (grasp.z_max > span.end) {
            table.fail("z_range", "crosses a step of the shaft: section " + std::to_string(low.section) +
                                      " ends at z = " + mm(span.end));
        }
    }
    if (high.radius <= 0.0) {
        table.fail("z_range", "reaches the apex, where there is no surface");
    }
    if (grasp.kind == GraspKind::pinch) {
        check_width(table, "z_range", 2.0 * std::min(low.radius, high.radius), 2.0 * std::max(low.radius, high.radius),
                    gripper);
    }
}

void read_faces(ConfigTable& table, const PartShape& shape, GraspModel& grasp) {
    if (grasp.kind != GraspKind::suction) {
        table.fail("region", "\"faces\" is for suction; a pinch takes region = \"point\" or \"side\"");
    }
    const std::vector<PartFace> flat = flat_faces(shape.primitive);
    std::vector<std::string> allowed;
    for (PartFace face : flat) {
        allowed.emplace_back(face_name(face));
    }
    if (allowed.empty()) {
        table.fail("region", "a sphere has no flat faces; use region = \"point\"");
    }
    if (!table.has("faces")) {
        table.fail("faces", "required for region = \"faces\": a list of faces such as [\"+z\", \"-z\"]");
    }
    for (const std::string& name : table.strings("faces", {}, allowed, allowed.size())) {
        for (PartFace face : flat) {
            if (name == face_name(face)) {
                grasp.faces = static_cast<std::uint8_t>(grasp.faces | (1u << static_cast<unsigned>(face)));
            }
        }
    }
}

void read_point(ConfigTable& table, const PartShape& shape, GraspModel& grasp, const GripperModel& gripper) {
    if (!table.has("position")) {
        table.fail("position", "required for region = \"point\": the TCP [x, y, z] in the part frame, mm");
    }
    const auto p = table.numbers("position", {}, 3, -kMaxCoordinateMm, kMaxCoordinateMm);
    grasp.position = {p[0], p[1], p[2]};
    // Catches a position in the wrong frame or units; 1 mm for rounding.
    const double bound = shape.bounding_radius() + 1.0;
    if (grasp.position.norm() > bound) {
        table.fail("position", "lies outside the part (further than " + mm(bound) + " mm from the part-frame origin)");
    }
    grasp.approach = read_direction(table, "approach");
    if (grasp.kind == GraspKind::pinch) {
        Eigen::Vector3d closing = read_direction(table, "closing");
        if (std::abs(closing.dot(grasp.approach)) > kMaxClosingCosine) {
            table.fail("closing", "must be normal to the approach");
        }
        grasp.closing = (closing - closing.dot(grasp.approach) * grasp.approach).normalized();
        grasp.width_mm = detail::required_number(table, "width_mm", 0.0, 2000.0);
        check_width(table, "width_mm", grasp.width_mm, grasp.width_mm, gripper);
    }
}

GraspModel read_grasp(ConfigTable& table, const PartShape& shape, const GripperLibrary& grippers) {
    GraspModel grasp;
    if (!table.has("name")) {
        table.fail("name", "required: what the grasp is called in logs and recordings");
    }
    grasp.name = table.string("name", "");
    if (grasp.name.empty()) {
        table.fail("name", "must not be empty");
    }
    if (!table.has("gripper")) {
        table.fail("gripper", "required: the name of a gripper model");
    }
    grasp.gripper = table.string("gripper", "");
    grasp.gripper_index = grippers.index_of(grasp.gripper);
    if (grasp.gripper_index == grippers.grippers.size()) {
        std::string known;
        for (const GripperModel& g : grippers.grippers) {
            known += (known.empty() ? "" : ", ") + g.name;
        }
        table.fail("gripper", "no gripper model \"" + grasp.gripper + "\" (there are: " + known + ")");
    }
    const GripperModel& gripper = grippers.grippers[grasp.gripper_index];
    if (!table.has("kind")) {
        table.fail("kind", "required: \"suction\" or \"pinch\"");
    }
    grasp.kind = table.string("kind", "", {"suction", "pinch"}) == "suction" ? GraspKind::suction : GraspKind::pinch;
    const GripperKind needed = grasp.kind == GraspKind::suction ? GripperKind::suction : GripperKind::parallel;
    if (gripper.kind != needed) {
        table.fail("kind", "gripper \"" + gripper.name + "\" is a " + gripper_kind_name(gripper.kind) + " gripper");
    }
    const std::string region = table.string("region", "point", {"point", "side", "faces"});
    grasp.region = region == "point" ? GraspRegion::point : region == "side" ? GraspRegion::side : GraspRegion::faces;
    const std::string only = "belongs to another region (this grasp has region = \"" + region + "\")";
    reject_unless(table, grasp.region == GraspRegion::point, "position", only);
    reject_unless(table, grasp.region == GraspRegion::point, "approach", only);
    reject_unless(table, grasp.region == GraspRegion::point, "closing", only);
    reject_unless(table, grasp.region == GraspRegion::point, "width_mm", only);
    reject_unless(table, grasp.region == GraspRegion::side, "z_range", only);
    reject_unless(table, grasp.region == GraspRegion::faces, "faces", only);
    reject_unless(table, grasp.kind == GraspKind::pinch, "closing", "is for a pinch only");
    reject_unless(table, grasp.kind == GraspKind::pinch, "width_mm", "is for a pinch only");
    switch (grasp.region) {
    case GraspRegion::point:
        read_point(table, shape, grasp, gripper);
        break;
    case GraspRegion::side:
        read_side(table, shape, grasp, gripper);
        break;
    case GraspRegion::faces:
        read_faces(table, shape, grasp);
        break;
    }
    grasp.approach_mm = table.number("approach_mm", grasp.approach_mm, 0.0, 1000.0);
    table.finish();
    return grasp;
}

PartModel read_part(ConfigTable& table, const std::string& file, const GripperLibrary& grippers) {
    PartModel part;
    part.file = file;
    part.name = detail::read_model_name(table, file);
    if (!table.has("number")) {
        table.fail("number", "required: an integer in [1, 99], unique among the parts");
    }
    part.number = static_cast<int>(table.integer("number", 0, 1, 99));
    if (!table.has("primitive")) {
        table.fail("primitive", "required: \"box\", \"cylinder\", \"sphere\", \"cone\" or \"shaft\"");
    }
    const std::string primitive = table.string("primitive", "", {"box", "cylinder", "sphere", "cone", "shaft"});
    PartPrimitive type = PartPrimitive::box;
    for (PartPrimitive p : {PartPrimitive::box, PartPrimitive::cylinder, PartPrimitive::sphere, PartPrimitive::cone,
                            PartPrimitive::shaft}) {
        if (primitive == primitive_name(p)) {
            type = p;
        }
    }
    part.shape = read_shape(table, type);
    part.tolerance_mm = table.number("tolerance_mm", part.tolerance_mm, 0.0, 100.0);
    part.tolerance_rel = table.number("tolerance_rel", part.tolerance_rel, 0.0, 0.5);

    std::vector<std::string> symmetries;
    for (Symmetry s : possible_symmetries(type)) {
        symmetries.emplace_back(symmetry_name(s));
    }
    const std::string symmetry = table.string("symmetry", symmetry_name(primitive_symmetry(type)), symmetries);
    for (Symmetry s : possible_symmetries(type)) {
        if (symmetry == symmetry_name(s)) {
            part.symmetry = s;
        }
    }
    const std::string segmentation = table.string("segmentation", "edges", {"edges", "region_growing", "dbscan"});
    part.segmentation = segmentation == "edges"            ? Segmentation::edges
                        : segmentation == "region_growing" ? Segmentation::region_growing
                                                           : Segmentation::dbscan;

    for (ConfigTable& grasp_table : table.tables("grasps")) {
        GraspModel grasp = read_grasp(grasp_table, part.shape, grippers);
        for (const GraspModel& earlier : part.grasps) {
            if (earlier.name == grasp.name) {
                grasp_table.fail("name", "\"" + grasp.name + "\" names another grasp of this part too");
            }
        }
        part.grasps.push_back(std::move(grasp));
    }
    table.finish();
    return part;
}

}  // namespace

const char* symmetry_name(Symmetry symmetry) {
    switch (symmetry) {
    case Symmetry::none:
        return "none";
    case Symmetry::half_turns:
        return "half_turns";
    case Symmetry::axial:
        return "axial";
    case Symmetry::axial_flip:
        return "axial_flip";
    case Symmetry::full:
        return "full";
    }
    return "none";
}

Symmetry primitive_symmetry(PartPrimitive primitive) {
    switch (primitive) {
    case PartPrimitive::box:
        return Symmetry::half_turns;
    case PartPrimitive::cylinder:
        return Symmetry::axial_flip;
    case PartPrimitive::sphere:
        return Symmetry::full;
    case PartPrimitive::cone:
    case PartPrimitive::shaft:
        return Symmetry::axial;
    }
    return Symmetry::none;
}

const char* segmentation_name(Segmentation segmentation) {
    switch (segmentation) {
    case Segmentation::edges:
        return "edges";
    case Segmentation::region_growing:
        return "region_growing";
    case Segmentation::dbscan:
        return "dbscan";
    }
    return "edges";
}

const char* face_name(PartFace face) {
    return kFaceNames[static_cast<std::size_t>(face)];
}

Eigen::Vector3d face_normal(PartFace face) {
    const int axis = static_cast<int>(face) / 2;
    const double sign = static_cast<int>(face) % 2 == 0 ? 1.0 : -1.0;
    return sign * Eigen::Vector3d::Unit(axis);
}

geom::Pose grasp_tool_pose(const PartShape& shape, const GraspModel& grasp, const GraspPlacement& placement) {
    Eigen::Vector3d position = grasp.position;
    Eigen::Vector3d z = grasp.approach;
    Eigen::Vector3d x = grasp.closing;
    switch (grasp.region) {
    case GraspRegion::point:
        if (grasp.kind == GraspKind::suction) {
            x = Eigen::Vector3d::UnitX() - z.x() * z;
            if (x.norm() < 1e-6) {
                x = Eigen::Vector3d::UnitY() - z.y() * z;
            }
            x.normalize();
        }
        break;
    case GraspRegion::side: {
        const SideProfile profile = side_profile(shape, placement.z).value_or(SideProfile{});
        const Eigen::Vector3d radial(std::cos(placement.angle_rad), std::sin(placement.angle_rad), 0.0);
        if (grasp.kind == GraspKind::pinch) {
            position = {0.0, 0.0, placement.z};
            z = -(std::cos(placement.pitch_rad) * radial + std::sin(placement.pitch_rad) * Eigen::Vector3d::UnitZ());
            x = Eigen::Vector3d::UnitZ().cross(radial);
        } else {
            const double c = std::cos(profile.slope_rad);
            const double s = std::sin(profile.slope_rad);
            position = profile.radius * radial + placement.z * Eigen::Vector3d::UnitZ();
            z = -(c * radial + s * Eigen::Vector3d::UnitZ());
            x = -s * radial + c * Eigen::Vector3d::UnitZ();
        }
        break;
    }
    case GraspRegion::faces: {
        const Eigen::Vector3d normal = face_normal(placement.face);
        const int axis = static_cast<int>(placement.face) / 2;
        if (shape.primitive == PartPrimitive::box) {
            position = 0.5 * shape.size[axis] * normal;
        } else {
            position = 0.5 * shape.length * normal;
        }
        z = -normal;
        x = Eigen::Vector3d::Unit((axis + 1) % 3);
        break;
    }
    }
    geom::Pose pose = geom::Pose::Identity();
    pose.linear().col(0) = x;
    pose.linear().col(1) = z.cross(x);
    pose.linear().col(2) = z;
    pose.translation() = position;
    return pose;
}

double grasp_width_mm(const PartShape& shape, const GraspModel& grasp, const GraspPlacement& placement) {
    if (grasp.kind != GraspKind::pinch) {
        return 0.0;
    }
    if (grasp.region == GraspRegion::side) {
        return 2.0 * side_profile(shape, placement.z).value_or(SideProfile{}).radius;
    }
    return grasp.width_mm;
}

bool PartModel::dimension_matches(double nominal, double measured) const {
    return std::abs(measured - nominal) <= std::max(tolerance_mm, tolerance_rel * std::abs(nominal));
}

const PartModel* PartLibrary::find_name(std::string_view name) const {
    for (const PartModel& part : parts) {
        if (equal_ignoring_case(part.name, name)) {
            return &part;
        }
    }
    return nullptr;
}

const PartModel* PartLibrary::find_number(int number) const {
    for (const PartModel& part : parts) {
        if (part.number == number) {
            return &part;
        }
    }
    return nullptr;
}

const PartModel* PartLibrary::lookup(std::string_view token) const {
    if (token.empty()) {
        return nullptr;
    }
    // Names start with a letter, so a token of digits is a number.
    if (std::all_of(token.begin(), token.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        if (token.size() > 2) {
            return nullptr;
        }
        int number = 0;
        for (char c : token) {
            number = number * 10 + (c - '0');
        }
        return find_number(number);
    }
    return find_name(token);
}

PartModel parse_part_model(std::string_view text, const std::string& file, const GripperLibrary& grippers) {
    const toml::table document = parse_toml_string(text, file);
    ConfigTable root = ConfigTable::root(document, file);
    return read_part(root, file, grippers);
}

PartModel load_part_model(const std::filesystem::path& file, const GripperLibrary& grippers) {
    const toml::table document = parse_toml_file(file.string());
    ConfigTable root = ConfigTable::root(document, file.string());
    return read_part(root, file.string(), grippers);
}

PartLibrary load_part_library(const std::filesystem::path& dir, const GripperLibrary& grippers) {
    PartLibrary library;
    std::map<std::string, std::string> names;
    std::map<int, std::string> numbers;
    for (const auto& file : detail::model_files(dir, "part")) {
        PartModel part = load_part_model(file, grippers);
        if (const auto [it, added] = names.emplace(part.name, part.file); !added) {
            throw ConfigError(part.file + ": name: \"" + part.name + "\" is already the name of " + it->second);
        }
        if (const auto [it, added] = numbers.emplace(part.number, part.file); !added) {
            throw ConfigError(part.file + ": number: " + std::to_string(part.number) + " is already the number of " +
                              it->second);
        }
        library.parts.push_back(std::move(part));
    }
    std::sort(library.parts.begin(), library.parts.end(),
              [](const PartModel& a, const PartModel& b) { return a.name < b.name; });
    return library;
}

}  // namespace binlight::pick
