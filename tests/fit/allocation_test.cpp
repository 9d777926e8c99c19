// After a warm-up fit, fits make no heap allocation: none through
// operator new, none through malloc, for RANSAC, the plane's PCA and the
// Levenberg-Marquardt refinement alike.

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "fit/fitter.hpp"
#include "fit/profile_match.hpp"
#include "fit/rotational.hpp"
#include "fit/synthetic.hpp"
#include "support/allocation_counter.hpp"
#include "support/malloc_counter.hpp"

namespace binlight::fit {
namespace {

struct Counts {
    long news = 0;
    long mallocs = 0;
};

template <typename Model>
Counts count_fits(Fitter& fitter, const Model& model, const testing::Segment& s, bool refine) {
    std::vector<std::uint8_t> flags(s.size());
    const FitParams params{.refine = refine};
    EXPECT_EQ(fitter.fit(model, s.points, s.normals, params, flags).status, FitStatus::ok);  // warm-up
    const long news = binlight::testing::heap_allocations();
    const long mallocs = binlight::testing::malloc_calls();
    bool all_ok = true;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const FitParams seeded{.ransac = {.seed = seed}, .refine = refine};
        all_ok = all_ok && fitter.fit(model, s.points, s.normals, seeded, flags).status == FitStatus::ok;
    }
    const Counts counts{binlight::testing::heap_allocations() - news, binlight::testing::malloc_calls() - mallocs};
    EXPECT_TRUE(all_ok);
    return counts;
}

TEST(Allocation, NoneForAnyFitRefinedOrNot) {
    SplitMix64 random(21);
    testing::Segment plane =
        testing::plane_patch({0.0, 0.0, 500.0}, Eigen::Vector3d(0.1, 0.2, -1.0).normalized(), 30.0, 3000, {}, random);
    testing::Segment sphere = testing::sphere_view({5.0, 0.0, 480.0}, 15.0, 3000, {}, random);
    testing::Segment cylinder = testing::cylinder_view({0.0, 5.0, 520.0}, Eigen::Vector3d(1.0, 0.2, 0.1).normalized(),
                                                       8.0, 40.0, 90.0, 3000, {}, random);
    testing::Segment cone = testing::cone_view({0.0, -5.0, 470.0}, Eigen::Vector3d(0.1, 1.0, 0.2).normalized(), 0.4,
                                               10.0, 40.0, 3000, {}, random);
    for (testing::Segment* s : {&plane, &sphere, &cylinder, &cone}) {
        testing::add_outliers(*s, 0.25, 5.0, random);
    }
    Fitter fitter(4096);

    const Counts plane_counts = count_fits(fitter, PlaneModel{}, plane, true);
    EXPECT_EQ(plane_counts.news, 0);
    if (!binlight::testing::malloc_counting()) {
        std::printf("malloc is not counted in this build (AddressSanitizer): operator new only\n");
    }
    EXPECT_EQ(plane_counts.mallocs, 0);
    for (const bool refine : {false, true}) {
        const Counts s = count_fits(fitter, SphereModel{}, sphere, refine);
        const Counts c = count_fits(fitter, CylinderModel{}, cylinder, refine);
        const Counts k = count_fits(fitter, ConeModel{}, cone, refine);
        EXPECT_EQ(s.news + c.news + k.news, 0) << "refine " << refine;
        EXPECT_EQ(s.mallocs, 0) << "sphere, refine " << refine;
        EXPECT_EQ(c.mallocs, 0) << "cylinder, refine " << refine;
        EXPECT_EQ(k.mallocs, 0) << "cone, refine " << refine;
    }
}

TEST(Allocation, NoneForTheSymmetryAxisProfileAndMatch) {
    SplitMix64 random(22);
    const testing::Segment shaft = testing::cylinder_view(
        {0.0, 5.0, 520.0}, Eigen::Vector3d(1.0, 0.2, 0.1).normalized(), 8.0, 40.0, 90.0, 3000, {}, random);
    RotationalFitter fitter(4096);
    std::vector<ProfileSlice> slices(128);
    const std::vector<ProfileSection> part{{.radius_mm = 8.0, .length_mm = 40.0}};
    const auto run = [&](std::uint64_t seed) {
        SymmetryAxis axis;
        int count = 0;
        return fitter.find_axis(shaft.points, shaft.normals, {.seed = seed}, axis) == FitStatus::ok &&
               fitter.radius_profile(shaft.points, shaft.normals, {}, axis, slices, count) == FitStatus::ok &&
               match_profile(std::span(slices).first(static_cast<std::size_t>(count)), part, {}).status ==
                   FitStatus::ok;
    };
    ASSERT_TRUE(run(1));
    const long news = binlight::testing::heap_allocations();
    const long mallocs = binlight::testing::malloc_calls();
    bool all_ok = true;
    for (std::uint64_t seed = 2; seed <= 6; ++seed) {
        all_ok = all_ok && run(seed);
    }
    EXPECT_EQ(binlight::testing::heap_allocations() - news, 0);
    EXPECT_EQ(binlight::testing::malloc_calls() - mallocs, 0);
    EXPECT_TRUE(all_ok);
}

}  // namespace
}  // namespace binlight::fit
