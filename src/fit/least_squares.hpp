#pragma once
// Levenberg-Marquardt for the small fixed-size problems of fit/: N
// parameters (4 to 11), any number of residuals. The residuals are never
// stored: each pass streams them into the N x N normal equations, so a
// solve needs only a few fixed-size matrices on the stack and touches no
// heap, whatever the point count.
//
// A problem supplies
//   static constexpr int kParams;
//   template <typename Sink> void residuals(const Vector& x, Sink&& sink) const;
//       calls sink(r) for every residual r at x;
//   template <typename Sink> void jacobian(const Vector& x, Sink&& sink) const;
//       calls sink(r, row) for every residual r and its gradient row.
//
// The step solves (J'J + lambda D) dx = -J'r with D the running maximum of
// diag(J'J) (Marquardt's scaling: invariant to the parameters' units, never
// zero once a parameter has moved the residuals), accepted when the cost
// falls; lambda follows the ratio of actual to predicted reduction
// (Nielsen's rule). Normal equations square the condition number; the
// problems here are parameterised in mm and radians about their start, so
// their J'J stays far from the limits of double precision.

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace binlight::fit {

struct LeastSquaresLimits {
    int max_evaluations = 100;      // residual passes (one per trial step), at least 1
    double x_tolerance = 1e-10;     // stop when |dx| <= x_tolerance (|x| + x_tolerance)
    double cost_tolerance = 1e-10;  // stop when an accepted step lowers the cost by less than this fraction
};

struct LeastSquaresReport {
    bool ok = false;  // false: no finite start, or the parameters left the finite range
    int iterations = 0;
    int evaluations = 0;
    double sum_squares = 0.0;  // of the residuals at the solution
    long residual_count = 0;
};

template <typename Problem>
LeastSquaresReport solve_least_squares(const Problem& problem, Eigen::Matrix<double, Problem::kParams, 1>& x,
                                       const LeastSquaresLimits& limits) {
    constexpr int n = Problem::kParams;
    using Vector = Eigen::Matrix<double, n, 1>;
    using Matrix = Eigen::Matrix<double, n, n>;

    Matrix jtj;
    Vector jtr;
    double sum_squares = 0.0;
    long count = 0;
    const auto linearise = [&](const Vector& at) {
        jtj.setZero();
        jtr.setZero();
        sum_squares = 0.0;
        count = 0;
        problem.jacobian(at, [&](double r, const Eigen::Matrix<double, 1, n>& row) {
            jtj.noalias() += row.transpose() * row;
            jtr.noalias() += row.transpose() * r;
            sum_squares += r * r;
            ++count;
        });
    };
    const auto sum_of_squares = [&](const Vector& at) {
        double sum = 0.0;
        problem.residuals(at, [&](double r) { sum += r * r; });
        return sum;
    };

    LeastSquaresReport report;
    if (!x.allFinite()) {
        return report;
    }
    linearise(x);
    report.residual_count = count;
    if (!std::isfinite(sum_squares) || !jtj.allFinite()) {
        return report;
    }
    Vector scale = jtj.diagonal().cwiseMax(1e-300);
    double lambda = 1e-3;
    double growth = 2.0;
    const int max_evaluations = std::max(1, limits.max_evaluations);
    Eigen::LDLT<Matrix> ldlt;
    while (report.evaluations < max_evaluations) {
        Matrix damped = jtj;
        damped.diagonal() += lambda * scale;
        ldlt.compute(damped);
        const Vector step = ldlt.solve(-jtr);
        if (ldlt.info() != Eigen::Success || !step.allFinite()) {
            lambda *= growth;
            growth *= 2.0;
            ++report.evaluations;  // a failed factorisation still spends the budget
            continue;
        }
        if (step.norm() <= limits.x_tolerance * (x.norm() + limits.x_tolerance)) {
            break;
        }
        const Vector trial = x + step;
        const double trial_sum = sum_of_squares(trial);
        ++report.evaluations;
        // Predicted by the linear model: |r|^2 - |r + J dx|^2.
        const double predicted = -(2.0 * step.dot(jtr) + step.dot(jtj * step));
        const double actual = sum_squares - trial_sum;
        if (std::isfinite(trial_sum) && actual > 0.0 && predicted > 0.0) {
            x = trial;
            ++report.iterations;
            const double rho = actual / predicted;
            lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
            growth = 2.0;
            const double before = sum_squares;
            linearise(x);
            if (!std::isfinite(sum_squares) || !jtj.allFinite()) {
                return report;
            }
            scale = scale.cwiseMax(jtj.diagonal());
            if (actual <= limits.cost_tolerance * before) {
                break;
            }
        } else {
            lambda *= growth;
            growth *= 2.0;
        }
    }
    report.ok = x.allFinite();
    report.sum_squares = sum_squares;
    return report;
}

}  // namespace binlight::fit
