// A two-section shaft (a bolt: shank r 6 mm x 20 mm, head r 10 mm x 8 mm,
// with its shoulder and end faces) seen from one side with 0.05 mm depth
// noise: the axis from normal pairs, the radius profile on 1 mm slices, the
// step within 1 mm, and the profile match finding which end is the head.

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "fit/profile_match.hpp"
#include "fit/rotational.hpp"
#include "fit/synthetic.hpp"

namespace binlight::fit {
namespace {

using testing::Segment;

const std::vector<ProfileSection> kBolt{{.radius_mm = 6.0, .length_mm = 20.0}, {.radius_mm = 10.0, .length_mm = 8.0}};

// Uniform by area over the sections' sides and the flat faces between and
// at the ends of them, as far as they face the camera. `base` is the
// part's z = 0 on the axis.
Segment revolved_view(const Eigen::Vector3d& base, const Eigen::Vector3d& axis, const std::vector<ProfileSection>& part,
                      int count, SplitMix64& random) {
    Eigen::Vector3d e1;
    Eigen::Vector3d e2;
    orthonormal_basis(axis, e1, e2);
    // Sides, then faces (end at 0, steps, end at the far end).
    struct Patch {
        double z0, z1, r0, r1;  // side: z range at radius r0; face: at z0, radii r0..r1
        bool side;
        double area;
    };
    std::vector<Patch> patches;
    double z = 0.0;
    double previous = 0.0;
    for (const ProfileSection& s : part) {
        patches.push_back({z, z + s.length_mm, s.radius_mm, s.radius_mm, true, 2 * M_PI * s.radius_mm * s.length_mm});
        const double lo = std::min(previous, s.radius_mm);
        const double hi = std::max(previous, s.radius_mm);
        patches.push_back({z, z, lo, hi, false, M_PI * (hi * hi - lo * lo)});
        previous = s.radius_mm;
        z += s.length_mm;
    }
    patches.push_back({z, z, 0.0, previous, false, M_PI * previous * previous});
    double total = 0.0;
    for (const Patch& p : patches) {
        total += p.area;
    }
    Segment s;
    while (static_cast<int>(s.size()) < count) {
        double pick = random.uniform() * total;
        std::size_t k = 0;
        while (k + 1 < patches.size() && pick > patches[k].area) {
            pick -= patches[k].area;
            ++k;
        }
        const Patch& patch = patches[k];
        const double phi = 2.0 * M_PI * random.uniform();
        const Eigen::Vector3d out = std::cos(phi) * e1 + std::sin(phi) * e2;
        Eigen::Vector3d p;
        Eigen::Vector3d n;
        if (patch.side) {
            const double along = patch.z0 + (patch.z1 - patch.z0) * random.uniform();
            p = base + axis * along + out * patch.r0;
            n = out;
        } else {
            const double r =
                std::sqrt(patch.r0 * patch.r0 + (patch.r1 * patch.r1 - patch.r0 * patch.r0) * random.uniform());
            p = base + axis * patch.z0 + out * r;
            n = axis;  // either way: add_point turns it towards the camera
            if (n.dot(-p) < 0.0) {
                n = -n;
            }
        }
        if (testing::faces_camera(p, n)) {
            testing::add_point(s, p, n, {}, random);
        }
    }
    return s;
}

struct Bolt {
    Eigen::Vector3d base;
    Eigen::Vector3d axis;
    Segment segment;
};

Bolt make_bolt(std::uint64_t seed) {
    SplitMix64 random(seed);
    const Eigen::Vector3d centre{30.0 * (random.uniform() - 0.5), 30.0 * (random.uniform() - 0.5), 500.0};
    const Eigen::Vector3d axis = testing::random_axis(random, centre, 50.0);
    const Eigen::Vector3d base = centre - 14.0 * axis;
    return {base, axis, revolved_view(base, axis, kBolt, 6000, random)};
}

TEST(Rotational, BoltAxisProfileStepAndHeadEnd) {
    RotationalFitter fitter(8192);
    std::vector<ProfileSlice> slices(256);
    double worst_axis_pairs = 0.0;
    double worst_axis = 0.0;
    double worst_step = 0.0;
    double worst_radius = 0.0;
    double worst_head = 0.0;
    double worst_score = 0.0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        const Bolt bolt = make_bolt(seed);
        SymmetryAxis axis;
        ASSERT_EQ(fitter.find_axis(bolt.segment.points, bolt.segment.normals, {.seed = seed}, axis), FitStatus::ok);
        EXPECT_GT(axis.axis_points, 50);
        worst_axis_pairs = std::max(worst_axis_pairs, testing::degrees_between_axes(axis.axis, bolt.axis));
        int count = 0;
        ASSERT_EQ(fitter.radius_profile(bolt.segment.points, bolt.segment.normals, {}, axis, slices, count),
                  FitStatus::ok);
        worst_axis = std::max(worst_axis, testing::degrees_between_axes(axis.axis, bolt.axis));
        EXPECT_LT(testing::distance_to_line(axis.point, bolt.base, bolt.axis), 0.1);
        ASSERT_GE(count, 24);
        const std::span<const ProfileSlice> profile(slices.data(), static_cast<std::size_t>(count));

        // Where the shoulder (z = 20) lies along the fitted axis.
        const double step_true = axis.axis.dot(bolt.base + 20.0 * bolt.axis - axis.point);
        const double sign = axis.axis.dot(bolt.axis) > 0.0 ? 1.0 : -1.0;
        // The step: between the two neighbouring slices that cross r = 8.
        double step = std::nan("");
        for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
            ASSERT_LT(profile[i].position_mm, profile[i + 1].position_mm);
            if ((profile[i].radius_mm - 8.0) * (profile[i + 1].radius_mm - 8.0) < 0.0) {
                step = 0.5 * (profile[i].position_mm + profile[i + 1].position_mm);
            }
        }
        worst_step = std::max(worst_step, std::abs(step - step_true));
        // Away from the shoulder and the ends, each slice has its section's radius.
        for (const ProfileSlice& slice : profile) {
            const double z = 20.0 + sign * (slice.position_mm - step_true);
            if ((z > 1.5 && z < 18.5) || (z > 21.5 && z < 26.5)) {
                worst_radius = std::max(worst_radius, std::abs(slice.radius_mm - section_radius(kBolt, z)));
            }
        }

