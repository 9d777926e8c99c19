#pragma once
// From the camera's organised cloud to the parts in the bin, each with its
// pose and measured dimensions, against the part library:
//
//   1. sample every `stride`-th pixel into the base frame (cloud/working_cloud)
//   2. normals on a sparse lattice -> the bin from the data (cloud/bin_model)
//   3. the bin's content; normals there; segments (cloud/segmentation)
//   4. per segment: the primitive that explains it (plane, sphere, cylinder,
//      cone: RANSAC on the sampled points with normals, then refinement on
//      the segment's full-resolution points), its extent
//   5. segments to parts: a primitive whose dimensions match a part model
//      (a cylinder of the pin's radius, a rectangle of a plate's face, a
//      disc of a cap...), completed from neighbouring segments of the same
//      part (a cylinder's visible cap fixes where along its axis it is, a
//      bolt's head which way it points), duplicates of one part merged
//   6. segments that match nothing are counted as unknown objects
//
// Every buffer is sized at construction from the camera size and the
// params; find() reuses them (the refinement's Levenberg-Marquardt is the
// one place that still allocates, see fit/refiner.hpp).

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cloud/bin_model.hpp"
#include "cloud/normals.hpp"
#include "cloud/organised_cloud.hpp"
#include "cloud/segmentation.hpp"
#include "fit/fitter.hpp"
#include "fit/profile_match.hpp"
#include "fit/refiner.hpp"
#include "fit/rotational.hpp"
#include "pick/part_model.hpp"

