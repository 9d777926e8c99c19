// The part finder and the pick planner on simulated bins scanned with the
// precise pattern set, held against the simulator's truth: detections where
// the parts are, picks whose cup lands on the true surface, an empty bin
// called empty, a bin of unknown objects never guessed at, the same answer
// twice, and no allocation in a repeated find.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "drivers/sim/sim_picking.hpp"
#include "drivers/sim/sim_scan.hpp"
#include "drivers/sim/solid.hpp"
#include "drivers/sim/world.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_finder.hpp"
#include "pick/part_model.hpp"
#include "pick/pick_planner.hpp"
#include "support/allocation_counter.hpp"
#include "support/malloc_counter.hpp"

namespace binlight::pick {
namespace {

struct Models {
    GripperLibrary grippers;
    PartLibrary parts;
};

const Models& models() {
    static const Models m = [] {
        Models out;
        const std::string root = std::getenv("BINLIGHT_SOURCE_DIR");
        out.grippers = load_gripper_library(root + "/firmware_config/grippers");
        out.parts = load_part_library(root + "/firmware_config/parts", out.grippers);
        return out;
    }();
    return m;
}

cloud::BinGeometry bin_of(const sim::SceneConfig& scene) {
    cloud::BinGeometry bin;
    bin.T_base_bin.translation() = scene.bin.floor_centre;
    bin.inner_x = scene.bin.inner_x;
    bin.inner_y = scene.bin.inner_y;
    bin.wall_height = scene.bin.wall_height;
    return bin;
}

struct Scanned {
    std::unique_ptr<sim::SimWorld> world;
    sim::SimScan scan;
};

Scanned scan_scene(const sim::SceneConfig& scene) {
    Scanned s;
    s.world = std::make_unique<sim::SimWorld>(scene);
    s.scan = sim::scan_simulated(*s.world, sim::precise_pattern_set());
    return s;
}

TEST(PartFinderSimulated, DetectionsLieOnTheTruePartsAndPicksOnTheirSurfaces) {
    sim::SceneConfig scene = sim::default_scene();
    scene.seed = 5;
    const Scanned s = scan_scene(scene);
    PartFinder finder(s.scan.camera_cloud.width, s.scan.camera_cloud.height, models().parts);
    finder.find(s.scan.camera_cloud, s.scan.white, s.world->rig().T_base_camera, bin_of(scene));
    const auto& truth = s.world->parts();

    // Each complete detection within 2 mm of a true part of its model.
    int matched = 0;
    std::vector<int> truth_of(finder.detections().size(), -1);
    for (std::size_t k = 0; k < finder.detections().size(); ++k) {
        const Detection& d = finder.detections()[k];
        const std::string& name = models().parts.parts[static_cast<std::size_t>(d.part)].name;
        for (std::size_t t = 0; t < truth.size(); ++t) {
            const bool same_model = scene.parts[static_cast<std::size_t>(truth[t].template_index)].name == name;
            const double distance = (truth[t].T_base_part.translation() - d.T_base_part.translation()).norm();
            if (same_model && (d.complete ? distance < 2.0 : distance < 30.0)) {
                truth_of[k] = static_cast<int>(t);
            }
        }
        EXPECT_GE(truth_of[k], 0) << name << " detection " << k << " matches no part";
        matched += truth_of[k] >= 0 ? 1 : 0;
        if (truth_of[k] >= 0 && d.type == PartPrimitive::cylinder) {
            EXPECT_NEAR(d.dims.radius, truth[static_cast<std::size_t>(truth_of[k])].shape.radius, 0.1);
        }
    }
    int well_visible = 0;
    for (const sim::PartVisibility& v : s.world->visibility()) {
        well_visible += v.silhouette_pixels > 0 && v.visible_pixels >= 0.6 * v.silhouette_pixels ? 1 : 0;
    }
    std::printf("%zu detections, %d on true parts; %d parts at least 60 %% visible\n", finder.detections().size(),
                matched, well_visible);
    EXPECT_GE(matched, 0.75 * well_visible);

    PickPlanner planner(models().parts, models().grippers, finder.working_cloud().points.size());
    planner.plan(finder);
    ASSERT_GE(planner.picks().size(), 5u);
    double previous_z = std::numeric_limits<double>::infinity();
    for (const PickCandidate& c : planner.picks()) {
        // Highest first.
        EXPECT_LE(c.T_base_tool.translation().z(), previous_z + 1e-9);
        previous_z = c.T_base_tool.translation().z();
        const int t = truth_of[static_cast<std::size_t>(c.detection)];
        ASSERT_GE(t, 0);
        const sim::PlacedPart& part = truth[static_cast<std::size_t>(t)];
        const GraspModel& grasp =
            models()
                .parts.parts[static_cast<std::size_t>(finder.detections()[static_cast<std::size_t>(c.detection)].part)]
                .grasps[static_cast<std::size_t>(c.grasp)];
        const Eigen::Vector3d tcp = part.T_base_part.inverse() * c.T_base_tool.translation();
        if (grasp.kind == GraspKind::suction) {
            EXPECT_LT(std::abs(sim::signed_distance(part.shape, tcp)), 1.0) << grasp.name;
        } else {
            EXPECT_LT(sim::signed_distance(part.shape, tcp), 1.0) << grasp.name;
        }
        EXPECT_LE(approach_angle_deg(c.T_base_tool), 45.0);
    }
    // After DONE OK the picked part's neighbours are not offered again.
    const Eigen::Vector3d picked = planner.picks()[0].part_centre;
    int near = 0;
    for (std::size_t k = 1; k < planner.picks().size(); ++k) {
        near += (planner.picks()[k].part_centre - picked).norm() <= PickParams{}.disturbed_radius_mm ? 1 : 0;
    }
    EXPECT_EQ(planner.mark_picked(0), near);
    EXPECT_FALSE(planner.available(0));
    for (std::size_t k = 1; k < planner.picks().size(); ++k) {
        EXPECT_EQ(planner.available(k),
                  (planner.picks()[k].part_centre - picked).norm() > PickParams{}.disturbed_radius_mm);
    }
    // Every rejected candidate says why.
    for (const PickCandidate& c : planner.rejected()) {
        EXPECT_NE(c.reason, RejectReason::none);
    }
}

TEST(PartFinderSimulated, AnEmptyBinIsEmpty) {
    sim::SceneConfig scene = sim::default_scene();
    scene.pile.count = 0;
    const Scanned s = scan_scene(scene);
    PartFinder finder(s.scan.camera_cloud.width, s.scan.camera_cloud.height, models().parts);
    finder.find(s.scan.camera_cloud, s.scan.white, s.world->rig().T_base_camera, bin_of(scene));
    EXPECT_TRUE(finder.bin().floor_seen);
    EXPECT_EQ(finder.detections().size(), 0u);
    EXPECT_EQ(finder.unknown_objects(), 0);
    for (const cloud::Segment& segment : finder.segments()) {
        EXPECT_LT(segment.points, finder.params().unknown_min_points);
    }
}

TEST(PartFinderSimulated, UnknownObjectsAreCountedNeverGuessed) {
    sim::SceneConfig scene = sim::default_scene();
    scene.seed = 3;
    scene.pile.count = 8;
    // Parts the library does not know: a 70 mm cube, a 40 mm ball, a tube of
    // radius 20.
    sim::PartTemplate cube;
    cube.name = "crate";
    cube.shape = sim::SolidShape::box(70.0, 70.0, 70.0);
    sim::PartTemplate ball;
    ball.name = "big_ball";
    ball.shape = sim::SolidShape::sphere(40.0);
    sim::PartTemplate tube;
    tube.name = "tube";
    tube.shape = sim::SolidShape::cylinder(20.0, 60.0);
    scene.parts = {cube, ball, tube};
    const Scanned s = scan_scene(scene);
    PartFinder finder(s.scan.camera_cloud.width, s.scan.camera_cloud.height, models().parts);
    finder.find(s.scan.camera_cloud, s.scan.white, s.world->rig().T_base_camera, bin_of(scene));
    EXPECT_EQ(finder.detections().size(), 0u);
    EXPECT_GT(finder.unknown_objects(), 0);
    PickPlanner planner(models().parts, models().grippers, finder.working_cloud().points.size());
    planner.plan(finder);
    EXPECT_EQ(planner.picks().size(), 0u);
}

// A bolt leaning 27 degrees with its head down towards the +x wall: every
// grasp square to its surface comes in over that wall. The pinch turned
// about its closing direction comes straight down instead, the fingers
// still closing across the shank; the simulator's truth holds it.
// A part of the default scene's model `name`, placed by hand.
sim::PlacedPart placed(const sim::SceneConfig& scene, const std::string& name, int id, const Eigen::Matrix3d& rotation,
                       const Eigen::Vector3d& origin) {
    sim::PlacedPart part;
    part.id = id;
    for (std::size_t k = 0; k < scene.parts.size(); ++k) {
        if (scene.parts[k].name == name) {
            part.template_index = static_cast<int>(k);
            part.shape = scene.parts[k].shape;
        }
    }
    part.T_base_part.linear() = rotation;
    part.T_base_part.translation() = origin;
    part.albedo = 0.55;
    return part;
}

// The detections of a hand-placed pile, by model name.
struct Found {
    std::vector<std::pair<std::string, Detection>> detections;
    std::size_t count(const std::string& name) const {
        return static_cast<std::size_t>(
            std::count_if(detections.begin(), detections.end(), [&](const auto& d) { return d.first == name; }));
    }
    const Detection& first(const std::string& name) const {
        for (const auto& [n, d] : detections) {
            if (n == name) {
                return d;
            }
        }
        throw std::out_of_range("no " + name + " found");
    }
};

Found find_in(const sim::SceneConfig& scene, const sim::PileResult& pile) {
    const sim::SimWorld world(scene, pile);
    const sim::SimScan scan = sim::scan_simulated(world, sim::precise_pattern_set());
    PartFinder finder(scan.camera_cloud.width, scan.camera_cloud.height, models().parts);
    finder.find(scan.camera_cloud, scan.white, world.rig().T_base_camera, bin_of(scene));
    Found found;
    for (const Detection& d : finder.detections()) {
        found.detections.emplace_back(models().parts.parts[static_cast<std::size_t>(d.part)].name, d);
    }
    return found;
}

TEST(PartFinderSimulated, APlateWithAPinAcrossItIsOnePlate) {
    // The pin cuts the plate's top into two pieces, neither a whole face.
    const sim::SceneConfig scene = sim::default_scene();
    const double floor = scene.bin.floor_centre.z();
    const Eigen::Vector3d plate_origin(600.0, 0.0, floor + 4.0);
    Eigen::Matrix3d across;  // part z along base y
    across << Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY();
    sim::PileResult pile;
    pile.parts.push_back(placed(scene, "plate", 1, Eigen::Matrix3d::Identity(), plate_origin));
    pile.parts.push_back(placed(scene, "pin", 2, across, Eigen::Vector3d(596.0, 0.0, floor + 16.0)));
    const Found found = find_in(scene, pile);
    ASSERT_EQ(found.count("plate"), 1u);
    ASSERT_EQ(found.count("pin"), 1u);
    EXPECT_EQ(found.detections.size(), 2u);
    const Detection& plate = found.first("plate");
    EXPECT_TRUE(plate.complete);
    EXPECT_LT((plate.T_base_part.translation() - plate_origin).norm(), 1.0);
}

TEST(PartFinderSimulated, APlateHalfHiddenIsPlacedFromItsTrueEnd) {
    // A pin across one end hides the last 16 mm of the plate's 60: its top
    // shows 44 mm, with the pin beyond one end and the plate's side beyond
    // the other.
    const sim::SceneConfig scene = sim::default_scene();
    const double floor = scene.bin.floor_centre.z();
    Eigen::Matrix3d across;  // part z along base y
    across << Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY();
#if defined(BINLIGHT_SANITIZED)
    const std::vector<double> sides{1.0};
#else
    const std::vector<double> sides{1.0, -1.0};
#endif
    for (const double side : sides) {
        const Eigen::Vector3d plate_origin(600.0, 10.0, floor + 4.0);
        sim::PileResult pile;
        pile.parts.push_back(placed(scene, "plate", 1, Eigen::Matrix3d::Identity(), plate_origin));
        pile.parts.push_back(placed(scene, "pin", 2, across, Eigen::Vector3d(600.0 + side * 22.0, 10.0, floor + 16.0)));
        const Found found = find_in(scene, pile);
        ASSERT_EQ(found.count("plate"), 1u) << "pin at " << side;
        EXPECT_EQ(found.count("pin"), 1u) << "pin at " << side;
        const Detection& plate = found.first("plate");
        EXPECT_LT((plate.T_base_part.translation() - plate_origin).norm(), 2.0) << "pin at " << side;
    }
}

TEST(PartFinderSimulated, AConeOnItsSideIsOneCone) {
    // Apex and base rim on the floor, the axis rising at the half-angle; the
    // side and the slanted base each place it.
    const sim::SceneConfig scene = sim::default_scene();
    const double floor = scene.bin.floor_centre.z();
    const double half_angle = std::atan2(15.0, 30.0);
#if defined(BINLIGHT_SANITIZED)
    const std::vector<double> yaws{70.0};
#else
    const std::vector<double> yaws{0.0, 70.0, 150.0};
#endif
    for (const double yaw_deg : yaws) {
        const double yaw = yaw_deg * M_PI / 180.0;
        const Eigen::Vector3d to_base(std::cos(half_angle) * std::cos(yaw), std::cos(half_angle) * std::sin(yaw),
                                      std::sin(half_angle));
        const Eigen::Vector3d apex(600.0 - 15.0 * std::cos(yaw), -15.0 * std::sin(yaw), floor);
        const Eigen::Vector3d z = -to_base;
        const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();
        Eigen::Matrix3d rotation;
        rotation << x, z.cross(x), z;
        const Eigen::Vector3d origin = apex + to_base * 15.0;
        sim::PileResult pile;
        pile.parts.push_back(placed(scene, "cone", 1, rotation, origin));
        const Found found = find_in(scene, pile);
        ASSERT_EQ(found.detections.size(), 1u) << "yaw " << yaw_deg;
        ASSERT_EQ(found.count("cone"), 1u) << "yaw " << yaw_deg;
        const Detection& cone = found.first("cone");
        EXPECT_LT((cone.T_base_part.translation() - origin).norm(), 1.0) << "yaw " << yaw_deg;
        EXPECT_GT(cone.T_base_part.linear().col(2).dot(z), std::cos(1.0 * M_PI / 180.0)) << "yaw " << yaw_deg;
    }
}

TEST(PartFinderSimulated, ABoltLyingFlatIsReadAsABolt) {
    // From above, a lying shank shows a narrow strip of its side, which a
    // larger cylinder with its axis further off fits nearly as well.
    const sim::SceneConfig scene = sim::default_scene();
    const double floor = scene.bin.floor_centre.z();
#if defined(BINLIGHT_SANITIZED)
    const std::vector<double> yaws{10.0};
#else
    const std::vector<double> yaws{10.0, 100.0};
#endif
    for (const double yaw_deg : yaws) {
        // Resting on the head's rim and the shank's tip, the axis rises
        // 3.5 mm over the 40 mm shank towards the head (part +z).
        const double yaw = yaw_deg * M_PI / 180.0;
        const double tilt = std::atan2(3.5, 40.0);
        const Eigen::Vector3d z(std::cos(tilt) * std::cos(yaw), std::cos(tilt) * std::sin(yaw), std::sin(tilt));
        const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();
        Eigen::Matrix3d rotation;
        rotation << x, z.cross(x), z;
        const Eigen::Vector3d origin(600.0, 0.0, floor + 6.0 + 23.75 * std::tan(tilt));
        sim::PileResult pile;
        pile.parts.push_back(placed(scene, "bolt_m12", 1, rotation, origin));
        const Found found = find_in(scene, pile);
        ASSERT_EQ(found.count("bolt_m12"), 1u) << "yaw " << yaw_deg;
        EXPECT_EQ(found.detections.size(), 1u) << "yaw " << yaw_deg;
        const Detection& bolt = found.first("bolt_m12");
        const Eigen::Vector3d seen_z = bolt.T_base_part.linear().col(2);
        EXPECT_GT(std::abs(seen_z.dot(z)), std::cos(0.5 * M_PI / 180.0)) << "yaw " << yaw_deg;
        const Eigen::Vector3d offset = bolt.T_base_part.translation() - origin;
        EXPECT_LT((offset - z * z.dot(offset)).norm(), 0.5) << "axis position, yaw " << yaw_deg;
    }
}

// Random bins that each once gave a false detection or missed a part in
// plain view: a cone laid over a pin's end, a pin placed from an eroded bolt
// head, a second cone 8 mm along a found one's axis, a larger cylinder over a
// lying shank's strip, a plate's long side taken for its short one with an
// end hidden, a plate two thirds hidden. Every detection now lies on a part
// of its model, one detection per part; the parts once missed are found.
TEST(PartFinderSimulated, BinsThatOnceFooledTheFinderAreAnsweredTruly) {
    struct Bin {
        std::uint64_t seed;
        int parts;
        int must_find;  // a part id that had been missed; 0: none
    };
#if defined(BINLIGHT_SANITIZED)
    const std::vector<Bin> bins{{10, 16, 0}, {40, 24, 19}};
#else
    const std::vector<Bin> bins{{2, 22, 6},  {3, 19, 0},  {10, 16, 0},  {18, 20, 6}, {19, 17, 9},
                                {29, 16, 0}, {31, 17, 0}, {40, 24, 19}, {45, 24, 0}};
#endif
    for (const Bin& bin : bins) {
        sim::SceneConfig scene = sim::default_scene();
        scene.seed = bin.seed;
        scene.pile.count = bin.parts;
        const Scanned s = scan_scene(scene);
        PartFinder finder(s.scan.camera_cloud.width, s.scan.camera_cloud.height, models().parts);
        finder.find(s.scan.camera_cloud, s.scan.white, s.world->rig().T_base_camera, bin_of(scene));
        const auto& truth = s.world->parts();
        std::vector<bool> taken(truth.size(), false);
        for (const Detection& d : finder.detections()) {
            const PartModel& part = models().parts.parts[static_cast<std::size_t>(d.part)];
            const Eigen::Vector3d origin = d.T_base_part.translation();
            const Eigen::Vector3d z = d.T_base_part.linear().col(2);
            int on = -1;
            for (std::size_t t = 0; t < truth.size() && on < 0; ++t) {
                if (taken[t] || scene.parts[static_cast<std::size_t>(truth[t].template_index)].name != part.name) {
                    continue;
                }
                const Eigen::Vector3d offset = truth[t].T_base_part.translation() - origin;
                // Where along its axis an incomplete detection lies is open;
                // an incomplete face says its centre only roughly.
                const bool along_axis = !d.complete && d.type != PartPrimitive::box && d.type != PartPrimitive::sphere;
                const double distance = along_axis ? (offset - z * z.dot(offset)).norm() : offset.norm();
                on = distance < (d.complete || along_axis ? 3.0 : 10.0) ? static_cast<int>(t) : -1;
            }
            EXPECT_GE(on, 0) << "seed " << bin.seed << ": " << part.name << " at " << origin.transpose()
                             << " lies on no part of its model, or on one already found";
            if (on >= 0) {
                taken[static_cast<std::size_t>(on)] = true;
            }
        }
        for (std::size_t t = 0; t < truth.size(); ++t) {
            if (truth[t].id == bin.must_find) {
                EXPECT_TRUE(taken[t]) << "seed " << bin.seed << ": part " << bin.must_find << " missed";
            }
        }
    }
}

TEST(PartFinderSimulated, ALeaningShaftByTheWallIsPinchedFromStraightAbove) {
    sim::SceneConfig scene = sim::default_scene();
    sim::PileResult pile;
    sim::PlacedPart bolt;
    bolt.id = 1;
    for (std::size_t k = 0; k < scene.parts.size(); ++k) {
        if (scene.parts[k].name == "bolt_m12") {
            bolt.template_index = static_cast<int>(k);
            bolt.shape = scene.parts[k].shape;
        }
    }
    const double lean = 27.0 * M_PI / 180.0;
    const Eigen::Vector3d axis(std::cos(lean), 0.0, -std::sin(lean));
    bolt.T_base_part.linear() << Eigen::Vector3d::UnitY().cross(axis), Eigen::Vector3d::UnitY(), axis;
    bolt.T_base_part.translation() = Eigen::Vector3d(728.0, 0.0, 72.0);
    bolt.albedo = 0.55;
    pile.parts.push_back(bolt);
    Scanned s;
    s.world = std::make_unique<sim::SimWorld>(scene, pile);
    s.scan = sim::scan_simulated(*s.world, sim::precise_pattern_set());
    PartFinder finder(s.scan.camera_cloud.width, s.scan.camera_cloud.height, models().parts);
    finder.find(s.scan.camera_cloud, s.scan.white, s.world->rig().T_base_camera, bin_of(scene));
    ASSERT_EQ(finder.detections().size(), 1u);
    const PartModel& part = models().parts.parts[static_cast<std::size_t>(finder.detections()[0].part)];
    ASSERT_EQ(part.name, "bolt_m12");

    PickParams square;
    square.max_pinch_pitch_deg = 0.0;
    PickPlanner square_planner(models().parts, models().grippers, finder.working_cloud().points.size(), square);
    square_planner.plan(finder);
    EXPECT_EQ(square_planner.picks().size(), 0u) << "square to the surface, every grasp meets the wall";

    PickPlanner planner(models().parts, models().grippers, finder.working_cloud().points.size());
    planner.plan(finder);
    ASSERT_EQ(planner.picks().size(), 1u);
    const PickCandidate& pick = planner.picks()[0];
    const GraspModel& grasp = part.grasps[static_cast<std::size_t>(pick.grasp)];
    EXPECT_EQ(grasp.name, "shank_pinch");
    EXPECT_LT(approach_angle_deg(pick.T_base_tool), 3.0);
    EXPECT_LT(std::abs(pick.T_base_tool.linear().col(0).dot(axis)), 0.05) << "the fingers close across the shank";
    const sim::PickJudgment judged = sim::judge_pick(s.world->parts(), scene.bin, pick.T_base_tool, grasp,
                                                     models().grippers.grippers[grasp.gripper_index]);
    EXPECT_EQ(judged.outcome, sim::PickOutcome::held) << sim::pick_outcome_name(judged.outcome);
}

TEST(PartFinderSimulated, SameAnswerTwiceAndNoAllocationInARepeatedFind) {
    sim::SceneConfig scene = sim::default_scene();
    scene.seed = 9;
    const Scanned s = scan_scene(scene);
    PartFinder finder(s.scan.camera_cloud.width, s.scan.camera_cloud.height, models().parts);
    const cloud::BinGeometry bin = bin_of(scene);
    finder.find(s.scan.camera_cloud, s.scan.white, s.world->rig().T_base_camera, bin);
    const std::vector<Detection> first(finder.detections().begin(), finder.detections().end());
    const long before = testing::heap_allocations();
    const long mallocs = testing::malloc_calls();
    finder.find(s.scan.camera_cloud, s.scan.white, s.world->rig().T_base_camera, bin);
    EXPECT_EQ(testing::heap_allocations() - before, 0);
    EXPECT_EQ(testing::malloc_calls() - mallocs, 0);
    ASSERT_EQ(finder.detections().size(), first.size());
    for (std::size_t k = 0; k < first.size(); ++k) {
        EXPECT_EQ(finder.detections()[k].part, first[k].part);
        EXPECT_TRUE(finder.detections()[k].T_base_part.isApprox(first[k].T_base_part, 0.0));
    }
}

TEST(PartFinder, RefusesACloudOfAnotherSize) {
    PartFinder finder(64, 48, models().parts);
    const cloud::OrganisedCloud cloud(32, 48);
    EXPECT_THROW(finder.find(cloud, {}, Eigen::Isometry3d::Identity(), {}), std::invalid_argument);
    const cloud::OrganisedCloud right(64, 48);
    const std::vector<float> short_white(10);
    EXPECT_THROW(finder.find(right, short_white, Eigen::Isometry3d::Identity(), {}), std::invalid_argument);
    // An all-NaN cloud of the right size finds nothing, and says so.
    cloud::BinGeometry bin;
    bin.inner_x = 100.0;
    bin.inner_y = 100.0;
    bin.wall_height = 50.0;
    finder.find(right, {}, Eigen::Isometry3d::Identity(), bin);
    EXPECT_EQ(finder.detections().size(), 0u);
    EXPECT_FALSE(finder.bin().floor_seen);
}

}  // namespace
}  // namespace binlight::pick
