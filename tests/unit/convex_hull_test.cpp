// The planar convex hull: a square with points inside and on its edges,
// collinear and repeated points, the degenerate sets, and the hull of
// random points holding every point on its inner side.

#include "geom/convex_hull.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace binlight::geom {
namespace {

std::vector<Eigen::Vector2d> hull_of(std::vector<Eigen::Vector2d> points) {
    std::vector<Eigen::Vector2d> hull(points.size() + 1);
    hull.resize(convex_hull(points, hull));
    return hull;
}

TEST(ConvexHull, ASquareWithPointsInsideAndOnItsEdges) {
    const auto hull = hull_of({{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}, {1, 0}, {2, 1}, {0.5, 1.5}, {0, 0}, {2, 2}});
    ASSERT_EQ(hull.size(), 4u);
    EXPECT_EQ(hull[0], Eigen::Vector2d(0, 0));
    EXPECT_EQ(hull[1], Eigen::Vector2d(2, 0));
    EXPECT_EQ(hull[2], Eigen::Vector2d(2, 2));
    EXPECT_EQ(hull[3], Eigen::Vector2d(0, 2));
}

TEST(ConvexHull, DegenerateSets) {
    EXPECT_EQ(hull_of({}).size(), 0u);
    EXPECT_EQ(hull_of({{1, 1}, {1, 1}}).size(), 1u);
    EXPECT_EQ(hull_of({{0, 0}, {1, 1}}).size(), 2u);
    // Collinear points: the two ends.
    const auto line = hull_of({{0, 0}, {1, 1}, {2, 2}, {3, 3}});
    ASSERT_EQ(line.size(), 2u);
    EXPECT_EQ(line[0], Eigen::Vector2d(0, 0));
    EXPECT_EQ(line[1], Eigen::Vector2d(3, 3));
}

TEST(ConvexHull, EveryPointLiesInsideTheHullOfRandomPoints) {
    std::mt19937 random(7);
    std::normal_distribution<double> normal(0.0, 10.0);
    std::vector<Eigen::Vector2d> points(2000);
    for (auto& p : points) {
        p = {normal(random), normal(random)};
    }
    const auto hull = hull_of(points);
    ASSERT_GE(hull.size(), 3u);
    EXPECT_LT(hull.size(), 60u);
    for (std::size_t i = 0; i < hull.size(); ++i) {
        const Eigen::Vector2d a = hull[i];
        const Eigen::Vector2d b = hull[(i + 1) % hull.size()];
        for (const Eigen::Vector2d& p : points) {
            EXPECT_GE((b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x()), -1e-9);
        }
    }
}

}  // namespace
}  // namespace binlight::geom