        const ProfileMatch match = match_profile(profile, kBolt, {});
        ASSERT_EQ(match.status, FitStatus::ok);
        // The head end (z = 28) of the matched placement, against the truth.
        const double head = match.flipped ? match.offset_mm - 28.0 : match.offset_mm + 28.0;
        const double head_true = axis.axis.dot(bolt.base + 28.0 * bolt.axis - axis.point);
        worst_head = std::max(worst_head, std::abs(head - head_true));
        EXPECT_EQ(match.flipped, sign < 0.0);
        EXPECT_GT(match.reversed_score_mm, match.score_mm + 0.5) << "the head tells the ends apart";
        worst_score = std::max(worst_score, match.score_mm);
        // The part turned end for end matches the other way round, as well.
        const std::vector<ProfileSection> reversed{kBolt[1], kBolt[0]};
        const ProfileMatch other = match_profile(profile, reversed, {});
        ASSERT_EQ(other.status, FitStatus::ok);
        EXPECT_NE(other.flipped, match.flipped);
        EXPECT_NEAR(other.score_mm, match.score_mm, 0.05);
    }
    std::printf(
        "bolt (10 views): axis from pairs %.3f deg, after slices %.3f deg; step %.3f mm; slice radius %.3f mm; head "
        "end %.3f mm; match score up to %.3f mm\n",
        worst_axis_pairs, worst_axis, worst_step, worst_radius, worst_head, worst_score);
    EXPECT_LT(worst_axis_pairs, 1.0);
    EXPECT_LT(worst_axis, 0.2);
    EXPECT_LT(worst_step, 1.0);
    EXPECT_LT(worst_radius, 0.05);
    EXPECT_LT(worst_head, 1.0);
    EXPECT_LT(worst_score, 0.2);
}

