#include "pick/part_finder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "cloud/working_cloud.hpp"
#include "fit/point_span.hpp"
#include "geom/convex_hull.hpp"

namespace binlight::pick {
namespace {

using Clock = std::chrono::steady_clock;

// A gap along the axis wider than this (mm) ends a cylinder's or cone's
// seen extent: a few missing pixels do not, another part lying across does.
constexpr double kExtentGapMm = 2.0;
constexpr double kExtentTrim = 0.005;
constexpr double kFaceTrim = 0.01;
constexpr double kRectangleSearchStep = 1.2 * M_PI / 180.0;
// A face is a rectangle when its corners hold at least this share of a
// filled rectangle's points (SegmentFit), a disc below; a face partly hidden still shows this share of each side.
constexpr double kMinRectangularity = 0.5;
constexpr double kMinPartialFace = 0.8;
constexpr double kCompleteRectangularity = 0.8;
constexpr double kConeAngleSlack = 3.0 * M_PI / 180.0;
// A cone's side is taken when seen over this share of its slant.
constexpr double kMinConeSeen = 0.4;
// Two plane segments are pieces of one face when their normals agree within
// this (degrees) and each one's centre lies this near the other's plane (mm).
constexpr double kJoinAngleDeg = 3.0;
constexpr double kJoinPlaneMm = 1.0;
// The share of a disc's extent at either end whose points place its
// diameter.
constexpr double kDiameterEndBand = 0.03;
// A disc seen in part: its longer extent the whole diameter, the other at
// least this share of it, and at most this rectangularity (a straight cut
// across a disc fills some of its box's corners).
constexpr double kMinPartialDisc = 0.5;
constexpr double kMaxPartialDiscRectangularity = 0.7;
// A cone replaces the cylinder fitted to a segment when its RMS is below
// this share of the cylinder's.
constexpr double kConeOverCylinderRms = 0.7;
// Only a cylinder fitting worse than this (RMS, mm) is tried as a cone: a
// cylinder's own points fit it to their noise.
constexpr double kConeSuspectRmsMm = 0.1;
// A face's or disc's sides, measured from its points, may differ from the
// model's by this many tolerances: its rim is where the edge marking and
// the mixed pixels of a depth edge meet.
constexpr double kFaceSlack = 3.0;
// A largest face seen over as little as this share of a side is placed
// from its true end when what lies beyond its ends says which is which:
// samples within the band beyond an end, more than the step above (an
// occluder) or below (the face's side, the floor) its plane, at least this
// many and this many times the others.
constexpr double kMinHiddenFace = 0.5;
constexpr double kEndBandMm = 5.0;
constexpr double kEndStepMm = 1.5;
constexpr int kMinEndSamples = 5;
constexpr int kEndMajority = 3;
// The band spans this share of the face's width, clear of its corners.
constexpr double kEndAcross = 0.8;
// Something lies over an end when it covers at least this share of the band.
constexpr double kEndFill = 0.25;
// Cells searched around a segment for a band: its width at the samples'
// pitch on the floor, and a margin.
constexpr double kSamplePitchMm = 1.1;
constexpr int kEndMarginCells = 3;
// Marks on the grid while a segment's inliers are clustered.
constexpr std::uint8_t kInlierCell = 1;
constexpr std::uint8_t kVisitedCell = 2;
// Fewer fits than this say too little of the sensor's noise to judge a fit by.
constexpr std::size_t kMinFitsForNoise = 5;
// A shaft's radius profile from a segment's samples (a stride apart): slices
// thick enough to hold a few of them, as many as the longest part needs.
constexpr double kProfileSliceMm = 2.0;
constexpr int kProfileSlicePoints = 8;
constexpr std::size_t kMaxProfileSlices = 512;
constexpr int kMinProfileSlices = 4;
// The profile reads the shaft only when the placed part fits its side
// samples this much closer than the one cylinder did.
constexpr double kProfileOverCylinderRms = 0.7;
// It tells the ends apart when the part turned end for end matches this
// much worse (mean radius difference, mm).
constexpr double kProfileEndMarginMm = 0.5;
// Side samples: normals within this of square to the axis.
constexpr double kSideNormalMaxAxial = 0.5;

// The axis of a box normal to the face a plane segment's rectangle is,
// its two sides matching the face's; -1 for none.
int box_face(const SegmentFit& f, const PartShape& shape, double tol) {
    if (f.kind != FitKind::plane || f.rectangularity < kMinRectangularity) {
        return -1;
    }
    for (int k = 0; k < 3; ++k) {
        const double a = std::max(shape.size[(k + 1) % 3], shape.size[(k + 2) % 3]);
        const double b = std::min(shape.size[(k + 1) % 3], shape.size[(k + 2) % 3]);
        if (std::abs(f.length1 - a) <= kFaceSlack * tol && std::abs(f.length2 - b) <= kFaceSlack * tol) {
            return k;
        }
    }
    return -1;
}

double ms_since(Clock::time_point& start) {
    const Clock::time_point now = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - start).count();
    start = now;
    return ms;
}

// A right-handed rotation whose column `axis` is `along` and whose column
// `second` lies as close to `towards` as possible.
Eigen::Matrix3d frame_with(int axis, const Eigen::Vector3d& along, int second, const Eigen::Vector3d& towards) {
    Eigen::Matrix3d r;
    const Eigen::Vector3d a = along.normalized();
    Eigen::Vector3d b = towards - a * a.dot(towards);
    if (b.squaredNorm() < 1e-12) {
        Eigen::Vector3d e1;
        Eigen::Vector3d e2;
        fit::orthonormal_basis(a, e1, e2);
        b = e1;
    }
    b.normalize();
    r.col(axis) = a;
    r.col(second) = b;
    const int third = 3 - axis - second;
    // Cyclic order (x, y, z): col(k) = col(k + 1) x col(k + 2).
    r.col(third) = r.col((third + 1) % 3).cross(r.col((third + 2) % 3));
    return r;
}

Eigen::Isometry3d pose_of(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& origin) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = rotation;
    pose.translation() = origin;
    return pose;
}

// Distance of p from the line through `point` along unit `axis`.
double line_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& point, const Eigen::Vector3d& axis) {
    const Eigen::Vector3d q = p - point;
    return (q - axis * axis.dot(q)).norm();
}

}  // namespace

const char* fit_kind_name(FitKind kind) {
    switch (kind) {
    case FitKind::none:
        return "none";
    case FitKind::plane:
        return "plane";
    case FitKind::sphere:
        return "sphere";
    case FitKind::cylinder:
        return "cylinder";
    case FitKind::cone:
        return "cone";
    }
    return "none";
}

PartFinder::PartFinder(int camera_width, int camera_height, const PartLibrary& library, const PartFinderParams& params)
    : library_(library),
      params_(params),
      camera_width_(camera_width),
      camera_height_(camera_height),
      work_(cloud::sampled_extent(camera_width, std::max(1, params.stride)),
            cloud::sampled_extent(camera_height, std::max(1, params.stride))),
      normals_(work_.points.size()),
      roles_(work_.points.size()),
      mask_(work_.points.size()),
      white_(work_.points.size()),
      bin_scratch_(work_.points.size()),
      segmenter_(work_.width, work_.height, params.max_segments),
      fitter_(static_cast<std::size_t>(params.max_segment_points)),
      rotational_(static_cast<std::size_t>(params.max_segment_points)),
      slices_(kMaxProfileSlices),
      fits_(static_cast<std::size_t>(params.max_segments)),
      segment_detection_(static_cast<std::size_t>(params.max_segments)),
      segment_mismatch_(static_cast<std::size_t>(params.max_segments)),
      segment_found_(static_cast<std::size_t>(params.max_segments)),
      rms_scratch_(static_cast<std::size_t>(params.max_segments)),
      detections_(static_cast<std::size_t>(params.max_detections)) {
    if (params.stride < 1 || params.bin_lattice < 1 || params.max_segment_points < 10 ||
        params.max_refine_points < 10 || params.max_detections < 1) {
        throw std::invalid_argument(
            "PartFinder: stride, bin_lattice, max_segment_points, max_refine_points and "
            "max_detections out of range");
    }
    const auto cells = static_cast<std::size_t>(params.max_segment_points);
    sampled_points_.reserve(cells);
    sampled_normals_.reserve(cells);
    sampled_cells_.reserve(cells);
    split_cells_.reserve(cells);
    split_queue_.reserve(cells);
    flags_.resize(cells);
    split_flags_.resize(cells);
    grid_mark_.assign(work_.points.size(), 0);
    face_points_.resize(cells);
    face_hull_.resize(cells + 1);
    // Room for the segment's own cells and as many again from its edge band.
    const std::size_t full = 2 * cells * static_cast<std::size_t>(params.stride * params.stride);
    full_points_.reserve(full);
    full_flags_.resize(full);
    full_across_fold_.resize(full);
    full_indices_.reserve(full);
    extent_scratch_.resize(full);
    refine_indices_.reserve(static_cast<std::size_t>(params.max_refine_points));
    min_radius_ = std::numeric_limits<double>::infinity();
    max_radius_ = 0.0;
    for (const PartModel& part : library.parts) {
        const PartShape& s = part.shape;
        const auto radius_range = [&](double r) {
            const double slack = std::max(part.tolerance_mm, part.tolerance_rel * r);
            min_radius_ = std::min(min_radius_, r - slack);
            max_radius_ = std::max(max_radius_, r + slack);
        };
        switch (s.primitive) {
        case PartPrimitive::sphere:
            want_sphere_ = true;
            radius_range(s.radius);
            break;
        case PartPrimitive::cylinder:
            want_cylinder_ = true;
            radius_range(s.radius);
            break;
        case PartPrimitive::shaft:
            want_cylinder_ = true;
            for (const ShaftSection& section : s.shaft_sections()) {
                radius_range(section.radius);
            }
            break;
        case PartPrimitive::cone: {
            want_cone_ = true;
            const double half_angle = std::atan2(s.radius, s.length) * 180.0 / M_PI;
            const double slack =
                std::atan2(std::max(part.tolerance_mm, part.tolerance_rel * s.length), s.length) * 180.0 / M_PI + 3.0;
            cone_min_deg_ = std::min(cone_min_deg_, half_angle - slack);
            cone_max_deg_ = std::max(cone_max_deg_, half_angle + slack);
            break;
        }
        case PartPrimitive::box:
            break;
        }
    }
    min_radius_ = std::max(0.5, std::isfinite(min_radius_) ? min_radius_ : 0.5);
    cone_min_deg_ = std::max(1.0, cone_min_deg_);
    cone_max_deg_ = std::min(89.0, std::max(cone_min_deg_, cone_max_deg_));
}

