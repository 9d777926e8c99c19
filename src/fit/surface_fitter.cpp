#include "fit/surface_fitter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include "fit/least_squares.hpp"

namespace binlight::fit {

namespace {

// The points a problem is fitted to (fit/least_squares.hpp).
struct Residuals {
    PointSpan points;
};

// x = (log a1..a3, eta1, eta2, centre offset, rotation vector after R0).
struct SuperquadricPose {
    Eigen::Matrix3d to_local;
    Eigen::Vector3d centre;
    Eigen::Vector3d size;
    double e1;
    double e2;
};

struct SuperquadricResiduals : Residuals {
    static constexpr int kParams = 11;
    using Vector = Eigen::Matrix<double, kParams, 1>;
    using Row = Eigen::Matrix<double, 1, kParams>;
    Eigen::Vector3d centre0 = Eigen::Vector3d::Zero();
    Eigen::Matrix3d rotation0 = Eigen::Matrix3d::Identity();
    double min_exponent = 0.1;
    double max_exponent = 1.9;

    double exponent(double eta) const { return min_exponent + (max_exponent - min_exponent) / (1.0 + std::exp(-eta)); }

    SuperquadricPose decode(const Vector& x) const {
        SuperquadricPose pose;
        pose.size = Eigen::Vector3d(std::exp(x(0)), std::exp(x(1)), std::exp(x(2)));
        pose.e1 = exponent(x(3));
        pose.e2 = exponent(x(4));
        pose.centre = centre0 + Eigen::Vector3d(x(5), x(6), x(7));
        const Eigen::Vector3d omega(x(8), x(9), x(10));
        const double angle = omega.norm();
        const Eigen::Matrix3d turn =
            angle > 0.0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
        pose.to_local = (rotation0 * turn).transpose();
        return pose;
    }

    // F^e1 at p (1 on the surface).
    static double inside_outside(const SuperquadricPose& pose, const Eigen::Vector3d& q) {
        const double x = std::abs(q.x()) / pose.size.x();
        const double y = std::abs(q.y()) / pose.size.y();
        const double z = std::abs(q.z()) / pose.size.z();
        const double xy = std::pow(x, 2.0 / pose.e2) + std::pow(y, 2.0 / pose.e2);
        const double f = std::pow(xy, pose.e2 / pose.e1) + std::pow(z, 2.0 / pose.e1);
        return std::pow(f, pose.e1);
    }

    static double residual(const SuperquadricPose& pose, const Eigen::Vector3d& p) {
        const Eigen::Vector3d q = pose.to_local * (p - pose.centre);
        return std::sqrt(pose.size.prod()) * (inside_outside(pose, q) - 1.0);
    }

    template <typename Sink>
    void residuals(const Vector& x, Sink&& sink) const {
        const SuperquadricPose pose = decode(x);
        for (const Eigen::Vector3f& p : points) {
            sink(residual(pose, to_double(p)));
        }
    }

    // Central differences, one pose per perturbed parameter decoded once
    // per call (the powers' derivatives in e1 and e2 are long and easy to
    // get wrong; the steps suit each parameter's unit and keep the
    // truncation error near 1e-10 of the residual).
    template <typename Sink>
    void jacobian(const Vector& x, Sink&& sink) const {
        static constexpr std::array<double, kParams> kStep{1e-6, 1e-6, 1e-6, 1e-5, 1e-5, 1e-5,
                                                           1e-5, 1e-5, 1e-6, 1e-6, 1e-6};
        std::array<SuperquadricPose, kParams> plus;
        std::array<SuperquadricPose, kParams> minus;
        const SuperquadricPose at = decode(x);
        Vector shifted = x;
        for (int k = 0; k < kParams; ++k) {
            shifted(k) = x(k) + kStep[k];
            plus[k] = decode(shifted);
            shifted(k) = x(k) - kStep[k];
            minus[k] = decode(shifted);
            shifted(k) = x(k);
        }
        Row row;
        for (const Eigen::Vector3f& point : points) {
            const Eigen::Vector3d p = to_double(point);
            for (int k = 0; k < kParams; ++k) {
                row(k) = (residual(plus[k], p) - residual(minus[k], p)) / (2.0 * kStep[k]);
            }
            sink(residual(at, p), row);
        }
    }
};

// The local frame's coordinates of p, and the quadratic's value and slopes.
struct QuadraticResiduals : Residuals {
    static constexpr int kParams = 6;
    using Vector = Eigen::Matrix<double, kParams, 1>;
    using Row = Eigen::Matrix<double, 1, kParams>;
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    Eigen::Matrix3d to_local = Eigen::Matrix3d::Identity();

    Eigen::Vector3d local(const Eigen::Vector3f& p) const { return to_local * (to_double(p) - origin); }

