// Known answers for the seen extent along a cylinder's or cone's axis: the
// run of heights around the median, ended by a gap wider than the limit.

#include "fit/extent.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

namespace binlight::fit {
namespace {

// Points on a cylinder about the z axis through (10, 20, 30), radius 6, at
// every `step` mm of height in [from, to].
void add_ring_heights(std::vector<Eigen::Vector3f>& points, double from, double to, double step) {
    for (double h = from; h <= to + 1e-9; h += step) {
        for (int k = 0; k < 8; ++k) {
            const double angle = k * M_PI / 8.0;
            points.emplace_back(static_cast<float>(10.0 + 6.0 * std::cos(angle)),
                                static_cast<float>(20.0 + 6.0 * std::sin(angle)), static_cast<float>(30.0 + h));
        }
    }
}

// Every point's index, and the scratch measure_extent needs for them.
struct Inputs {
    explicit Inputs(std::size_t n) : indices(n), scratch(n) { std::iota(indices.begin(), indices.end(), 0U); }
    std::vector<std::uint32_t> indices;
    std::vector<double> scratch;
};

Cylinder measured(const std::vector<Eigen::Vector3f>& points, double max_gap_mm, double trim) {
    Inputs in(points.size());
    Cylinder c;
    c.point = {10.0, 20.0, 0.0};
    c.axis = Eigen::Vector3d::UnitZ();
    c.radius = 6.0;
    measure_extent(c, points, in.indices, in.scratch, max_gap_mm, trim);
    return c;
}

TEST(Extent, APieceBeyondAGapDoesNotLengthenACylinder) {
    // A shank seen over 37 mm, 2.8 mm of nothing, then 1.6 mm of a
    // neighbour's points on the surface's continuation.
    std::vector<Eigen::Vector3f> points;
    add_ring_heights(points, -19.0, 18.0, 0.5);
    add_ring_heights(points, 20.8, 22.4, 0.4);
    const Cylinder c = measured(points, 2.0, 0.0);
    EXPECT_NEAR(c.length, 37.0, 1e-4);
    EXPECT_NEAR(c.point.z(), 30.0 - 0.5, 1e-4);
    EXPECT_NEAR(c.point.x(), 10.0, 1e-9);
}

TEST(Extent, AStrayFarAlongTheAxisIsLeftOut) {
    // Heights spread over more than a metre are measured by sorting.
    std::vector<Eigen::Vector3f> points;
    add_ring_heights(points, -20.0, 20.0, 0.5);
    add_ring_heights(points, 1500.0, 1500.0, 1.0);
    const Cylinder c = measured(points, 2.0, 0.0);
    EXPECT_NEAR(c.length, 40.0, 1e-4);
    EXPECT_NEAR(c.point.z(), 30.0, 1e-4);
}

TEST(Extent, AGapWithinTheLimitIsBridged) {
    std::vector<Eigen::Vector3f> points;
    add_ring_heights(points, -20.0, -1.0, 0.5);
    add_ring_heights(points, 1.0, 20.0, 0.5);  // 2 mm of missing pixels: the limit
    const Cylinder c = measured(points, 2.0, 0.0);
    EXPECT_NEAR(c.length, 40.0, 1e-4);
    EXPECT_NEAR(c.point.z(), 30.0, 1e-4);
}

TEST(Extent, TrimLeavesTheRunsOutermostPointsOut) {
    // 101 heights from -25 to 25; a 2 % trim leaves two at either end out.
    std::vector<Eigen::Vector3f> points;
    add_ring_heights(points, -25.0, 25.0, 0.5);
    const Cylinder c = measured(points, 2.0, 0.02);
    // 808 points, 16 of them (two heights) dropped at either end.
    EXPECT_NEAR(c.length, 48.0, 1e-4);
    EXPECT_NEAR(c.point.z(), 30.0, 1e-4);
}

TEST(Extent, AConeGetsItsNearAndFarEndsFromTheApex) {
    std::vector<Eigen::Vector3f> points;
    add_ring_heights(points, 5.0, 25.0, 0.5);
    add_ring_heights(points, 40.0, 42.0, 0.5);  // a stray piece far beyond
    Inputs in(points.size());
    Cone cone;
    cone.apex = {10.0, 20.0, 30.0};
    cone.axis = Eigen::Vector3d::UnitZ();
    measure_extent(cone, points, in.indices, in.scratch, 2.0);
    EXPECT_NEAR(cone.near_mm, 5.0, 1e-4);
    EXPECT_NEAR(cone.far_mm, 25.0, 1e-4);
}

}  // namespace
}  // namespace binlight::fit
