// Part files: primitives, symmetry and segmentation defaults, the three grasp
// regions and where their tool poses land, the library's lookups, and every
// kind of mistake stopping with the file and the dotted key.

#include "pick/part_model.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "pick/model_test_support.hpp"

namespace binlight::pick {
namespace {

using testing::contains;
using testing::error_of;

GripperLibrary test_grippers() {
    GripperLibrary library;
    library.grippers.push_back(parse_gripper_model(
        "name = \"cup\"\nkind = \"suction\"\ncup_radius_mm = 5\ncup_height_mm = 10\nbody_radius_mm = 8\n"
        "body_length_mm = 100\n",
        "cup.toml"));
    library.grippers.push_back(parse_gripper_model(
        "name = \"jaws\"\nkind = \"parallel\"\nfinger_width_mm = 10\nfinger_thickness_mm = 6\nfinger_length_mm = 40\n"
        "opening_min_mm = 2\nopening_max_mm = 40\npalm_size_mm = [60, 20, 30]\n",
        "jaws.toml"));
    return library;
}

const std::string kPin = "name = \"pin\"\nnumber = 1\nprimitive = \"cylinder\"\nradius = 8\nlength = 50\n";
const std::string kBolt = "name = \"bolt\"\nnumber = 5\nprimitive = \"shaft\"\nsections = [[6, 40], [9.5, 7.5]]\n";
const std::string kBox = "name = \"plate\"\nnumber = 2\nprimitive = \"box\"\nsize = [60, 40, 8]\n";

PartModel parse(const std::string& text, const std::string& file) {
    return parse_part_model(text, file, test_grippers());
}

TEST(PartModel, PrimitiveDefaultsAndTolerance) {
    const PartModel pin = parse(kPin, "parts/pin.toml");
    EXPECT_EQ(pin.name, "pin");
    EXPECT_EQ(pin.number, 1);
    EXPECT_EQ(pin.shape.primitive, PartPrimitive::cylinder);
    EXPECT_DOUBLE_EQ(pin.shape.radius, 8.0);
    EXPECT_DOUBLE_EQ(pin.shape.length, 50.0);
    EXPECT_EQ(pin.symmetry, Symmetry::axial_flip);
    EXPECT_EQ(pin.segmentation, Segmentation::edges);
    EXPECT_DOUBLE_EQ(pin.tolerance_mm, 1.0);
    EXPECT_TRUE(pin.grasps.empty());
    EXPECT_TRUE(pin.dimension_matches(8.0, 8.9));
    EXPECT_FALSE(pin.dimension_matches(8.0, 9.1));

    const PartModel plate =
        parse(kBox + "tolerance_rel = 0.05\nsymmetry = \"none\"\nsegmentation = \"dbscan\"\n", "plate.toml");
    EXPECT_EQ(plate.shape.size, Eigen::Vector3d(60.0, 40.0, 8.0));
    EXPECT_EQ(plate.symmetry, Symmetry::none);
    EXPECT_EQ(plate.segmentation, Segmentation::dbscan);
    EXPECT_TRUE(plate.dimension_matches(60.0, 62.9));  // 5 % of 60 = 3 mm > 1 mm
    EXPECT_FALSE(plate.dimension_matches(60.0, 63.1));
    EXPECT_TRUE(plate.dimension_matches(8.0, 8.9));  // 1 mm > 5 % of 8

    const PartModel bolt = parse(kBolt, "bolt.toml");
    EXPECT_EQ(bolt.shape.section_count, 2u);
    EXPECT_DOUBLE_EQ(bolt.shape.length, 47.5);
    EXPECT_EQ(bolt.symmetry, Symmetry::axial);
    EXPECT_EQ(parse("name = \"ball\"\nnumber = 3\nprimitive = \"sphere\"\nradius = 15\n", "ball.toml").symmetry,
              Symmetry::full);
    EXPECT_EQ(
        parse("name = \"cone\"\nnumber = 4\nprimitive = \"cone\"\nradius = 15\nlength = 30\n", "cone.toml").symmetry,
        Symmetry::axial);
}

TEST(PartShape, InscribedRadiusIsTheNearestSurfaceFromTheOrigin) {
    EXPECT_DOUBLE_EQ(PartShape::box(60, 40, 8).inscribed_radius(), 4.0);
    EXPECT_DOUBLE_EQ(PartShape::sphere(15).inscribed_radius(), 15.0);
    EXPECT_DOUBLE_EQ(PartShape::cylinder(8, 50).inscribed_radius(), 8.0);
    EXPECT_DOUBLE_EQ(PartShape::cylinder(8, 10).inscribed_radius(), 5.0);
    // Half the height (15) times sin(atan(15 / 30)).
    EXPECT_NEAR(PartShape::cone(15, 30).inscribed_radius(), 15.0 / std::sqrt(5.0), 1e-12);
    // Bolt: the origin lies in the shank, 16.25 mm short of the head.
    const std::array<ShaftSection, 2> bolt{{{6.0, 40.0}, {9.5, 7.5}}};
    EXPECT_DOUBLE_EQ(PartShape::shaft(bolt).inscribed_radius(), 6.0);
    // A thin neck beside the origin: spans -24..-4, -4..-2, -2..24, so the
    // neck's side is 3 mm off the axis and 2 mm along it.
    const std::array<ShaftSection, 3> necked{{{5.0, 20.0}, {3.0, 2.0}, {5.0, 26.0}}};
    EXPECT_DOUBLE_EQ(PartShape::shaft(necked).inscribed_radius(), std::hypot(3.0, 2.0));
    const std::array<ShaftSection, 3> neck_near{{{5.0, 20.0}, {3.0, 4.0}, {5.0, 16.0}}};
    // Spans: -20..0, 0..4, 4..20; the neck's side is 3 mm off the origin.
    EXPECT_DOUBLE_EQ(PartShape::shaft(neck_near).inscribed_radius(), 3.0);
}

TEST(PartModel, SideGraspsOnACylinderLandOnItsSurface) {
    const PartModel pin = parse(kPin +
                                    "[[grasps]]\nname = \"top_line\"\ngripper = \"cup\"\nkind = \"suction\"\n"
                                    "region = \"side\"\nz_range = [-18, 18]\napproach_mm = 70\n"
                                    "[[grasps]]\nname = \"pinch\"\ngripper = \"jaws\"\nkind = \"pinch\"\n"
                                    "region = \"side\"\nz_range = [-18, 18]\n",
                                "pin.toml");
    ASSERT_EQ(pin.grasps.size(), 2u);
    const GraspModel& suck = pin.grasps[0];
    EXPECT_EQ(suck.region, GraspRegion::side);
    EXPECT_EQ(suck.gripper_index, 0u);
    EXPECT_DOUBLE_EQ(suck.z_min, -18.0);
    EXPECT_DOUBLE_EQ(suck.z_max, 18.0);
    EXPECT_DOUBLE_EQ(suck.approach_mm, 70.0);
    EXPECT_DOUBLE_EQ(pin.grasps[1].approach_mm, 50.0);
    EXPECT_EQ(pin.grasps[1].gripper_index, 1u);

    for (double angle : {0.0, 1.0, M_PI / 2, 4.0}) {
        const GraspPlacement at{.z = 7.0, .angle_rad = angle, .face = PartFace::pos_z};
        const geom::Pose tool = grasp_tool_pose(pin.shape, suck, at);
        EXPECT_NEAR((tool.linear().transpose() * tool.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
        EXPECT_NEAR(tool.linear().determinant(), 1.0, 1e-12);
        const Eigen::Vector3d p = tool.translation();
        EXPECT_NEAR(std::hypot(p.x(), p.y()), 8.0, 1e-12);  // on the surface
        EXPECT_NEAR(p.z(), 7.0, 1e-12);
        const Eigen::Vector3d inwards = -Eigen::Vector3d(p.x(), p.y(), 0.0).normalized();
        EXPECT_NEAR((tool.linear().col(2) - inwards).norm(), 0.0, 1e-12);
        EXPECT_DOUBLE_EQ(grasp_width_mm(pin.shape, suck, at), 0.0);

        const geom::Pose pinch = grasp_tool_pose(pin.shape, pin.grasps[1], at);
        EXPECT_NEAR((pinch.translation() - Eigen::Vector3d(0, 0, 7)).norm(), 0.0, 1e-12);  // on the axis
        EXPECT_NEAR(pinch.linear().col(2).z(), 0.0, 1e-12);                                // radial approach
        EXPECT_NEAR(pinch.linear().col(0).dot(Eigen::Vector3d::UnitZ()), 0.0, 1e-12);      // closes across
        EXPECT_NEAR(std::abs(pinch.linear().col(1).z()), 1.0, 1e-12);  // fingers' width along the axis
        EXPECT_DOUBLE_EQ(grasp_width_mm(pin.shape, pin.grasps[1], at), 16.0);
    }
}

TEST(PartModel, SideGraspOnAConeFollowsItsSlope) {
    const PartModel cone = parse(
        "name = \"cone\"\nnumber = 4\nprimitive = \"cone\"\nradius = 15\nlength = 30\n"
        "[[grasps]]\nname = \"side\"\ngripper = \"cup\"\nkind = \"suction\"\nregion = \"side\"\nz_range = [-10, 2]\n",
        "cone.toml");
    const geom::Pose tool = grasp_tool_pose(cone.shape, cone.grasps[0], {.z = 0.0, .angle_rad = 0.0});
    // At z = 0 the radius is half the base radius; the outward normal of the
    // line from (15, 0, -15) to the apex (0, 0, 15) is (2, 0, 1) / sqrt(5).
    EXPECT_NEAR((tool.translation() - Eigen::Vector3d(7.5, 0.0, 0.0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((tool.linear().col(2) + Eigen::Vector3d(2.0, 0.0, 1.0).normalized()).norm(), 0.0, 1e-12);
    EXPECT_NEAR((tool.linear().col(0) - Eigen::Vector3d(-1.0, 0.0, 2.0).normalized()).norm(), 0.0, 1e-12);
}

TEST(PartModel, FacesAndPointGrasps) {
    const PartModel plate = parse(kBox +
                                      "[[grasps]]\nname = \"face\"\ngripper = \"cup\"\nkind = \"suction\"\n"
                                      "region = \"faces\"\nfaces = [\"+z\", \"-z\"]\n"
                                      "[[grasps]]\nname = \"edge\"\ngripper = \"jaws\"\nkind = \"pinch\"\n"
                                      "position = [0, 12, 0]\napproach = [0, -2, 0]\nclosing = [0, 0.001, 1]\n"
                                      "width_mm = 8\n",
                                  "plate.toml");
    const GraspModel& face = plate.grasps[0];
    EXPECT_TRUE(face.allows(PartFace::pos_z));
    EXPECT_TRUE(face.allows(PartFace::neg_z));
    EXPECT_FALSE(face.allows(PartFace::pos_x));
    const geom::Pose down = grasp_tool_pose(plate.shape, face, {.face = PartFace::neg_z});
    EXPECT_NEAR((down.translation() - Eigen::Vector3d(0, 0, -4)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((down.linear().col(2) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(down.linear().determinant(), 1.0, 1e-12);

    const GraspModel& edge = plate.grasps[1];
    EXPECT_EQ(edge.region, GraspRegion::point);
    EXPECT_NEAR((edge.approach - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-12);  // normalised
    EXPECT_NEAR(edge.closing.dot(edge.approach), 0.0, 1e-12);                     // made exactly normal
    EXPECT_NEAR(edge.closing.norm(), 1.0, 1e-12);
    const geom::Pose pinch = grasp_tool_pose(plate.shape, edge, {});
    EXPECT_NEAR((pinch.linear().col(0) - edge.closing).norm(), 0.0, 1e-12);
    EXPECT_NEAR(pinch.linear().determinant(), 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(grasp_width_mm(plate.shape, edge, {}), 8.0);
}

TEST(PartModel, ErrorsNameFileAndDottedKey) {
    const std::string suck = "[[grasps]]\nname = \"g\"\ngripper = \"cup\"\nkind = \"suction\"\n";
    const std::string pinch = "[[grasps]]\nname = \"g\"\ngripper = \"jaws\"\nkind = \"pinch\"\n";
    struct Case {
        std::string text;
        std::string file;
        std::string key;
        std::string words;
    };
    const Case cases[] = {
        {"number = 1\n", "pin.toml", "pin.toml: name", "required"},
        {kPin, "peg.toml", "peg.toml: name", "differs from the file name"},
        {"name = \"1pin\"\n", "1pin.toml", "1pin.toml: name", "starting with a letter"},
        {"name = \"pin\"\nprimitive = \"box\"\n", "pin.toml", "pin.toml: number", "required"},
        {"name = \"pin\"\nnumber = 100\n", "pin.toml", "pin.toml: number", "[1, 99]"},
        {"name = \"pin\"\nnumber = 1\nprimitive = \"torus\"\n", "pin.toml", "pin.toml: primitive", "not one of"},
        {"name = \"pin\"\nnumber = 1\nprimitive = \"cylinder\"\nradius = 8\n", "pin.toml", "pin.toml: length",
         "required"},
        {kPin + "size = [1, 2, 3]\n", "pin.toml", "pin.toml: size", "unknown key"},
        {kBox + "symmetry = \"axial\"\n", "plate.toml", "plate.toml: symmetry", "\"axial\" is not one of"},
        {kPin + "segmentation = \"watershed\"\n", "pin.toml", "pin.toml: segmentation", "not one of"},
        {kPin + "tolerance_rel = 0.6\n", "pin.toml", "pin.toml: tolerance_rel", "[0, 0.5]"},
        {kPin + "[[grasps]]\ngripper = \"cup\"\n", "pin.toml", "pin.toml: grasps[0].name", "required"},
        {kPin + "[[grasps]]\nname = \"g\"\ngripper = \"magnet\"\nkind = \"suction\"\n", "pin.toml",
         "pin.toml: grasps[0].gripper", "no gripper model \"magnet\" (there are: cup, jaws)"},
        {kPin + "[[grasps]]\nname = \"g\"\ngripper = \"jaws\"\nkind = \"suction\"\n", "pin.toml",
         "pin.toml: grasps[0].kind", "is a parallel gripper"},
        {kPin + suck + "region = \"side\"\nz_range = [-30, 0]\n", "pin.toml", "pin.toml: grasps[0].z_range",
         "[-25, 25]"},
        {kPin + suck + "region = \"side\"\nz_range = [5, 0]\n", "pin.toml", "pin.toml: grasps[0].z_range",
         "must not exceed"},
        {kPin + suck + "region = \"side\"\n", "pin.toml", "pin.toml: grasps[0].z_range", "required"},
        {kBox + suck + "region = \"side\"\nz_range = [0, 1]\n", "plate.toml", "plate.toml: grasps[0].region",
         "needs a cylinder, cone or shaft"},
        {kBolt + suck + "region = \"side\"\nz_range = [0, 20]\n", "bolt.toml", "bolt.toml: grasps[0].z_range",
         "crosses a step of the shaft"},
        {"name = \"bolt\"\nnumber = 5\nprimitive = \"shaft\"\nsections = [[6, 40], [25, 7.5]]\n" + pinch +
             "region = \"side\"\nz_range = [17, 20]\n",
         "bolt.toml", "bolt.toml: grasps[0].z_range",
         "the part is 50 mm wide there; gripper \"jaws\" opens 2 to 40 mm"},
        {kBolt + suck + "region = \"side\"\nz_range = [0, 20]\n", "bolt.toml", "bolt.toml: grasps[0].z_range",
         "section 0 ends at z = 16.25"},
        {"name = \"cone\"\nnumber = 4\nprimitive = \"cone\"\nradius = 15\nlength = 30\n" + suck +
             "region = \"side\"\nz_range = [0, 15]\n",
         "cone.toml", "cone.toml: grasps[0].z_range", "apex"},
        {"name = \"cone\"\nnumber = 4\nprimitive = \"cone\"\nradius = 15\nlength = 30\n" + suck +
             "region = \"faces\"\nfaces = [\"+z\"]\n",
         "cone.toml", "cone.toml: grasps[0].faces", "\"+z\" is not one of \"-z\""},
        {"name = \"ball\"\nnumber = 3\nprimitive = \"sphere\"\nradius = 15\n" + suck + "region = \"faces\"\n",
         "ball.toml", "ball.toml: grasps[0].region", "no flat faces"},
        {kBox + pinch + "region = \"faces\"\nfaces = [\"+z\"]\n", "plate.toml", "plate.toml: grasps[0].region",
         "is for suction"},
        {kBox + suck + "region = \"faces\"\n", "plate.toml", "plate.toml: grasps[0].faces", "required"},
        {kBox + suck + "position = [0, 0, 4]\napproach = [0, 0, 0]\n", "plate.toml", "plate.toml: grasps[0].approach",
         "must not be zero"},
        {kBox + suck + "position = [0, 0, 40]\napproach = [0, 0, -1]\n", "plate.toml", "plate.toml: grasps[0].position",
         "lies outside the part"},
        {kBox + suck + "approach = [0, 0, -1]\n", "plate.toml", "plate.toml: grasps[0].position", "required"},
        {kBox + suck + "position = [0, 0, 4]\napproach = [0, 0, -1]\nclosing = [1, 0, 0]\n", "plate.toml",
         "plate.toml: grasps[0].closing", "is for a pinch only"},
        {kBox + pinch + "position = [0, 0, 0]\napproach = [0, 0, -1]\nclosing = [1, 0, 1]\nwidth_mm = 8\n",
         "plate.toml", "plate.toml: grasps[0].closing", "must be normal to the approach"},
        {kBox + pinch + "position = [0, 0, 0]\napproach = [0, 0, -1]\nclosing = [1, 0, 0]\nwidth_mm = 60\n",
         "plate.toml", "plate.toml: grasps[0].width_mm", "gripper \"jaws\" opens"},
        {kBox + pinch + "position = [0, 0, 0]\napproach = [0, 0, -1]\nclosing = [1, 0, 0]\n", "plate.toml",
         "plate.toml: grasps[0].width_mm", "required"},
        {kPin + suck + "region = \"side\"\nz_range = [0, 1]\nfaces = [\"+z\"]\n", "pin.toml",
         "pin.toml: grasps[0].faces", "belongs to another region"},
        {kPin + suck + "region = \"side\"\nz_range = [0, 1]\nstandoff = 3\n", "pin.toml",
         "pin.toml: grasps[0].standoff", "unknown key"},
        {kPin + suck + "region = \"side\"\nz_range = [0, 1]\n" + suck + "region = \"side\"\nz_range = [2, 3]\n",
         "pin.toml", "pin.toml: grasps[1].name", "names another grasp"},
    };
    for (const Case& c : cases) {
        const std::string message = error_of([&] { (void)parse(c.text, c.file); });
        EXPECT_TRUE(contains(message, c.key + ": ")) << c.text;
        EXPECT_TRUE(contains(message, c.words)) << c.text;
    }
}

TEST(PartLibrary, LoadsSortedAndLooksUpByNameOrNumber) {
    const testing::ScratchDir dir("parts");
    dir.write("pin.toml", kPin);
    dir.write("bolt.toml", kBolt);
    dir.write("plate.toml", kBox);
    const PartLibrary library = load_part_library(dir.path(), test_grippers());
    ASSERT_EQ(library.parts.size(), 3u);
    EXPECT_EQ(library.parts[0].name, "bolt");
    EXPECT_EQ(library.parts[1].name, "pin");
    EXPECT_EQ(library.parts[2].name, "plate");
    EXPECT_EQ(library.lookup("pin"), &library.parts[1]);
    EXPECT_EQ(library.lookup("PIN"), &library.parts[1]);  // protocol keywords are case-insensitive
    EXPECT_EQ(library.lookup("5"), &library.parts[0]);
    EXPECT_EQ(library.lookup("05"), &library.parts[0]);
    EXPECT_EQ(library.lookup("2"), &library.parts[2]);
    EXPECT_EQ(library.lookup("3"), nullptr);
    EXPECT_EQ(library.lookup("0"), nullptr);
    EXPECT_EQ(library.lookup("105"), nullptr);
    EXPECT_EQ(library.lookup(""), nullptr);
    EXPECT_EQ(library.lookup("peg"), nullptr);
    EXPECT_EQ(library.find_number(1), &library.parts[1]);
    EXPECT_EQ(library.find_name("Bolt"), &library.parts[0]);
}

TEST(PartLibrary, DuplicateNumbersNameBothFiles) {
    const testing::ScratchDir dir("parts-dup");
    dir.write("pin.toml", kPin);
    dir.write("peg.toml", "name = \"peg\"\nnumber = 1\nprimitive = \"cylinder\"\nradius = 4\nlength = 20\n");
    const std::string message = error_of([&] { (void)load_part_library(dir.path(), test_grippers()); });
    EXPECT_TRUE(contains(message, (dir.path() / "pin.toml").string() + ": number: 1 is already the number of " +
                                      (dir.path() / "peg.toml").string()));
}

TEST(PartLibrary, EmptyFolderAndUnknownGripperAreErrors) {
    const testing::ScratchDir dir("parts-empty");
    EXPECT_TRUE(contains(error_of([&] { (void)load_part_library(dir.path(), test_grippers()); }), "no part files"));
    dir.write("pin.toml", kPin +
                              "[[grasps]]\nname = \"g\"\ngripper = \"cup\"\nkind = \"suction\"\n"
                              "region = \"side\"\nz_range = [0, 1]\n");
    EXPECT_TRUE(contains(error_of([&] { (void)load_part_library(dir.path(), GripperLibrary{}); }),
                         (dir.path() / "pin.toml").string() + ": grasps[0].gripper: no gripper model \"cup\""));
}

}  // namespace
}  // namespace binlight::pick
