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
