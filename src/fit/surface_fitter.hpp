#pragma once
// Two free-form descriptions of a segment, each refined with
// Levenberg-Marquardt (fit/least_squares.hpp, no heap):
//   superquadric (Solina and Bajcsy 1990): sizes a1 a2 a3, shape exponents
//     e1 e2 and a pose, from the inside-outside function
//       F = ((x/a1)^(2/e2) + (y/a2)^(2/e2))^(e2/e1) + (z/a3)^(2/e1)
//     by minimising sqrt(a1 a2 a3) (F^e1 - 1) over the points, started from
//     their centroid and principal axes;
//   quadratic surface z = D x^2 + E y^2 + F x + G y + H xy + J in a local
//     frame (origin at the centroid, z along the mean normal; then again in
//     the frame of the normal found), and from it
//     the surface point, tangent plane and normal at the segment's centre,
//     the approach direction the Roboscan cell computes.

#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "fit/fit_result.hpp"
#include "fit/point_span.hpp"

namespace binlight::fit {

struct Superquadric {
    Eigen::Vector3d size = Eigen::Vector3d::Ones();  // a1 a2 a3: half extents along the local axes (mm)
    double e1 = 1.0;                                 // along local z: 1 round, -> 0 square, 2 pinched
    double e2 = 1.0;                                 // in the local xy plane
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // columns: the local axes in the input frame
};

struct SuperquadricParams {
    int max_evaluations = 400;
    int min_points = 30;
    // The exponents are kept inside (min, max) by the parameterisation
    // e = min + (max - min) / (1 + exp(-eta)); sizes as exp(s) stay positive.
    double min_exponent = 0.1;
    double max_exponent = 1.9;
};

struct QuadraticSurface {
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();     // of the local frame (see QuadraticParams)
    Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();  // columns: local x, y, z (z along the mean normal)
    Eigen::Matrix<double, 6, 1> coefficients = Eigen::Matrix<double, 6, 1>::Zero();  // D E F G H J
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();   // the surface at local (0, 0): origin + J z
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, there, on the side of the points' normals
    // The tangent plane at the centre: normal . x = tangent_d.
    double tangent_d = 0.0;
};

struct QuadraticParams {
    int max_evaluations = 100;  // per pass
    int min_points = 10;
    // The first pass's local frame: origin at the centroid, z along the mean
    // normal; each further one at the centre and normal just found.
    int frame_passes = 2;
};

class SurfaceFitter {
public:
    SurfaceFitter();
    ~SurfaceFitter();
    SurfaceFitter(const SurfaceFitter&) = delete;
    SurfaceFitter& operator=(const SurfaceFitter&) = delete;

    // All points count (segment them first); non-finite ones are
    // too_few_points / invalid_input. `inliers` is the number of points used.
    FitResult<Superquadric> fit_superquadric(PointSpan points, const SuperquadricParams& params);
    // Residual: the first-order orthogonal distance (z - f) / |(-f_x, -f_y, 1)|,
    // started from the linear least-squares fit of z. rms_mm is of it.
    FitResult<QuadraticSurface> fit_quadratic(PointSpan points, NormalSpan normals, const QuadraticParams& params);

private:
    struct Solvers;
    std::unique_ptr<Solvers> solvers_;
};

}  // namespace binlight::fit
