// RANSAC on its own (no refinement) against strays, its determinism for a
// seed, and hostile input through the whole fit: too few points, identical
// points, NaNs, mismatched spans. Each must give a clear status.

#include "fit/ransac.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "fit/cone.hpp"
#include "fit/cylinder.hpp"
#include "fit/fitter.hpp"
#include "fit/plane.hpp"
#include "fit/sphere.hpp"
#include "fit/synthetic.hpp"

namespace binlight::fit {
namespace {

using testing::Segment;

TEST(Ransac, FindsACylinderAmongAFifthStraysAndFlagsItsPoints) {
    SplitMix64 random(11);
    const Eigen::Vector3d centre(10.0, 0.0, 500.0);
    const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 0.3, 0.1).normalized();
    Segment s = testing::cylinder_view(centre, axis, 6.0, 40.0, 90.0, 2000, {}, random);
    testing::add_outliers(s, 0.25, 5.0, random);
    std::vector<std::uint8_t> flags(s.size(), 7);
    const auto found = ransac(CylinderModel{}, s.points, s.normals, {}, flags);
    ASSERT_EQ(found.status, FitStatus::ok);
    // A minimal sample with normals 1 degree off: a few degrees, half a millimetre.
    EXPECT_LT(testing::degrees_between_axes(found.shape.axis, axis), 3.0);
    EXPECT_NEAR(found.shape.radius, 6.0, 0.5);
    // Early stop: two of five points stray, far fewer than max_iterations.
    EXPECT_LT(found.iterations, 200);
    int true_flagged = 0;
    int strays_flagged = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        ASSERT_LE(flags[i], 1);
        (i < 2000 ? true_flagged : strays_flagged) += flags[i];
    }
    EXPECT_EQ(true_flagged + strays_flagged, found.inliers);
    EXPECT_GT(true_flagged, 1900);
    EXPECT_LT(strays_flagged, 25);  // a stray needs both distance and normal to agree
}

TEST(Ransac, NormalsDecideBetweenSurfacesAtTheSameDistance) {
    // Points on a plane whose normals all lie in it: no plane inliers with
    // the normal test, all of them without it (threshold 90 degrees).
    SplitMix64 random(12);
    Segment s = testing::plane_patch({0.0, 0.0, 500.0}, -Eigen::Vector3d::UnitZ(), 20.0, 500, {}, random);
    for (Eigen::Vector3f& n : s.normals) {
        n = Eigen::Vector3f::UnitX();
    }
    std::vector<std::uint8_t> flags(s.size());
    EXPECT_EQ(ransac(PlaneModel{}, s.points, s.normals, {}, flags).status, FitStatus::no_consensus);
    const auto loose = ransac(PlaneModel{}, s.points, s.normals, {.normal_threshold_deg = 90.0}, flags);
    EXPECT_EQ(loose.status, FitStatus::ok);
    EXPECT_EQ(loose.inliers, 500);
}

// Field by field (== on doubles is bit equality short of NaN and -0).
bool identical(const FitResult<Cone>& a, const FitResult<Cone>& b) {
    return a.status == b.status && a.shape.apex == b.shape.apex && a.shape.axis == b.shape.axis &&
           a.shape.half_angle_rad == b.shape.half_angle_rad && a.shape.near_mm == b.shape.near_mm &&
           a.shape.far_mm == b.shape.far_mm && a.inliers == b.inliers && a.rms_mm == b.rms_mm &&
           a.ransac_iterations == b.ransac_iterations && a.refine_iterations == b.refine_iterations;
}

TEST(Ransac, SameSeedSameResultBitForBit) {
    SplitMix64 random(13);
    const Eigen::Vector3d apex(0.0, 10.0, 480.0);
    Segment s =
        testing::cone_view(apex, Eigen::Vector3d(0.2, 1.0, 0.3).normalized(), 0.5, 10.0, 40.0, 2000, {}, random);
    testing::add_outliers(s, 0.25, 5.0, random);
    Fitter fitter(4096);
    std::vector<std::uint8_t> flags_a(s.size());
    std::vector<std::uint8_t> flags_b(s.size());
    const FitParams params{.ransac = {.seed = 99}};
    const FitResult<Cone> a = fitter.fit(ConeModel{}, s.points, s.normals, params, flags_a);
    const FitResult<Cone> b = fitter.fit(ConeModel{}, s.points, s.normals, params, flags_b);
    ASSERT_EQ(a.status, FitStatus::ok);
    EXPECT_TRUE(identical(a, b));
    EXPECT_EQ(flags_a, flags_b);
    // A second Fitter (fresh workspace) agrees too.
    Fitter other(4096);
    EXPECT_TRUE(identical(a, other.fit(ConeModel{}, s.points, s.normals, params, flags_b)));
    // Another seed draws other samples (the fit still converges to the same cone).
    const FitResult<Cone> c = fitter.fit(ConeModel{}, s.points, s.normals, {.ransac = {.seed = 100}}, flags_b);
    ASSERT_EQ(c.status, FitStatus::ok);
    EXPECT_FALSE(identical(a, c));
    EXPECT_LT((a.shape.apex - c.shape.apex).norm(), 0.05);
}