void PartFinder::gather(const cloud::Segment& segment, const cloud::OrganisedCloud& camera_cloud,
                        const Eigen::Isometry3d& T_base_camera, std::int32_t also_label) {
    sampled_points_.clear();
    sampled_normals_.clear();
    sampled_cells_.clear();
    full_points_.clear();
    const std::span<const std::int32_t> labels = segmenter_.labels();
    const int stride = params_.stride;
    const int reach = params_.completion_cells;
    const Eigen::Matrix3f rotation = T_base_camera.linear().cast<float>();
    const Eigen::Vector3f translation = T_base_camera.translation().cast<float>();
    const auto add_full = [&](int row, int col, bool across_fold) {
        for (int y = row * stride; y < std::min(camera_height_, (row + 1) * stride); ++y) {
            for (int x = col * stride; x < std::min(camera_width_, (col + 1) * stride); ++x) {
                const cloud::Point3f& q = camera_cloud.at(x, y);
                if (q.valid() && full_points_.size() < full_points_.capacity()) {
                    full_points_.push_back(rotation * Eigen::Vector3f(q.x, q.y, q.z) + translation);
                    full_across_fold_[full_points_.size() - 1] = across_fold ? 1 : 0;
                }
            }
        }
    };
    // The edge band left out of a segment: content cells within `reach`
    // cells of it. Their points join the fit's
    // full-resolution points (if they lie on the fitted shape), so a face's
    // extent is not shrunk by the edge marking.
    // An edge cell between two segments facing alike lends its points to
    // neither: a neighbour lying flush (two plates side by side) would widen
    // the face. Across a fold (a plate's top and side) the neighbour's points
    // lie off the face's plane and stay out anyway. They are marked, and
    // count only for a face's extent: a curved shape's continuation would
    // take the rim of the face beyond it (a pin's cap, a cone's base) as its
    // own, and the rim's mixed pixels would tilt a small face.
    const double cos_fold = std::cos(params_.segmentation.fold_angle_deg * M_PI / 180.0);
    enum class Band { none, lent, across_fold };
    const auto band_of = [&](int row, int col) {
        bool own = false;
        bool fold = false;
        for (int r = std::max(0, row - reach); r <= std::min(work_.height - 1, row + reach); ++r) {
            for (int c = std::max(0, col - reach); c <= std::min(work_.width - 1, col + reach); ++c) {
                const std::int32_t label = labels[static_cast<std::size_t>(r) * work_.width + c];
                const bool mine = label >= 0 && (label == segment.label || label == also_label);
                if (label >= 0 && !mine) {
                    if (segments_[static_cast<std::size_t>(label)].mean_normal.dot(segment.mean_normal) >= cos_fold) {
                        return Band::none;
                    }
                    fold = true;
                }
                own = own || mine;
            }
        }
        return !own ? Band::none : fold ? Band::across_fold : Band::lent;
    };
    for (int row = std::max(0, segment.min_row - reach); row <= std::min(work_.height - 1, segment.max_row + reach);
         ++row) {
        for (int col = std::max(0, segment.min_col - reach); col <= std::min(work_.width - 1, segment.max_col + reach);
             ++col) {
            const std::size_t i = static_cast<std::size_t>(row) * work_.width + col;
            if (labels[i] == segment.label || (also_label >= 0 && labels[i] == also_label)) {
                if (sampled_points_.size() == sampled_points_.capacity()) {
                    continue;
                }
                const cloud::Point3f& p = work_.points[i];
                const cloud::SurfaceNormal& n = normals_[i];
                sampled_points_.emplace_back(p.x, p.y, p.z);
                sampled_normals_.emplace_back(n.x, n.y, n.z);
                sampled_cells_.push_back(static_cast<std::int32_t>(i));
                add_full(row, col, false);
            } else if (reach > 0 && labels[i] < 0 && roles_[i] == cloud::BinRole::content) {
                if (const Band band = band_of(row, col); band != Band::none) {
                    add_full(row, col, band == Band::across_fold);
                }
            }
        }
    }
}

// The curved models within the radius and angle ranges the library's parts
// can produce.
fit::SphereModel PartFinder::library_sphere() const {
    fit::SphereModel model;
    model.min_radius_mm = min_radius_;
    model.max_radius_mm = max_radius_;
    return model;
}

fit::CylinderModel PartFinder::library_cylinder() const {
    fit::CylinderModel model;
    model.min_radius_mm = min_radius_;
    model.max_radius_mm = max_radius_;
    return model;
}

fit::ConeModel PartFinder::library_cone() const {
    fit::ConeModel model;
    model.min_half_angle_deg = cone_min_deg_;
    model.max_half_angle_deg = cone_max_deg_;
    return model;
}

