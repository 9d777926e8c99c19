// Gripper files: both kinds read with their defaults, and every kind of
// mistake stops with the file and the key.

#include "pick/gripper_model.hpp"

#include <gtest/gtest.h>

#include <string>

#include "pick/model_test_support.hpp"

namespace binlight::pick {
namespace {

using testing::contains;
using testing::error_of;

const std::string kSuction =
    "name = \"cup\"\nkind = \"suction\"\ncup_radius_mm = 10\ncup_height_mm = 12.0\nbody_radius_mm = 14\n"
    "body_length_mm = 100\n";
const std::string kParallel =
    "name = \"jaws\"\nkind = \"parallel\"\nfinger_width_mm = 10\nfinger_thickness_mm = 6\nfinger_length_mm = 40\n"
    "opening_max_mm = 40\npalm_size_mm = [60, 20, 30]\n";

TEST(GripperModel, SuctionWithDefaults) {
    const GripperModel g = parse_gripper_model(kSuction, "grippers/cup.toml");
    EXPECT_EQ(g.name, "cup");
    EXPECT_EQ(g.kind, GripperKind::suction);
    EXPECT_EQ(g.file, "grippers/cup.toml");
    EXPECT_DOUBLE_EQ(g.suction.cup_radius_mm, 10.0);
    EXPECT_DOUBLE_EQ(g.suction.cup_height_mm, 12.0);
    EXPECT_DOUBLE_EQ(g.suction.body_radius_mm, 14.0);
    EXPECT_DOUBLE_EQ(g.suction.body_length_mm, 100.0);
    EXPECT_DOUBLE_EQ(g.suction.bellows_compliance_mm, 0.0);
    EXPECT_DOUBLE_EQ(g.suction.max_tilt_deg, 15.0);
    EXPECT_DOUBLE_EQ(g.suction.min_patch_radius_mm, 10.0);  // the cup radius
    EXPECT_DOUBLE_EQ(g.max_approach_angle_deg, 45.0);
    EXPECT_DOUBLE_EQ(g.position_tolerance_mm, 2.0);
    EXPECT_DOUBLE_EQ(g.angle_tolerance_deg, 5.0);
}

TEST(GripperModel, ParallelWithDefaults) {
    const GripperModel g = parse_gripper_model(kParallel + "max_approach_angle_deg = 30\n", "jaws.toml");
    EXPECT_EQ(g.kind, GripperKind::parallel);
    EXPECT_DOUBLE_EQ(g.parallel.finger_width_mm, 10.0);
    EXPECT_DOUBLE_EQ(g.parallel.finger_thickness_mm, 6.0);
    EXPECT_DOUBLE_EQ(g.parallel.finger_length_mm, 40.0);
    EXPECT_DOUBLE_EQ(g.parallel.opening_min_mm, 0.0);
    EXPECT_DOUBLE_EQ(g.parallel.opening_max_mm, 40.0);
    EXPECT_EQ(g.parallel.palm_size_mm, Eigen::Vector3d(60.0, 20.0, 30.0));
    EXPECT_DOUBLE_EQ(g.parallel.tip_depth_mm, 0.0);
    EXPECT_DOUBLE_EQ(g.parallel.open_clearance_mm, 5.0);
    EXPECT_DOUBLE_EQ(g.max_approach_angle_deg, 30.0);
}

TEST(GripperModel, ErrorsNameFileAndKey) {
    struct Case {
        std::string text;
        std::string file;
        std::string key;
        std::string words;
    };
    const Case cases[] = {
        {"kind = \"suction\"\n", "cup.toml", "cup.toml: name", "required"},
        {kSuction, "other.toml", "other.toml: name", "differs from the file name \"other\""},
        {"name = \"Cup\"\n", "Cup.toml", "Cup.toml: name", "a-z, 0-9 and _"},
        {"name = \"cup\"\n", "cup.toml", "cup.toml: kind", "required"},
        {"name = \"cup\"\nkind = \"magnet\"\n", "cup.toml", "cup.toml: kind", "\"magnet\" is not one of"},
        {"name = \"cup\"\nkind = \"suction\"\n", "cup.toml", "cup.toml: cup_radius_mm", "required: a number in"},
        {kSuction + "bellows_compliance_mm = 13\n", "cup.toml", "cup.toml: bellows_compliance_mm",
         "outside the allowed range [0, 12]"},
        {kSuction + "min_patch_radius_mm = 11\n", "cup.toml", "cup.toml: min_patch_radius_mm", "[0, 10]"},
        {kSuction + "finger_width_mm = 10\n", "cup.toml", "cup.toml: finger_width_mm", "parallel grippers"},
        {kSuction + "cup_diameter_mm = 20\n", "cup.toml", "cup.toml: cup_diameter_mm", "unknown key"},
        {kSuction + "max_approach_angle_deg = 95\n", "cup.toml", "cup.toml: max_approach_angle_deg", "[0, 90]"},
        {kParallel + "cup_radius_mm = 10\n", "jaws.toml", "jaws.toml: cup_radius_mm", "suction grippers"},
        {kParallel + "opening_min_mm = 50\n", "jaws.toml", "jaws.toml: opening_max_mm", "[50, 2000]"},
        {kParallel + "tip_depth_mm = 41\n", "jaws.toml", "jaws.toml: tip_depth_mm", "[0, 40]"},
        {"name = \"jaws\"\nkind = \"parallel\"\nfinger_width_mm = 10\nfinger_thickness_mm = 6\n"
         "finger_length_mm = 40\nopening_max_mm = 40\n",
         "jaws.toml", "jaws.toml: palm_size_mm", "required"},
    };
    for (const Case& c : cases) {
        const std::string message = error_of([&] { (void)parse_gripper_model(c.text, c.file); });
        EXPECT_TRUE(contains(message, c.key + ": ")) << c.text;
        EXPECT_TRUE(contains(message, c.words)) << c.text;
    }
}

TEST(GripperLibrary, LoadsAFolderSortedAndFindsByName) {
    const testing::ScratchDir dir("grippers");
    dir.write("jaws.toml", kParallel);
    dir.write("cup.toml", kSuction);
    dir.write("notes.txt", "not a gripper");
    const GripperLibrary library = load_gripper_library(dir.path());
    ASSERT_EQ(library.grippers.size(), 2u);
    EXPECT_EQ(library.grippers[0].name, "cup");
    EXPECT_EQ(library.grippers[1].name, "jaws");
    EXPECT_EQ(library.find("jaws"), &library.grippers[1]);
    EXPECT_EQ(library.find("hand"), nullptr);
    EXPECT_EQ(library.index_of("hand"), 2u);
}

TEST(GripperLibrary, EmptyOrMissingFolderIsAnError) {
    const testing::ScratchDir dir("grippers-empty");
    EXPECT_TRUE(contains(error_of([&] { (void)load_gripper_library(dir.path()); }), "no gripper files"));
    EXPECT_TRUE(contains(error_of([&] { (void)load_gripper_library(dir.path() / "absent"); }),
                         "cannot read the gripper folder"));
}

TEST(GripperLibrary, AnErrorInOneFileNamesThatFile) {
    const testing::ScratchDir dir("grippers-bad");
    dir.write("cup.toml", kSuction);
    dir.write("jaws.toml", kParallel + "open_clearance_mm = -1\n");
    const std::string message = error_of([&] { (void)load_gripper_library(dir.path()); });
    EXPECT_TRUE(contains(message, (dir.path() / "jaws.toml").string() + ": open_clearance_mm"));
}

}  // namespace
}  // namespace binlight::pick
