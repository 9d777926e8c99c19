#include "pick/collision.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace binlight::pick {

namespace {

constexpr int kPrismSides = 16;

struct AxisRange {
    double low = 0.0;  // tool z
    double high = 0.0;
};

// A piece whose tool-frame centre is (x, 0, z) and whose axes are the
// tool's, over `z` along tool z at the grasp: as a solid it reaches `back`
// further back for its approach path and grows by `grow` on every side. A
// piece of no size (a gripper without a body or palm) adds nothing.
void add_solid(GripperSolids& out, SolidKind kind, const geom::Pose& T_base_tool, double x, AxisRange z, double half_x,
               double half_y, double back, double grow) {
    if (out.count == kMaxGripperSolids || z.high <= z.low || half_x <= 0.0 || half_y <= 0.0) {
        return;
    }
    const AxisRange grown{z.low - back - grow, z.high + grow};
    GripperSolid& solid = out.solids[out.count++];
    solid.kind = kind;
    solid.T_base_solid = T_base_tool * Eigen::Translation3d(x, 0.0, 0.5 * (grown.low + grown.high));
    solid.half_extents = {half_x + grow, half_y + grow, 0.5 * (grown.high - grown.low)};
    const Eigen::Matrix3d R_solid_base = solid.T_base_solid.linear().transpose();
    solid.R_solid_base = R_solid_base.cast<float>();
    solid.t_solid_base = (-R_solid_base * solid.T_base_solid.translation()).cast<float>();
}

double solid_bound(const GripperSolid& solid) {
    return solid.kind == SolidKind::box ? solid.half_extents.norm()
                                        : std::hypot(solid.half_extents.x(), solid.half_extents.z());
}

bool inside(const GripperSolid& solid, const Eigen::Vector3f& p) {
    const Eigen::Vector3f q = solid.R_solid_base * p + solid.t_solid_base;
    const Eigen::Vector3f h = solid.half_extents.cast<float>();
    if (std::abs(q.z()) > h.z()) {
        return false;
    }
    if (solid.kind == SolidKind::cylinder) {
        return q.x() * q.x() + q.y() * q.y() <= h.x() * h.x();
    }
    return std::abs(q.x()) <= h.x() && std::abs(q.y()) <= h.y();
}

// --- Bin ---------------------------------------------------------------

// A solid as a convex polytope: a box exactly, a cylinder as the prism
// circumscribing it.
struct Polytope {
    std::array<Eigen::Vector3d, 2 * kPrismSides> vertices{};
    std::array<std::array<std::uint8_t, 2>, 3 * kPrismSides> edges{};
    std::size_t vertex_count = 0;
    std::size_t edge_count = 0;
};

void polytope_of(const GripperSolid& solid, Polytope& out) {
    const Eigen::Matrix3d& R = solid.T_base_solid.linear();
    const Eigen::Vector3d c = solid.T_base_solid.translation();
    const Eigen::Vector3d& h = solid.half_extents;
    out.vertex_count = 0;
    out.edge_count = 0;
    if (solid.kind == SolidKind::box) {
        for (int i = 0; i < 8; ++i) {
            const Eigen::Vector3d corner((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
            out.vertices[out.vertex_count++] = c + R * corner;
        }
        for (int i = 0; i < 8; ++i) {
            for (int bit = 1; bit < 8; bit <<= 1) {
                if ((i & bit) == 0) {
                    out.edges[out.edge_count++] = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i | bit)};
                }
            }
        }
        return;
    }
    // The circumscribed polygon's corners lie at r / cos(pi / n).
    const double corner = h.x() / std::cos(M_PI / kPrismSides);
    for (int end = 0; end < 2; ++end) {
        for (int k = 0; k < kPrismSides; ++k) {
            const double a = 2.0 * M_PI * k / kPrismSides;
            const Eigen::Vector3d local(corner * std::cos(a), corner * std::sin(a), end == 0 ? -h.z() : h.z());
            out.vertices[out.vertex_count++] = c + R * local;
        }
    }
    for (int k = 0; k < kPrismSides; ++k) {
        const auto next = static_cast<std::uint8_t>((k + 1) % kPrismSides);
        const auto here = static_cast<std::uint8_t>(k);
        out.edges[out.edge_count++] = {here, next};
        out.edges[out.edge_count++] = {static_cast<std::uint8_t>(here + kPrismSides),
                                       static_cast<std::uint8_t>(next + kPrismSides)};
        out.edges[out.edge_count++] = {here, static_cast<std::uint8_t>(here + kPrismSides)};
    }
}

// min over the solid of plane.distance, exact for both kinds.
double lowest_distance(const GripperSolid& solid, const BinPlane& plane) {
    const Eigen::Matrix3d& R = solid.T_base_solid.linear();
    const Eigen::Vector3d& h = solid.half_extents;
    const double centre = plane.distance(solid.T_base_solid.translation());
    const Eigen::Vector3d n_local = R.transpose() * plane.normal;
    if (solid.kind == SolidKind::box) {
        return centre - n_local.cwiseAbs().dot(h);
    }
    const double along = std::abs(n_local.z());
    return centre - along * h.z() - h.x() * std::sqrt(std::max(0.0, 1.0 - along * along));
}

// --- Parts: convex pieces and GJK ----------------------------------------

struct Convex {
    enum class Kind : std::uint8_t { box, cylinder, sphere, cone };
    Kind kind = Kind::box;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    // box: half extents; cylinder: radius, -, half length; sphere: radius;
    // cone: base radius, -, half length (base at -z, apex at +z).
    Eigen::Vector3d h = Eigen::Vector3d::Zero();

