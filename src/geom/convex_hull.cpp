#include "geom/convex_hull.hpp"

#include <algorithm>
#include <cassert>

namespace binlight::geom {
namespace {

// > 0 when o -> a -> b turns counter-clockwise.
double turn(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

std::size_t convex_hull(std::span<Eigen::Vector2d> points, std::span<Eigen::Vector2d> hull) {
    assert(hull.size() >= points.size() + 1);
    const auto less = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
        return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
    };
    std::sort(points.begin(), points.end(), less);
    const auto end = std::unique(points.begin(), points.end());
    const auto n = static_cast<std::size_t>(end - points.begin());
    if (n < 3) {
        std::copy(points.begin(), end, hull.begin());
        return n;
    }
    std::size_t k = 0;
    // The lower chain left to right, then the upper right to left.
    for (std::size_t i = 0; i < n; ++i) {
        while (k >= 2 && turn(hull[k - 2], hull[k - 1], points[i]) <= 0.0) {
            --k;
        }
        hull[k++] = points[i];
    }
    const std::size_t lower = k + 1;
    for (std::size_t i = n - 1; i-- > 0;) {
        while (k >= lower && turn(hull[k - 2], hull[k - 1], points[i]) <= 0.0) {
            --k;
        }
        hull[k++] = points[i];
    }
    return k - 1;  // the last is the first again
}

}  // namespace binlight::geom
