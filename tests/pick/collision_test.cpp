// The gripper collision check against known answers: points just inside and
// outside the cup and the body, the contact region left out, a swept path
// meeting a point above the part, a cup pressed into a wall and the floor,
// fingers meeting a neighbouring cylinder at a face and at an edge, other
// primitives, the exact convex test held against brute-force separating
// directions, and no allocation on the cycle path.

#include "pick/collision.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "drivers/sim/solid.hpp"
#include "support/allocation_counter.hpp"

namespace binlight::pick {
namespace {

GripperModel cup20() {
    GripperModel g;
    g.name = "cup20";
    g.kind = GripperKind::suction;
    g.max_approach_angle_deg = 45.0;
    g.suction = {.cup_radius_mm = 10.0,
                 .cup_height_mm = 12.0,
                 .bellows_compliance_mm = 5.0,
                 .body_radius_mm = 14.0,
                 .body_length_mm = 120.0,
                 .max_tilt_deg = 20.0,
                 .min_patch_radius_mm = 8.0};
    return g;
}

GripperModel jaws40() {
    GripperModel g;
    g.name = "jaws40";
    g.kind = GripperKind::parallel;
    g.max_approach_angle_deg = 30.0;
    g.parallel = {.finger_width_mm = 10.0,
                  .finger_thickness_mm = 6.0,
                  .finger_length_mm = 40.0,
                  .opening_min_mm = 2.0,
                  .opening_max_mm = 40.0,
                  .palm_size_mm = {64.0, 24.0, 30.0},
                  .tip_depth_mm = 4.0,
                  .open_clearance_mm = 4.0};
    return g;
}

// A tool at `tcp` whose z is `approach` (unit), x as near base x as can be.
geom::Pose tool_at(const Eigen::Vector3d& tcp, const Eigen::Vector3d& approach) {
    Eigen::Vector3d x = Eigen::Vector3d::UnitX() - approach.x() * approach;
    if (x.norm() < 1e-6) {
        x = Eigen::Vector3d::UnitY() - approach.y() * approach;
    }
    x.normalize();
    geom::Pose pose = geom::Pose::Identity();
    pose.linear() << x, approach.cross(x), approach;
    pose.translation() = tcp;
    return pose;
}

geom::Pose down_at(const Eigen::Vector3d& tcp) {
    return tool_at(tcp, -Eigen::Vector3d::UnitZ());
}

cloud::Point3f point(double x, double y, double z) {
    return {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)};
}

std::size_t count_one(const GripperSolids& solids, double x, double y, double z, const ContactIgnore& ignore = {}) {
    const cloud::Point3f p = point(x, y, z);
    return count_points_in_gripper(solids, std::span<const cloud::Point3f>(&p, 1), ignore);
}

// A part whose z axis is `axis` (unit), centred at `centre`.
DetectedPart part_along(const PartShape& shape, const Eigen::Vector3d& centre, const Eigen::Vector3d& axis) {
    DetectedPart part;
    part.shape = shape;
    part.T_base_part.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
    part.T_base_part.translation() = centre;
    return part;
}

TEST(GripperSolids, SuctionCupAndBodyPointByPoint) {
    // Cup: r 10 over 0..12 above the TCP; body: r 14 over 12..132.
    const GripperSolids exact = gripper_solids(cup20(), down_at({0, 0, 0}), {.clearance_mm = 0.0});
    EXPECT_EQ(exact.count, 2u);
    EXPECT_EQ(count_one(exact, 9.99, 0.0, 6.0), 1u);
    EXPECT_EQ(count_one(exact, 10.01, 0.0, 6.0), 0u);
    EXPECT_EQ(count_one(exact, 7.07, 7.07, 6.0), 1u);  // r = 9.998
    EXPECT_EQ(count_one(exact, 7.08, 7.08, 6.0), 0u);  // r = 10.013
    EXPECT_EQ(count_one(exact, 0.0, 0.0, -0.01), 0u);  // past the lip, in the part
    EXPECT_EQ(count_one(exact, 0.0, 0.0, 0.01), 1u);
    EXPECT_EQ(count_one(exact, 12.0, 0.0, 11.99), 0u);  // beside the cup, under the body
    EXPECT_EQ(count_one(exact, 12.0, 0.0, 12.01), 1u);
    EXPECT_EQ(count_one(exact, 13.99, 0.0, 100.0), 1u);
    EXPECT_EQ(count_one(exact, 14.01, 0.0, 100.0), 0u);
    EXPECT_EQ(count_one(exact, 0.0, 0.0, 131.99), 1u);
    EXPECT_EQ(count_one(exact, 0.0, 0.0, 132.01), 0u);

    const GripperSolids grown = gripper_solids(cup20(), down_at({0, 0, 0}), {.clearance_mm = 1.0});
    EXPECT_EQ(count_one(grown, 10.9, 0.0, 6.0), 1u);
    EXPECT_EQ(count_one(grown, 11.1, 0.0, 6.0), 0u);
    EXPECT_EQ(count_one(grown, 0.0, 0.0, -0.9), 1u);
    EXPECT_EQ(count_one(grown, 0.0, 0.0, -1.1), 0u);

    const float nan = std::numeric_limits<float>::quiet_NaN();
    const cloud::Point3f missing{nan, nan, nan};
    EXPECT_EQ(count_points_in_gripper(grown, std::span<const cloud::Point3f>(&missing, 1)), 0u);
}

TEST(GripperSolids, TheContactRegionAndAMaskAreLeftOut) {
    const GripperSolidParams params{.clearance_mm = 1.0};
    const GripperSolids solids = gripper_solids(cup20(), down_at({5, 5, 20}), params);
    const ContactIgnore ignore = contact_ignore(cup20(), params);
    EXPECT_DOUBLE_EQ(ignore.radius_mm, 11.0);
    EXPECT_DOUBLE_EQ(ignore.margin_mm, 5.0);
    // The target's surface under the lip, up to the bellows' compliance
    // above the contact plane: not obstacles.
    const std::vector<cloud::Point3f> points{point(5, 5, 22), point(15.5, 5, 24.9), point(5, 5, 19.5), point(5, 5, 26),
                                             point(5, 16.5, 22)};
    EXPECT_EQ(count_points_in_gripper(solids, points), 4u);
    EXPECT_EQ(count_points_in_gripper(solids, points, ignore), 1u);  // only the one 6 mm above the contact
    const std::vector<std::uint8_t> mask{0, 0, 0, 1, 0};
    EXPECT_EQ(count_points_in_gripper(solids, points, {.mask = mask}), 3u);
    ContactIgnore both = ignore;
    both.mask = mask;
    EXPECT_EQ(count_points_in_gripper(solids, points, both), 0u);
    EXPECT_TRUE(contact_ignore(jaws40(), params).radius_mm == 0.0);
}

TEST(GripperSolids, TheApproachPathMeetsAPointAboveThePart) {
    // Tilted 30 degrees: the point lies on the path 150 mm back along the
    // tool axis, above the body's end (133 mm with clearance).
    const Eigen::Vector3d approach(std::sin(M_PI / 6), 0.0, -std::cos(M_PI / 6));
    const geom::Pose tool = tool_at({10, 20, 30}, approach);
    const Eigen::Vector3d above = tool.translation() - 150.0 * approach;
    const Eigen::Vector3d beside = above + 16.0 * tool.linear().col(1);
    const GripperSolids at_grasp = gripper_solids(cup20(), tool, {.approach_mm = 0.0, .clearance_mm = 1.0});
    const GripperSolids with_path = gripper_solids(cup20(), tool, {.approach_mm = 60.0, .clearance_mm = 1.0});
    EXPECT_EQ(count_one(at_grasp, above.x(), above.y(), above.z()), 0u);
    EXPECT_EQ(count_one(with_path, above.x(), above.y(), above.z()), 1u);
    EXPECT_EQ(count_one(with_path, beside.x(), beside.y(), beside.z()), 0u);  // body radius 15
}

TEST(GripperSolids, ParallelFingersAndPalm) {
    // Opening 24: fingers at |x| in [12, 18], |y| <= 5, 4 below the TCP to
    // 36 above; the palm 36..66 above, |x| <= 32, |y| <= 12.
    const GripperSolids s = gripper_solids(jaws40(), down_at({0, 0, 0}), {.opening_mm = 24.0, .clearance_mm = 0.0});
    EXPECT_EQ(s.count, 3u);
    EXPECT_EQ(count_one(s, 0.0, 0.0, 0.0), 0u);  // between the fingers
    EXPECT_EQ(count_one(s, 12.01, 4.99, -3.99), 1u);
    EXPECT_EQ(count_one(s, -17.99, -4.99, 35.0), 1u);
    EXPECT_EQ(count_one(s, 11.99, 0.0, 0.0), 0u);
    EXPECT_EQ(count_one(s, 18.01, 0.0, 0.0), 0u);
    EXPECT_EQ(count_one(s, 15.0, 5.01, 0.0), 0u);
    EXPECT_EQ(count_one(s, 15.0, 0.0, -4.01), 0u);
    EXPECT_EQ(count_one(s, 31.99, 11.99, 36.01), 1u);
    EXPECT_EQ(count_one(s, 0.0, 0.0, 65.99), 1u);
    EXPECT_EQ(count_one(s, 0.0, 0.0, 66.01), 0u);
    EXPECT_DOUBLE_EQ(approach_opening_mm(jaws40(), 16.0), 24.0);
    EXPECT_DOUBLE_EQ(approach_opening_mm(jaws40(), 39.0), 40.0);  // clamped to the range
    const GripperSolids wide = gripper_solids(jaws40(), down_at({0, 0, 0}), {.opening_mm = 90.0});
    EXPECT_EQ(count_one(wide, 20.5, 0.0, 0.0), 1u);  // clamped to 40: finger over 20..26 (+1 clearance)
}

TEST(GripperSolids, APieceOfNoSizeIsNoSolid) {
    GripperModel bare_cup = cup20();
    bare_cup.suction.body_radius_mm = 0.0;
    EXPECT_EQ(gripper_solids(bare_cup, down_at({0, 0, 0}), {.clearance_mm = 1.0}).count, 1u);
    GripperModel no_palm = jaws40();
    no_palm.parallel.palm_size_mm.z() = 0.0;
    const GripperSolids fingers = gripper_solids(no_palm, down_at({0, 0, 0}), {.opening_mm = 24.0});
    EXPECT_EQ(fingers.count, 2u);
    EXPECT_EQ(count_one(fingers, 0.0, 0.0, 36.5), 0u);
}

TEST(BinCheck, ASuctionToolPointingIntoAWall) {
    const BinPlanes bin = bin_planes({.inner_x = 320.0, .inner_y = 240.0, .wall_height = 150.0});
    const GripperModel cup = cup20();
    const GripperSolidParams p{.clearance_mm = 1.0};
    // Horizontal, into the +x wall at x = 160: the cup's front is 1 mm past the TCP.
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup, tool_at({158.5, 0, 60}, Eigen::Vector3d::UnitX()), p), bin),
              BinContact::none);
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup, tool_at({159.5, 0, 60}, Eigen::Vector3d::UnitX()), p), bin),
              BinContact::wall);
    // Vertical beside the +y wall (y = 120): the body (r 15 grown) reaches it.
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup, down_at({0, 104.5, 30}), p), bin), BinContact::none);
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup, down_at({0, 105.5, 30}), p), bin), BinContact::wall);
    // Tilted 45 degrees towards the -x wall from the middle of the bin: the
    // body crosses it below its top.
    const Eigen::Vector3d tilted(std::sqrt(0.5), 0.0, -std::sqrt(0.5));
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup, tool_at({-100, 0, 20}, tilted), p), bin), BinContact::wall);
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup, tool_at({60, 0, 20}, tilted), p), bin), BinContact::none);
    // The floor: the grown lip 1 mm below the TCP.
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup, down_at({0, 0, 0.9}), p), bin), BinContact::floor);
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup, down_at({0, 0, 1.1}), p), bin), BinContact::none);
}

