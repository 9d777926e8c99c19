#pragma once
// Rotationally symmetric parts the way the primitive-model bin-picking
// literature (Bone et al.'s radius profiles) finds them:
//   1. the axis from pairs of points with normals: on a surface of
//      revolution every normal line meets the axis, and two points at the
//      same height meet it at the same point; so a pair whose normal lines
//      come close, and whose points lie equally far from where they do,
//      gives a point on the axis (the midpoint of the common
//      perpendicular). A line through those points by SVD, with the far
//      ones trimmed, is the axis;
//   2. the radius profile: 1 mm cross-sections normal to the axis, a 2-D
//      least-squares circle in each through the points whose normals face
//      sideways (slices with too few points or too small an arc are
//      skipped); the circles' centres refine the axis and the slices are
//      cut again.
// Sized once; writes only into its own buffers and the caller's slices.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "fit/fit_result.hpp"
#include "fit/point_span.hpp"

namespace binlight::fit {

struct SymmetryAxisParams {
    int pairs = 20000;  // random pairs tried
    // The two normal lines pass within this of each other (mm) ...
    double max_line_gap_mm = 0.5;
    // ... and the two points' distances to the midpoint agree within this.
    double radius_tolerance_mm = 0.5;
    // Nearly parallel normals have no well-defined closest points.
    double min_normal_angle_deg = 5.0;
    int min_axis_points = 20;
    // Twice: axis points further from the line than this many times the
    // median distance are dropped and the line fitted again.
    double trim_factor = 3.0;
    std::uint64_t seed = 1;
};

struct SymmetryAxis {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the axis; positions along it count from here
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, either sign
    int axis_points = 0;                              // pairs that supported it, after the trim
};

struct ProfileParams {
    double slice_mm = 1.0;
    int min_points = 12;        // per slice
    double min_arc_deg = 45.0;  // of the circle covered by a slice's points
    // Points whose normal is tilted further than this from the plane of the
    // slice lie on a shoulder or an end face, not on the side: left out of
    // the circles.
    double max_normal_tilt_deg = 45.0;
    // Fit a line through the slice circles' centres and cut the slices again.
    bool refine_axis = true;
};

struct ProfileSlice {
    double position_mm = 0.0;  // of the slice's middle, along the axis from axis.point
    double radius_mm = 0.0;
    int points = 0;
    double rms_mm = 0.0;  // of the slice's circle fit
};

class RotationalFitter {
public:
    // Up to `max_points` points per segment, `max_axis_points` accepted
    // pairs (more are ignored) and `max_slices` slices along the axis.
    RotationalFitter(std::size_t max_points, std::size_t max_axis_points = 4096, std::size_t max_slices = 1024);

    // too_few_points: fewer usable points than 2 or pairs accepted than
    // min_axis_points; no_consensus: the axis points do not spread along a
    // line (a sphere's all meet in its centre); invalid_input: more points
    // than max_points, mismatched spans.
    [[nodiscard]] FitStatus find_axis(PointSpan points, NormalSpan normals, const SymmetryAxisParams& params,
                                      SymmetryAxis& axis);

    // The slices along `axis` (refined in place when params.refine_axis),
    // in order of position, into `slices`; `count` says how many. A part
    // longer than max_slices slices (or than `slices` holds) is
    // invalid_input; no slice passing the tests is no_consensus.
    [[nodiscard]] FitStatus radius_profile(PointSpan points, NormalSpan normals, const ProfileParams& params,
                                           SymmetryAxis& axis, std::span<ProfileSlice> slices, int& count);

private:
    FitStatus cut_slices(PointSpan points, NormalSpan normals, const ProfileParams& params, const SymmetryAxis& axis,
                         std::span<ProfileSlice> slices, int& count);

    std::vector<Eigen::Vector3d> axis_points_;
    std::vector<double> distances_;           // per axis point, for the trim
    std::vector<std::uint32_t> order_;        // point indices grouped by slice
    std::vector<std::uint32_t> slice_start_;  // max_slices + 1 offsets into order_
    std::vector<Eigen::Vector3d> centres_;    // per slice, for refining the axis
};

}  // namespace binlight::fit
