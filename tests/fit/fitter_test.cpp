// Known answers: planes, spheres, cylinders and cones sampled as the camera
// sees them (the part facing it within 75 degrees), 0.05 mm depth noise along the viewing
// ray, normals 1 degree off, and a fifth of all points strays with random
// normals. Each test states the worst error it allows and prints what it
// measured.

#include "fit/fitter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "fit/synthetic.hpp"

namespace binlight::fit {
namespace {

using testing::Segment;

constexpr double kStrays = 0.25;  // added per true point: 20 % of all points
constexpr std::size_t kCapacity = 8192;

Eigen::Vector3d random_centre(SplitMix64& random) {
    return {60.0 * (random.uniform() - 0.5), 60.0 * (random.uniform() - 0.5), 450.0 + 100.0 * random.uniform()};
}

TEST(Fitter, TiltedPlanesWithStrays) {
    Fitter fitter(kCapacity);
    double worst_angle = 0.0;
    double worst_offset = 0.0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        SplitMix64 random(seed);
        const Eigen::Vector3d centre = random_centre(random);
        Eigen::Vector3d normal = (-centre.normalized() + 0.6 * testing::random_unit(random)).normalized();
        Segment s = testing::plane_patch(centre, normal, 40.0, 2000, {}, random);
        testing::add_outliers(s, kStrays, 10.0, random);
        std::vector<std::uint8_t> flags(s.size());
        const FitResult<Plane> fit = fitter.fit(PlaneModel{}, s.points, s.normals, {.ransac = {.seed = seed}}, flags);
        ASSERT_EQ(fit.status, FitStatus::ok);
        if (fit.shape.normal.dot(normal) < 0.0) {
            normal = -normal;
        }
        worst_angle = std::max(worst_angle, testing::degrees_between_axes(fit.shape.normal, normal));
        // At the patch: d itself moves by the normal's error times the
        // 500 mm lever arm to the camera's origin.
        worst_offset = std::max(worst_offset, std::abs(fit.shape.normal.dot(centre) - fit.shape.d));
        EXPECT_GE(fit.inliers, 1980);
        EXPECT_LT(fit.inliers, 2050);  // strays lying within 0.5 mm of the plane count too
        EXPECT_LT(fit.rms_mm, 0.06);
    }
    std::printf("plane: worst normal %.4f deg, worst offset %.4f mm\n", worst_angle, worst_offset);
    EXPECT_LT(worst_angle, 0.02);
    EXPECT_LT(worst_offset, 0.01);
}

TEST(Fitter, SpheresRadius5To30SeenFromOneSideWithStrays) {
    Fitter fitter(kCapacity);
    double worst_centre = 0.0;
    double worst_radius = 0.0;
    int fits = 0;
    for (const double radius : {5.0, 8.0, 12.0, 20.0, 30.0}) {
        for (std::uint64_t seed = 1; seed <= 4; ++seed) {
            SplitMix64 random(seed * 100 + static_cast<std::uint64_t>(radius));
            const Eigen::Vector3d centre = random_centre(random);
            Segment s = testing::sphere_view(centre, radius, 2000, {}, random);
            testing::add_outliers(s, kStrays, 5.0, random);
            std::vector<std::uint8_t> flags(s.size());
            const FitResult<Sphere> fit =
                fitter.fit(SphereModel{}, s.points, s.normals, {.ransac = {.seed = seed}}, flags);
            ASSERT_EQ(fit.status, FitStatus::ok) << radius;
            worst_centre = std::max(worst_centre, (fit.shape.centre - centre).norm());
            worst_radius = std::max(worst_radius, std::abs(fit.shape.radius - radius));
            EXPECT_GE(fit.inliers, 1980);
            ++fits;
        }
    }
    std::printf("sphere (%d fits): worst centre %.4f mm, worst radius %.4f mm\n", fits, worst_centre, worst_radius);
    EXPECT_LT(worst_centre, 0.03);
    EXPECT_LT(worst_radius, 0.02);
}

TEST(Fitter, CylindersRadius4To15AtRandomOrientationsWithStrays) {
    Fitter fitter(kCapacity);
    double worst_axis = 0.0;
    double worst_radius = 0.0;
    double worst_offset = 0.0;
    double worst_length = 0.0;
    int fits = 0;
    for (const double radius : {4.0, 6.0, 9.0, 12.0, 15.0}) {
        for (std::uint64_t seed = 1; seed <= 4; ++seed) {
            SplitMix64 random(seed * 1000 + static_cast<std::uint64_t>(radius));
            const Eigen::Vector3d centre = random_centre(random);
            const Eigen::Vector3d axis = testing::random_axis(random, centre, 30.0);
            Segment s = testing::cylinder_view(centre, axis, radius, 50.0, 90.0, 3000, {}, random);
            testing::add_outliers(s, kStrays, 5.0, random);
            std::vector<std::uint8_t> flags(s.size());
            const FitResult<Cylinder> fit =
                fitter.fit(CylinderModel{}, s.points, s.normals, {.ransac = {.seed = seed}}, flags);
            ASSERT_EQ(fit.status, FitStatus::ok) << radius;
            worst_axis = std::max(worst_axis, testing::degrees_between_axes(fit.shape.axis, axis));
            worst_radius = std::max(worst_radius, std::abs(fit.shape.radius - radius));
            worst_offset = std::max(worst_offset, testing::distance_to_line(fit.shape.point, centre, axis));
            worst_length = std::max(worst_length, std::abs(fit.shape.length - 50.0));
            // The point lies halfway along the seen extent: at the centre
            // (a stray on the continuation within the 1 mm gap can stretch it).
            EXPECT_LT((fit.shape.point - centre).norm(), 0.6);
            EXPECT_GE(fit.inliers, 2970);
            ++fits;
        }
    }
    std::printf("cylinder (%d fits): worst axis %.4f deg, radius %.4f mm, axis offset %.4f mm, length %.3f mm\n", fits,
                worst_axis, worst_radius, worst_offset, worst_length);
    EXPECT_LT(worst_axis, 0.1);
    EXPECT_LT(worst_radius, 0.02);
    EXPECT_LT(worst_offset, 0.03);
    EXPECT_LT(worst_length, 1.2);
}

TEST(Fitter, ConesAtRandomOrientationsWithStrays) {
    Fitter fitter(kCapacity);
    double worst_apex = 0.0;
    double worst_axis = 0.0;
    double worst_angle = 0.0;
    int fits = 0;
    for (const double degrees : {15.0, 25.0, 35.0, 45.0}) {
        for (std::uint64_t seed = 1; seed <= 4; ++seed) {
            SplitMix64 random(seed * 10000 + static_cast<std::uint64_t>(degrees));
            const Eigen::Vector3d apex = random_centre(random);
            const double half_angle = degrees * M_PI / 180.0;
            const Eigen::Vector3d axis = testing::random_cone_axis(random, apex, half_angle);
            Segment s = testing::cone_view(apex, axis, half_angle, 15.0, 50.0, 3000, {}, random);
            testing::add_outliers(s, kStrays, 5.0, random);
            std::vector<std::uint8_t> flags(s.size());
            const FitResult<Cone> fit = fitter.fit(ConeModel{}, s.points, s.normals, {.ransac = {.seed = seed}}, flags);
            ASSERT_EQ(fit.status, FitStatus::ok) << degrees;
            worst_apex = std::max(worst_apex, (fit.shape.apex - apex).norm());
            worst_axis = std::max(worst_axis, testing::degrees_between_axes(fit.shape.axis, axis));
            worst_angle = std::max(worst_angle, std::abs(fit.shape.half_angle_rad - half_angle) * 180.0 / M_PI);
            EXPECT_GT(fit.shape.axis.dot(axis), 0.0);
            EXPECT_NEAR(fit.shape.near_mm, 15.0, 1.2);
            EXPECT_NEAR(fit.shape.far_mm, 50.0, 1.2);
            EXPECT_GE(fit.inliers, 2970);
            ++fits;
        }
    }
    std::printf("cone (%d fits): worst apex %.4f mm, axis %.4f deg, half-angle %.4f deg\n", fits, worst_apex,
                worst_axis, worst_angle);
    EXPECT_LT(worst_apex, 0.15);
    EXPECT_LT(worst_axis, 0.1);
    EXPECT_LT(worst_angle, 0.08);
}

}  // namespace
}  // namespace binlight::fit
