// Normals against analytic surfaces seen by a pinhole camera: a tilted plane
// (exact), a sphere and a cylinder (the true normal at each point), a step
// between two planes (each side keeps its own normal), holes and edges.

#include "cloud/normals.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "support/allocation_counter.hpp"

namespace binlight::cloud {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;
constexpr double kFocal = 1200.0;  // 0.6-0.7 mm between points, as in the cell

using Surface = std::function<std::optional<Eigen::Vector3d>(const Eigen::Vector3d& ray)>;
using TrueNormal = std::function<Eigen::Vector3d(const Eigen::Vector3d& point)>;

OrganisedCloud render(const Surface& surface) {
    OrganisedCloud cloud(kWidth, kHeight);
    for (int row = 0; row < kHeight; ++row) {
        for (int col = 0; col < kWidth; ++col) {
            const Eigen::Vector3d ray((col - 0.5 * kWidth) / kFocal, (row - 0.5 * kHeight) / kFocal, 1.0);
            if (const auto p = surface(ray)) {
                cloud.at(col, row) = {static_cast<float>(p->x()), static_cast<float>(p->y()),
                                      static_cast<float>(p->z())};
            }
        }
    }
    return cloud;
}

// The largest angle (degrees) between estimated and true normals over the
// points that have both, and how many there were.
std::pair<double, int> worst_angle(const OrganisedCloud& cloud, const std::vector<SurfaceNormal>& normals,
                                   const TrueNormal& truth) {
    double worst = 0.0;
    int compared = 0;
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
        if (!normals[i].valid()) {
            continue;
        }
        const Point3f& p = cloud.points[i];
        const Eigen::Vector3d n(normals[i].x, normals[i].y, normals[i].z);
        const Eigen::Vector3d t = truth({p.x, p.y, p.z});
        worst = std::max(worst, std::acos(std::clamp(n.dot(t), -1.0, 1.0)) * 180.0 / M_PI);
        ++compared;
    }
    return {worst, compared};
}

// Within the window's radius of the image border the window is one-sided,
// which on a curved surface tilts the normal.
bool at_image_border(std::size_t i) {
    const int col = static_cast<int>(i % kWidth);
    const int row = static_cast<int>(i / kWidth);
    const int r = NormalParams{}.radius_px;
    return col < r || row < r || col >= kWidth - r || row >= kHeight - r;
}

TEST(Normals, ATiltedPlaneIsExactAndFacesTheCamera) {
    const Eigen::Vector3d normal = Eigen::Vector3d(0.3, -0.2, -1.0).normalized();
    const Eigen::Vector3d on(0.0, 0.0, 800.0);
    const OrganisedCloud cloud = render([&](const Eigen::Vector3d& ray) -> std::optional<Eigen::Vector3d> {
        return ray * (normal.dot(on) / normal.dot(ray));
    });
    std::vector<SurfaceNormal> normals(cloud.points.size());
    estimate_normals(cloud, {}, normals);
    const auto [worst, compared] = worst_angle(cloud, normals, [&](const Eigen::Vector3d&) { return normal; });
    EXPECT_EQ(compared, kWidth * kHeight);  // image corners included
    EXPECT_LT(worst, 0.05);                 // float points
    for (const SurfaceNormal& n : normals) {
        ASSERT_LT(n.curvature, 1e-4);
    }
}