SegmentFit PartFinder::fit_segment(const cloud::Segment& segment, std::uint64_t seed) {
    SegmentFit out;
    const fit::PointSpan points(sampled_points_);
    const fit::NormalSpan normals(sampled_normals_);
    const double n = static_cast<double>(points.size());
    fit::FitParams fit_params;
    fit_params.ransac = params_.ransac;
    fit_params.ransac.seed = seed;
    fit_params.ransac.min_inliers = std::min(params_.ransac.min_inliers, static_cast<int>(points.size()));
    fit_params.refine = false;  // refined below on the full-resolution points
    const std::span<std::uint8_t> flags(flags_.data(), points.size());
    const fit::PointSpan full(full_points_);
    const std::span<std::uint8_t> full_flags(full_flags_.data(), full_points_.size());

    // The full-resolution points within the inlier distance of a shape:
    // flagged, and an evenly spread subset of them to refine with.
    const auto take_full = [&](const auto& model, const auto& shape, bool across_folds = false) {
        int count = 0;
        for (std::size_t i = 0; i < full.size(); ++i) {
            const bool in = (across_folds || full_across_fold_[i] == 0) &&
                            model.distance(shape, fit::to_double(full[i])) <= params_.ransac.distance_threshold_mm;
            full_flags[i] = in ? 1 : 0;
            count += in ? 1 : 0;
        }
        refine_indices_.clear();
        const std::size_t step = std::max<std::size_t>(
            1, (count + params_.max_refine_points - 1) / static_cast<std::size_t>(params_.max_refine_points));
        std::size_t seen = 0;
        for (std::size_t i = 0; i < full.size(); ++i) {
            if (full_flags[i] != 0 && seen++ % step == 0 && refine_indices_.size() < refine_indices_.capacity()) {
                refine_indices_.push_back(static_cast<std::uint32_t>(i));
            }
        }
        return count;
    };
    const auto rms_of = [&](const auto& model, const auto& shape) {
        double sum = 0.0;
        int count = 0;
        for (std::size_t i = 0; i < full.size(); ++i) {
            if (full_flags[i] != 0) {
                const double d = model.distance(shape, fit::to_double(full[i]));
                sum += d * d;
                ++count;
            }
        }
        return count > 0 ? std::sqrt(sum / count) : std::numeric_limits<double>::infinity();
    };
    // Every full-resolution inlier, for the extent along an axis.
    const auto flagged_indices = [&]() {
        full_indices_.clear();
        for (std::size_t i = 0; i < full.size(); ++i) {
            if (full_flags[i] != 0) {
                full_indices_.push_back(static_cast<std::uint32_t>(i));
            }
        }
        return std::span<const std::uint32_t>(full_indices_);
    };
    // Where along its axis a cylinder's inliers lie: their run around the
    // median (a neighbour's stray piece beyond a gap does not lengthen it),
    // the outermost half percent at either end left out.
    const auto trimmed_extent = [&](fit::Cylinder& c) {
        fit::measure_extent(c, full, flagged_indices(), extent_scratch_, kExtentGapMm, kExtentTrim);
    };
    // Refines on the full-resolution points, twice (the second pass on the
    // points near the refined shape); returns the inlier count.
    const auto refine_full = [&](const auto& model, auto& shape, bool across_folds = false) {
        int count = 0;
        for (int pass = 0; pass < 2; ++pass) {
            count = take_full(model, shape, across_folds);
            auto refined = shape;
            if (count >= std::remove_cvref_t<decltype(model)>::kSampleSize + 1 &&
                refiner_.refine(model, full, refine_indices_, refined, params_.refine_evaluations).ok &&
                model.within_limits(refined)) {
                shape = refined;
            }
        }
        return take_full(model, shape, across_folds);
    };

    // The plane's rectangle: the bounding rectangle of the inliers along
    // their principal directions in the plane.
    const auto measure_rectangle = [&]() {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        int count = 0;
        for (std::size_t i = 0; i < full.size(); ++i) {
            if (full_flags[i] != 0) {
                mean += fit::to_double(full[i]);
                ++count;
            }
        }
        mean /= std::max(1, count);
        Eigen::Vector3d u;
        Eigen::Vector3d v;
        fit::orthonormal_basis(out.plane.normal, u, v);
        Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
        for (std::size_t i = 0; i < full.size(); ++i) {
            if (full_flags[i] != 0) {
                const Eigen::Vector3d d = fit::to_double(full[i]) - mean;
                const Eigen::Vector2d q(d.dot(u), d.dot(v));
                scatter.noalias() += q * q.transpose();
            }
        }
        // The rectangle's orientation: the smallest trimmed bounding box
        // near the principal directions. A face with a corner hidden turns
        // its principal axes a few degrees off its edges, and a box along
        // those is larger than the face.
        // On the hull of the segment's samples in the plane: the orientation
        // needs no more, and a box's sides touch only hull vertices. In
        // (u, v), e1 = (cos a, sin a) and e2 = normal x e1 = (-sin a, cos a).
        std::size_t projected = 0;
        for (const Eigen::Vector3f& p : points) {
            const Eigen::Vector3d d = fit::to_double(p) - mean;
            face_points_[projected++] = Eigen::Vector2d(d.dot(u), d.dot(v));
        }
        const auto hull = std::span<const Eigen::Vector2d>(face_hull_)
                              .first(geom::convex_hull(std::span(face_points_).first(projected), face_hull_));
        const auto box_area = [&](double a) {
            const double c = std::cos(a);
            const double s = std::sin(a);
            double l1 = std::numeric_limits<double>::infinity();
            double h1 = -l1;
            double l2 = l1;
            double h2 = -l1;
            for (const Eigen::Vector2d& q : hull) {
                const double along1 = c * q.x() + s * q.y();
                const double along2 = c * q.y() - s * q.x();
                l1 = std::min(l1, along1);
                h1 = std::max(h1, along1);
                l2 = std::min(l2, along2);
                h2 = std::max(h2, along2);
            }
            return (h1 - l1) * (h2 - l2);
        };
        // Over every orientation first: a face with a side hidden turns its
        // principal axes far off its edges, and its smallest box is still
        // along the edges it shows.
        double angle = 0.5 * std::atan2(2.0 * scatter(0, 1), scatter(0, 0) - scatter(1, 1));
        double coarse_area = box_area(angle);
        for (int k = 1; k < 30; ++k) {
            const double a = angle + k * (0.5 * M_PI / 30.0);
            const double area = box_area(a);
            if (area < coarse_area) {
                coarse_area = area;
                angle = a;
            }
        }
        for (const double step : {kRectangleSearchStep, 0.1 * kRectangleSearchStep}) {
            double best_angle = angle;
            double best_area = box_area(angle);
            for (int k = -10; k <= 10; ++k) {
                const double area = box_area(angle + k * step);
                if (area < best_area) {
                    best_area = area;
                    best_angle = angle + k * step;
                }
            }
            angle = best_angle;
        }
        out.e1 = std::cos(angle) * u + std::sin(angle) * v;
        out.e2 = out.plane.normal.cross(out.e1);
        double lo1 = std::numeric_limits<double>::infinity();
        double hi1 = -lo1;
        double lo2 = lo1;
        double hi2 = -lo1;
        for (std::size_t i = 0; i < full.size(); ++i) {
            if (full_flags[i] != 0) {
                const Eigen::Vector3d d = fit::to_double(full[i]) - mean;
                const double a1 = d.dot(out.e1);
                const double a2 = d.dot(out.e2);
                lo1 = std::min(lo1, a1);
                hi1 = std::max(hi1, a1);
                lo2 = std::min(lo2, a2);
                hi2 = std::max(hi2, a2);
            }
        }
        // The inliers' extent along each direction with a share of the
        // outermost left out at either end: stray points (mixed pixels at an
        // edge, a flush neighbour's rim) lengthen the bare extent. A filled
        // rectangle spreads its points with variance side^2 / 12, a disc with
        // diameter^2 / 16: that tells the two apart, on the extent less the
        // outer half percent. A rectangle's sides are then read from the
        // extent less 3 % at either end, scaled back (a filled side loses 6 %
        // of its length to that trim), a disc's from the first.
        const auto quantile_span = [&](const Eigen::Vector3d& e, double trim, double& lo, double& hi) {
            std::size_t k = 0;
            for (std::size_t i = 0; i < full.size(); ++i) {
                if (full_flags[i] != 0) {
                    extent_scratch_[k++] = e.dot(fit::to_double(full[i]) - mean);
                }
            }
            const auto begin = extent_scratch_.begin();
            const auto low = static_cast<std::ptrdiff_t>(static_cast<double>(k) * trim);
            const auto high = static_cast<std::ptrdiff_t>(k) - 1 - low;
            std::nth_element(begin, begin + low, begin + static_cast<std::ptrdiff_t>(k));
            lo = extent_scratch_[static_cast<std::size_t>(low)];
            std::nth_element(begin, begin + high, begin + static_cast<std::ptrdiff_t>(k));
            hi = extent_scratch_[static_cast<std::size_t>(high)];
        };
        double flo1 = lo1;
        double fhi1 = hi1;
        double flo2 = lo2;
        double fhi2 = hi2;
        if (count >= 2) {
            quantile_span(out.e1, kExtentTrim, lo1, hi1);
            quantile_span(out.e2, kExtentTrim, lo2, hi2);
            quantile_span(out.e1, kFaceTrim, flo1, fhi1);
            quantile_span(out.e2, kFaceTrim, flo2, fhi2);
        }
        // Corners tell a rectangle from a disc: 9 % of a filled
        // rectangle's points lie in the four corner patches beyond 0.35 of
        // each side from its centre, none of a disc's.
        const double side1 = (fhi1 - flo1) / (1.0 - 2.0 * kFaceTrim);
        const double side2 = (fhi2 - flo2) / (1.0 - 2.0 * kFaceTrim);
        const double mid1 = 0.5 * (flo1 + fhi1);
        const double mid2 = 0.5 * (flo2 + fhi2);
        int corners = 0;
        for (std::size_t i = 0; i < full.size(); ++i) {
            if (full_flags[i] != 0) {
                const Eigen::Vector3d d = fit::to_double(full[i]) - mean;
                corners +=
                    std::abs(d.dot(out.e1) - mid1) > 0.35 * side1 && std::abs(d.dot(out.e2) - mid2) > 0.35 * side2 ? 1
                                                                                                                   : 0;
            }
        }
        out.rectangularity = count > 0 ? (static_cast<double>(corners) / count) / 0.09 : 0.0;
        if (out.rectangularity >= kMinRectangularity) {
            lo1 = mid1 - 0.5 * side1;
            hi1 = mid1 + 0.5 * side1;
            lo2 = mid2 - 0.5 * side2;
            hi2 = mid2 + 0.5 * side2;
        }
        out.length1 = hi1 - lo1;
        out.length2 = hi2 - lo2;
        out.centre = mean + out.e1 * 0.5 * (lo1 + hi1) + out.e2 * 0.5 * (lo2 + hi2);
        out.centre -= out.plane.normal * (out.plane.normal.dot(out.centre) - out.plane.d);  // onto the plane
        // The points at either end of the longer extent, where a disc's
        // diameter meets its rim: their mean across it is the disc's centre
        // line, however much of the disc the other way is hidden.
        const bool first_longer = out.length1 >= out.length2;
        const Eigen::Vector3d along_axis = first_longer ? out.e1 : out.e2;
        const Eigen::Vector3d across_axis = first_longer ? out.e2 : out.e1;
        const double along_lo = first_longer ? lo1 : lo2;
        const double along_hi = first_longer ? hi1 : hi2;
        const double band = kDiameterEndBand * (along_hi - along_lo);
        double across_sum[2] = {0.0, 0.0};
        int across_count[2] = {0, 0};
        for (std::size_t i = 0; i < full.size(); ++i) {
            if (full_flags[i] != 0) {
                const Eigen::Vector3d d = fit::to_double(full[i]) - mean;
                const double along = d.dot(along_axis);
                const int end = along <= along_lo + band ? 0 : along >= along_hi - band ? 1 : -1;
                if (end >= 0) {
                    across_sum[end] += d.dot(across_axis);
                    ++across_count[end];
                }
            }
        }
        const double across = across_count[0] > 0 && across_count[1] > 0
                                  ? 0.5 * (across_sum[0] / across_count[0] + across_sum[1] / across_count[1])
                                  : across_axis.dot(out.centre - mean);
        out.diameter_centre = mean + along_axis * 0.5 * (along_lo + along_hi) + across_axis * across;
        out.diameter_centre -= out.plane.normal * (out.plane.normal.dot(out.diameter_centre) - out.plane.d);
        if (out.length2 > out.length1) {
            std::swap(out.length1, out.length2);
            std::swap(out.e1, out.e2);
            out.e2 = -out.e2;
        }
    };

    // Every model the library needs; the best supported wins, and of
    // nearly equally supported ones the closest fitting: a cylinder also
    // fits a slender cone's points, a sphere a gently curved face's.
    double best_ratio = 0.0;
    double best_rms = std::numeric_limits<double>::infinity();
    const auto consider = [&](FitKind kind, const auto& result) {
        if (result.status != fit::FitStatus::ok) {
            return false;
        }
        const double ratio = result.inliers / n;
        if (ratio < params_.min_inlier_ratio) {
            return false;
        }
        const bool clearly_better = ratio > best_ratio + 0.03;
        const bool as_good = ratio >= best_ratio - 0.03 && result.rms_mm < best_rms;
        if (out.kind != FitKind::none && !clearly_better && !as_good) {
            return false;
        }
        out.kind = kind;
        best_ratio = ratio;
        best_rms = result.rms_mm;
        return true;
    };
    const fit::PlaneModel plane_model;
    const fit::SphereModel sphere_model = library_sphere();
    const fit::CylinderModel cylinder_model = library_cylinder();
    const fit::ConeModel cone_model = library_cone();

    // A plane first: most of a bin's faces are flat, and a clearly flat
    // segment needs no other model.
    const auto plane = fitter_.fit(plane_model, points, normals, fit_params, flags);
    if (consider(FitKind::plane, plane)) {
        out.plane = plane.shape;
    }
    const bool flat =
        out.kind == FitKind::plane && best_ratio >= params_.plane_inlier_ratio && plane.rms_mm <= params_.plane_rms_mm;
    if (!flat && want_sphere_) {
        const auto r = fitter_.fit(sphere_model, points, normals, fit_params, flags);
        if (consider(FitKind::sphere, r)) {
            out.sphere = r.shape;
        }
    }
    if (!flat && want_cylinder_) {
        const auto r = fitter_.fit(cylinder_model, points, normals, fit_params, flags);
        if (consider(FitKind::cylinder, r)) {
            out.cylinder = r.shape;
        }
    }
    bool cone_sampled = false;
    fit::Cone sampled_cone{};
    if (!flat && want_cone_) {
        const auto r = fitter_.fit(cone_model, points, normals, fit_params, flags);
        cone_sampled = r.status == fit::FitStatus::ok;
        sampled_cone = r.shape;
        if (consider(FitKind::cone, r)) {
            out.cone = r.shape;
        }
    }
    out.inlier_ratio = best_ratio;
    switch (out.kind) {
    case FitKind::plane: {
        // A box's face reaches over the fold band to its edges. A disc's rim
        // across the fold is where a solid of revolution's side begins, and
        // its mixed pixels tilt a small face: a disc is fitted again without.
        const fit::Plane sampled = out.plane;
        const auto fit_face = [&](bool across_folds) {
            out.full_points = refine_full(plane_model, out.plane, across_folds);
            // Facing the camera side: up, out of the bin.
            if (out.plane.normal.dot(segment.mean_normal.cast<double>()) < 0.0) {
                out.plane.normal = -out.plane.normal;
                out.plane.d = -out.plane.d;
            }
            measure_rectangle();
        };
        fit_face(true);
        if (out.rectangularity < kMinRectangularity) {
            out.plane = sampled;
            fit_face(false);
        }
        out.rms_mm = rms_of(plane_model, out.plane);
        break;
    }
    case FitKind::sphere:
        out.full_points = refine_full(sphere_model, out.sphere);
        out.rms_mm = rms_of(sphere_model, out.sphere);
        break;
    case FitKind::cylinder: {
        out.full_points = refine_full(cylinder_model, out.cylinder);
        out.rms_mm = rms_of(cylinder_model, out.cylinder);
        trimmed_extent(out.cylinder);
        if (out.rms_mm < kConeSuspectRmsMm) {
            break;
        }
        // A narrow strip of a cylinder's side also fits a larger cylinder
        // with its axis further off, nearly as well; a bolt's shank and head
        // in one segment fit no one cylinder. The radius profile tells both.
        if (fit::Cylinder straight; read_profile(out, straight)) {
            const int straight_points = refine_full(cylinder_model, straight);
            const double straight_rms = cylinder_model.within_limits(straight)
                                            ? rms_of(cylinder_model, straight)
                                            : std::numeric_limits<double>::infinity();
            if (straight_rms < kProfileOverCylinderRms * out.rms_mm && straight_points >= out.full_points) {
                out.cylinder = straight;
                out.full_points = straight_points;
                out.rms_mm = straight_rms;
                trimmed_extent(out.cylinder);
            } else {
                take_full(cylinder_model, out.cylinder);
            }
        }
        // A short piece of a cone's side reads as a cylinder of its mean
        // radius, a little worse than as the cone, and with fewer of its
        // samples within reach of RANSAC's three-point cone. That cone,
        // refined on the full-resolution points, wins only when it is
        // clearly closer with as much support.
        if (!want_cone_ || !cone_sampled || out.profile_part >= 0 || out.rms_mm < kConeSuspectRmsMm) {
            break;
        }
        fit::Cone cone = sampled_cone;
        const int cone_points = refine_full(cone_model, cone);
        const double cone_rms =
            cone_model.within_limits(cone) ? rms_of(cone_model, cone) : std::numeric_limits<double>::infinity();
        if (cone_rms < kConeOverCylinderRms * out.rms_mm && cone_points >= out.full_points) {
            out.kind = FitKind::cone;
            out.cone = cone;
            out.full_points = cone_points;
            out.rms_mm = cone_rms;
            fit::measure_extent(out.cone, full, flagged_indices(), extent_scratch_, kExtentGapMm);
        } else {
            take_full(cylinder_model, out.cylinder);  // the flags back on the cylinder's points
        }
        break;
    }
    case FitKind::cone:
        out.full_points = refine_full(cone_model, out.cone);
        out.rms_mm = rms_of(cone_model, out.cone);
        fit::measure_extent(out.cone, full, flagged_indices(), extent_scratch_, kExtentGapMm);
        break;
    case FitKind::none:
        break;
    }
    return out;
}

