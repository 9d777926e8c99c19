// The fixed-size Levenberg-Marquardt solver on problems with known
// answers: Rosenbrock's valley (the classic hard start), an exponential
// decay fitted to exact samples, noisy samples against the closed-form
// linear least-squares answer, and its limits and failures.

#include "fit/least_squares.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

#include "fit/random.hpp"
#include "fit/synthetic.hpp"

namespace binlight::fit {
namespace {

// r1 = 10 (x2 - x1^2), r2 = 1 - x1: minimum 0 at (1, 1).
struct Rosenbrock {
    static constexpr int kParams = 2;
    using Vector = Eigen::Matrix<double, 2, 1>;
    using Row = Eigen::Matrix<double, 1, 2>;
    template <typename Sink>
    void residuals(const Vector& x, Sink&& sink) const {
        sink(10.0 * (x(1) - x(0) * x(0)));
        sink(1.0 - x(0));
    }
    template <typename Sink>
    void jacobian(const Vector& x, Sink&& sink) const {
        sink(10.0 * (x(1) - x(0) * x(0)), Row(-20.0 * x(0), 10.0));
        sink(1.0 - x(0), Row(-1.0, 0.0));
    }
};

// y = a exp(b t) at the sample times.
struct Decay {
    static constexpr int kParams = 2;
    using Vector = Eigen::Matrix<double, 2, 1>;
    using Row = Eigen::Matrix<double, 1, 2>;
    std::array<double, 40> t{};
    std::array<double, 40> y{};
    template <typename Sink>
    void residuals(const Vector& x, Sink&& sink) const {
        for (std::size_t i = 0; i < t.size(); ++i) {
            sink(x(0) * std::exp(x(1) * t[i]) - y[i]);
        }
    }
    template <typename Sink>
    void jacobian(const Vector& x, Sink&& sink) const {
        for (std::size_t i = 0; i < t.size(); ++i) {
            const double e = std::exp(x(1) * t[i]);
            sink(x(0) * e - y[i], Row(e, x(0) * t[i] * e));
        }
    }
};

// A line y = p0 + p1 t + p2 t^2: linear, so the answer is the normal
// equations' own.
struct Quadratic {
    static constexpr int kParams = 3;
    using Vector = Eigen::Matrix<double, 3, 1>;
    using Row = Eigen::Matrix<double, 1, 3>;
    std::array<double, 200> t{};
    std::array<double, 200> y{};
    template <typename Sink>
    void residuals(const Vector& x, Sink&& sink) const {
        for (std::size_t i = 0; i < t.size(); ++i) {
            sink(x(0) + x(1) * t[i] + x(2) * t[i] * t[i] - y[i]);
        }
    }
    template <typename Sink>
    void jacobian(const Vector& x, Sink&& sink) const {
        for (std::size_t i = 0; i < t.size(); ++i) {
            sink(x(0) + x(1) * t[i] + x(2) * t[i] * t[i] - y[i], Row(1.0, t[i], t[i] * t[i]));
        }
    }
};

TEST(LeastSquares, FindsTheBottomOfRosenbrocksValley) {
    Rosenbrock::Vector x(-1.2, 1.0);
    const LeastSquaresReport report = solve_least_squares(Rosenbrock{}, x, {.max_evaluations = 200});
    ASSERT_TRUE(report.ok);
    EXPECT_NEAR(x(0), 1.0, 1e-8);
    EXPECT_NEAR(x(1), 1.0, 1e-8);
    EXPECT_LT(report.sum_squares, 1e-16);
    EXPECT_EQ(report.residual_count, 2);
    EXPECT_LE(report.evaluations, 200);
    EXPECT_GT(report.iterations, 3);
}

TEST(LeastSquares, FitsAnExponentialDecayToExactSamples) {
    Decay decay;
    for (std::size_t i = 0; i < decay.t.size(); ++i) {
        decay.t[i] = 0.1 * static_cast<double>(i);
        decay.y[i] = 2.0 * std::exp(-0.5 * decay.t[i]);
    }
    Decay::Vector x(1.0, 0.0);
    const LeastSquaresReport report = solve_least_squares(decay, x, {.max_evaluations = 100});
    ASSERT_TRUE(report.ok);
    EXPECT_NEAR(x(0), 2.0, 1e-9);
    EXPECT_NEAR(x(1), -0.5, 1e-9);
}

TEST(LeastSquares, MatchesTheClosedFormAnswerOnNoisyLinearData) {
    Quadratic q;
    SplitMix64 random(5);
    for (std::size_t i = 0; i < q.t.size(); ++i) {
        q.t[i] = -1.0 + 2.0 * static_cast<double>(i) / static_cast<double>(q.t.size() - 1);
        q.y[i] = 0.3 - 1.5 * q.t[i] + 0.8 * q.t[i] * q.t[i] + 0.05 * testing::gaussian(random);
    }
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < q.t.size(); ++i) {
        const Eigen::Vector3d row(1.0, q.t[i], q.t[i] * q.t[i]);
        normal += row * row.transpose();
        rhs += row * q.y[i];
    }
    const Eigen::Vector3d exact = normal.ldlt().solve(rhs);
    Quadratic::Vector x = Quadratic::Vector::Zero();
    const LeastSquaresReport report = solve_least_squares(q, x, {.max_evaluations = 50});
    ASSERT_TRUE(report.ok);
    EXPECT_LT((x - exact).norm(), 1e-8);
    EXPECT_NEAR(report.sum_squares / 200.0, 0.05 * 0.05, 0.001);
}

TEST(LeastSquares, StopsAtItsEvaluationBudget) {
    Rosenbrock::Vector x(-1.2, 1.0);
    const LeastSquaresReport report = solve_least_squares(Rosenbrock{}, x, {.max_evaluations = 3});
    EXPECT_TRUE(report.ok);
    EXPECT_LE(report.evaluations, 3);
    EXPECT_GT(std::abs(x(0) - 1.0), 1e-3) << "three steps do not reach the bottom from this start";
}

TEST(LeastSquares, RefusesANonFiniteStart) {
    Rosenbrock::Vector x(std::numeric_limits<double>::quiet_NaN(), 1.0);
    EXPECT_FALSE(solve_least_squares(Rosenbrock{}, x, {}).ok);
    Decay decay;
    decay.t.fill(1000.0);  // exp(b t) overflows at the start
    Decay::Vector y(1.0, 1.0);
    EXPECT_FALSE(solve_least_squares(decay, y, {}).ok);
}

}  // namespace
}  // namespace binlight::fit