TEST(Ransac, BadInputGivesAClearStatus) {
    Fitter fitter(1024);
    SplitMix64 random(14);
    const Segment good = testing::sphere_view({0.0, 0.0, 500.0}, 10.0, 200, {}, random);
    std::vector<std::uint8_t> flags(good.size());
    const FitParams params{};

    // Too few points for min_inliers (30), and for a minimal sample.
    const std::span<const Eigen::Vector3f> few(good.points.data(), 20);
    const std::span<const Eigen::Vector3f> few_normals(good.normals.data(), 20);
    EXPECT_EQ(fitter.fit(SphereModel{}, few, few_normals, params, flags).status, FitStatus::too_few_points);
    EXPECT_EQ(fitter.fit(ConeModel{}, few.first(2), few_normals.first(2), params, flags).status,
              FitStatus::too_few_points);
    EXPECT_EQ(fitter.fit(PlaneModel{}, PointSpan{}, NormalSpan{}, params, flags).status, FitStatus::too_few_points);

    // All points identical: every sample is degenerate.
    const std::vector<Eigen::Vector3f> same(200, Eigen::Vector3f(1.0f, 2.0f, 500.0f));
    const std::vector<Eigen::Vector3f> same_normals(200, Eigen::Vector3f(0.0f, 0.0f, -1.0f));
    EXPECT_EQ(fitter.fit(PlaneModel{}, same, same_normals, params, flags).status, FitStatus::no_consensus);
    EXPECT_EQ(fitter.fit(SphereModel{}, same, same_normals, params, flags).status, FitStatus::no_consensus);
    EXPECT_EQ(fitter.fit(CylinderModel{}, same, same_normals, params, flags).status, FitStatus::no_consensus);
    EXPECT_EQ(fitter.fit(ConeModel{}, same, same_normals, params, flags).status, FitStatus::no_consensus);

    // NaNs: all of them is too few points; a third of them is ignored.
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<Eigen::Vector3f> nans(200, Eigen::Vector3f(nan, nan, nan));
    EXPECT_EQ(fitter.fit(CylinderModel{}, nans, same_normals, params, flags).status, FitStatus::too_few_points);
    EXPECT_EQ(fitter.fit(SphereModel{}, good.points, nans, params, flags).status, FitStatus::too_few_points);
    Segment holed = good;
    for (std::size_t i = 0; i < holed.size(); i += 3) {
        (i % 2 == 0 ? holed.points[i] : holed.normals[i]).x() = nan;
    }
    const FitResult<Sphere> holed_fit = fitter.fit(SphereModel{}, holed.points, holed.normals, params, flags);
    ASSERT_EQ(holed_fit.status, FitStatus::ok);
    EXPECT_NEAR(holed_fit.shape.radius, 10.0, 0.05);
    EXPECT_EQ(holed_fit.inliers, 200 - 67);
    for (std::size_t i = 0; i < holed.size(); i += 3) {
        EXPECT_EQ(flags[i], 0);
    }

    // Spans that do not match, an inlier buffer too short, bad parameters.
    EXPECT_EQ(fitter.fit(SphereModel{}, good.points, few_normals, params, flags).status, FitStatus::invalid_input);
    std::vector<std::uint8_t> short_flags(10);
    EXPECT_EQ(fitter.fit(SphereModel{}, good.points, good.normals, params, short_flags).status,
              FitStatus::invalid_input);
    EXPECT_EQ(fitter.fit(SphereModel{}, good.points, good.normals, {.ransac = {.confidence = 1.0}}, flags).status,
              FitStatus::invalid_input);
    EXPECT_EQ(fitter.fit(SphereModel{}, good.points, good.normals, {.ransac = {.max_iterations = 0}}, flags).status,
              FitStatus::invalid_input);

    // A shape just beyond the limits: RANSAC takes a sample within them (a
    // sphere 0.2 mm smaller fits the cap within the threshold), refinement
    // finds the true radius, and that is out of limits.
    const FitResult<Sphere> limited =
        fitter.fit(SphereModel{.max_radius_mm = 9.8}, good.points, good.normals, params, flags);
    EXPECT_EQ(limited.status, FitStatus::out_of_limits);
    EXPECT_NEAR(limited.shape.radius, 10.0, 0.05);
    // Far outside them: not even a hypothesis.
    EXPECT_EQ(fitter.fit(SphereModel{.max_radius_mm = 3.0}, good.points, good.normals, params, flags).status,
              FitStatus::no_consensus);
}

}  // namespace
}  // namespace binlight::fit