// Two parts touching without an edge between them (a pin lying flush
// against a plate's side) make one segment no primitive explains. The
// model with most of its samples as inliers, the largest connected piece
// of them on the image grid, becomes a segment of its own when it is a
// segment's size and leaves one (RANSAC then grid clustering: the split the
// structured-light bin-picking literature makes with DBSCAN). Works on the
// samples of the last gather; true when it split.
bool PartFinder::split_touching(int s) {
    const fit::PointSpan points(sampled_points_);
    const fit::NormalSpan normals(sampled_normals_);
    const int least = params_.segmentation.min_points;
    if (static_cast<int>(points.size()) < 2 * least) {
        return false;
    }
    fit::FitParams fit_params;
    fit_params.ransac = params_.ransac;
    fit_params.ransac.seed = 0x5eedULL ^ static_cast<std::uint64_t>(s);
    fit_params.ransac.min_inliers = least;
    fit_params.refine = false;
    const std::span<std::uint8_t> flags(flags_.data(), points.size());
    int best = 0;
    const auto consider = [&](const auto& result) {
        if (result.status == fit::FitStatus::ok && result.inliers > best) {
            best = result.inliers;
            std::copy(flags.begin(), flags.end(), split_flags_.begin());
        }
    };
    consider(fitter_.fit(fit::PlaneModel{}, points, normals, fit_params, flags));
    if (want_sphere_) {
        consider(fitter_.fit(library_sphere(), points, normals, fit_params, flags));
    }
    if (want_cylinder_) {
        consider(fitter_.fit(library_cylinder(), points, normals, fit_params, flags));
    }
    if (want_cone_) {
        consider(fitter_.fit(library_cone(), points, normals, fit_params, flags));
    }
    if (best < least || best > static_cast<int>(points.size()) - least) {
        return false;
    }
    // The inliers' largest 4-connected piece on the grid.
    for (std::size_t i = 0; i < points.size(); ++i) {
        grid_mark_[static_cast<std::size_t>(sampled_cells_[i])] = split_flags_[i] != 0 ? kInlierCell : 0;
    }
    split_cells_.clear();
    for (std::size_t i = 0; i < points.size(); ++i) {
        const std::int32_t start = sampled_cells_[i];
        if (grid_mark_[static_cast<std::size_t>(start)] != kInlierCell) {
            continue;
        }
        split_queue_.clear();
        split_queue_.push_back(start);
        grid_mark_[static_cast<std::size_t>(start)] = kVisitedCell;
        for (std::size_t head = 0; head < split_queue_.size(); ++head) {
            const std::int32_t c = split_queue_[head];
            const int row = c / work_.width;
            const int col = c % work_.width;
            const std::int32_t neighbours[4] = {row > 0 ? c - work_.width : -1,
                                                row + 1 < work_.height ? c + work_.width : -1, col > 0 ? c - 1 : -1,
                                                col + 1 < work_.width ? c + 1 : -1};
            for (const std::int32_t m : neighbours) {
                if (m >= 0 && grid_mark_[static_cast<std::size_t>(m)] == kInlierCell) {
                    grid_mark_[static_cast<std::size_t>(m)] = kVisitedCell;
                    split_queue_.push_back(m);
                }
            }
        }
        if (split_queue_.size() > split_cells_.size()) {
            split_cells_.swap(split_queue_);
        }
    }
    for (const std::int32_t c : sampled_cells_) {
        grid_mark_[static_cast<std::size_t>(c)] = 0;
    }
    const auto piece = static_cast<int>(split_cells_.size());
    if (piece < least || piece > static_cast<int>(points.size()) - least) {
        return false;
    }
    return segmenter_.split(s, split_cells_, work_, normals_) >= 0;
}

