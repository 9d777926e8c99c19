#include "pick/part_shape.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace binlight::pick {

const char* primitive_name(PartPrimitive primitive) {
    switch (primitive) {
    case PartPrimitive::box:
        return "box";
    case PartPrimitive::cylinder:
        return "cylinder";
    case PartPrimitive::sphere:
        return "sphere";
    case PartPrimitive::cone:
        return "cone";
    case PartPrimitive::shaft:
        return "shaft";
    }
    return "box";
}

PartShape PartShape::box(double size_x, double size_y, double size_z) {
    PartShape shape;
    shape.primitive = PartPrimitive::box;
    shape.size = {size_x, size_y, size_z};
    return shape;
}

PartShape PartShape::cylinder(double radius, double length) {
    PartShape shape;
    shape.primitive = PartPrimitive::cylinder;
    shape.radius = radius;
    shape.length = length;
    return shape;
}

PartShape PartShape::sphere(double radius) {
    PartShape shape;
    shape.primitive = PartPrimitive::sphere;
    shape.radius = radius;
    return shape;
}

PartShape PartShape::cone(double radius, double length) {
    PartShape shape;
    shape.primitive = PartPrimitive::cone;
    shape.radius = radius;
    shape.length = length;
    return shape;
}

PartShape PartShape::shaft(std::span<const ShaftSection> sections) {
    assert(!sections.empty() && sections.size() <= kMaxShaftSections);
    PartShape shape;
    shape.primitive = PartPrimitive::shaft;
    shape.section_count = std::min(sections.size(), kMaxShaftSections);
    for (std::size_t i = 0; i < shape.section_count; ++i) {
        shape.sections[i] = sections[i];
        shape.length += sections[i].length;
        shape.radius = std::max(shape.radius, sections[i].radius);
    }
    return shape;
}

double PartShape::bounding_radius() const {
    switch (primitive) {
    case PartPrimitive::box:
        return 0.5 * size.norm();
    case PartPrimitive::sphere:
        return radius;
    case PartPrimitive::cylinder:
    case PartPrimitive::cone:
        return std::hypot(radius, 0.5 * length);
    case PartPrimitive::shaft: {
        double bound = 0.0;
        for (std::size_t i = 0; i < section_count; ++i) {
            const AxisSpan span = shaft_section_span(*this, i);
            const double far_end = std::max(std::abs(span.begin), std::abs(span.end));
            bound = std::max(bound, std::hypot(sections[i].radius, far_end));
        }
        return bound;
    }
    }
    return 0.0;
}

double PartShape::inscribed_radius() const {
    switch (primitive) {
    case PartPrimitive::box:
        return 0.5 * size.minCoeff();
    case PartPrimitive::sphere:
        return radius;
    case PartPrimitive::cylinder:
        return std::min(radius, 0.5 * length);
    case PartPrimitive::cone:
        // The origin is half the height from the apex: the side passes at
        // that height times the sine of the half-angle.
        return std::min(0.5 * length * std::sin(std::atan2(radius, length)), 0.5 * length);
    case PartPrimitive::shaft: {
        // The nearest of the end faces and each section's side, the side
        // measured from the nearest point of the section's span.
        double inside = 0.5 * length;
        for (std::size_t i = 0; i < section_count; ++i) {
            const AxisSpan span = shaft_section_span(*this, i);
            const double along = span.begin > 0.0 ? span.begin : span.end < 0.0 ? -span.end : 0.0;
            inside = std::min(inside, std::hypot(sections[i].radius, along));
        }
        return inside;
    }
    }
    return 0.0;
}

AxisSpan shaft_section_span(const PartShape& shape, std::size_t section) {
    double begin = -0.5 * shape.length;
    for (std::size_t i = 0; i < section && i < shape.section_count; ++i) {
        begin += shape.sections[i].length;
    }
    return {begin, begin + shape.sections[std::min(section, kMaxShaftSections - 1)].length};
}

std::optional<SideProfile> side_profile(const PartShape& shape, double z) {
    const double half = 0.5 * shape.length;
    if (z < -half || z > half) {
        return std::nullopt;
    }
    switch (shape.primitive) {
    case PartPrimitive::cylinder:
        return SideProfile{.radius = shape.radius, .slope_rad = 0.0, .section = 0};
    case PartPrimitive::cone:
        // The radius shrinks linearly from the base (z = -half) to the apex.
        return SideProfile{.radius = shape.radius * (half - z) / shape.length,
                           .slope_rad = std::atan2(shape.radius, shape.length),
                           .section = 0};
    case PartPrimitive::shaft:
        for (std::size_t i = 0; i < shape.section_count; ++i) {
            const AxisSpan span = shaft_section_span(shape, i);
            if (z <= span.end || i + 1 == shape.section_count) {
                return SideProfile{.radius = shape.sections[i].radius, .slope_rad = 0.0, .section = i};
            }
        }
        return std::nullopt;
    case PartPrimitive::box:
    case PartPrimitive::sphere:
        return std::nullopt;
    }
    return std::nullopt;
}

}  // namespace binlight::pick