TEST(BinCheck, WallsCountOnlyBelowTheirTop) {
    const BinPlanes bin = bin_planes({.inner_x = 320.0, .inner_y = 240.0, .wall_height = 150.0});
    const GripperSolidParams p{.clearance_mm = 1.0};
    // Over the +x wall (x = 160), cup r 11 reaching x = 163: a hit while any
    // of the cup is below the wall's top.
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup20(), down_at({152, 0, 150.5}), p), bin), BinContact::wall);
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup20(), down_at({152, 0, 151.5}), p), bin), BinContact::none);
    EXPECT_EQ(gripper_hits_bin(gripper_solids(cup20(), down_at({152, 0, 400}), p), bin), BinContact::none);
}

TEST(BinCheck, AMovedBinGivesTheSameAnswers) {
    // The same scenes in a bin turned 30 degrees and moved: its planes
    // follow, whether from BinGeometry or written down as if found in data.
    geom::Pose T_base_bin = geom::Pose::Identity();
    T_base_bin.linear() = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T_base_bin.translation() = Eigen::Vector3d(600.0, -40.0, 50.0);
    const BinPlanes bin =
        bin_planes({.T_base_bin = T_base_bin, .inner_x = 320.0, .inner_y = 240.0, .wall_height = 150.0});
    BinPlanes found;
    found.floor = {.normal = Eigen::Vector3d::UnitZ(), .offset = 50.0};
    const Eigen::Vector3d ex = T_base_bin.linear().col(0);
    const Eigen::Vector3d ey = T_base_bin.linear().col(1);
    const Eigen::Vector3d c = T_base_bin.translation();
    found.walls = {BinPlane{-ex, -ex.dot(c + 160.0 * ex)}, BinPlane{ex, ex.dot(c - 160.0 * ex)},
                   BinPlane{-ey, -ey.dot(c + 120.0 * ey)}, BinPlane{ey, ey.dot(c - 120.0 * ey)}};
    found.wall_height_mm = 150.0;
    const GripperSolidParams p{.clearance_mm = 1.0};
    for (const BinPlanes* planes : std::array<const BinPlanes*, 2>{&bin, &found}) {
        const auto in_bin = [&](const Eigen::Vector3d& tcp, const Eigen::Vector3d& approach) {
            return gripper_hits_bin(
                gripper_solids(cup20(), tool_at(T_base_bin * tcp, T_base_bin.linear() * approach), p), *planes);
        };
        EXPECT_EQ(in_bin({158.5, 0, 60}, Eigen::Vector3d::UnitX()), BinContact::none);
        EXPECT_EQ(in_bin({159.5, 0, 60}, Eigen::Vector3d::UnitX()), BinContact::wall);
        EXPECT_EQ(in_bin({0, -105.5, 30}, -Eigen::Vector3d::UnitZ()), BinContact::wall);
        EXPECT_EQ(in_bin({0, 0, 0.9}, -Eigen::Vector3d::UnitZ()), BinContact::floor);
        EXPECT_EQ(in_bin({0, 0, 1.1}, -Eigen::Vector3d::UnitZ()), BinContact::none);
    }
}