// The radius profile of a segment one cylinder fits badly, along that
// cylinder's axis (refined by the slices' circles). Slid along each shaft of
// the library and turned end for end, it places a shaft when the placed
// part fits the side samples clearly closer than the cylinder and the
// profile crosses a step between sections (else nothing fixes where along
// the axis the part lies). Otherwise the refined axis and the median slice
// radius are a straight cylinder to refine from: true when there is one.
bool PartFinder::read_profile(SegmentFit& out, fit::Cylinder& straight) {
    const fit::PointSpan points(sampled_points_);
    const fit::NormalSpan normals(sampled_normals_);
    fit::SymmetryAxis axis{.point = out.cylinder.point, .axis = out.cylinder.axis, .axis_points = 0};
    fit::ProfileParams profile_params;
    profile_params.slice_mm = kProfileSliceMm;
    profile_params.min_points = kProfileSlicePoints;
    int count = 0;
    if (rotational_.radius_profile(points, normals, profile_params, axis, slices_, count) != fit::FitStatus::ok ||
        count < kMinProfileSlices) {
        return false;
    }
    const auto measured = std::span<const fit::ProfileSlice>(slices_).first(static_cast<std::size_t>(count));
    double best_rms = kProfileOverCylinderRms * out.rms_mm;
    for (std::size_t p = 0; p < library_.parts.size(); ++p) {
        const PartShape& shape = library_.parts[p].shape;
        if (shape.primitive != PartPrimitive::shaft) {
            continue;
        }
        std::array<fit::ProfileSection, kMaxShaftSections> sections{};
        for (std::size_t k = 0; k < shape.section_count; ++k) {
            sections[k] = {.radius_mm = shape.sections[k].radius, .length_mm = shape.sections[k].length};
        }
        const auto part = std::span<const fit::ProfileSection>(sections).first(shape.section_count);
        const fit::ProfileMatch match = fit::match_profile(measured, part, {});
        if (match.status != fit::FitStatus::ok) {
            continue;
        }
        // Profile z (from the part's first end) of a position along the axis.
        const auto profile_z = [&](double t) { return match.flipped ? match.offset_mm - t : t - match.offset_mm; };
        const double seen_a = profile_z(measured.front().position_mm);
        const double seen_b = profile_z(measured.back().position_mm);
        bool step_seen = false;
        double boundary = 0.0;
        for (std::size_t k = 0; k + 1 < shape.section_count; ++k) {
            boundary += shape.sections[k].length;
            step_seen = step_seen || (boundary > std::min(seen_a, seen_b) + kProfileSliceMm &&
                                      boundary < std::max(seen_a, seen_b) - kProfileSliceMm);
        }
        if (!step_seen) {
            continue;
        }
        // The side samples' distances from the placed part's surface.
        double sum = 0.0;
        int used = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            const Eigen::Vector3d q = fit::to_double(points[i]) - axis.point;
            const double t = axis.axis.dot(q);
            const double radius = fit::section_radius(part, profile_z(t));
            if (radius <= 0.0 || std::abs(axis.axis.dot(normals[i].cast<double>())) > kSideNormalMaxAxial) {
                continue;
            }
            const double d = (q - axis.axis * t).norm() - radius;
            sum += d * d;
            ++used;
        }
        const double rms = used > 0 ? std::sqrt(sum / used) : std::numeric_limits<double>::infinity();
        if (used < kProfileSlicePoints * kMinProfileSlices || rms >= best_rms) {
            continue;
        }
        best_rms = rms;
        out.profile_part = static_cast<int>(p);
        out.profile_z = match.flipped ? Eigen::Vector3d(-axis.axis) : axis.axis;
        const double origin_t =
            match.flipped ? match.offset_mm - 0.5 * shape.length : match.offset_mm + 0.5 * shape.length;
        out.profile_origin = axis.point + axis.axis * origin_t;
        out.profile_score_mm = match.score_mm;
        out.profile_certain = match.reversed_score_mm >= match.score_mm + kProfileEndMarginMm;
    }
    if (out.profile_part >= 0) {
        out.rms_mm = best_rms;
        out.cylinder.point = axis.point;
        out.cylinder.axis = axis.axis;
        return false;
    }
    for (int k = 0; k < count; ++k) {
        extent_scratch_[static_cast<std::size_t>(k)] = slices_[static_cast<std::size_t>(k)].radius_mm;
    }
    const auto middle = extent_scratch_.begin() + count / 2;
    std::nth_element(extent_scratch_.begin(), middle, extent_scratch_.begin() + count);
    straight = out.cylinder;
    straight.point = axis.point + axis.axis * axis.axis.dot(out.cylinder.point - axis.point);
    straight.axis = axis.axis;
    straight.radius = *middle;
    return true;
}

// A box face with something lying across it is cut into coplanar
// segments; a strip of it may even pass for a box's narrow face. Two
// pieces on one plane, together no larger than the library's largest face,
// are fitted again as one segment; they are joined when that is a whole
// face of a box.
void PartFinder::join_split_faces(const cloud::OrganisedCloud& camera_cloud, const Eigen::Isometry3d& T_base_camera) {
    double longest = 0.0;
    double widest = 0.0;
    const auto whole_face = [&](const SegmentFit& f) {
        for (const PartModel& part : library_.parts) {
            if (part.shape.primitive == PartPrimitive::box && box_face(f, part.shape, part.tolerance_mm) >= 0) {
                return true;
            }
        }
        return false;
    };
    for (const PartModel& part : library_.parts) {
        if (part.shape.primitive == PartPrimitive::box) {
            std::array<double, 3> size = {part.shape.size[0], part.shape.size[1], part.shape.size[2]};
            std::sort(size.begin(), size.end());
            const double slack = kFaceSlack * part.tolerance_mm;
            longest = std::max(longest, size[2] + slack);
            widest = std::max(widest, size[1] + slack);
        }
    }
    if (longest == 0.0) {
        return;
    }
    const double cos_parallel = std::cos(kJoinAngleDeg * M_PI / 180.0);
    for (std::size_t a = 0; a < segments_.size(); ++a) {
        for (std::size_t b = a + 1; b < segments_.size(); ++b) {
            const SegmentFit& fa = fits_[a];
            const SegmentFit& fb = fits_[b];
            if (fa.kind != FitKind::plane || fb.kind != FitKind::plane || segments_[a].points == 0 ||
                segments_[b].points == 0 || fa.plane.normal.dot(fb.plane.normal) < cos_parallel ||
                std::abs(fa.plane.normal.dot(fb.centre) - fa.plane.d) > kJoinPlaneMm ||
                std::abs(fb.plane.normal.dot(fa.centre) - fb.plane.d) > kJoinPlaneMm) {
                continue;
            }
            // The two rectangles together, along the first one's sides.
            double lo1 = std::numeric_limits<double>::infinity();
            double hi1 = -lo1;
            double lo2 = lo1;
            double hi2 = -lo1;
            for (const SegmentFit* f : {&fa, &fb}) {
                for (const double s1 : {-0.5, 0.5}) {
                    for (const double s2 : {-0.5, 0.5}) {
                        const Eigen::Vector3d corner =
                            f->centre + f->e1 * (s1 * f->length1) + f->e2 * (s2 * f->length2) - fa.centre;
                        lo1 = std::min(lo1, corner.dot(fa.e1));
                        hi1 = std::max(hi1, corner.dot(fa.e1));
                        lo2 = std::min(lo2, corner.dot(fa.e2));
                        hi2 = std::max(hi2, corner.dot(fa.e2));
                    }
                }
            }
            const double long_side = std::max(hi1 - lo1, hi2 - lo2);
            const double short_side = std::min(hi1 - lo1, hi2 - lo2);
            if (long_side > longest || short_side > widest) {
                continue;
            }
            cloud::Segment joined = segments_[a];
            const cloud::Segment& other = segments_[b];
            joined.min_row = std::min(joined.min_row, other.min_row);
            joined.max_row = std::max(joined.max_row, other.max_row);
            joined.min_col = std::min(joined.min_col, other.min_col);
            joined.max_col = std::max(joined.max_col, other.max_col);
            gather(joined, camera_cloud, T_base_camera, other.label);
            const SegmentFit fit = fit_segment(joined, 0x9e3779b97f4a7c15ULL ^ a);
            if (!whole_face(fit)) {
                continue;
            }
            segmenter_.merge(static_cast<int>(b), static_cast<int>(a));
            fits_[a] = fit;
            fits_[b] = SegmentFit{};
        }
    }
}