namespace binlight::pick {

struct PartFinderParams {
    int stride = 3;
    cloud::NormalParams normals{};
    int bin_lattice = 3;  // the bin is searched on every bin_lattice-th sampled point
    // Normals for the bin search reach further: the walls are seen at a
    // grazing angle, their neighbouring samples several mm apart in depth.
    float bin_normal_distance_mm = 10.0f;
    cloud::BinSearchParams bin_search{};
    cloud::ContentParams content{};
    cloud::SegmentationParams segmentation{};
    int max_segments = 256;
    int max_detections = 64;
    // Segments larger than this (sampled points) are not fitted.
    int max_segment_points = 20000;
    // RANSAC on the sampled points with normals, refinement on at most
    // max_refine_points full-resolution ones. A segment is taken only when
    // a model explains min_inlier_ratio of it, and a minimal sample of up to
    // three points is then all inliers with probability 0.8^3 or more: 60
    // draws miss such a model once in 10^6.
    fit::RansacParams ransac{.max_iterations = 60};
    int max_refine_points = 1200;
    // Edge cells this close to a segment (sampled cells) lend it their
    // points where those lie on its fitted shape.
    int completion_cells = 3;
    int refine_evaluations = 100;
    // A segment is the primitive when this share of its points are inliers.
    double min_inlier_ratio = 0.8;
    // A plane explains a segment when it is at least this share and this
    // flat (RMS, mm); curved models are then not tried.
    double plane_inlier_ratio = 0.95;
    double plane_rms_mm = 0.15;
    // Segments of at least this many sampled points that match no part are
    // unknown objects; smaller ones are slivers.
    int unknown_min_points = 200;
    // Two segments lie on one axis (a bolt's shank and head, a pin and its
    // cap) within these (degrees, mm).
    double coaxial_angle_deg = 6.0;
    double coaxial_distance_mm = 2.0;
    // A segment places a part only when it fits its primitive within this
    // many times the scan's median fit RMS (the sensor's noise): a worse fit
    // is a primitive laid over something else (a cone over a pin's end, one
    // cylinder over a bolt's shank and head).
    double max_rms_over_noise = 2.3;
};

enum class FitKind : std::uint8_t { none, plane, sphere, cylinder, cone };
const char* fit_kind_name(FitKind kind);

// What one segment is, geometrically.
struct SegmentFit {
    FitKind kind = FitKind::none;
    fit::Plane plane{};
    fit::Sphere sphere{};
    fit::Cylinder cylinder{};  // point at the middle of the inliers' extent
    fit::Cone cone{};
    double rms_mm = 0.0;
    double inlier_ratio = 0.0;
    int full_points = 0;  // full-resolution inliers
    // Planes: the inliers' bounding rectangle in the plane, centre and axes
    // (e1 along the longer side), and whether it is disc-like.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();
    Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();
    double length1 = 0.0;
    double length2 = 0.0;
    // The share of its points in the corners of its rectangle over a filled
    // rectangle's: about 1 for a rectangle, 0 for a disc.
    double rectangularity = 0.0;
    // A disc seen in part, its whole diameter along e1: the middle of that
    // diameter (the chord through the points at either end of e1's extent).
    Eigen::Vector3d diameter_centre = Eigen::Vector3d::Zero();
    // A shaft read from its radius profile, when one cylinder fits the
    // segment badly (it covers two of the shaft's sections): which part,
    // where its origin lies, which way its z runs, and whether the profile
    // tells its ends apart.
    int profile_part = -1;
    Eigen::Vector3d profile_origin = Eigen::Vector3d::Zero();
    Eigen::Vector3d profile_z = Eigen::Vector3d::UnitZ();
    double profile_score_mm = 0.0;
    bool profile_certain = false;
    int detection = -1;  // the detection it was used for
};

struct Detection {
    int part = -1;  // index into the library's parts
    PartPrimitive type = PartPrimitive::box;
    Eigen::Isometry3d T_base_part = Eigen::Isometry3d::Identity();
    PartShape dims{};  // measured where measured, nominal elsewhere
    double residual_mm = 0.0;
    double score = 0.0;  // 0..1
    // The pose is fixed in every direction the part's symmetry leaves
    // (false: e.g. a cylinder of which neither end is seen, so where along
    // its axis it lies is a guess).
    bool complete = false;
    // The stretch of a cylinder or shaft section the main segment shows:
    // its middle along part z, half its length (0: no such stretch) and
    // its radius, mm. Where the pose is not fixed along the axis (an end
    // unseen, a shaft's direction ambiguous) a side grasp on that section
    // is still safe at the stretch's middle: the surface there was seen.
    double seen_z_mm = 0.0;
    double seen_half_mm = 0.0;
    double seen_radius_mm = 0.0;
    int segment = -1;  // the main segment
    int points = 0;    // sampled points of its segments
    float top_z = 0.0f;
};

struct FindTimings {
    double sample_ms = 0.0;
    double bin_ms = 0.0;
    double normals_ms = 0.0;
    double segment_ms = 0.0;
    double fit_ms = 0.0;
    double match_ms = 0.0;
};

class PartFinder {
public:
    PartFinder(int camera_width, int camera_height, const PartLibrary& library, const PartFinderParams& params = {});

    // `camera_cloud` in the camera frame; `white` empty or one value per
    // camera pixel. `only_part` (an index into the library, -1 for all)
    // restricts the matching to one part model (protocol PART).
    void find(const cloud::OrganisedCloud& camera_cloud, std::span<const float> white,
              const Eigen::Isometry3d& T_base_camera, const cloud::BinGeometry& bin_prior, int only_part = -1);