TEST(PartCheck, AFingerMeetsANeighbouringCylinder) {
    // Fingers over |x| in [12, 18], |y| <= 5, base z -4..36 (see above).
    const GripperSolids s = gripper_solids(jaws40(), down_at({0, 0, 0}), {.opening_mm = 24.0, .clearance_mm = 0.0});
    const PartShape pin = PartShape::cylinder(8.0, 50.0);
    const Eigen::Vector3d along_y = Eigen::Vector3d::UnitY();
    const Eigen::Vector3d along_x = Eigen::Vector3d::UnitX();
    const std::vector<DetectedPart> beside{part_along(pin, {0, 0, 0}, along_y),  // the target, between the fingers
                                           part_along(pin, {26.5, 0, 10}, along_y)};
    EXPECT_EQ(first_colliding_part(s, beside, 0), std::nullopt);
    const std::vector<DetectedPart> touching{part_along(pin, {0, 0, 0}, along_y),
                                             part_along(pin, {25.5, 0, 10}, along_y)};
    EXPECT_EQ(first_colliding_part(s, touching, 0), std::optional<std::size_t>(1));
    EXPECT_EQ(first_colliding_part(s, std::span(touching).subspan(0, 1), 0), std::nullopt);
    // Under a fingertip, across it.
    EXPECT_EQ(first_colliding_part(s, std::vector{part_along(pin, {15, 0, -12.5}, along_x)}), std::nullopt);
    EXPECT_EQ(first_colliding_part(s, std::vector{part_along(pin, {15, 0, -11.5}, along_x)}),
              std::optional<std::size_t>(0));
    // At the finger's outer lower edge (x 18, z -4): 8.49 from the axis, then 7.78.
    EXPECT_EQ(first_colliding_part(s, std::vector{part_along(pin, {24, 0, -10}, along_y)}), std::nullopt);
    EXPECT_EQ(first_colliding_part(s, std::vector{part_along(pin, {23.5, 0, -9.5}, along_y)}),
              std::optional<std::size_t>(0));
}