TEST(Normals, SphereAndCylinderGiveTheirTrueNormals) {
    const Eigen::Vector3d centre(10.0, -5.0, 700.0);
    const double radius = 60.0;
    const OrganisedCloud sphere = render([&](const Eigen::Vector3d& ray) -> std::optional<Eigen::Vector3d> {
        const Eigen::Vector3d d = ray.normalized();
        const double b = d.dot(centre);
        const double disc = b * b - (centre.squaredNorm() - radius * radius);
        if (disc < 0.0) {
            return std::nullopt;
        }
        return d * (b - std::sqrt(disc));
    });
    std::vector<SurfaceNormal> normals(sphere.points.size());
    estimate_normals(sphere, {}, normals);
    const auto [sphere_worst, on_sphere] = worst_angle(
        sphere, normals, [&](const Eigen::Vector3d& p) { return Eigen::Vector3d((p - centre).normalized()); });
    EXPECT_GT(on_sphere, 5000);
    // Away from the silhouette (where the surface turns from the camera and
    // a window spans a large arc) the fit follows the sphere closely.
    EXPECT_LT(sphere_worst, 20.0);
    int inner = 0;
    int inner_good = 0;
    for (std::size_t i = 0; i < sphere.points.size(); ++i) {
        const Point3f& p = sphere.points[i];
        if (!normals[i].valid() || at_image_border(i)) {
            continue;
        }
        const Eigen::Vector3d t = (Eigen::Vector3d(p.x, p.y, p.z) - centre).normalized();
        if (-t.z() > 0.5) {  // facing the camera within 60 degrees
            ++inner;
            const Eigen::Vector3d n(normals[i].x, normals[i].y, normals[i].z);
            inner_good += n.dot(t) > std::cos(0.5 * M_PI / 180.0) ? 1 : 0;
        }
    }
    EXPECT_EQ(inner_good, inner);

    // A cylinder along the image's x axis.
    const double axis_y = 0.0;
    const double axis_z = 650.0;
    const double r = 40.0;
    const OrganisedCloud cylinder = render([&](const Eigen::Vector3d& ray) -> std::optional<Eigen::Vector3d> {
        // (t ry - axis_y)^2 + (t - axis_z)^2 = r^2
        const double a = ray.y() * ray.y() + 1.0;
        const double b = -2.0 * (ray.y() * axis_y + axis_z);
        const double c = axis_y * axis_y + axis_z * axis_z - r * r;
        const double disc = b * b - 4.0 * a * c;
        if (disc < 0.0) {
            return std::nullopt;
        }
        return ray * ((-b - std::sqrt(disc)) / (2.0 * a));
    });
    std::vector<SurfaceNormal> cylinder_normals(cylinder.points.size());
    estimate_normals(cylinder, {}, cylinder_normals);
    int facing = 0;
    int facing_good = 0;
    for (std::size_t i = 0; i < cylinder.points.size(); ++i) {
        if (!cylinder_normals[i].valid() || at_image_border(i)) {
            continue;
        }
        const Point3f& p = cylinder.points[i];
        const Eigen::Vector3d t = Eigen::Vector3d(0.0, p.y - axis_y, p.z - axis_z).normalized();
        if (-t.z() > 0.5) {
            ++facing;
            const Eigen::Vector3d n(cylinder_normals[i].x, cylinder_normals[i].y, cylinder_normals[i].z);
            facing_good += n.dot(t) > std::cos(0.5 * M_PI / 180.0) ? 1 : 0;
        }
    }
    EXPECT_GT(facing, 3000);
    EXPECT_EQ(facing_good, facing);
}

// A step: the left half at 700 mm, the right half at 720 mm, both facing the
// camera. Each side keeps its own normal right up to the step, where a
// window mixing both would tilt.
TEST(Normals, NeighboursAcrossADepthEdgeAreLeftOut) {
    OrganisedCloud cloud = render([](const Eigen::Vector3d& ray) -> std::optional<Eigen::Vector3d> {
        return ray * (ray.x() < 0.0 ? 700.0 : 720.0);
    });
    std::vector<SurfaceNormal> normals(cloud.points.size());
    estimate_normals(cloud, {}, normals);
    for (const SurfaceNormal& n : normals) {
        ASSERT_TRUE(n.valid());
        ASSERT_GT(-n.z, 0.99999);
    }
}