    Eigen::Vector3d support(const Eigen::Vector3d& d) const {
        const Eigen::Vector3d local = R.transpose() * d;
        switch (kind) {
        case Kind::box:
            return centre + R * Eigen::Vector3d(local.x() >= 0.0 ? h.x() : -h.x(), local.y() >= 0.0 ? h.y() : -h.y(),
                                                local.z() >= 0.0 ? h.z() : -h.z());
        case Kind::sphere:
            return centre + h.x() * d.normalized();
        case Kind::cylinder:
        case Kind::cone: {
            const double radial = std::hypot(local.x(), local.y());
            Eigen::Vector3d rim(0.0, 0.0, 0.0);
            if (radial > 1e-12) {
                rim.x() = h.x() * local.x() / radial;
                rim.y() = h.x() * local.y() / radial;
            }
            if (kind == Kind::cylinder) {
                rim.z() = local.z() >= 0.0 ? h.z() : -h.z();
                return centre + R * rim;
            }
            rim.z() = -h.z();
            const Eigen::Vector3d apex(0.0, 0.0, h.z());
            return centre + R * (apex.dot(local) > rim.dot(local) ? apex : rim);
        }
        }
        return centre;
    }
};

Convex convex_of(const GripperSolid& solid) {
    Convex c;
    c.kind = solid.kind == SolidKind::box ? Convex::Kind::box : Convex::Kind::cylinder;
    c.R = solid.T_base_solid.linear();
    c.centre = solid.T_base_solid.translation();
    c.h = solid.half_extents;
    return c;
}

// The segment of the simplex nearest the origin as a new search direction,
// for the line case of do_simplex.
bool line_case(std::array<Eigen::Vector3d, 4>& s, int& n, Eigen::Vector3d& d) {
    const Eigen::Vector3d a = s[n - 1];
    const Eigen::Vector3d b = s[n - 2];
    const Eigen::Vector3d ab = b - a;
    const Eigen::Vector3d ao = -a;
    if (ab.dot(ao) > 0.0) {
        d = ab.cross(ao).cross(ab);
        s[0] = b;
        s[1] = a;
        n = 2;
        // The origin on the segment: the shapes touch.
        return d.squaredNorm() <= 1e-20 * ab.squaredNorm() * ab.squaredNorm() * ao.squaredNorm();
    }
    s[0] = a;
    n = 1;
    d = ao;
    return false;
}

bool triangle_case(std::array<Eigen::Vector3d, 4>& s, int& n, Eigen::Vector3d& d) {
    const Eigen::Vector3d a = s[2];
    const Eigen::Vector3d b = s[1];
    const Eigen::Vector3d c = s[0];
    const Eigen::Vector3d ab = b - a;
    const Eigen::Vector3d ac = c - a;
    const Eigen::Vector3d ao = -a;
    const Eigen::Vector3d abc = ab.cross(ac);
    if (abc.cross(ac).dot(ao) > 0.0) {
        if (ac.dot(ao) > 0.0) {
            s[0] = c;
            s[1] = a;
            n = 2;
            d = ac.cross(ao).cross(ac);
            return false;
        }
        s[0] = b;
        s[1] = a;
        n = 2;
        return line_case(s, n, d);
    }
    if (ab.cross(abc).dot(ao) > 0.0) {
        s[0] = b;
        s[1] = a;
        n = 2;
        return line_case(s, n, d);
    }
    const double side = abc.dot(ao);
    if (std::abs(side) <= 1e-12 * abc.norm() * ao.norm()) {
        return true;  // the origin lies in the triangle
    }
    if (side > 0.0) {
        d = abc;  // keep the winding: abc faces the origin
    } else {
        s[0] = b;
        s[1] = c;
        d = -abc;
    }
    s[2] = a;
    n = 3;
    return false;
}

bool tetrahedron_case(std::array<Eigen::Vector3d, 4>& s, int& n, Eigen::Vector3d& d) {
    const Eigen::Vector3d a = s[3];
    const Eigen::Vector3d b = s[2];
    const Eigen::Vector3d c = s[1];
    const Eigen::Vector3d e = s[0];
    const Eigen::Vector3d ao = -a;
    // The winding kept by triangle_case makes these the outward normals of
    // the three faces that meet at the newest point.
    if ((b - a).cross(c - a).dot(ao) > 0.0) {
        s = {c, b, a, a};
        n = 3;
        return triangle_case(s, n, d);
    }
    if ((c - a).cross(e - a).dot(ao) > 0.0) {
        s = {e, c, a, a};
        n = 3;
        return triangle_case(s, n, d);
    }
    if ((e - a).cross(b - a).dot(ao) > 0.0) {
        s = {b, e, a, a};
        n = 3;
        return triangle_case(s, n, d);
    }
    return true;
}

// Boolean GJK (Gilbert, Johnson, Keerthi 1988, in the form of the
// simplex-case walk): whether the origin lies in the Minkowski difference
// A - B. Undecided after the iteration limit (only near touching) counts as
// a collision, the safe answer.
bool intersect(const Convex& a, const Convex& b) {
    const auto support = [&](const Eigen::Vector3d& dir) { return Eigen::Vector3d(a.support(dir) - b.support(-dir)); };
    Eigen::Vector3d d = a.centre - b.centre;
    if (d.squaredNorm() < 1e-18) {
        return true;  // both centres lie inside their shapes
    }
    std::array<Eigen::Vector3d, 4> s{};
    s[0] = support(d);
    int n = 1;
    d = -s[0];
    for (int iteration = 0; iteration < 64; ++iteration) {
        const double length = d.norm();
        if (length < 1e-12) {
            return true;
        }
        d /= length;
        const Eigen::Vector3d p = support(d);
        if (p.dot(d) < 0.0) {
            return false;  // d separates the shapes
        }
        s[n++] = p;
        bool contains = false;
        if (n == 2) {
            contains = line_case(s, n, d);
        } else if (n == 3) {
            contains = triangle_case(s, n, d);
        } else {
            contains = tetrahedron_case(s, n, d);
        }
        if (contains) {
            return true;
        }
    }
    return true;
}

template <typename Visit>
void for_each_piece(const DetectedPart& part, Visit&& visit) {
    const PartShape& shape = part.shape;
    Convex piece;
    piece.R = part.T_base_part.linear();
    piece.centre = part.T_base_part.translation();
    switch (shape.primitive) {
    case PartPrimitive::box:
        piece.kind = Convex::Kind::box;
        piece.h = 0.5 * shape.size;
        visit(piece);
        return;
    case PartPrimitive::sphere:
        piece.kind = Convex::Kind::sphere;
        piece.h = Eigen::Vector3d::Constant(shape.radius);
        visit(piece);
        return;
    case PartPrimitive::cylinder:
    case PartPrimitive::cone:
        piece.kind = shape.primitive == PartPrimitive::cone ? Convex::Kind::cone : Convex::Kind::cylinder;
        piece.h = {shape.radius, shape.radius, 0.5 * shape.length};
        visit(piece);
        return;
    case PartPrimitive::shaft:
        piece.kind = Convex::Kind::cylinder;
        for (std::size_t i = 0; i < shape.section_count; ++i) {
            const AxisSpan span = shaft_section_span(shape, i);
            piece.centre = part.T_base_part * Eigen::Vector3d(0.0, 0.0, 0.5 * (span.begin + span.end));
            piece.h = {shape.sections[i].radius, shape.sections[i].radius, 0.5 * shape.sections[i].length};
            if (visit(piece)) {
                return;
            }
        }
        return;
    }
}

}  // namespace