bool PartFinder::EndView::hidden() const {
    return above >= kMinEndSamples && above > kEndMajority * below && above >= kEndFill * band_samples;
}
bool PartFinder::EndView::ends() const {
    return below >= kMinEndSamples && below > kEndMajority * above;
}

// What lies just beyond one end of a plane segment's rectangle, along
// `axis` from its centre: samples above the plane (something on the face
// hides it there) or below it (the face ends: its side, the floor).
PartFinder::EndView PartFinder::view_beyond(const cloud::Segment& segment, const SegmentFit& f,
                                            const Eigen::Vector3d& axis, double half_length, double half_width,
                                            double band_mm) const {
    const Eigen::Vector3d across = f.plane.normal.cross(axis);
    EndView view;
    view.band_samples = band_mm * 2.0 * kEndAcross * half_width / (kSamplePitchMm * kSamplePitchMm);
    const int margin = static_cast<int>(std::ceil(band_mm / kSamplePitchMm)) + kEndMarginCells;
    for (int row = std::max(0, segment.min_row - margin); row <= std::min(work_.height - 1, segment.max_row + margin);
         ++row) {
        for (int col = std::max(0, segment.min_col - margin);
             col <= std::min(work_.width - 1, segment.max_col + margin); ++col) {
            const cloud::Point3f& p = work_.at(col, row);
            if (!p.valid()) {
                continue;
            }
            const Eigen::Vector3d q = Eigen::Vector3d(p.x, p.y, p.z) - f.centre;
            const double along = q.dot(axis) - half_length;
            if (along <= 0.0 || along > band_mm || std::abs(q.dot(across)) > kEndAcross * half_width) {
                continue;
            }
            const double height = q.dot(f.plane.normal);
            view.above += height > kEndStepMm ? 1 : 0;
            view.below += height < -kEndStepMm ? 1 : 0;
        }
    }
    return view;
}

// A box's largest face seen over less than kMinPartialFace of a side: where
// it lies rests on which ends are the face's own. Each side of the
// rectangle is matched to the face's (longer to either); a side seen whole
// keeps its middle; a side seen short must show something lying over one
// end and the face ending at the other, and the face reaches its full
// length from that true end. Placed when exactly one matching of the sides
// works that way.
bool PartFinder::place_hidden_face(const cloud::Segment& segment, const SegmentFit& f, double a, double b, double tol,
                                   Eigen::Vector3d& centre, Eigen::Vector3d& along_long) const {
    const Eigen::Vector3d axes[2] = {f.e1, f.e2};
    const double seen[2] = {f.length1, f.length2};
    int placements = 0;
    for (const int long_axis : {0, 1}) {
        const double model[2] = {long_axis == 0 ? a : b, long_axis == 0 ? b : a};
        Eigen::Vector3d c = f.centre;
        bool works = true;
        bool short_seen = false;
        for (int e = 0; e < 2 && works; ++e) {
            if (seen[e] > model[e] + 2.0 * tol || seen[e] < kMinHiddenFace * model[e]) {
                works = false;
            } else if (seen[e] < model[e] - kFaceSlack * tol) {
                short_seen = true;
                const double half_width = 0.5 * seen[1 - e];
                const EndView high = view_beyond(segment, f, axes[e], 0.5 * seen[e], half_width, kEndBandMm);
                const EndView low = view_beyond(segment, f, -axes[e], 0.5 * seen[e], half_width, kEndBandMm);
                // From the true end, the whole side towards the hidden one.
                if (high.hidden() && low.ends()) {
                    c += axes[e] * (0.5 * model[e] - 0.5 * seen[e]);
                } else if (low.hidden() && high.ends()) {
                    c -= axes[e] * (0.5 * model[e] - 0.5 * seen[e]);
                } else {
                    works = false;
                }
            }
        }
        if (works && short_seen) {
            ++placements;
            centre = c;
            along_long = axes[long_axis];
        }
    }
    return placements == 1;
}

void PartFinder::add_detection(const Detection& detection) {
    // One part seen as several segments (a plate's top and side, a pin's
    // side and cap) gives several detections; the better one stays.
    const PartModel& part = library_.parts[static_cast<std::size_t>(detection.part)];
    // Two solid parts cannot hold their origins closer than twice the
    // inscribed radius; a few mm closer still, the detections place one part.
    const double near =
        std::max({4.0, 0.35 * part.shape.bounding_radius(), 2.0 * (part.shape.inscribed_radius() - part.tolerance_mm)});
    const bool axial = part.shape.primitive == PartPrimitive::cylinder ||
                       part.shape.primitive == PartPrimitive::shaft || part.shape.primitive == PartPrimitive::cone;
    const double cos_coaxial = std::cos(params_.coaxial_angle_deg * M_PI / 180.0);
    const auto better = [](const Detection& a, const Detection& b) {
        return (a.complete && !b.complete) || (a.complete == b.complete && a.points > b.points);
    };
    for (std::size_t k = 0; k < detection_count_; ++k) {
        Detection& other = detections_[k];
        if (other.part != detection.part) {
            // Two parts placed where their solids would overlap: only one
            // of them is there. Only placed parts say where they are.
            const PartModel& other_part = library_.parts[static_cast<std::size_t>(other.part)];
            const double apart = part.shape.inscribed_radius() + other_part.shape.inscribed_radius() -
                                 part.tolerance_mm - other_part.tolerance_mm;
            if (detection.complete && other.complete &&
                (detection.T_base_part.translation() - other.T_base_part.translation()).norm() < apart) {
                if (better(detection, other)) {
                    other = detection;
                }
                return;
            }
            continue;
        }
        const Eigen::Vector3d offset = detection.T_base_part.translation() - other.T_base_part.translation();
        const Eigen::Vector3d axis = other.T_base_part.linear().col(2);
        // Two pieces of one solid of revolution (something lies across it,
        // or its base and side are placed apart) share its axis and lie
        // within its length.
        const bool same_axis = axial && std::abs(axis.dot(detection.T_base_part.linear().col(2))) >= cos_coaxial &&
                               (offset - axis * axis.dot(offset)).norm() <= params_.coaxial_distance_mm &&
                               std::abs(axis.dot(offset)) <= part.shape.length;
        if (offset.norm() > near && !same_axis) {
            continue;
        }
        if (better(detection, other)) {
            other = detection;
        }
        return;
    }
    if (detection_count_ < detections_.size()) {
        detections_[detection_count_++] = detection;
    }
}

