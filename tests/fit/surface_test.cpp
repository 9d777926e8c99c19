// The superquadric recovers a box-like and an ellipsoid-like part from
// samples all over its surface; the quadratic surface gives the normal at
// the centre of a paraboloid patch seen by the camera.

#include "fit/surface_fitter.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include <Eigen/Geometry>

#include "fit/synthetic.hpp"

namespace binlight::fit {
namespace {

using testing::Segment;

double signed_power(double v, double e) {
    return (v < 0.0 ? -1.0 : 1.0) * std::pow(std::abs(v), e);
}

Eigen::Matrix3d random_rotation(SplitMix64& random) {
    Eigen::Quaterniond q;
    q.w() = testing::gaussian(random);
    q.x() = testing::gaussian(random);
    q.y() = testing::gaussian(random);
    q.z() = testing::gaussian(random);
    return q.normalized().toRotationMatrix();
}

// Solina's parametric form, (eta, omega) uniform, 0.05 mm isotropic noise.
Segment superquadric_samples(const Superquadric& s, int count, SplitMix64& random) {
    Segment out;
    for (int i = 0; i < count; ++i) {
        const double eta = M_PI * (random.uniform() - 0.5);
        const double omega = 2.0 * M_PI * (random.uniform() - 0.5);
        const Eigen::Vector3d local(
            s.size.x() * signed_power(std::cos(eta), s.e1) * signed_power(std::cos(omega), s.e2),
            s.size.y() * signed_power(std::cos(eta), s.e1) * signed_power(std::sin(omega), s.e2),
            s.size.z() * signed_power(std::sin(eta), s.e1));
        const Eigen::Vector3d p = s.centre + s.rotation * local + 0.05 * testing::gaussian3(random);
        out.points.push_back(p.cast<float>());
        out.normals.push_back(Eigen::Vector3f::UnitZ());  // unused
    }
    return out;
}

struct SuperquadricErrors {
    double size = 0.0;
    double exponent = 0.0;
    double centre = 0.0;
    double axis = 0.0;
    double rms = 0.0;
};

SuperquadricErrors fit_and_compare(SurfaceFitter& fitter, const Superquadric& truth, std::uint64_t seed) {
    SplitMix64 random(seed);
    const Segment s = superquadric_samples(truth, 3000, random);
    const FitResult<Superquadric> fit = fitter.fit_superquadric(s.points, {});
    EXPECT_EQ(fit.status, FitStatus::ok);
    SuperquadricErrors e;
    // Each fitted axis against the true one it lies along (either sign).
    for (int k = 0; k < 3; ++k) {
        int match = 0;
        for (int j = 1; j < 3; ++j) {
            if (std::abs(fit.shape.rotation.col(k).dot(truth.rotation.col(j))) >
                std::abs(fit.shape.rotation.col(k).dot(truth.rotation.col(match)))) {
                match = j;
            }
        }
        EXPECT_EQ(match, k);  // the principal axes start in the same order
        e.size = std::max(e.size, std::abs(fit.shape.size(k) - truth.size(match)));
        e.axis = std::max(e.axis, testing::degrees_between_axes(fit.shape.rotation.col(k), truth.rotation.col(match)));
    }
    e.exponent = std::max(std::abs(fit.shape.e1 - truth.e1), std::abs(fit.shape.e2 - truth.e2));
    e.centre = (fit.shape.centre - truth.centre).norm();
    e.rms = fit.rms_mm;
    return e;
}

TEST(Superquadric, RecoversABoxLikeAndAnEllipsoidLikePart) {
    SurfaceFitter fitter;
    SuperquadricErrors box_worst;
    SuperquadricErrors ellipsoid_worst;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        SplitMix64 random(seed * 31);
        Superquadric box{.size = {20.0, 14.0, 8.0}, .e1 = 0.3, .e2 = 0.3, .centre = {10.0, -5.0, 480.0}};
        box.rotation = random_rotation(random);
        Superquadric ellipsoid{.size = {18.0, 11.0, 6.0}, .e1 = 1.0, .e2 = 1.0, .centre = {-8.0, 4.0, 520.0}};
        ellipsoid.rotation = random_rotation(random);
        for (auto [truth, worst] : {std::pair{&box, &box_worst}, std::pair{&ellipsoid, &ellipsoid_worst}}) {
            const SuperquadricErrors e = fit_and_compare(fitter, *truth, seed);
            worst->size = std::max(worst->size, e.size);
            worst->exponent = std::max(worst->exponent, e.exponent);
            worst->centre = std::max(worst->centre, e.centre);
            worst->axis = std::max(worst->axis, e.axis);
            worst->rms = std::max(worst->rms, e.rms);
        }
    }
    for (const auto& [name, w] : {std::pair{"box-like", box_worst}, std::pair{"ellipsoid-like", ellipsoid_worst}}) {
        std::printf(
            "superquadric %s (5 poses): size %.3f mm, exponent %.4f, centre %.3f mm, axes %.3f deg, rms %.3f mm\n",
            name, w.size, w.exponent, w.centre, w.axis, w.rms);
    }
    EXPECT_LT(box_worst.size, 0.05);
    EXPECT_LT(box_worst.exponent, 0.01);
    EXPECT_LT(box_worst.centre, 0.05);
    EXPECT_LT(box_worst.axis, 0.2);
    EXPECT_LT(ellipsoid_worst.size, 0.08);
    EXPECT_LT(ellipsoid_worst.exponent, 0.015);
    EXPECT_LT(ellipsoid_worst.centre, 0.05);
    EXPECT_LT(ellipsoid_worst.axis, 0.2);
}

TEST(Superquadric, BadInput) {
    SurfaceFitter fitter;
    EXPECT_EQ(fitter.fit_superquadric(PointSpan{}, {}).status, FitStatus::too_few_points);
    std::vector<Eigen::Vector3f> nan_points(100, Eigen::Vector3f(0.0f, 0.0f, std::nanf("")));
    EXPECT_EQ(fitter.fit_superquadric(nan_points, {}).status, FitStatus::too_few_points);
    EXPECT_EQ(fitter.fit_superquadric(nan_points, {.min_exponent = 1.2}).status, FitStatus::invalid_input);
    // All points identical: a degenerate start, but a clear status.
    const std::vector<Eigen::Vector3f> same(100, Eigen::Vector3f(1.0f, 2.0f, 500.0f));
    const FitStatus status = fitter.fit_superquadric(same, {}).status;
    EXPECT_TRUE(status == FitStatus::ok || status == FitStatus::no_consensus);
}

// z' = a x'^2 + b y'^2 + c x'y' in a tilted frame (a bowl or a saddle), a
// 30 mm patch seen by the camera. Centred on the vertex, the centroid lies
// on the paraboloid's axis and the mean normal along it, so the surface is
// exactly a quadratic z = f(x, y) in the local frame: the noise alone
// decides. Off the vertex the local frame is tilted against the
// paraboloid's, in which it has cubic terms (2 tilt a^2 x^3) that a
// quadratic cannot follow and that pull the slope at the centre: that model
// error is measured too (an `offset` of 2.5 mm puts a slope of about 4
// degrees at the centre).
double worst_normal_error(SurfaceFitter& fitter, double offset, double& worst_height) {
    double worst_normal = 0.0;
    worst_height = 0.0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        SplitMix64 random(seed * 77);
        const double a = 0.004 + 0.01 * random.uniform();
        const double b = seed % 2 == 0 ? a + 0.005 : -a;  // bowls and saddles
        const double c = 0.004;
        const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.4 * (random.uniform() - 0.5), Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(0.4 * (random.uniform() - 0.5), Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
        const Eigen::Vector3d vertex{5.0, -3.0, 500.0};
        const auto height = [&](double x, double y) { return a * x * x + b * y * y + c * x * y; };
        const auto true_normal = [&](double x, double y) {
            return Eigen::Vector3d(turn *
                                   Eigen::Vector3d(-(2 * a * x + c * y), -(2 * b * y + c * x), 1.0).normalized());
        };
        // A 55 x 55 grid, 0.55 mm apart, as the camera's pixels would be.
        Segment s;
        for (int row = 0; row < 55; ++row) {
            for (int col = 0; col < 55; ++col) {
                const double x = offset + 0.55 * (col - 27);
                const double y = -0.6 * offset + 0.55 * (row - 27);
                testing::add_point(s, vertex + turn * Eigen::Vector3d(x, y, height(x, y)), true_normal(x, y), {},
                                   random);
            }
        }
        const FitResult<QuadraticSurface> fit = fitter.fit_quadratic(s.points, s.normals, {});
        EXPECT_EQ(fit.status, FitStatus::ok);
        const Eigen::Vector3d local = turn.transpose() * (fit.shape.centre - vertex);
        worst_height = std::max(worst_height, std::abs(local.z() - height(local.x(), local.y())));
        worst_normal =
            std::max(worst_normal, testing::degrees_between_axes(fit.shape.normal, true_normal(local.x(), local.y())));
        EXPECT_GT(fit.shape.normal.dot(-fit.shape.centre), 0.0);  // towards the camera, as the normals
        EXPECT_NEAR(fit.shape.tangent_d, fit.shape.normal.dot(fit.shape.centre), 1e-9);
    }
    return worst_normal;
}

TEST(QuadraticSurface, NormalAtTheCentreOfAParaboloidPatch) {
    SurfaceFitter fitter;
    double height = 0.0;
    const double at_vertex = worst_normal_error(fitter, 0.0, height);
    EXPECT_LT(at_vertex, 0.05);
    EXPECT_LT(height, 0.01);
    double off_height = 0.0;
    const double off_vertex = worst_normal_error(fitter, 2.5, off_height);
    std::printf(
        "quadratic surface (10 patches): normal at the centre %.4f deg (height %.4f mm); 2.5 mm off the vertex "
        "%.4f deg (height %.4f mm)\n",
        at_vertex, height, off_vertex, off_height);
    EXPECT_LT(off_vertex, 0.5);
}

TEST(QuadraticSurface, BadInput) {
    SurfaceFitter fitter;
    EXPECT_EQ(fitter.fit_quadratic(PointSpan{}, NormalSpan{}, {}).status, FitStatus::too_few_points);
    const std::vector<Eigen::Vector3f> same(100, Eigen::Vector3f(1.0f, 2.0f, 500.0f));
    const std::vector<Eigen::Vector3f> up(100, Eigen::Vector3f(0.0f, 0.0f, -1.0f));
    EXPECT_EQ(fitter.fit_quadratic(same, up, {}).status, FitStatus::no_consensus);
    EXPECT_EQ(fitter.fit_quadratic(same, NormalSpan(up).first(3), {}).status, FitStatus::invalid_input);
}

}  // namespace
}  // namespace binlight::fit