    std::span<const Detection> detections() const { return {detections_.data(), detection_count_}; }
    std::span<const cloud::Segment> segments() const { return segments_; }
    std::span<const SegmentFit> segment_fits() const { return {fits_.data(), segments_.size()}; }
    const cloud::BinModel& bin() const { return bin_; }
    int unknown_objects() const { return unknown_objects_; }
    const FindTimings& timings() const { return timings_; }
    // The sampled base-frame cloud, its normals, roles and segment labels.
    const cloud::OrganisedCloud& working_cloud() const { return work_; }
    std::span<const cloud::SurfaceNormal> normals() const { return normals_; }
    std::span<const cloud::BinRole> roles() const { return roles_; }
    std::span<const std::int32_t> labels() const { return segmenter_.labels(); }
    const PartFinderParams& params() const { return params_; }
    const PartLibrary& library() const { return library_; }

private:
    // The segment's points, and those of segment `also_label` with them.
    void gather(const cloud::Segment& segment, const cloud::OrganisedCloud& camera_cloud,
                const Eigen::Isometry3d& T_base_camera, std::int32_t also_label = -1);
    fit::SphereModel library_sphere() const;
    fit::CylinderModel library_cylinder() const;
    fit::ConeModel library_cone() const;
    SegmentFit fit_segment(const cloud::Segment& segment, std::uint64_t seed);
    bool read_profile(SegmentFit& fit, fit::Cylinder& straight);
    bool split_touching(int segment);
    void join_split_faces(const cloud::OrganisedCloud& camera_cloud, const Eigen::Isometry3d& T_base_camera);
    void match(int only_part);
    // Samples beyond an end of a face: above its plane, below it.
    struct EndView {
        int above = 0;
        int below = 0;
        double band_samples = 0.0;  // the band's area over a sample's
        bool hidden() const;        // something lies over the face there
        bool ends() const;          // the face ends there
    };
    EndView view_beyond(const cloud::Segment& segment, const SegmentFit& f, const Eigen::Vector3d& axis,
                        double half_length, double half_width, double band_mm) const;
    bool place_hidden_face(const cloud::Segment& segment, const SegmentFit& f, double a, double b, double tol,
                           Eigen::Vector3d& centre, Eigen::Vector3d& along_long) const;
    void add_detection(const Detection& detection);

    const PartLibrary& library_;
    PartFinderParams params_;
    int camera_width_;
    int camera_height_;
    cloud::OrganisedCloud work_;
    std::vector<cloud::SurfaceNormal> normals_;
    std::vector<cloud::BinRole> roles_;
    std::vector<std::uint8_t> mask_;
    std::vector<float> white_;
    std::vector<cloud::BinPoint> bin_scratch_;
    cloud::Segmenter segmenter_;
    std::span<const cloud::Segment> segments_;
    cloud::BinModel bin_;
    // One segment's points: sampled with normals, and full resolution.
    std::vector<Eigen::Vector3f> sampled_points_;
    std::vector<Eigen::Vector3f> sampled_normals_;
    std::vector<std::int32_t> sampled_cells_;  // their indices in the working cloud
    // Splitting a segment: the best model's inliers, grid marks, the piece.
    std::vector<std::uint8_t> split_flags_;
    std::vector<std::uint8_t> grid_mark_;
    std::vector<std::int32_t> split_cells_;
    std::vector<std::int32_t> split_queue_;
    std::vector<Eigen::Vector3f> full_points_;
    std::vector<std::uint8_t> flags_;
    std::vector<std::uint8_t> full_flags_;
    std::vector<std::uint8_t> full_across_fold_;  // lent from an edge band across a fold
    std::vector<std::uint32_t> refine_indices_;
    std::vector<std::uint32_t> full_indices_;
    std::vector<double> extent_scratch_;
    // A plane segment's samples in its plane, and their convex hull.
    std::vector<Eigen::Vector2d> face_points_;
    std::vector<Eigen::Vector2d> face_hull_;
    fit::Fitter fitter_;
    fit::Refiner refiner_;
    fit::RotationalFitter rotational_;
    std::vector<fit::ProfileSlice> slices_;
    std::vector<SegmentFit> fits_;
    // Per segment, the detection of the model it matches best.
    std::vector<Detection> segment_detection_;
    std::vector<double> segment_mismatch_;
    std::vector<std::uint8_t> segment_found_;
    std::vector<double> rms_scratch_;
    std::vector<Detection> detections_;
    std::size_t detection_count_ = 0;
    int unknown_objects_ = 0;
    // Radius and angle ranges the library's parts can produce.
    double min_radius_ = 0.0;
    double max_radius_ = 0.0;
    double cone_min_deg_ = 90.0;
    double cone_max_deg_ = 0.0;
    bool want_sphere_ = false;
    bool want_cylinder_ = false;
    bool want_cone_ = false;
    FindTimings timings_;
};

}  // namespace binlight::pick