double approach_opening_mm(const GripperModel& gripper, double width_mm) {
    const ParallelGeometry& p = gripper.parallel;
    return std::clamp(width_mm + 2.0 * p.open_clearance_mm, p.opening_min_mm, p.opening_max_mm);
}

GripperSolids gripper_solids(const GripperModel& gripper, const geom::Pose& T_base_tool,
                             const GripperSolidParams& params) {
    GripperSolids out;
    out.T_base_tool = T_base_tool;
    const double c = params.clearance_mm;
    const double back = params.approach_mm;
    if (gripper.kind == GripperKind::suction) {
        const SuctionGeometry& s = gripper.suction;
        add_solid(out, SolidKind::cylinder, T_base_tool, 0.0, {-s.cup_height_mm, 0.0}, s.cup_radius_mm, s.cup_radius_mm,
                  back, c);
        add_solid(out, SolidKind::cylinder, T_base_tool, 0.0, {-s.cup_height_mm - s.body_length_mm, -s.cup_height_mm},
                  s.body_radius_mm, s.body_radius_mm, back, c);
    } else {
        const ParallelGeometry& p = gripper.parallel;
        const double opening = std::clamp(params.opening_mm, p.opening_min_mm, p.opening_max_mm);
        const double finger_x = 0.5 * (opening + p.finger_thickness_mm);
        const double finger_top = p.tip_depth_mm - p.finger_length_mm;
        for (double side : {-1.0, 1.0}) {
            add_solid(out, SolidKind::box, T_base_tool, side * finger_x, {finger_top, p.tip_depth_mm},
                      0.5 * p.finger_thickness_mm, 0.5 * p.finger_width_mm, back, c);
        }
        add_solid(out, SolidKind::box, T_base_tool, 0.0, {finger_top - p.palm_size_mm.z(), finger_top},
                  0.5 * p.palm_size_mm.x(), 0.5 * p.palm_size_mm.y(), back, c);
    }
    const Eigen::Matrix3d R_tool_base = T_base_tool.linear().transpose();
    out.R_tool_base = R_tool_base.cast<float>();
    out.t_tool_base = (-R_tool_base * T_base_tool.translation()).cast<float>();
    Eigen::Vector3d box_min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d box_max = -box_min;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < out.count; ++i) {
        const GripperSolid& solid = out.solids[i];
        centre += solid.T_base_solid.translation();
        // Each solid's own box, turned into the tool frame: its half-width
        // along each tool axis is |R| h.
        const Eigen::Matrix3d R_tool_solid = R_tool_base * solid.T_base_solid.linear();
        const Eigen::Vector3d c_tool = R_tool_base * (solid.T_base_solid.translation() - T_base_tool.translation());
        const Eigen::Vector3d reach = R_tool_solid.cwiseAbs() * solid.half_extents;
        box_min = box_min.cwiseMin(c_tool - reach);
        box_max = box_max.cwiseMax(c_tool + reach);
    }
    if (out.count > 0) {
        // Float rounding of the per-point transform must not reject a point
        // the exact test keeps.
        constexpr double kSlackMm = 1e-3;
        out.tool_box_min = (box_min.array() - kSlackMm).matrix().cast<float>();
        out.tool_box_max = (box_max.array() + kSlackMm).matrix().cast<float>();
    }
    out.bound_centre = out.count > 0 ? Eigen::Vector3d(centre / static_cast<double>(out.count)) : centre;
    for (std::size_t i = 0; i < out.count; ++i) {
        const GripperSolid& solid = out.solids[i];
        out.bound_radius = std::max(out.bound_radius,
                                    (solid.T_base_solid.translation() - out.bound_centre).norm() + solid_bound(solid));
    }
    return out;
}