    // r = (z - f) / g, g = |(-f_x, -f_y, 1)|: the distance to the tangent
    // plane at (x, y), the first-order orthogonal distance.
    template <typename Sink>
    void residuals(const Vector& c, Sink&& sink) const {
        for (const Eigen::Vector3f& p : points) {
            const Eigen::Vector3d q = local(p);
            const double x = q.x();
            const double y = q.y();
            const double value = c(0) * x * x + c(1) * y * y + c(2) * x + c(3) * y + c(4) * x * y + c(5);
            const double fx = 2.0 * c(0) * x + c(2) + c(4) * y;
            const double fy = 2.0 * c(1) * y + c(3) + c(4) * x;
            sink((q.z() - value) / std::sqrt(1.0 + fx * fx + fy * fy));
        }
    }

    // dr/dc = -(df/dc) / g - r (f_x dfx/dc + f_y dfy/dc) / g^2 with
    //   df/dc = (x^2, y^2, x, y, xy, 1), dfx/dc = (2x, 0, 1, 0, y, 0),
    //   dfy/dc = (0, 2y, 0, 1, x, 0).
    template <typename Sink>
    void jacobian(const Vector& c, Sink&& sink) const {
        for (const Eigen::Vector3f& p : points) {
            const Eigen::Vector3d q = local(p);
            const double x = q.x();
            const double y = q.y();
            const double value = c(0) * x * x + c(1) * y * y + c(2) * x + c(3) * y + c(4) * x * y + c(5);
            const double fx = 2.0 * c(0) * x + c(2) + c(4) * y;
            const double fy = 2.0 * c(1) * y + c(3) + c(4) * x;
            const double g = std::sqrt(1.0 + fx * fx + fy * fy);
            const double r = (q.z() - value) / g;
            const std::array<double, kParams> d_value{x * x, y * y, x, y, x * y, 1.0};
            const std::array<double, kParams> d_fx{2.0 * x, 0.0, 1.0, 0.0, y, 0.0};
            const std::array<double, kParams> d_fy{0.0, 2.0 * y, 0.0, 1.0, x, 0.0};
            Row row;
            for (int k = 0; k < kParams; ++k) {
                row(k) = -d_value[k] / g - r * (fx * d_fx[k] + fy * d_fy[k]) / (g * g);
            }
            sink(r, row);
        }
    }
};

bool all_finite(PointSpan points) {
    for (const Eigen::Vector3f& p : points) {
        if (!is_finite(p)) {
            return false;
        }
    }
    return true;
}

}  // namespace

struct SurfaceFitter::Solvers {
    SuperquadricResiduals superquadric;
    QuadraticResiduals quadratic;
};

SurfaceFitter::SurfaceFitter() : solvers_(std::make_unique<Solvers>()) {}
SurfaceFitter::~SurfaceFitter() = default;

FitResult<Superquadric> SurfaceFitter::fit_superquadric(PointSpan points, const SuperquadricParams& params) {
    FitResult<Superquadric> out;
    // The start (an ellipsoid, e = 1) must lie inside the exponents' range.
    if (!(params.min_exponent > 0.0) || !(params.min_exponent < 1.0) || !(params.max_exponent > 1.0) ||
        params.min_points < 11) {
        out.status = FitStatus::invalid_input;
        return out;
    }
    if (points.size() < static_cast<std::size_t>(params.min_points) || !all_finite(points)) {
        out.status = FitStatus::too_few_points;
        return out;
    }
    // Start: the principal axes through the centroid (largest along local
    // x, right-handed), the middle and half the range of the points along
    // each, an ellipsoid.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3f& p : points) {
        mean += to_double(p);
    }
    mean /= static_cast<double>(points.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3f& p : points) {
        const Eigen::Vector3d d = to_double(p) - mean;
        scatter.noalias() += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
    Eigen::Matrix3d rotation;
    rotation.col(0) = eigen.eigenvectors().col(2);
    rotation.col(1) = eigen.eigenvectors().col(1);
    rotation.col(2) = rotation.col(0).cross(rotation.col(1));
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const Eigen::Vector3f& p : points) {
        const Eigen::Vector3d q = rotation.transpose() * (to_double(p) - mean);
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
    }
    const Eigen::Vector3d half = (0.5 * (hi - lo)).cwiseMax(1e-3);
    SuperquadricResiduals& f = solvers_->superquadric;
    f.points = points;
    f.centre0 = mean + rotation * (0.5 * (hi + lo));
    f.rotation0 = rotation;
    f.min_exponent = params.min_exponent;
    f.max_exponent = params.max_exponent;
    SuperquadricResiduals::Vector x;
    // eta for e = 1: the middle of the range when it is symmetric about 1.
    const double eta_one = -std::log((params.max_exponent - params.min_exponent) / (1.0 - params.min_exponent) - 1.0);
    x << std::log(half.x()), std::log(half.y()), std::log(half.z()), eta_one, eta_one, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;
    const LeastSquaresReport solved = solve_least_squares(f, x, {.max_evaluations = params.max_evaluations});
    out.refine_iterations = solved.iterations;
    if (!solved.ok) {
        out.status = FitStatus::no_consensus;
        return out;
    }
    const SuperquadricPose pose = f.decode(x);
    out.shape.size = pose.size;
    out.shape.e1 = pose.e1;
    out.shape.e2 = pose.e2;
    out.shape.centre = pose.centre;
    out.shape.rotation = pose.to_local.transpose();
    // RMS of the radial Euclidean distance |q| |1 - F^(-e1/2)| (Jaklic et
    // al.), close to the orthogonal one near the surface.
    double sum = 0.0;
    for (const Eigen::Vector3f& p : points) {
        const Eigen::Vector3d q = pose.to_local * (to_double(p) - pose.centre);
        const double fe1 = SuperquadricResiduals::inside_outside(pose, q);
        const double d = q.norm() * (1.0 - std::pow(fe1, -0.5));
        sum += d * d;
    }
    out.inliers = static_cast<int>(points.size());
    out.rms_mm = std::sqrt(sum / static_cast<double>(points.size()));
    out.status = FitStatus::ok;
    return out;
}