TEST(PartCheck, OtherPrimitivesUnderTheCup) {
    // The cup: r 10 over z 0..12 above the TCP at the origin.
    const GripperSolids s = gripper_solids(cup20(), down_at({0, 0, 0}), {.clearance_mm = 0.0});
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    const auto hits = [&](const DetectedPart& part) {
        return first_colliding_part(s, std::span<const DetectedPart>(&part, 1)).has_value();
    };
    EXPECT_FALSE(hits(part_along(PartShape::sphere(15.0), {0, 0, -15.5}, up)));
    EXPECT_TRUE(hits(part_along(PartShape::sphere(15.0), {0, 0, -14.5}, up)));
    EXPECT_FALSE(hits(part_along(PartShape::sphere(15.0), {29.5, 0, 60}, up)));  // beside the body (r 14)
    EXPECT_TRUE(hits(part_along(PartShape::sphere(15.0), {28.5, 0, 60}, up)));
    EXPECT_FALSE(hits(part_along(PartShape::cone(15.0, 30.0), {0, 0, -15.5}, up)));  // apex up, 0.5 below
    EXPECT_TRUE(hits(part_along(PartShape::cone(15.0, 30.0), {0, 0, -14.5}, up)));
    EXPECT_FALSE(hits(part_along(PartShape::box(60, 40, 8), {0, 0, -4.5}, up)));
    EXPECT_TRUE(hits(part_along(PartShape::box(60, 40, 8), {0, 0, -3.5}, up)));
    // A bolt lying along x, axis 9 mm under the lip: its shank (r 6) stays
    // clear; its head (r 9.5) reaches 0.5 mm into the cup only where it is.
    const std::array<ShaftSection, 2> bolt_sections{ShaftSection{6.0, 40.0}, ShaftSection{9.5, 7.5}};
    const PartShape bolt = PartShape::shaft(bolt_sections);
    EXPECT_FALSE(hits(part_along(bolt, {0, 0, -9}, Eigen::Vector3d::UnitX())));        // head at x 16.25..23.75
    EXPECT_TRUE(hits(part_along(bolt, {-20.25, 0, -9}, Eigen::Vector3d::UnitX())));    // head at x -4..3.5
    EXPECT_FALSE(hits(part_along(bolt, {-20.25, 0, -10}, Eigen::Vector3d::UnitX())));  // head top 0.5 below
}