ContactIgnore contact_ignore(const GripperModel& gripper, const GripperSolidParams& params) {
    ContactIgnore ignore;
    if (gripper.kind == GripperKind::suction) {
        ignore.radius_mm = gripper.suction.cup_radius_mm + params.clearance_mm;
        ignore.margin_mm = gripper.suction.bellows_compliance_mm;
    }
    return ignore;
}

std::size_t count_points_in_gripper(const GripperSolids& solids, std::span<const cloud::Point3f> points,
                                    const ContactIgnore& ignore) {
    const auto ignore_radius_sq = static_cast<float>(ignore.radius_mm * ignore.radius_mm);
    const auto ignore_from = static_cast<float>(-ignore.margin_mm);
    const Eigen::Matrix3f& R_tool = solids.R_tool_base;
    const Eigen::Vector3f& t_tool = solids.t_tool_base;
    std::size_t count = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const cloud::Point3f& point = points[i];
        if (!point.valid() || (i < ignore.mask.size() && ignore.mask[i] != 0)) {
            continue;
        }
        const Eigen::Vector3f p(point.x, point.y, point.z);
        const Eigen::Vector3f q = R_tool * p + t_tool;
        if ((q.array() < solids.tool_box_min.array()).any() || (q.array() > solids.tool_box_max.array()).any()) {
            continue;
        }
        if (ignore_radius_sq > 0.0f && q.z() > ignore_from && q.x() * q.x() + q.y() * q.y() <= ignore_radius_sq) {
            continue;
        }
        for (std::size_t s = 0; s < solids.count; ++s) {
            if (inside(solids.solids[s], p)) {
                ++count;
                break;
            }
        }
    }
    return count;
}

