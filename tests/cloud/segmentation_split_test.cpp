// Splitting a segment in two (touching parts the edges did not part): the
// cells move to a new segment at the end of the table and both segments'
// statistics follow them.

#include <gtest/gtest.h>

#include <vector>

#include "cloud/bin_model.hpp"
#include "cloud/normals.hpp"
#include "cloud/segmentation.hpp"

namespace binlight::cloud {
namespace {

TEST(Segmenter, SplitMovesCellsToANewSegmentAndCountsBothAgain) {
    // A flat 20 x 10 patch, 1 mm apart, facing up: one segment.
    constexpr int kWidth = 20;
    constexpr int kHeight = 10;
    OrganisedCloud cloud(kWidth, kHeight);
    std::vector<SurfaceNormal> normals(cloud.points.size());
    const std::vector<BinRole> roles(cloud.points.size(), BinRole::content);
    for (int row = 0; row < kHeight; ++row) {
        for (int col = 0; col < kWidth; ++col) {
            cloud.at(col, row) = {static_cast<float>(col), static_cast<float>(row), 5.0f};
            normals[static_cast<std::size_t>(row) * kWidth + col] = {0.0f, 0.0f, 1.0f, 0.0f};
        }
    }
    Segmenter segmenter(kWidth, kHeight, 2);
    SegmentationParams params;
    params.min_points = 10;
    const auto segments = segmenter.segment(cloud, normals, roles, {}, params);
    ASSERT_EQ(segments.size(), 1u);
    const int before = segments[0].points;

    // The columns from 12 on, within the segment.
    std::vector<std::int32_t> cells;
    for (int row = 0; row < kHeight; ++row) {
        for (int col = 12; col < kWidth; ++col) {
            const std::int32_t i = row * kWidth + col;
            if (segmenter.labels()[static_cast<std::size_t>(i)] == 0) {
                cells.push_back(i);
            }
        }
    }
    ASSERT_FALSE(cells.empty());
    ASSERT_EQ(segmenter.split(0, cells, cloud, normals), 1);
    const auto after = segmenter.segments();
    ASSERT_EQ(after.size(), 2u);
    EXPECT_EQ(after[0].points + after[1].points, before);
    EXPECT_EQ(after[1].points, static_cast<int>(cells.size()));
    EXPECT_EQ(after[1].label, 1);
    EXPECT_GE(after[1].min_col, 12);
    EXPECT_LT(after[0].max_col, 12);
    EXPECT_LT(after[0].centroid.x(), 12.0f);
    EXPECT_GT(after[1].centroid.x(), 12.0f);
    EXPECT_NEAR(after[1].mean_normal.z(), 1.0f, 1e-6f);
    for (const std::int32_t i : cells) {
        EXPECT_EQ(segmenter.labels()[static_cast<std::size_t>(i)], 1);
    }
    // The table holds two: a third segment has no room.
    EXPECT_EQ(segmenter.split(0, std::span<const std::int32_t>(cells).first(0), cloud, normals), -1);
}

}  // namespace
}  // namespace binlight::cloud
