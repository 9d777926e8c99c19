#pragma once
// The primitive a part is, with its dimensions, in the part frame of
// docs/capture-format.md ("Part frames and dims, per type"):
//   box       origin at the centre, size x/y/z along part x/y/z
//   cylinder  axis = part z, origin at the axis midpoint, ends at z = +-length/2
//   sphere    origin at the centre
//   cone      axis = part z from base to apex, origin at the axis midpoint:
//             base disc at z = -length/2, apex at z = +length/2
//   shaft     coaxial [radius, length] sections along z from the -z end,
//             origin at the midpoint of the whole axis
// Fixed size (no heap), so detections on the cycle path can carry one.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include <Eigen/Core>

namespace binlight::pick {

enum class PartPrimitive : std::uint8_t { box, cylinder, sphere, cone, shaft };

const char* primitive_name(PartPrimitive primitive);

inline constexpr std::size_t kMaxShaftSections = 16;

// One coaxial section of a shaft, listed from the part's -z end.
struct ShaftSection {
    double radius = 0.0;
    double length = 0.0;
};

struct PartShape {
    PartPrimitive primitive = PartPrimitive::box;
    Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: full edge lengths along x, y, z
    double radius = 0.0;                             // cylinder, sphere; cone: base radius
    double length = 0.0;                             // cylinder, cone (height); shaft: sum of the sections
    std::array<ShaftSection, kMaxShaftSections> sections{};
    std::size_t section_count = 0;

    static PartShape box(double size_x, double size_y, double size_z);
    static PartShape cylinder(double radius, double length);
    static PartShape sphere(double radius);
    static PartShape cone(double radius, double length);
    // 1 to kMaxShaftSections sections; more are an assertion failure.
    static PartShape shaft(std::span<const ShaftSection> sections);

    std::span<const ShaftSection> shaft_sections() const { return {sections.data(), section_count}; }
    // Radius of the smallest sphere about the part-frame origin holding the part.
    double bounding_radius() const;
    // Radius of the largest sphere about the part-frame origin inside the
    // part: two parts' origins are at least twice this apart.
    double inscribed_radius() const;
};

// The lateral surface of a solid of revolution (cylinder, cone, shaft) at
// height z on the part axis.
struct SideProfile {
    double radius = 0.0;
    // The outward normal is tilted from the radial direction towards +z by
    // this angle: 0 on a cylinder, atan(radius / length) on a cone.
    double slope_rad = 0.0;
    // Shaft: the section z lies in; 0 otherwise.
    std::size_t section = 0;
};

// Empty for a box or sphere, and for z outside the axis segment.
std::optional<SideProfile> side_profile(const PartShape& shape, double z);

// Where shaft section i spans along part z: [begin, end].
struct AxisSpan {
    double begin = 0.0;
    double end = 0.0;
};
AxisSpan shaft_section_span(const PartShape& shape, std::size_t section);

}  // namespace binlight::pick