TEST(Normals, HolesIsolatedPointsAndBadArguments) {
    OrganisedCloud cloud(kWidth, kHeight);    // all NaN
    cloud.at(50, 50) = {0.0f, 0.0f, 500.0f};  // alone
    cloud.at(52, 50) = {2.0f, 0.0f, 500.0f};
    std::vector<SurfaceNormal> normals(cloud.points.size());
    const long before = testing::heap_allocations();
    estimate_normals(cloud, {}, normals);
    EXPECT_EQ(testing::heap_allocations() - before, 0);
    for (const SurfaceNormal& n : normals) {
        ASSERT_FALSE(n.valid());  // too few neighbours everywhere
    }
    std::vector<SurfaceNormal> short_output(10);
    EXPECT_THROW(estimate_normals(cloud, {}, short_output), std::invalid_argument);
    EXPECT_THROW(estimate_normals(cloud, {.radius_px = 0}, normals), std::invalid_argument);
    EXPECT_THROW(estimate_normals(cloud, {.max_distance_mm = 0.0f}, normals), std::invalid_argument);
    EXPECT_THROW(estimate_normals(cloud, {.min_points = 2}, normals), std::invalid_argument);
}

TEST(Normals, MaskLimitsTheWork) {
    const OrganisedCloud cloud =
        render([](const Eigen::Vector3d& ray) -> std::optional<Eigen::Vector3d> { return ray * 700.0; });
    std::vector<std::uint8_t> mask(cloud.points.size(), 0);
    for (std::size_t i = 0; i < mask.size(); i += 3) {
        mask[i] = 1;
    }
    std::vector<SurfaceNormal> normals(cloud.points.size());
    estimate_normals(cloud, {}, normals, mask);
    for (std::size_t i = 0; i < mask.size(); ++i) {
        ASSERT_EQ(normals[i].valid(), mask[i] != 0) << i;
    }
    std::vector<std::uint8_t> short_mask(10, 1);
    EXPECT_THROW(estimate_normals(cloud, {}, normals, short_mask), std::invalid_argument);
}

// The Newton solver against Eigen's trigonometric closed form, on patch-like
// covariances (one small eigenvalue), near-degenerate ones (a line, a ball)
// and an exactly repeated pair.
TEST(Normals, SmallestEigenvectorMatchesTheClosedForm) {
    std::uint64_t state = 12345;
    const auto uniform = [&state] {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<double>(state >> 11) / 9007199254740992.0;
    };
    for (int trial = 0; trial < 3000; ++trial) {
        const Eigen::Quaterniond q =
            Eigen::Quaterniond(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5, uniform() - 0.5).normalized();
        const int kind = trial % 4;
        Eigen::Vector3d eigenvalues(uniform() * 1e-3, 0.5 + uniform(), 0.5 + uniform());  // a patch
        if (kind == 1) {
            eigenvalues = {uniform() * 1e-3, uniform() * 1e-3, 1.0};  // a line
        } else if (kind == 2) {
            eigenvalues = {1.0, 1.0 + 1e-9 * uniform(), 1.2};  // a ball-like scatter
        } else if (kind == 3) {
            eigenvalues = {0.2, 0.2, 1.0};  // repeated smallest
        }
        const Eigen::Matrix3d r = q.toRotationMatrix();
        const Eigen::Matrix3d c = r * eigenvalues.asDiagonal() * r.transpose();
        Eigen::Vector3d vector;
        double value = 0.0;
        smallest_eigenvector(c, vector, value);
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> reference;
        reference.computeDirect(c);
        ASSERT_NEAR(value, reference.eigenvalues()[0], 1e-9) << trial;
        ASSERT_NEAR(vector.norm(), 1.0, 1e-9);
        // An eigenvector of the smallest eigenvalue, whichever one of a
        // repeated pair.
        ASSERT_LT((c * vector - value * vector).norm(), 1e-7) << trial;
        if (kind == 0) {
            ASSERT_GT(std::abs(vector.dot(reference.eigenvectors().col(0))), 1.0 - 1e-9) << trial;
        }
    }
}

}  // namespace
}  // namespace binlight::cloud