FitResult<QuadraticSurface> SurfaceFitter::fit_quadratic(PointSpan points, NormalSpan normals,
                                                         const QuadraticParams& params) {
    FitResult<QuadraticSurface> out;
    if (normals.size() != points.size() || params.min_points < 6 || params.frame_passes < 1) {
        out.status = FitStatus::invalid_input;
        return out;
    }
    if (points.size() < static_cast<std::size_t>(params.min_points) || !all_finite(points) || !all_finite(normals)) {
        out.status = FitStatus::too_few_points;
        return out;
    }
    QuadraticSurface& s = out.shape;
    s.origin = Eigen::Vector3d::Zero();
    Eigen::Vector3d mean_normal = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < points.size(); ++i) {
        s.origin += to_double(points[i]);
        mean_normal += to_double(normals[i]).normalized();
    }
    s.origin /= static_cast<double>(points.size());
    if (!(mean_normal.norm() > 0.0)) {
        out.status = FitStatus::no_consensus;
        return out;
    }
    // The first pass's frame has z along the mean normal; the next ones
    // along the normal just found, at the centre just found, where a
    // paraboloid seen off its axis has the smallest cubic terms that a
    // quadratic cannot follow.
    Eigen::Vector3d z = mean_normal.normalized();
    double sum_squares = 0.0;  // of the last pass's residuals
    for (int pass = 0; pass < params.frame_passes; ++pass) {
        Eigen::Vector3d x_axis;
        Eigen::Vector3d y_axis;
        orthonormal_basis(z, x_axis, y_axis);
        s.frame.col(0) = x_axis;
        s.frame.col(1) = y_axis;
        s.frame.col(2) = z;
        QuadraticResiduals& f = solvers_->quadratic;
        f.points = points;
        f.origin = s.origin;
        f.to_local = s.frame.transpose();
        // Start: linear least squares of z on (x^2, y^2, x, y, xy, 1), 6x6.
        Eigen::Matrix<double, 6, 6> normal_matrix = Eigen::Matrix<double, 6, 6>::Zero();
        Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
        for (std::size_t i = 0; i < points.size(); ++i) {
            const Eigen::Vector3d q = f.local(points[i]);
            Eigen::Matrix<double, 6, 1> row;
            row << q.x() * q.x(), q.y() * q.y(), q.x(), q.y(), q.x() * q.y(), 1.0;
            normal_matrix.noalias() += row * row.transpose();
            rhs += row * q.z();
        }
        const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(normal_matrix);
        QuadraticResiduals::Vector c = ldlt.solve(rhs);
        const Eigen::Matrix<double, 6, 1> pivots = ldlt.vectorD().cwiseAbs();
        if (ldlt.info() != Eigen::Success || !(pivots.minCoeff() > 1e-12 * pivots.maxCoeff()) || !c.allFinite()) {
            out.status = FitStatus::no_consensus;  // the points do not span a surface (a line, a point)
            return out;
        }
        const LeastSquaresReport solved = solve_least_squares(f, c, {.max_evaluations = params.max_evaluations});
        if (!solved.ok) {
            out.status = FitStatus::no_consensus;
            return out;
        }
        out.refine_iterations += solved.iterations;
        sum_squares = solved.sum_squares;
        s.coefficients = c;
        s.centre = s.origin + z * c(5);
        s.normal = (s.frame * Eigen::Vector3d(-c(2), -c(3), 1.0)).normalized();
        s.tangent_d = s.normal.dot(s.centre);
        if (pass + 1 < params.frame_passes) {
            z = s.normal;
            s.origin = s.centre;
        }
    }
    out.inliers = static_cast<int>(points.size());
    out.rms_mm = std::sqrt(sum_squares / static_cast<double>(points.size()));
    out.status = FitStatus::ok;
    return out;
}

}  // namespace binlight::fit