// Brute force: the largest gap min_B(d) - max_A(d) over unit directions d,
// from a sphere of directions refined by a shrinking local search. Positive:
// separated by that much (a lower bound on the true distance).
double best_gap(const sim::SolidShape& a, const geom::Pose& pose_a, const sim::SolidShape& b, const geom::Pose& pose_b,
                std::mt19937& random) {
    const auto gap = [&](const Eigen::Vector3d& d) {
        const double max_a = d.dot(pose_a.translation()) + sim::support(a, pose_a.linear().transpose() * d);
        const double min_b = d.dot(pose_b.translation()) - sim::support(b, -(pose_b.linear().transpose() * d));
        return min_b - max_a;
    };
    Eigen::Vector3d best_d = Eigen::Vector3d::UnitZ();
    double best = -std::numeric_limits<double>::infinity();
    constexpr int kDirections = 4000;
    for (int i = 0; i < kDirections; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / kDirections;
        const double phi = i * M_PI * (3.0 - std::sqrt(5.0));
        const Eigen::Vector3d d(std::sqrt(1.0 - z * z) * std::cos(phi), std::sqrt(1.0 - z * z) * std::sin(phi), z);
        if (const double g = gap(d); g > best) {
            best = g;
            best_d = d;
        }
    }
    std::normal_distribution<double> step(0.0, 1.0);
    for (double scale = 0.05; scale > 1e-6; scale *= 0.7) {
        for (int i = 0; i < 30; ++i) {
            const Eigen::Vector3d d =
                (best_d + scale * Eigen::Vector3d(step(random), step(random), step(random))).normalized();
            if (const double g = gap(d); g > best) {
                best = g;
                best_d = d;
            }
        }
    }
    return best;
}