void PartFinder::match(int only_part) {
    const std::size_t segment_count = segments_.size();
    const double cos_coaxial = std::cos(params_.coaxial_angle_deg * M_PI / 180.0);
    const auto score_of = [](const SegmentFit& f, bool complete) {
        return std::clamp(f.inlier_ratio, 0.0, 1.0) * std::exp(-f.rms_mm / 0.3) * (complete ? 1.0 : 0.5);
    };
    std::fill(segment_found_.begin(), segment_found_.end(), 0);
    // The scan's noise: the median RMS of its segments' fits.
    std::size_t fitted = 0;
    for (std::size_t s = 0; s < segment_count; ++s) {
        if (fits_[s].kind != FitKind::none) {
            rms_scratch_[fitted++] = fits_[s].rms_mm;
        }
    }
    double max_rms = std::numeric_limits<double>::infinity();
    if (fitted >= kMinFitsForNoise) {
        const auto middle = rms_scratch_.begin() + static_cast<std::ptrdiff_t>(fitted / 2);
        std::nth_element(rms_scratch_.begin(), middle, rms_scratch_.begin() + static_cast<std::ptrdiff_t>(fitted));
        max_rms = params_.max_rms_over_noise * *middle;
    }
    for (std::size_t p = 0; p < library_.parts.size(); ++p) {
        if (only_part >= 0 && static_cast<int>(p) != only_part) {
            continue;
        }
        const PartModel& part = library_.parts[p];
        const PartShape& shape = part.shape;
        const double tol = part.tolerance_mm;
        for (std::size_t s = 0; s < segment_count; ++s) {
            SegmentFit& f = fits_[s];
            if (f.rms_mm > max_rms || (f.profile_part >= 0 && f.profile_part != static_cast<int>(p))) {
                continue;
            }
            Detection d;
            d.part = static_cast<int>(p);
            d.type = shape.primitive;
            d.dims = shape;
            d.segment = static_cast<int>(s);
            d.points = segments_[s].points;
            d.top_z = segments_[s].highest_z;
            d.residual_mm = f.rms_mm;
            bool found = false;
            double mismatch = 0.0;  // how far the measured dimensions are from the model's, mm
            if (shape.primitive == PartPrimitive::sphere && f.kind == FitKind::sphere &&
                part.dimension_matches(shape.radius, f.sphere.radius)) {
                d.T_base_part = pose_of(Eigen::Matrix3d::Identity(), f.sphere.centre);
                d.dims.radius = f.sphere.radius;
                d.complete = true;
                mismatch = std::abs(f.sphere.radius - shape.radius);
                found = true;
            } else if (shape.primitive == PartPrimitive::cylinder && f.kind == FitKind::cylinder &&
                       part.dimension_matches(shape.radius, f.cylinder.radius) &&
                       f.cylinder.length <= shape.length + 2.0 * tol) {
                Eigen::Vector3d axis = f.cylinder.axis.z() < 0.0 ? Eigen::Vector3d(-f.cylinder.axis) : f.cylinder.axis;
                Eigen::Vector3d centre = f.cylinder.point;
                d.complete = f.cylinder.length >= shape.length - 2.0 * tol;
                // A cap at one end of the seen extent fixes the position.
                for (std::size_t c = 0; c < segment_count && !d.complete; ++c) {
                    const SegmentFit& cap = fits_[c];
                    if (cap.kind != FitKind::plane || std::abs(cap.plane.normal.dot(axis)) < cos_coaxial ||
                        line_distance(cap.centre, f.cylinder.point, axis) > params_.coaxial_distance_mm + 0.5 * tol) {
                        continue;
                    }
                    const double t = axis.dot(cap.centre - f.cylinder.point);
                    if (std::abs(std::abs(t) - 0.5 * f.cylinder.length) > 3.0 + tol) {
                        continue;
                    }
                    centre = f.cylinder.point + axis * (t - std::copysign(0.5 * shape.length, t));
                    d.complete = true;
                }
                d.T_base_part = pose_of(frame_with(2, axis, 0, Eigen::Vector3d::UnitX()), centre);
                d.seen_z_mm = axis.dot(f.cylinder.point - centre);
                d.seen_half_mm = 0.5 * f.cylinder.length;
                d.seen_radius_mm = f.cylinder.radius;
                d.dims.radius = f.cylinder.radius;
                if (d.complete && f.cylinder.length >= shape.length - 2.0 * tol) {
                    d.dims.length = f.cylinder.length;
                }
                mismatch = std::abs(f.cylinder.radius - shape.radius);
                found = true;
            } else if (shape.primitive == PartPrimitive::cone && f.kind == FitKind::cone) {
                const double nominal = std::atan2(shape.radius, shape.length);
                // The half-angle of a small, partly seen cone is uncertain
                // by a few degrees; the model limits allow as much.
                const double slack = std::atan2(tol, shape.length) + kConeAngleSlack;
                const double slant = std::hypot(shape.radius, shape.length);
                // Seen over a good part of its slant, within it.
                if (std::abs(f.cone.half_angle_rad - nominal) <= slack && f.cone.far_mm <= slant + 2.0 * tol &&
                    f.cone.near_mm >= -2.0 * tol && f.cone.far_mm - f.cone.near_mm >= kMinConeSeen * slant) {
                    mismatch = std::abs(f.cone.half_angle_rad - nominal) * shape.length;
                    const Eigen::Vector3d z = -f.cone.axis;
                    d.T_base_part = pose_of(frame_with(2, z, 0, Eigen::Vector3d::UnitX()),
                                            f.cone.apex + f.cone.axis * (0.5 * shape.length));
                    d.complete = true;
                    found = true;
                }
            } else if (shape.primitive == PartPrimitive::shaft && f.profile_part >= 0) {
                d.T_base_part = pose_of(frame_with(2, f.profile_z, 0, Eigen::Vector3d::UnitX()), f.profile_origin);
                d.complete = f.profile_certain;
                mismatch = f.profile_score_mm;
                found = true;
            } else if (shape.primitive == PartPrimitive::shaft && f.kind == FitKind::cylinder) {
                // The sections seen along this axis, each an interval of
                // where the part's origin can be.
                const Eigen::Vector3d axis =
                    f.cylinder.axis.z() < 0.0 ? Eigen::Vector3d(-f.cylinder.axis) : f.cylinder.axis;
                const auto sections = shape.shaft_sections();
                const auto section_of = [&](double radius) {
                    for (std::size_t k = 0; k < sections.size(); ++k) {
                        if (part.dimension_matches(sections[k].radius, radius)) {
                            return static_cast<int>(k);
                        }
                    }
                    return -1;
                };
                if (section_of(f.cylinder.radius) < 0) {
                    continue;
                }
                mismatch = std::abs(f.cylinder.radius -
                                    sections[static_cast<std::size_t>(section_of(f.cylinder.radius))].radius);
                // For each direction of part z along the axis: the origin's
                // admissible interval along the axis, from every coaxial
                // section seen.
                double best_width = std::numeric_limits<double>::infinity();
                double best_origin = 0.0;
                int best_flip = 0;
                bool consistent_any = false;
                bool ambiguous = false;  // both directions fit what is seen
                for (const int flip : {1, -1}) {
                    double lo = -std::numeric_limits<double>::infinity();
                    double hi = std::numeric_limits<double>::infinity();
                    bool consistent = true;
                    for (std::size_t c = 0; c < segment_count && consistent; ++c) {
                        const SegmentFit& g = fits_[c];
                        if (g.kind != FitKind::cylinder || std::abs(g.cylinder.axis.dot(axis)) < cos_coaxial ||
                            line_distance(g.cylinder.point, f.cylinder.point, axis) > params_.coaxial_distance_mm) {
                            continue;
                        }
                        const int k = section_of(g.cylinder.radius);
                        if (k < 0) {
                            continue;
                        }
                        const AxisSpan span = shaft_section_span(shape, static_cast<std::size_t>(k));
                        // Seen from a to b along `axis` (relative to f's point).
                        const double mid = axis.dot(g.cylinder.point - f.cylinder.point);
                        const double a = mid - 0.5 * g.cylinder.length;
                        const double b = mid + 0.5 * g.cylinder.length;
                        // Part z = flip axis; a point at axial t has part z
                        // = flip (t - origin). The seen extent lies inside
                        // the section: span.begin <= flip (t - o) <= span.end.
                        double o_lo;
                        double o_hi;
                        if (flip > 0) {
                            o_lo = b - span.end;
                            o_hi = a - span.begin;
                        } else {
                            o_lo = span.begin + b;
                            o_hi = span.end + a;
                        }
                        lo = std::max(lo, o_lo - tol);
                        hi = std::min(hi, o_hi + tol);
                        consistent = lo <= hi;
                    }
                    if (consistent) {
                        ambiguous = consistent_any;
                        consistent_any = true;
                        if (hi - lo < best_width) {
                            best_width = hi - lo;
                            best_origin = 0.5 * (lo + hi);
                            best_flip = flip;
                        }
                    }
                }
                if (!consistent_any) {
                    continue;
                }
                d.T_base_part = pose_of(frame_with(2, axis * best_flip, 0, Eigen::Vector3d::UnitX()),
                                        f.cylinder.point + axis * best_origin);
                // Fixed when the interval is narrow and only one direction fits.
                d.complete = !ambiguous && best_width <= 4.0 * tol + 1.0;
                // Part z = flip axis from the origin at best_origin.
                d.seen_z_mm = -best_flip * best_origin;
                d.seen_half_mm = 0.5 * f.cylinder.length;
                d.seen_radius_mm = f.cylinder.radius;
                found = true;
            } else if (f.kind == FitKind::plane) {
                const Eigen::Vector3d n = f.plane.normal;
                if (shape.primitive == PartPrimitive::box) {
                    if (f.rectangularity < kMinRectangularity) {
                        continue;
                    }
                    // The face it is: its two sides match two of the box's.
                    if (const int k = box_face(f, shape, tol); k >= 0) {
                        const int i = (k + 1) % 3;
                        const int j = (k + 2) % 3;
                        const bool i_long = shape.size[i] >= shape.size[j];
                        const double a = i_long ? shape.size[i] : shape.size[j];
                        const double b = i_long ? shape.size[j] : shape.size[i];
                        // A plate's short side face may be a strip of its long
                        // one with an end hidden: so taken only when neither
                        // end shows something lying over it.
                        double longer = 0.0;  // the long side of a longer face as wide
                        for (int other = 0; other < 3; ++other) {
                            const double s1 = shape.size[(other + 1) % 3];
                            const double s2 = shape.size[(other + 2) % 3];
                            if (other != k && std::abs(std::min(s1, s2) - b) <= tol &&
                                std::max(s1, s2) > a + 2.0 * tol) {
                                longer = std::max(longer, std::max(s1, s2));
                            }
                        }
                        // Hidden over all the length the longer face would add.
                        const auto hidden = [&](const Eigen::Vector3d& axis) {
                            return view_beyond(segments_[s], f, axis, 0.5 * f.length1, 0.5 * f.length2, longer - a)
                                .hidden();
                        };
                        if (longer == 0.0 || (!hidden(f.e1) && !hidden(-f.e1))) {
                            d.T_base_part =
                                pose_of(frame_with(k, n, i_long ? i : j, f.e1), f.centre - n * (0.5 * shape.size[k]));
                            // With a corner hidden, where the face's centre is rests on the
                            // edges that remain: not fixed enough to pick by.
                            d.complete = f.rectangularity >= kCompleteRectangularity;
                            mismatch = std::abs(f.length1 - a) + std::abs(f.length2 - b);
                            found = true;
                        }
                    }
                    // Part of the largest face (something lies on it).
                    const int k = shape.size[0] <= shape.size[1] && shape.size[0] <= shape.size[2] ? 0
                                  : shape.size[1] <= shape.size[2]                                 ? 1
                                                                                                   : 2;
                    const int i = (k + 1) % 3;
                    const int j = (k + 2) % 3;
                    const double a = std::max(shape.size[i], shape.size[j]);
                    const double b = std::min(shape.size[i], shape.size[j]);
                    if (!found && f.length1 <= a + 2.0 * tol && f.length2 <= b + 2.0 * tol &&
                        f.length1 >= kMinPartialFace * a && f.length2 >= kMinPartialFace * b &&
                        f.length2 > shape.size[k] + 2.0 * tol) {
                        const bool i_long = shape.size[i] >= shape.size[j];
                        d.T_base_part =
                            pose_of(frame_with(k, n, i_long ? i : j, f.e1), f.centre - n * (0.5 * shape.size[k]));
                        d.complete = false;
                        mismatch = std::abs(f.length1 - a) + std::abs(f.length2 - b);
                        found = true;
                    }
                    // Less of the largest face, its hidden ends told from its
                    // true ones by what lies beyond them.
                    Eigen::Vector3d centre;
                    Eigen::Vector3d along_long;
                    if (!found && f.length2 > shape.size[k] + 2.0 * tol &&
                        place_hidden_face(segments_[s], f, a, b, tol, centre, along_long)) {
                        const bool i_long = shape.size[i] >= shape.size[j];
                        d.T_base_part =
                            pose_of(frame_with(k, n, i_long ? i : j, along_long), centre - n * (0.5 * shape.size[k]));
                        d.complete = false;
                        mismatch = std::abs(std::max(f.length1, f.length2) - a);
                        found = true;
                    }
                } else {
                    // An end disc of a solid of revolution: the origin lies
                    // half the length behind it, whichever end it is.
                    // Eroded at its rim, a disc measures smaller, hardly larger.
                    const auto diameter = [&](double radius, double length) {
                        return length >= 2.0 * radius - kFaceSlack * tol && length <= 2.0 * radius + tol;
                    };
                    const auto disc = [&](double radius) {
                        return f.rectangularity < kMinRectangularity && diameter(radius, f.length1) &&
                               diameter(radius, f.length2);
                    };
                    // A cone's base, large and seen at a slant as the cone lies
                    // on its side, often shows its whole diameter one way only.
                    const auto partial_disc = [&](double radius) {
                        return f.rectangularity < kMaxPartialDiscRectangularity && diameter(radius, f.length1) &&
                               f.length2 >= kMinPartialDisc * 2.0 * radius;
                    };
                    double end_radius = 0.0;
                    double length = shape.length;
                    Eigen::Vector3d z = n;
                    if (shape.primitive == PartPrimitive::cylinder) {
                        end_radius = shape.radius;
                    } else if (shape.primitive == PartPrimitive::cone) {
                        end_radius = shape.radius;
                        z = -n;
                    } else if (shape.primitive == PartPrimitive::shaft && shape.section_count > 0) {
                        const auto sections = shape.shaft_sections();
                        if (disc(sections.back().radius)) {
                            end_radius = sections.back().radius;  // the +z end
                        } else {
                            end_radius = sections.front().radius;
                            z = -n;
                        }
                    }
                    const bool whole = end_radius > 0.0 && disc(end_radius);
                    if (whole || (shape.primitive == PartPrimitive::cone && partial_disc(end_radius))) {
                        mismatch = std::abs(f.length1 - 2.0 * end_radius) +
                                   (whole ? std::abs(f.length2 - 2.0 * end_radius) : 0.0);
                        const Eigen::Vector3d centre = whole ? f.centre : f.diameter_centre;
                        d.T_base_part =
                            pose_of(frame_with(2, z, 0, Eigen::Vector3d::UnitX()), centre - n * (0.5 * length));
                        // A shaft with ends of one radius leaves which end it is open.
                        d.complete = shape.primitive != PartPrimitive::shaft ||
                                     !part.dimension_matches(shape.shaft_sections().front().radius,
                                                             shape.shaft_sections().back().radius);
                        found = true;
                    }
                }
            }
            if (!found) {
                continue;
            }
            d.score = score_of(f, d.complete);
            // One segment is one part: the model it matches best.
            if (!segment_found_[s] || mismatch < segment_mismatch_[s]) {
                segment_found_[s] = 1;
                segment_mismatch_[s] = mismatch;
                segment_detection_[s] = d;
            }
        }
    }
    for (std::size_t s = 0; s < segment_count; ++s) {
        if (segment_found_[s]) {
            fits_[s].detection = 1;
            add_detection(segment_detection_[s]);
        }
    }
    // Unknown objects: sizeable segments that explain no detection and lie
    // on no detected part.
    unknown_objects_ = 0;
    for (std::size_t s = 0; s < segment_count; ++s) {
        if (fits_[s].detection >= 0 || segments_[s].points < params_.unknown_min_points) {
            continue;
        }
        const Eigen::Vector3d c = segments_[s].centroid.cast<double>();
        bool on_part = false;
        for (std::size_t k = 0; k < detection_count_ && !on_part; ++k) {
            const Detection& d = detections_[k];
            const double reach = library_.parts[static_cast<std::size_t>(d.part)].shape.bounding_radius() + 2.0;
            on_part = (c - d.T_base_part.translation()).norm() <= reach;
        }
        unknown_objects_ += on_part ? 0 : 1;
    }
}