TEST(Rotational, SameSeedSameAxisAndProfile) {
    const Bolt bolt = make_bolt(5);
    RotationalFitter fitter(8192);
    SymmetryAxis a;
    SymmetryAxis b;
    ASSERT_EQ(fitter.find_axis(bolt.segment.points, bolt.segment.normals, {.seed = 3}, a), FitStatus::ok);
    ASSERT_EQ(fitter.find_axis(bolt.segment.points, bolt.segment.normals, {.seed = 3}, b), FitStatus::ok);
    EXPECT_EQ(a.point, b.point);
    EXPECT_EQ(a.axis, b.axis);
    std::vector<ProfileSlice> sa(64);
    std::vector<ProfileSlice> sb(64);
    int na = 0;
    int nb = 0;
    ASSERT_EQ(fitter.radius_profile(bolt.segment.points, bolt.segment.normals, {}, a, sa, na), FitStatus::ok);
    ASSERT_EQ(fitter.radius_profile(bolt.segment.points, bolt.segment.normals, {}, b, sb, nb), FitStatus::ok);
    ASSERT_EQ(na, nb);
    for (int i = 0; i < na; ++i) {
        EXPECT_EQ(sa[i].radius_mm, sb[i].radius_mm);
        EXPECT_EQ(sa[i].position_mm, sb[i].position_mm);
    }
}

TEST(Rotational, ASphereHasNoAxisAndBadInputIsRefused) {
    RotationalFitter fitter(4096);
    SplitMix64 random(8);
    const Segment sphere = testing::sphere_view({0.0, 0.0, 500.0}, 10.0, 2000, {}, random);
    SymmetryAxis axis;
    // Every normal line meets in the centre: the axis points do not spread.
    EXPECT_EQ(fitter.find_axis(sphere.points, sphere.normals, {}, axis), FitStatus::no_consensus);
    EXPECT_EQ(fitter.find_axis(PointSpan{}, NormalSpan{}, {}, axis), FitStatus::too_few_points);
    EXPECT_EQ(fitter.find_axis(sphere.points, NormalSpan(sphere.normals).first(10), {}, axis),
              FitStatus::invalid_input);
    const std::vector<Eigen::Vector3f> same(100, Eigen::Vector3f(0.0f, 0.0f, 500.0f));
    const std::vector<Eigen::Vector3f> up(100, Eigen::Vector3f(0.0f, 0.0f, -1.0f));
    EXPECT_EQ(fitter.find_axis(same, up, {}, axis), FitStatus::too_few_points);
    const std::vector<Eigen::Vector3f> too_many(5000, Eigen::Vector3f(0.0f, 0.0f, 500.0f));
    EXPECT_EQ(fitter.find_axis(too_many, too_many, {}, axis), FitStatus::invalid_input);

    std::vector<ProfileSlice> slices(8);
    int count = -1;
    SymmetryAxis along_x{.point = {0.0, 0.0, 500.0}, .axis = Eigen::Vector3d::UnitX(), .axis_points = 0};
    // A 20 mm sphere is 20 slices long: more than 8.
    EXPECT_EQ(fitter.radius_profile(sphere.points, sphere.normals, {}, along_x, slices, count),
              FitStatus::invalid_input);
    EXPECT_EQ(count, 0);
    EXPECT_EQ(fitter.radius_profile(sphere.points, sphere.normals, {.slice_mm = 0.0}, along_x, slices, count),
              FitStatus::invalid_input);

    EXPECT_EQ(match_profile({}, kBolt, {}).status, FitStatus::too_few_points);
    const std::vector<ProfileSlice> one{{.position_mm = 0.0, .radius_mm = 6.0, .points = 20, .rms_mm = 0.0}};
    EXPECT_EQ(match_profile(one, {}, {}).status, FitStatus::invalid_input);
    const std::vector<ProfileSection> empty_section{{.radius_mm = 6.0, .length_mm = 0.0}};
    EXPECT_EQ(match_profile(one, empty_section, {}).status, FitStatus::invalid_input);
    EXPECT_EQ(match_profile(one, kBolt, {}).status, FitStatus::ok);
}

}  // namespace
}  // namespace binlight::fit