BinPlanes bin_planes(const cloud::BinGeometry& bin) {
    const Eigen::Matrix3d& R = bin.T_base_bin.linear();
    const Eigen::Vector3d origin = bin.T_base_bin.translation();
    BinPlanes planes;
    planes.floor.normal = R.col(2);
    planes.floor.offset = planes.floor.normal.dot(origin);
    const std::array<double, 2> half{0.5 * bin.inner_x, 0.5 * bin.inner_y};
    for (int axis = 0; axis < 2; ++axis) {
        for (int side = 0; side < 2; ++side) {
            const double sign = side == 0 ? 1.0 : -1.0;
            BinPlane& wall = planes.walls[static_cast<std::size_t>(2 * axis + side)];
            wall.normal = -sign * R.col(axis);  // inwards, away from the wall at sign * half
            wall.offset = wall.normal.dot(origin + sign * half[static_cast<std::size_t>(axis)] * R.col(axis));
        }
    }
    planes.wall_height_mm = bin.wall_height;
    return planes;
}

BinContact gripper_hits_bin(const GripperSolids& solids, const BinPlanes& bin) {
    for (std::size_t i = 0; i < solids.count; ++i) {
        if (lowest_distance(solids.solids[i], bin.floor) < 0.0) {
            return BinContact::floor;
        }
    }
    Polytope poly;
    for (std::size_t i = 0; i < solids.count; ++i) {
        const GripperSolid& solid = solids.solids[i];
        if (lowest_distance(solid, bin.floor) > bin.wall_height_mm) {
            continue;  // wholly above the walls
        }
        polytope_of(solid, poly);
        std::array<double, 2 * kPrismSides> height{};
        for (std::size_t v = 0; v < poly.vertex_count; ++v) {
            height[v] = bin.floor.distance(poly.vertices[v]);
        }
        // The part of the polytope below the walls' top is the hull of its
        // vertices there and of its edges' crossings of the top plane; a
        // linear function is least at one of those points.
        for (const BinPlane& wall : bin.walls) {
            double lowest = std::numeric_limits<double>::infinity();
            for (std::size_t v = 0; v < poly.vertex_count; ++v) {
                if (height[v] <= bin.wall_height_mm) {
                    lowest = std::min(lowest, wall.distance(poly.vertices[v]));
                }
            }
            for (std::size_t e = 0; e < poly.edge_count; ++e) {
                const std::size_t v0 = poly.edges[e][0];
                const std::size_t v1 = poly.edges[e][1];
                const double h0 = height[v0] - bin.wall_height_mm;
                const double h1 = height[v1] - bin.wall_height_mm;
                if ((h0 < 0.0) != (h1 < 0.0)) {
                    const double t = h0 / (h0 - h1);
                    lowest = std::min(lowest,
                                      wall.distance(poly.vertices[v0] + t * (poly.vertices[v1] - poly.vertices[v0])));
                }
            }
            if (lowest < 0.0) {
                return BinContact::wall;
            }
        }
    }
    return BinContact::none;
}

std::optional<std::size_t> first_colliding_part(const GripperSolids& solids, std::span<const DetectedPart> parts,
                                                std::optional<std::size_t> target) {
    for (std::size_t i = 0; i < parts.size(); ++i) {
        if (target && *target == i) {
            continue;
        }
        const DetectedPart& part = parts[i];
        const double reach = solids.bound_radius + part.shape.bounding_radius();
        if ((part.T_base_part.translation() - solids.bound_centre).squaredNorm() > reach * reach) {
            continue;
        }
        for (std::size_t s = 0; s < solids.count; ++s) {
            const Convex solid = convex_of(solids.solids[s]);
            bool hit = false;
            for_each_piece(part, [&](const Convex& piece) {
                hit = intersect(solid, piece);
                return hit;
            });
            if (hit) {
                return i;
            }
        }
    }
    return std::nullopt;
}

double approach_angle_deg(const geom::Pose& T_base_tool) {
    const double down = -T_base_tool.linear().col(2).z();
    return std::acos(std::clamp(down, -1.0, 1.0)) * 180.0 / M_PI;
}

bool within_approach_angle(const GripperModel& gripper, const geom::Pose& T_base_tool) {
    return approach_angle_deg(T_base_tool) <= gripper.max_approach_angle_deg;
}

}  // namespace binlight::pick
