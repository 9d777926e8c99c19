// Each model's minimal sample on exact points reproduces the shape it came
// from, and its distance and normal are the analytic ones; degenerate
// samples are refused.

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "fit/cone.hpp"
#include "fit/cylinder.hpp"
#include "fit/plane.hpp"
#include "fit/sphere.hpp"
#include "fit/synthetic.hpp"

namespace binlight::fit {
namespace {

using testing::Segment;

constexpr testing::Noise kExact{.depth_mm = 0.0, .normal_deg = 0.0};

TEST(Models, PlaneFromThreePoints) {
    SplitMix64 random(3);
    const Eigen::Vector3d normal = Eigen::Vector3d(0.2, -0.3, -1.0).normalized();
    const Segment s = testing::plane_patch({10.0, 5.0, 500.0}, normal, 30.0, 3, kExact, random);
    Plane plane;
    ASSERT_TRUE(PlaneModel{}.from_sample(s.points, s.normals, {0, 1, 2}, plane));
    EXPECT_GT(plane.normal.dot(normal), 1.0 - 1e-9);  // faces the camera, as the normals do
    EXPECT_NEAR(plane.d, normal.dot(Eigen::Vector3d(10.0, 5.0, 500.0)), 1e-3);
    EXPECT_NEAR(PlaneModel{}.distance(plane, Eigen::Vector3d(10.0, 5.0, 500.0) + 2.5 * normal), 2.5, 1e-3);

    std::vector<Eigen::Vector3f> line{{0, 0, 500}, {1, 1, 500}, {2, 2, 500}};
    EXPECT_FALSE(PlaneModel{}.from_sample(line, s.normals, {0, 1, 2}, plane));
}

TEST(Models, SphereFromTwoPointsWithNormals) {
    SplitMix64 random(4);
    const Eigen::Vector3d centre(-20.0, 10.0, 450.0);
    const Segment s = testing::sphere_view(centre, 12.0, 2, kExact, random);
    Sphere sphere;
    ASSERT_TRUE(SphereModel{}.from_sample(s.points, s.normals, {0, 1}, sphere));
    EXPECT_LT((sphere.centre - centre).norm(), 1e-4);
    EXPECT_NEAR(sphere.radius, 12.0, 1e-4);
    const Eigen::Vector3d outside = centre + Eigen::Vector3d(0.0, 0.0, -15.0);
    EXPECT_NEAR(SphereModel{}.distance(sphere, outside), 3.0, 1e-4);
    EXPECT_GT(SphereModel{}.normal(sphere, outside).dot(-Eigen::Vector3d::UnitZ()), 1.0 - 1e-9);
    // Radius outside the model's limits: refused.
    EXPECT_FALSE((SphereModel{.max_radius_mm = 10.0}).from_sample(s.points, s.normals, {0, 1}, sphere));
    // The same point twice: parallel normal lines.
    EXPECT_FALSE(SphereModel{}.from_sample(s.points, s.normals, {0, 0}, sphere));
}

TEST(Models, CylinderFromTwoPointsWithNormals) {
    SplitMix64 random(5);
    const Eigen::Vector3d centre(15.0, -8.0, 520.0);
    const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 0.4, 0.2).normalized();
    const Segment s = testing::cylinder_view(centre, axis, 7.5, 40.0, 90.0, 2, kExact, random);
    Cylinder cylinder;
    ASSERT_TRUE(CylinderModel{}.from_sample(s.points, s.normals, {0, 1}, cylinder));
    EXPECT_LT(testing::degrees_between_axes(cylinder.axis, axis), 1e-5);
    EXPECT_NEAR(cylinder.radius, 7.5, 1e-4);
    EXPECT_LT(testing::distance_to_line(cylinder.point, centre, axis), 1e-4);
    Eigen::Vector3d e1;
    Eigen::Vector3d e2;
    orthonormal_basis(axis, e1, e2);
    const Eigen::Vector3d probe = centre + 3.0 * axis + 9.5 * e1;
    EXPECT_NEAR(CylinderModel{}.distance(cylinder, probe), 2.0, 1e-4);
    EXPECT_GT(CylinderModel{}.normal(cylinder, probe).dot(e1), 1.0 - 1e-9);
}

TEST(Models, ConeFromThreePointsWithNormals) {
    SplitMix64 random(6);
    const Eigen::Vector3d apex(5.0, 20.0, 430.0);
    const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -1.0, 0.5).normalized();
    const double half_angle = 25.0 * M_PI / 180.0;
    const Segment s = testing::cone_view(apex, axis, half_angle, 10.0, 40.0, 3, kExact, random);
    Cone cone;
    ASSERT_TRUE(ConeModel{}.from_sample(s.points, s.normals, {0, 1, 2}, cone));
    EXPECT_LT((cone.apex - apex).norm(), 1e-3);
    EXPECT_LT(testing::degrees_between_axes(cone.axis, axis), 1e-4);
    EXPECT_GT(cone.axis.dot(axis), 0.0);  // from the apex into the cone
    EXPECT_NEAR(cone.half_angle_rad, half_angle, 1e-6);
    Eigen::Vector3d e1;
    Eigen::Vector3d e2;
    orthonormal_basis(axis, e1, e2);
    // 1 mm outside the surface, normal to it, at 20 mm along the axis.
    const Eigen::Vector3d on = apex + 20.0 * axis + 20.0 * std::tan(half_angle) * e1;
    const Eigen::Vector3d n = e1 * std::cos(half_angle) - axis * std::sin(half_angle);
    EXPECT_NEAR(ConeModel{}.distance(cone, on + n), 1.0, 1e-3);  // float points, apex 20-50 mm away
    EXPECT_GT(ConeModel{}.normal(cone, on).dot(n), 1.0 - 1e-9);
    // Behind the apex the nearest surface point is the apex.
    EXPECT_NEAR(ConeModel{}.distance(cone, apex - 5.0 * axis), 5.0, 1e-3);
}

}  // namespace
}  // namespace binlight::fit