sim::SolidShape sim_shape(const PartShape& shape) {
    switch (shape.primitive) {
    case PartPrimitive::box:
        return sim::SolidShape::box(shape.size.x(), shape.size.y(), shape.size.z());
    case PartPrimitive::sphere:
        return sim::SolidShape::sphere(shape.radius);
    case PartPrimitive::cone:
        return sim::SolidShape::cone(shape.radius, shape.length);
    default:
        return sim::SolidShape::cylinder(shape.radius, shape.length);
    }
}

TEST(PartCheck, AgreesWithBruteForceSeparatingDirections) {
    std::mt19937 random(11);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const auto random_rotation = [&] {
        return Eigen::Quaterniond(Eigen::Vector4d(unit(random), unit(random), unit(random), unit(random)).normalized())
            .toRotationMatrix();
    };
    const std::array<PartShape, 4> shapes{PartShape::box(30, 20, 8), PartShape::cylinder(8, 50), PartShape::sphere(15),
                                          PartShape::cone(15, 30)};
    int hits = 0;
    int misses = 0;
    int close_calls = 0;  // within 1 mm of touching
    for (int trial = 0; trial < 1000; ++trial) {
        const GripperModel gripper = trial % 2 == 0 ? cup20() : jaws40();
        const geom::Pose tool = tool_at(Eigen::Vector3d::Zero(), random_rotation().col(2));
        const GripperSolids solids = gripper_solids(gripper, tool, {.opening_mm = 20.0, .clearance_mm = 0.0});
        const std::size_t which = static_cast<std::size_t>(trial / 2) % solids.count;
        GripperSolids one = solids;
        one.solids[0] = solids.solids[which];
        one.count = 1;
        one.bound_centre = one.solids[0].T_base_solid.translation();
        one.bound_radius = 1e6;  // the prefilter is not under test here
        const GripperSolid& g = one.solids[0];
        const sim::SolidShape solid =
            g.kind == SolidKind::box
                ? sim::SolidShape::box(2 * g.half_extents.x(), 2 * g.half_extents.y(), 2 * g.half_extents.z())
                : sim::SolidShape::cylinder(g.half_extents.x(), 2 * g.half_extents.z());
        DetectedPart part;
        part.shape = shapes[static_cast<std::size_t>(trial) % shapes.size()];
        part.T_base_part.linear() = random_rotation();
        const Eigen::Vector3d offset(unit(random), unit(random), unit(random));
        part.T_base_part.translation() = g.T_base_solid * Eigen::Vector3d(g.half_extents.x() + 8.0 + 12.0 * offset.x(),
                                                                          g.half_extents.y() + 8.0 + 12.0 * offset.y(),
                                                                          g.half_extents.z() * offset.z());
        const bool collides = first_colliding_part(one, std::span<const DetectedPart>(&part, 1)).has_value();
        const double gap = best_gap(solid, g.T_base_solid, sim_shape(part.shape), part.T_base_part, random);
        close_calls += std::abs(gap) < 1.0 ? 1 : 0;
        if (collides) {
            ++hits;
            EXPECT_LE(gap, 1e-6) << "trial " << trial << ": a collision reported for shapes " << gap << " mm apart";
        } else {
            ++misses;
            EXPECT_GT(gap, -0.01) << "trial " << trial << ": no collision reported for shapes overlapping by " << -gap
                                  << " mm";
        }
    }
    EXPECT_GT(hits, 250);
    EXPECT_GT(misses, 250);
    EXPECT_GT(close_calls, 50);
    RecordProperty("close_calls", close_calls);
    RecordProperty("hits", hits);
    RecordProperty("misses", misses);
}

