// The bin model and the segmentation on simulated scans with the precise
// pattern set, held against the truth: the floor and walls where the
// simulator put them, segments that each lie on one part, and every part
// that shows enough of itself covered by a segment.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "cloud/bin_model.hpp"
#include "cloud/normals.hpp"
#include "cloud/segmentation.hpp"
#include "cloud/working_cloud.hpp"
#include "drivers/sim/sim_scan.hpp"
#include "drivers/sim/world.hpp"

namespace binlight::sim {
namespace {

constexpr int kStride = 3;

struct Prepared {
    cloud::OrganisedCloud base;
    std::vector<cloud::SurfaceNormal> normals;
    std::vector<float> white;
    std::vector<std::uint16_t> part_id;  // truth, sampled like the cloud
};

// `normal_reach_mm`: how far a neighbour may be and still shape a normal;
// the bin's walls, seen at a grazing angle, need more than the parts.
Prepared prepare(const SimWorld& world, float normal_reach_mm = 4.0f) {
    const SimScan scan = scan_simulated(world, precise_pattern_set());
    const int width = cloud::sampled_extent(scan.camera_cloud.width, kStride);
    const int height = cloud::sampled_extent(scan.camera_cloud.height, kStride);
    Prepared p;
    p.base = cloud::OrganisedCloud(width, height);
    cloud::sample_into_frame(scan.camera_cloud, world.rig().T_base_camera, kStride, p.base);
    p.normals.resize(p.base.points.size());
    cloud::NormalParams normal_params;
    normal_params.viewpoint = world.rig().T_base_camera.translation().cast<float>();
    normal_params.max_distance_mm = normal_reach_mm;
    cloud::estimate_normals(p.base, normal_params, p.normals);
    p.white.resize(p.base.points.size());
    p.part_id.resize(p.base.points.size());
    const SurfaceMap& s = world.surface();
    for (int row = 0; row < height; ++row) {
        for (int col = 0; col < width; ++col) {
            const std::size_t j = static_cast<std::size_t>(cloud::sampled_pixel(row, kStride, s.height)) * s.width +
                                  cloud::sampled_pixel(col, kStride, s.width);
            p.white[static_cast<std::size_t>(row) * width + col] = scan.white[j];
            p.part_id[static_cast<std::size_t>(row) * width + col] = s.part_id[j];
        }
    }
    return p;
}

std::span<cloud::BinPoint> bin_scratch(const Prepared& p) {
    static std::vector<cloud::BinPoint> scratch;
    scratch.resize(p.base.points.size());
    return scratch;
}

cloud::BinGeometry prior_of(const SceneConfig& scene) {
    cloud::BinGeometry bin;
    bin.T_base_bin.translation() = scene.bin.floor_centre;
    bin.inner_x = scene.bin.inner_x;
    bin.inner_y = scene.bin.inner_y;
    bin.wall_height = scene.bin.wall_height;
    return bin;
}

TEST(BinModelSimulated, FindsAShiftedBinFromTheData) {
    SceneConfig scene = default_scene();
    scene.seed = 11;
    const SimWorld world(scene);
    const Prepared p = prepare(world, 10.0f);
    // The config believes the bin 12 mm off in x, 7 mm in y, 4 mm too low.
    cloud::BinGeometry prior = prior_of(scene);
    prior.T_base_bin.translation() += Eigen::Vector3d(12.0, -7.0, -4.0);
    const cloud::BinModel model = cloud::find_bin(p.base, p.normals, prior, {}, bin_scratch(p));
    const Eigen::Vector3d found = model.geometry.T_base_bin.translation();
    std::printf(
        "floor %s (%d points, rms %.3f mm), walls seen %d %d %d %d; origin (%.2f, %.2f, %.2f), inner %.2f x "
        "%.2f\n",
        model.floor_seen ? "seen" : "not seen", model.floor_points, model.floor_rms_mm, model.walls_seen[0],
        model.walls_seen[1], model.walls_seen[2], model.walls_seen[3], found.x(), found.y(), found.z(),
        model.geometry.inner_x, model.geometry.inner_y);
    ASSERT_TRUE(model.floor_seen);
    EXPECT_NEAR(found.z(), scene.bin.floor_centre.z(), 0.2);
    EXPECT_LT(std::acos(std::min(1.0, model.geometry.T_base_bin.linear().col(2).z())) * 180.0 / M_PI, 0.2);
    // The projector stands beyond the +x wall, so that wall's inner face is
    // in shadow; the other three are seen.
    EXPECT_TRUE(model.walls_seen[0]);
    EXPECT_FALSE(model.walls_seen[1]);
    EXPECT_TRUE(model.walls_seen[2]);
    EXPECT_TRUE(model.walls_seen[3]);
    EXPECT_NEAR(found.x(), scene.bin.floor_centre.x(), 0.5);  // from the -x wall and the known size
    EXPECT_NEAR(found.y(), scene.bin.floor_centre.y(), 0.5);
    EXPECT_NEAR(model.geometry.inner_y, scene.bin.inner_y, 0.5);
}

TEST(SegmentationSimulated, SegmentsLieOnOnePartAndCoverTheVisibleParts) {
    for (const cloud::SegmentationMethod method :
         {cloud::SegmentationMethod::edges, cloud::SegmentationMethod::region_growing}) {
        SceneConfig scene = default_scene();
        scene.seed = 7;
        const SimWorld world(scene);
        const Prepared p = prepare(world);
        const cloud::BinModel bin = cloud::find_bin(p.base, p.normals, prior_of(scene), {}, bin_scratch(p));
        std::vector<cloud::BinRole> roles(p.base.points.size());
        cloud::classify_bin_points(p.base, bin.geometry, {}, roles);
        cloud::Segmenter segmenter(p.base.width, p.base.height, 256);
        cloud::SegmentationParams params;
        params.method = method;
        const auto segments = segmenter.segment(p.base, p.normals, roles, p.white, params);
        const auto labels = segmenter.labels();

        // Per segment: its points per truth part.
        std::vector<std::map<int, int>> owners(segments.size());
        std::map<int, int> covered;  // part -> points in segments it owns
        for (std::size_t i = 0; i < labels.size(); ++i) {
            if (labels[i] >= 0) {
                ++owners[static_cast<std::size_t>(labels[i])][p.part_id[i]];
            }
        }
        int impure = 0;
        int on_bin = 0;
        for (std::size_t s = 0; s < segments.size(); ++s) {
            const auto best = std::max_element(owners[s].begin(), owners[s].end(),
                                               [](const auto& a, const auto& b) { return a.second < b.second; });
            if (best->first == 0) {
                ++on_bin;
            }
            if (best->second < 0.97 * segments[s].points) {
                ++impure;
                std::printf("  segment %zu: %d points, %.1f%% on part %d\n", s, segments[s].points,
                            100.0 * best->second / segments[s].points, best->first);
            }
            covered[best->first] += best->second;
        }
        // Parts showing at least 60 % of themselves, lit.
        int visible = 0;
        int found = 0;
        for (std::size_t k = 0; k < world.parts().size(); ++k) {
            const PartVisibility& v = world.visibility()[k];
            if (v.silhouette_pixels == 0 || v.lit_pixels < 0.6 * v.silhouette_pixels) {
                continue;
            }
            ++visible;
            const int sampled = v.lit_pixels / (kStride * kStride);
            const int id = world.parts()[k].id;
            found += covered[id] >= 0.3 * sampled ? 1 : 0;
            if (covered[id] < 0.3 * sampled) {
                std::printf("  part %d: %d of about %d lit points in its segments\n", id, covered[id], sampled);
            }
        }
        std::printf(
            "%s: %zu segments (%d impure, %d on the bin), %d of %d well visible parts covered; dropped %d "
            "small, %d large\n",
            method == cloud::SegmentationMethod::edges ? "edges" : "region growing", segments.size(), impure, on_bin,
            found, visible, segmenter.dropped_small(), segmenter.dropped_large());
        EXPECT_LE(impure, 1);
        EXPECT_EQ(found, visible);
    }
}

}  // namespace
}  // namespace binlight::sim
