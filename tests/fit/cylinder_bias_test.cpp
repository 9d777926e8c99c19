// The radius of a small cylinder seen from one side: a 120 degree arc, as
// the camera sees it, 0.05 mm Gaussian depth noise along the viewing ray,
// 5000 points, 50 seeds. The orthogonal-distance fit must carry no noise
// bias: median radius error <= 0.01 mm, axis <= 0.1 degree. For contrast,
// the algebraic (Kasa) circle fit on the same points, projected along the
// fitted axis, which minimises (|p - c|^2 - r^2)^2 and so weights the
// arc's far side differently.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include <Eigen/QR>

#include "fit/fitter.hpp"
#include "fit/synthetic.hpp"

namespace binlight::fit {
namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

// x^2 + y^2 + D x + E y + F = 0 by linear least squares in the plane normal
// to `axis`.
double kasa_radius(const testing::Segment& s, const std::vector<std::uint8_t>& flags, const Eigen::Vector3d& axis) {
    Eigen::Vector3d e1;
    Eigen::Vector3d e2;
    orthonormal_basis(axis, e1, e2);
    int n = 0;
    for (const std::uint8_t f : flags) {
        n += f;
    }
    Eigen::MatrixXd a(n, 3);
    Eigen::VectorXd b(n);
    const Eigen::Vector3d origin = s.points.front().cast<double>();
    int row = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (flags[i] != 0) {
            const Eigen::Vector3d p = s.points[i].cast<double>() - origin;
            const double x = p.dot(e1);
            const double y = p.dot(e2);
            a.row(row) << x, y, 1.0;
            b(row) = -(x * x + y * y);
            ++row;
        }
    }
    const Eigen::Vector3d c = a.colPivHouseholderQr().solve(b);
    return std::sqrt(0.25 * (c(0) * c(0) + c(1) * c(1)) - c(2));
}

void check_radius(double radius) {
    Fitter fitter(8192);
    std::vector<double> radius_errors;
    std::vector<double> signed_errors;
    std::vector<double> axis_errors;
    std::vector<double> kasa_errors;
    for (std::uint64_t seed = 1; seed <= 50; ++seed) {
        SplitMix64 random(seed * 7919 + static_cast<std::uint64_t>(radius));
        const Eigen::Vector3d centre{40.0 * (random.uniform() - 0.5), 40.0 * (random.uniform() - 0.5), 500.0};
        const Eigen::Vector3d axis = testing::random_axis(random, centre, 60.0);
        const testing::Segment s = testing::cylinder_view(centre, axis, radius, 40.0, 60.0, 5000, {}, random);
        std::vector<std::uint8_t> flags(s.size());
        const FitResult<Cylinder> fit =
            fitter.fit(CylinderModel{}, s.points, s.normals, {.ransac = {.seed = seed}}, flags);
        ASSERT_EQ(fit.status, FitStatus::ok);
        EXPECT_NEAR(fit.shape.length, 40.0, 0.1);  // no strays: the extent is the part's
        radius_errors.push_back(std::abs(fit.shape.radius - radius));
        signed_errors.push_back(fit.shape.radius - radius);
        axis_errors.push_back(testing::degrees_between_axes(fit.shape.axis, axis));
        kasa_errors.push_back(std::abs(kasa_radius(s, flags, fit.shape.axis) - radius));
    }
    const double worst_axis = *std::max_element(axis_errors.begin(), axis_errors.end());
    std::printf(
        "r %.0f: radius |error| median %.4f mm (signed median %+.4f, worst %.4f), axis median %.4f deg (worst "
        "%.4f); Kasa median %.4f mm\n",
        radius, median(radius_errors), median(signed_errors),
        *std::max_element(radius_errors.begin(), radius_errors.end()), median(axis_errors), worst_axis,
        median(kasa_errors));
    EXPECT_LE(median(radius_errors), 0.01);
    EXPECT_LE(std::abs(median(signed_errors)), 0.005);  // no bias either way
    EXPECT_LE(worst_axis, 0.1);
}

TEST(CylinderBias, Radius8SeenAsA120DegreeArc) {
    check_radius(8.0);
}

TEST(CylinderBias, Radius4SeenAsA120DegreeArc) {
    check_radius(4.0);
}

}  // namespace
}  // namespace binlight::fit
