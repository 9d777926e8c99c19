#include "cloud/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace binlight::cloud {
namespace {

constexpr std::int32_t kUnlabelled = -1;
constexpr std::int32_t kDropped = -2;
constexpr int kCurvatureBuckets = 256;

float squared_step(const Point3f& a, const Point3f& b) {
    const float dx = a.x - b.x;
    const float dy = a.y - b.y;
    const float dz = a.z - b.z;
    return dx * dx + dy * dy + dz * dz;
}

float normal_cos(const SurfaceNormal& a, const SurfaceNormal& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

}  // namespace

Segmenter::Segmenter(int width, int height, int max_segments)
    : width_(width),
      height_(height),
      max_segments_(max_segments),
      labels_(static_cast<std::size_t>(width) * height, kUnlabelled),
      usable_(labels_.size(), 0),
      queue_(labels_.size()),
      seeds_(labels_.size()),
      bucket_starts_(kCurvatureBuckets + 1),
      segments_(static_cast<std::size_t>(std::max(0, max_segments))) {
    if (width < 1 || height < 1 || max_segments < 1) {
        throw std::invalid_argument("Segmenter: width, height and max_segments must be positive");
    }
}

void Segmenter::mark_edges(const OrganisedCloud& cloud, std::span<const SurfaceNormal> normals,
                           std::span<const BinRole> roles, const SegmentationParams& params) {
    const bool edges = params.method == SegmentationMethod::edges;
    const float step2 = params.max_step_mm * params.max_step_mm;
    const float fold_cos = std::cos(params.fold_angle_deg * static_cast<float>(M_PI) / 180.0f);
    for (int row = 0; row < height_; ++row) {
        for (int col = 0; col < width_; ++col) {
            const std::size_t i = static_cast<std::size_t>(row) * width_ + col;
            std::uint8_t usable = roles[i] == BinRole::content && normals[i].valid() ? 1 : 0;
            if (usable && edges) {
                usable = normals[i].curvature <= params.max_curvature ? 1 : 0;
                // Each of the four neighbours that lies on measured content.
                const int offsets[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
                for (const auto& offset : offsets) {
                    const int c = col + offset[0];
                    const int r = row + offset[1];
                    if (!usable || c < 0 || r < 0 || c >= width_ || r >= height_) {
                        continue;
                    }
                    const std::size_t j = static_cast<std::size_t>(r) * width_ + c;
                    if (!cloud.points[j].valid()) {
                        continue;
                    }
                    if (squared_step(cloud.points[i], cloud.points[j]) > step2 ||
                        (normals[j].valid() && normal_cos(normals[i], normals[j]) < fold_cos)) {
                        usable = 0;
                    }
                }
            }
            usable_[i] = usable;
        }
    }
}

void Segmenter::order_seeds(std::span<const SurfaceNormal> normals, const SegmentationParams& params) {
    // A counting sort by curvature: flattest first, ties in image order, so
    // the order is deterministic and needs no allocation.
    const float scale = kCurvatureBuckets / std::max(params.max_curvature, 1e-6f);
    const auto bucket = [&](std::size_t i) {
        return std::min(kCurvatureBuckets - 1, static_cast<int>(normals[i].curvature * scale));
    };
    std::fill(bucket_starts_.begin(), bucket_starts_.end(), 0);
    int flat = 0;
    for (std::size_t i = 0; i < labels_.size(); ++i) {
        if (usable_[i] && normals[i].curvature <= params.max_curvature) {
            ++bucket_starts_[bucket(i) + 1];
            ++flat;
        }
    }
    for (int b = 0; b < kCurvatureBuckets; ++b) {
        bucket_starts_[b + 1] += bucket_starts_[b];
    }
    for (std::size_t i = 0; i < labels_.size(); ++i) {
        if (usable_[i] && normals[i].curvature <= params.max_curvature) {
            seeds_[bucket_starts_[bucket(i)]++] = static_cast<std::int32_t>(i);
        }
    }
    seeds_.resize(static_cast<std::size_t>(flat));  // shrinking keeps the capacity
}

int Segmenter::grow(int seed, int label, const OrganisedCloud& cloud, std::span<const SurfaceNormal> normals,
                    std::span<const float> intensity, const SegmentationParams& params) {
    const bool smooth = params.method == SegmentationMethod::region_growing;
    const float step2 = params.max_step_mm * params.max_step_mm;
    const float smooth_cos = std::cos(params.smooth_angle_deg * static_cast<float>(M_PI) / 180.0f);
    const bool with_intensity = smooth && !intensity.empty();
    int count = 0;
    queue_[count++] = seed;
    labels_[static_cast<std::size_t>(seed)] = label;
    for (int k = 0; k < count; ++k) {
        const int i = queue_[k];
        if (smooth && normals[static_cast<std::size_t>(i)].curvature > params.max_curvature) {
            continue;  // joined the region, grows no further
        }
        const int row = i / width_;
        const int col = i % width_;
        const int neighbours[4] = {col > 0 ? i - 1 : -1, col + 1 < width_ ? i + 1 : -1, row > 0 ? i - width_ : -1,
                                   row + 1 < height_ ? i + width_ : -1};
        for (const int j : neighbours) {
            if (j < 0 || !usable_[static_cast<std::size_t>(j)] || labels_[static_cast<std::size_t>(j)] != kUnlabelled) {
                continue;
            }
            const auto ui = static_cast<std::size_t>(i);
            const auto uj = static_cast<std::size_t>(j);
            if (squared_step(cloud.points[ui], cloud.points[uj]) > step2) {
                continue;
            }
            if (smooth && normal_cos(normals[ui], normals[uj]) < smooth_cos) {
                continue;
            }
            if (with_intensity) {
                const float brighter = std::max(intensity[ui], intensity[uj]);
                if (std::abs(intensity[ui] - intensity[uj]) > params.max_intensity_step * brighter) {
                    continue;
                }
            }
            labels_[uj] = label;
            queue_[count++] = j;
        }
    }
    return count;
}

void Segmenter::merge(int from, int into) {
    Segment& source = segments_[static_cast<std::size_t>(from)];
    Segment& target = segments_[static_cast<std::size_t>(into)];
    for (int row = source.min_row; row <= source.max_row; ++row) {
        for (int col = source.min_col; col <= source.max_col; ++col) {
            std::int32_t& label = labels_[static_cast<std::size_t>(row) * width_ + col];
            label = label == from ? into : label;
        }
    }
    const float total = static_cast<float>(std::max(1, source.points + target.points));
    target.centroid =
        (target.centroid * static_cast<float>(target.points) + source.centroid * static_cast<float>(source.points)) /
        total;
    const Eigen::Vector3f normal =
        target.mean_normal * static_cast<float>(target.points) + source.mean_normal * static_cast<float>(source.points);
    target.mean_normal = normal.squaredNorm() > 0.0f ? normal.normalized() : target.mean_normal;
    target.points += source.points;
    target.min_col = std::min(target.min_col, source.min_col);
    target.max_col = std::max(target.max_col, source.max_col);
    target.min_row = std::min(target.min_row, source.min_row);
    target.max_row = std::max(target.max_row, source.max_row);
    target.highest_z = std::max(target.highest_z, source.highest_z);
    source.points = 0;
}

int Segmenter::split(int from, std::span<const std::int32_t> cells, const OrganisedCloud& cloud,
                     std::span<const SurfaceNormal> normals) {
    if (segment_count_ >= max_segments_) {
        return -1;
    }
    const int label = segment_count_++;
    for (const std::int32_t c : cells) {
        labels_[static_cast<std::size_t>(c)] = label;
    }
    const Segment old = segments_[static_cast<std::size_t>(from)];
    count_segment(from, old.min_row, old.max_row, old.min_col, old.max_col, cloud, normals);
    count_segment(label, old.min_row, old.max_row, old.min_col, old.max_col, cloud, normals);
    return label;
}

namespace {

// A segment's statistics, gathered cell by cell.
void start_segment(Segment& segment, int label, int width, int height) {
    segment = Segment{};
    segment.label = label;
    segment.min_col = width;
    segment.min_row = height;
    segment.max_col = -1;
    segment.max_row = -1;
    segment.highest_z = -std::numeric_limits<float>::infinity();
}

void add_cell(Segment& segment, int row, int col, const Point3f& p, const SurfaceNormal& n) {
    ++segment.points;
    segment.min_col = std::min(segment.min_col, col);
    segment.max_col = std::max(segment.max_col, col);
    segment.min_row = std::min(segment.min_row, row);
    segment.max_row = std::max(segment.max_row, row);
    segment.centroid += Eigen::Vector3f(p.x, p.y, p.z);
    segment.mean_normal += Eigen::Vector3f(n.x, n.y, n.z);
    segment.highest_z = std::max(segment.highest_z, p.z);
}

void end_segment(Segment& segment) {
    segment.centroid /= static_cast<float>(std::max(1, segment.points));
    if (segment.mean_normal.squaredNorm() > 0.0f) {
        segment.mean_normal.normalize();
    }
}

}  // namespace

void Segmenter::count_segment(int s, int min_row, int max_row, int min_col, int max_col, const OrganisedCloud& cloud,
                              std::span<const SurfaceNormal> normals) {
    Segment& segment = segments_[static_cast<std::size_t>(s)];
    start_segment(segment, s, width_, height_);
    for (int row = min_row; row <= max_row; ++row) {
        for (int col = min_col; col <= max_col; ++col) {
            const std::size_t i = static_cast<std::size_t>(row) * width_ + col;
            if (labels_[i] == s) {
                add_cell(segment, row, col, cloud.points[i], normals[i]);
            }
        }
    }
    end_segment(segment);
}

void Segmenter::finish_segments(const OrganisedCloud& cloud, std::span<const SurfaceNormal> normals) {
    for (int s = 0; s < segment_count_; ++s) {
        start_segment(segments_[static_cast<std::size_t>(s)], s, width_, height_);
    }
    for (int row = 0; row < height_; ++row) {
        for (int col = 0; col < width_; ++col) {
            const std::size_t i = static_cast<std::size_t>(row) * width_ + col;
            std::int32_t& label = labels_[i];
            if (label < 0) {
                label = kUnlabelled;
                continue;
            }
            add_cell(segments_[static_cast<std::size_t>(label)], row, col, cloud.points[i], normals[i]);
        }
    }
    for (int s = 0; s < segment_count_; ++s) {
        end_segment(segments_[static_cast<std::size_t>(s)]);
    }
}

std::span<const Segment> Segmenter::segment(const OrganisedCloud& cloud, std::span<const SurfaceNormal> normals,
                                            std::span<const BinRole> roles, std::span<const float> intensity,
                                            const SegmentationParams& params) {
    const std::size_t n = labels_.size();
    if (cloud.width != width_ || cloud.height != height_ || cloud.points.size() != n || normals.size() != n ||
        roles.size() != n || (!intensity.empty() && intensity.size() != n)) {
        throw std::invalid_argument("Segmenter: inputs for a " + std::to_string(cloud.width) + "x" +
                                    std::to_string(cloud.height) + " cloud given to a segmenter for " +
                                    std::to_string(width_) + "x" + std::to_string(height_));
    }
    if (!(params.max_step_mm > 0.0f) || params.min_points < 1 || params.max_points < params.min_points) {
        throw std::invalid_argument("Segmenter: max_step_mm above 0 and 1 <= min_points <= max_points");
    }
    std::fill(labels_.begin(), labels_.end(), kUnlabelled);
    segment_count_ = 0;
    dropped_small_ = 0;
    dropped_large_ = 0;
    dropped_overflow_ = 0;
    mark_edges(cloud, normals, roles, params);

    const auto visit = [&](int seed) {
        const int label = segment_count_ < max_segments_ ? segment_count_ : kDropped;
        const int count = grow(seed, label == kDropped ? kDropped : label, cloud, normals, intensity, params);
        const bool small = count < params.min_points;
        const bool large = count > params.max_points;
        if (label == kDropped || small || large) {
            for (int k = 0; k < count; ++k) {
                labels_[static_cast<std::size_t>(queue_[k])] = kDropped;
            }
            dropped_small_ += small ? 1 : 0;
            dropped_large_ += large ? 1 : 0;
            dropped_overflow_ += !small && !large ? 1 : 0;
            return;
        }
        ++segment_count_;
    };
    if (params.method == SegmentationMethod::region_growing) {
        seeds_.resize(n);
        order_seeds(normals, params);
        for (const std::int32_t seed : seeds_) {
            if (labels_[static_cast<std::size_t>(seed)] == kUnlabelled) {
                visit(seed);
            }
        }
    } else {
        for (std::size_t i = 0; i < n; ++i) {
            if (usable_[i] && labels_[i] == kUnlabelled) {
                visit(static_cast<int>(i));
            }
        }
    }
    finish_segments(cloud, normals);
    return {segments_.data(), static_cast<std::size_t>(segment_count_)};
}

}  // namespace binlight::cloud
