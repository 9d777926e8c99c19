// The part and gripper files shipped in firmware_config/ load, describe the
// simulator's default parts, and every grasp in them is geometrically sound:
// a cup sits on the surface with its approach into the part, a pinch holds
// the part between the fingers, and neither gripper cuts into the part it
// takes.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "drivers/sim/scene.hpp"
#include "drivers/sim/solid.hpp"
#include "pick/collision.hpp"
#include "pick/model_test_support.hpp"
#include "pick/part_model.hpp"

namespace binlight::pick {
namespace {

GripperLibrary shipped_grippers() {
    return load_gripper_library(testing::source_dir() / "firmware_config/grippers");
}

PartLibrary shipped_parts() {
    return load_part_library(testing::source_dir() / "firmware_config/parts", shipped_grippers());
}

sim::SolidShape sim_shape(const PartShape& shape) {
    switch (shape.primitive) {
    case PartPrimitive::box:
        return sim::SolidShape::box(shape.size.x(), shape.size.y(), shape.size.z());
    case PartPrimitive::cylinder:
        return sim::SolidShape::cylinder(shape.radius, shape.length);
    case PartPrimitive::sphere:
        return sim::SolidShape::sphere(shape.radius);
    case PartPrimitive::cone:
        return sim::SolidShape::cone(shape.radius, shape.length);
    case PartPrimitive::shaft: {
        std::vector<sim::ShaftSection> sections;
        for (const ShaftSection& s : shape.shaft_sections()) {
            sections.push_back({s.radius, s.length});
        }
        return sim::SolidShape::shaft(sections);
    }
    }
    return {};
}

// A few placements spread over a grasp's region.
std::vector<GraspPlacement> placements(const GraspModel& grasp) {
    std::vector<GraspPlacement> all;
    switch (grasp.region) {
    case GraspRegion::point:
        all.push_back({});
        break;
    case GraspRegion::side:
        for (double z : {grasp.z_min, 0.5 * (grasp.z_min + grasp.z_max), grasp.z_max}) {
            for (double angle : {0.0, 1.0, 2.5, -2.0}) {
                all.push_back({.z = z, .angle_rad = angle});
            }
        }
        break;
    case GraspRegion::faces:
        for (int f = 0; f < 6; ++f) {
            if (grasp.allows(static_cast<PartFace>(f))) {
                all.push_back({.face = static_cast<PartFace>(f)});
            }
        }
        break;
    }
    return all;
}

TEST(ShippedModels, LoadAndNumberTheParts) {
    const GripperLibrary grippers = shipped_grippers();
    ASSERT_EQ(grippers.grippers.size(), 3u);
    EXPECT_NE(grippers.find("suction_20"), nullptr);
    EXPECT_NE(grippers.find("suction_10"), nullptr);
    EXPECT_NE(grippers.find("parallel_40"), nullptr);
    const PartLibrary parts = shipped_parts();
    ASSERT_EQ(parts.parts.size(), 5u);
    EXPECT_EQ(parts.lookup("1")->name, "pin");
    EXPECT_EQ(parts.lookup("2")->name, "plate");
    EXPECT_EQ(parts.lookup("3")->name, "ball");
    EXPECT_EQ(parts.lookup("4")->name, "cone");
    EXPECT_EQ(parts.lookup("5")->name, "bolt_m12");
    for (const PartModel& part : parts.parts) {
        EXPECT_FALSE(part.grasps.empty()) << part.name;
        EXPECT_EQ(part.symmetry, primitive_symmetry(part.shape.primitive)) << part.name;
    }
}

TEST(ShippedModels, TheSimulatorsDefaultPartsAllHaveModels) {
    const PartLibrary parts = shipped_parts();
    const sim::SceneConfig scene = sim::default_scene();
    ASSERT_EQ(scene.parts.size(), parts.parts.size());
    for (const sim::PartTemplate& truth : scene.parts) {
        const PartModel* model = parts.find_name(truth.name);
        ASSERT_NE(model, nullptr) << truth.name;
        const sim::SolidShape& s = truth.shape;
        EXPECT_EQ(std::string(primitive_name(model->shape.primitive)), sim::solid_type_name(s.type)) << truth.name;
        EXPECT_NEAR(model->shape.length, s.length, 1e-12) << truth.name;
        if (s.type == sim::SolidType::box) {
            EXPECT_EQ(model->shape.size, s.size) << truth.name;
        } else if (s.type == sim::SolidType::shaft) {
            ASSERT_EQ(model->shape.section_count, s.sections.size()) << truth.name;
            for (std::size_t i = 0; i < s.sections.size(); ++i) {
                EXPECT_EQ(model->shape.sections[i].radius, s.sections[i].radius) << truth.name;
                EXPECT_EQ(model->shape.sections[i].length, s.sections[i].length) << truth.name;
            }
        } else {
            EXPECT_EQ(model->shape.radius, s.radius) << truth.name;
        }
    }
}

TEST(ShippedModels, EveryGraspSitsOnItsPart) {
    for (const PartModel& part : shipped_parts().parts) {
        const sim::SolidShape solid = sim_shape(part.shape);
        for (const GraspModel& grasp : part.grasps) {
            for (const GraspPlacement& at : placements(grasp)) {
                const geom::Pose tool = grasp_tool_pose(part.shape, grasp, at);
                const Eigen::Vector3d tcp = tool.translation();
                const Eigen::Vector3d z = tool.linear().col(2);
                const std::string what = part.name + "/" + grasp.name;
                EXPECT_NEAR(tool.linear().determinant(), 1.0, 1e-12) << what;
                if (grasp.kind == GraspKind::suction) {
                    EXPECT_NEAR(sim::signed_distance(solid, tcp), 0.0, 1e-9) << what;
                    EXPECT_LT(sim::signed_distance(solid, tcp + 0.5 * z), 0.0) << what;  // into the part
                    EXPECT_GT(sim::signed_distance(solid, tcp - 0.5 * z), 0.0) << what;
                } else {
                    const double half_width = 0.5 * grasp_width_mm(part.shape, grasp, at);
                    const Eigen::Vector3d x = tool.linear().col(0);
                    EXPECT_LT(sim::signed_distance(solid, tcp), 0.0) << what;
                    EXPECT_NEAR(sim::signed_distance(solid, tcp + half_width * x), 0.0, 1e-9) << what;
                    EXPECT_NEAR(sim::signed_distance(solid, tcp - half_width * x), 0.0, 1e-9) << what;
                }
            }
        }
    }
}

TEST(ShippedModels, NoGripperCutsIntoThePartItTakes) {
    const GripperLibrary grippers = shipped_grippers();
    for (const PartModel& part : shipped_parts().parts) {
        const sim::SolidShape solid = sim_shape(part.shape);
        std::vector<cloud::Point3f> surface;
        for (const Eigen::Vector3d& p : sim::surface_samples(solid, 0.5)) {
            surface.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
        }
        for (const GraspModel& grasp : part.grasps) {
            const GripperModel& gripper = grippers.grippers[grasp.gripper_index];
            for (const GraspPlacement& at : placements(grasp)) {
                GripperSolidParams params{.approach_mm = grasp.approach_mm, .clearance_mm = 0.5};
                if (gripper.kind == GripperKind::parallel) {
                    params.opening_mm = approach_opening_mm(gripper, grasp_width_mm(part.shape, grasp, at));
                }
                const GripperSolids solids = gripper_solids(gripper, grasp_tool_pose(part.shape, grasp, at), params);
                EXPECT_EQ(count_points_in_gripper(solids, surface, contact_ignore(gripper, params)), 0u)
                    << part.name << "/" << grasp.name << " at z " << at.z << ", angle " << at.angle_rad;
            }
        }
    }
}

}  // namespace
}  // namespace binlight::pick
