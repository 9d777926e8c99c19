#pragma once
// Splits the bin's content into surface segments on the organised grid,
// several methods behind one call, chosen per part model:
//   edges:          3D edges first, as in primitive-model bin picking (Wani's
//                   classes): boundary and semi-step edges where neighbours
//                   are further apart in depth than a surface allows, fold
//                   edges where the normals of neighbours turn sharply or the
//                   surface variation is high (a crease inside the normal
//                   window); then the regions the edges enclose.
//   region_growing: normal-angle region growing as planar bin picking does
//                   it, from the flattest points outwards; a neighbour joins
//                   while its normal stays within an angle of the point it
//                   grows from, its depth is continuous and, where a white
//                   frame is given, its brightness is close (parts of another
//                   colour stop the growth); only flat points grow further.
// Both link 4-neighbours of the grid and keep segments of min..max points.
// All memory is allocated by the constructor; segment() allocates nothing.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloud/bin_model.hpp"
#include "cloud/normals.hpp"
#include "cloud/organised_cloud.hpp"

namespace binlight::cloud {

enum class SegmentationMethod : std::uint8_t { edges, region_growing };

struct SegmentationParams {
    SegmentationMethod method = SegmentationMethod::edges;
    // Neighbours further apart than this (mm) lie across a depth edge.
    float max_step_mm = 2.5f;
    // edges: a fold where neighbours' normals differ by more (degrees) or the
    // surface variation exceeds max_curvature.
    float fold_angle_deg = 20.0f;
    float max_curvature = 0.02f;
    // region_growing: a neighbour joins within this angle (degrees) of the
    // point it is reached from; it grows on only if flatter than
    // max_curvature; with a white frame, brightness may differ by this share
    // of the brighter one.
    float smooth_angle_deg = 8.0f;
    float max_intensity_step = 0.25f;
    int min_points = 60;
    int max_points = 200000;
};

struct Segment {
    int label = 0;
    int points = 0;
    int min_col = 0;
    int max_col = 0;
    int min_row = 0;
    int max_row = 0;
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    Eigen::Vector3f mean_normal = Eigen::Vector3f::Zero();  // normalised
    float highest_z = 0.0f;                                 // in the cloud's frame
};

class Segmenter {
public:
    // For clouds of width x height points and at most `max_segments`
    // segments (further ones are dropped and counted).
    Segmenter(int width, int height, int max_segments);

    // Segments the points whose role is content. `intensity` is empty or one
    // value per point (the white frame, any scale). Labels are 0..n-1 in the
    // order the segments are returned, -1 elsewhere.
    std::span<const Segment> segment(const OrganisedCloud& cloud, std::span<const SurfaceNormal> normals,
                                     std::span<const BinRole> roles, std::span<const float> intensity,
                                     const SegmentationParams& params);

    std::span<const std::int32_t> labels() const { return labels_; }
    // Joins segment `from` into `into` (one face the edges split where
    // something lies across it): its points take the label, `into` the
    // statistics of both, and `from` stays in the table with no points.
    void merge(int from, int into);
    // Moves `cells` (indices into labels(), each of segment `from`) into a
    // new segment at the end of the table (two touching parts the edges did
    // not part); both segments' statistics are counted again. Returns the
    // new label, or -1 when the table is full.
    int split(int from, std::span<const std::int32_t> cells, const OrganisedCloud& cloud,
              std::span<const SurfaceNormal> normals);
    // The table as it stands after merges and splits.
    std::span<const Segment> segments() const { return {segments_.data(), static_cast<std::size_t>(segment_count_)}; }
    // Of the last call: regions dropped for too few or too many points, or
    // for want of room in the segment table.
    int dropped_small() const { return dropped_small_; }
    int dropped_large() const { return dropped_large_; }
    int dropped_overflow() const { return dropped_overflow_; }

private:
    void mark_edges(const OrganisedCloud& cloud, std::span<const SurfaceNormal> normals, std::span<const BinRole> roles,
                    const SegmentationParams& params);
    void order_seeds(std::span<const SurfaceNormal> normals, const SegmentationParams& params);
    int grow(int seed, int label, const OrganisedCloud& cloud, std::span<const SurfaceNormal> normals,
             std::span<const float> intensity, const SegmentationParams& params);
    void finish_segments(const OrganisedCloud& cloud, std::span<const SurfaceNormal> normals);
    // Segment s's statistics from its cells within rows and columns
    // [min, max].
    void count_segment(int s, int min_row, int max_row, int min_col, int max_col, const OrganisedCloud& cloud,
                       std::span<const SurfaceNormal> normals);

    int width_;
    int height_;
    int max_segments_;
    std::vector<std::int32_t> labels_;
    std::vector<std::uint8_t> usable_;  // content and not an edge
    std::vector<std::int32_t> queue_;
    std::vector<std::int32_t> seeds_;
    std::vector<std::int32_t> bucket_starts_;
    std::vector<std::int32_t> region_sizes_;
    std::vector<Segment> segments_;
    int segment_count_ = 0;
    int dropped_small_ = 0;
    int dropped_large_ = 0;
    int dropped_overflow_ = 0;
};

}  // namespace binlight::cloud