TEST(Reach, ApproachAngleFromStraightDown) {
    EXPECT_NEAR(approach_angle_deg(down_at({1, 2, 3})), 0.0, 1e-9);
    const Eigen::Vector3d thirty(std::sin(M_PI / 6), 0.0, -std::cos(M_PI / 6));
    EXPECT_NEAR(approach_angle_deg(tool_at({0, 0, 0}, thirty)), 30.0, 1e-9);
    EXPECT_NEAR(approach_angle_deg(tool_at({0, 0, 0}, Eigen::Vector3d::UnitY())), 90.0, 1e-9);
    EXPECT_NEAR(approach_angle_deg(tool_at({0, 0, 0}, Eigen::Vector3d::UnitZ())), 180.0, 1e-9);
    EXPECT_TRUE(within_approach_angle(cup20(), tool_at({0, 0, 0}, thirty)));                           // limit 45
    EXPECT_FALSE(within_approach_angle(jaws40(), tool_at({0, 0, 0}, Eigen::Vector3d(0.6, 0, -0.8))));  // 36.9 > 30
}

TEST(Collision, TheCyclePathAllocatesNothing) {
    std::vector<cloud::Point3f> cloud;
    std::mt19937 random(3);
    std::uniform_real_distribution<float> coordinate(-100.0f, 100.0f);
    for (int i = 0; i < 20000; ++i) {
        cloud.push_back({coordinate(random), coordinate(random), coordinate(random) + 100.0f});
    }
    const std::vector<std::uint8_t> mask(cloud.size(), 0);
    const std::array<ShaftSection, 2> sections{ShaftSection{6.0, 40.0}, ShaftSection{9.5, 7.5}};
    const std::vector<DetectedPart> parts{part_along(PartShape::box(60, 40, 8), {0, 0, 4}, Eigen::Vector3d::UnitZ()),
                                          part_along(PartShape::shaft(sections), {30, 0, 6}, Eigen::Vector3d::UnitX()),
                                          part_along(PartShape::sphere(15), {-30, 0, 15}, Eigen::Vector3d::UnitZ())};
    const BinPlanes bin = bin_planes({.inner_x = 320.0, .inner_y = 240.0, .wall_height = 150.0});
    const GripperModel suction = cup20();
    const GripperModel parallel = jaws40();
    std::size_t points = 0;
    int collisions = 0;
    const long before = testing::heap_allocations();
    for (const GripperModel* gripper : {&suction, &parallel}) {
        const GripperSolidParams params{.approach_mm = 60.0, .opening_mm = 20.0, .clearance_mm = 1.0};
        const GripperSolids solids = gripper_solids(*gripper, down_at({0, 0, 8}), params);
        ContactIgnore ignore = contact_ignore(*gripper, params);
        ignore.mask = mask;
        points += count_points_in_gripper(solids, cloud, ignore);
        collisions += gripper_hits_bin(solids, bin) != BinContact::none ? 1 : 0;
        collisions += first_colliding_part(solids, parts, 0).has_value() ? 1 : 0;
        collisions += within_approach_angle(*gripper, solids.T_base_tool) ? 0 : 1;
    }
    EXPECT_EQ(testing::heap_allocations() - before, 0);
    EXPECT_GT(points, 0u);
    EXPECT_GE(collisions, 0);
}

}  // namespace
}  // namespace binlight::pick