void PartFinder::find(const cloud::OrganisedCloud& camera_cloud, std::span<const float> white,
                      const Eigen::Isometry3d& T_base_camera, const cloud::BinGeometry& bin_prior, int only_part) {
    if (camera_cloud.width != camera_width_ || camera_cloud.height != camera_height_ ||
        (!white.empty() && white.size() != camera_cloud.points.size())) {
        throw std::invalid_argument("PartFinder: a " + std::to_string(camera_cloud.width) + "x" +
                                    std::to_string(camera_cloud.height) + " cloud for a finder of " +
                                    std::to_string(camera_width_) + "x" + std::to_string(camera_height_));
    }
    Clock::time_point start = Clock::now();
    timings_ = {};
    const int stride = params_.stride;
    cloud::sample_into_frame(camera_cloud, T_base_camera, stride, work_);
    for (int row = 0; row < work_.height; ++row) {
        for (int col = 0; col < work_.width; ++col) {
            const std::size_t i = static_cast<std::size_t>(row) * work_.width + col;
            white_[i] = white.empty()
                            ? 0.0f
                            : white[static_cast<std::size_t>(cloud::sampled_pixel(row, stride, camera_height_)) *
                                        camera_width_ +
                                    cloud::sampled_pixel(col, stride, camera_width_)];
        }
    }
    timings_.sample_ms = ms_since(start);

    cloud::NormalParams normal_params = params_.normals;
    normal_params.viewpoint = T_base_camera.translation().cast<float>();
    for (int row = 0; row < work_.height; ++row) {
        for (int col = 0; col < work_.width; ++col) {
            mask_[static_cast<std::size_t>(row) * work_.width + col] =
                row % params_.bin_lattice == 0 && col % params_.bin_lattice == 0 ? 1 : 0;
        }
    }
    cloud::NormalParams bin_normal_params = normal_params;
    bin_normal_params.max_distance_mm = params_.bin_normal_distance_mm;
    cloud::estimate_normals(work_, bin_normal_params, normals_, mask_);
    bin_ = cloud::find_bin(work_, normals_, bin_prior, params_.bin_search, bin_scratch_);
    cloud::classify_bin_points(work_, bin_.geometry, params_.content, roles_);
    timings_.bin_ms = ms_since(start);

    for (std::size_t i = 0; i < roles_.size(); ++i) {
        mask_[i] = roles_[i] == cloud::BinRole::content ? 1 : 0;
    }
    cloud::estimate_normals(work_, normal_params, normals_, mask_);
    timings_.normals_ms = ms_since(start);

    cloud::SegmentationParams segmentation = params_.segmentation;
    segments_ =
        segmenter_.segment(work_, normals_, roles_, white.empty() ? std::span<const float>() : white_, segmentation);
    timings_.segment_ms = ms_since(start);

    // Segments found by splitting join the end of the table, and are
    // fitted in turn.
    for (std::size_t s = 0; s < segments_.size(); ++s) {
        fits_[s] = SegmentFit{};
        if (segments_[s].points > params_.max_segment_points) {
            continue;
        }
        gather(segments_[s], camera_cloud, T_base_camera);
        fits_[s] = fit_segment(segments_[s], 0x9e3779b97f4a7c15ULL ^ s);
        // RANSAC's few draws can all miss on a segment that is one
        // primitive: a second set of draws, then a split.
        if (fits_[s].kind == FitKind::none) {
            fits_[s] = fit_segment(segments_[s], 0xc2b2ae3d27d4eb4fULL ^ s);
        }
        if (fits_[s].kind == FitKind::none && split_touching(static_cast<int>(s))) {
            segments_ = segmenter_.segments();
            gather(segments_[s], camera_cloud, T_base_camera);
            fits_[s] = fit_segment(segments_[s], 0x9e3779b97f4a7c15ULL ^ s);
        }
    }
    join_split_faces(camera_cloud, T_base_camera);
    timings_.fit_ms = ms_since(start);

    detection_count_ = 0;
    match(only_part);
    timings_.match_ms = ms_since(start);
}

}  // namespace binlight::pick
