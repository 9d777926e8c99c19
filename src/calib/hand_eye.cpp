#include "calib/hand_eye.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "fit/least_squares.hpp"

namespace binlight::calib {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Matrix3d skew(const Vector3d& v) {
    Matrix3d s;
    s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
    return s;
}

Matrix3d rotation_of(const Vector3d& rotvec) {
    const double angle = rotvec.norm();
    return angle > 0.0 ? Matrix3d(Eigen::AngleAxisd(angle, rotvec / angle)) : Matrix3d::Identity();
}

// The nearest rotation to a 3x3 matrix (in the Frobenius norm).
Matrix3d nearest_rotation(const Matrix3d& m) {
    const Eigen::JacobiSVD<Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Matrix3d d = Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    return svd.matrixU() * d * svd.matrixV().transpose();
}

// The residual of one sample, in the base frame.
Vector3d residual(const BallSample& s, const Matrix3d& r, const Vector3d& t, const Vector3d& ball) {
    return r * s.centre_camera + t - (s.T_base_flange.linear() * ball + s.T_base_flange.translation());
}

// Offsets (rotation vector about the start's rotation, then both
// translations) from a start near the solution.
struct HandEyeProblem {
    std::span<const BallSample> samples;
    Matrix3d r0;
    Vector3d t0;
    Vector3d ball0;

    static constexpr int kParams = 9;
    using Vector = Eigen::Matrix<double, kParams, 1>;
    using Row = Eigen::Matrix<double, 1, kParams>;

    template <typename Sink>
    void residuals(const Vector& x, Sink&& sink) const {
        const Matrix3d r = rotation_of(x.head<3>()) * r0;
        const Vector3d t = t0 + x.segment<3>(3);
        const Vector3d ball = ball0 + x.tail<3>();
        for (const BallSample& s : samples) {
            const Vector3d e = residual(s, r, t, ball);
            sink(e.x());
            sink(e.y());
            sink(e.z());
        }
    }
    // The rotation's derivative is exact at x = 0; solve() starts each
    // round there, so the last round's steps follow the true gradient.
    template <typename Sink>
    void jacobian(const Vector& x, Sink&& sink) const {
        const Matrix3d r = rotation_of(x.head<3>()) * r0;
        const Vector3d t = t0 + x.segment<3>(3);
        const Vector3d ball = ball0 + x.tail<3>();
        for (const BallSample& s : samples) {
            const Vector3d e = residual(s, r, t, ball);
            const Matrix3d d_rotation = -skew(r * s.centre_camera);
            const Matrix3d& r_flange = s.T_base_flange.linear();
            for (int k = 0; k < 3; ++k) {
                Row row;
                row.head<3>() = d_rotation.row(k);
                row.segment<3>(3) = Eigen::RowVector3d::Unit(k);
                row.tail<3>() = -r_flange.row(k);
                sink(e(k), row);
            }
        }
    }
};

}  // namespace

HandEyeSolution solve_eye_to_hand(std::span<const BallSample> samples) {
    HandEyeSolution solution;
    if (samples.size() < kMinBallSamples) {
        return solution;
    }

    // Linear start. The centres are taken about their mean and over their
    // spread (p = s p' + mean), so every coefficient is of order one:
    //   M p' + t' - R_flange ball = t_flange,  M = s R,  t' = R mean + t.
    Vector3d mean = Vector3d::Zero();
    for (const BallSample& s : samples) {
        mean += s.centre_camera;
    }
    mean /= static_cast<double>(samples.size());
    double spread = 0.0;
    for (const BallSample& s : samples) {
        spread += (s.centre_camera - mean).squaredNorm();
    }
    spread = std::sqrt(spread / static_cast<double>(samples.size()));
    if (!(spread > 1e-6)) {
        solution.status = HandEyeStatus::degenerate;
        return solution;
    }
    using Matrix15 = Eigen::Matrix<double, 15, 15>;
    using Vector15 = Eigen::Matrix<double, 15, 1>;
    Matrix15 ata = Matrix15::Zero();
    Vector15 atb = Vector15::Zero();
    for (const BallSample& s : samples) {
        const Vector3d p = (s.centre_camera - mean) / spread;
        Eigen::Matrix<double, 3, 15> a;
        for (int j = 0; j < 3; ++j) {
            a.block<3, 3>(0, 3 * j) = p(j) * Matrix3d::Identity();  // column j of M
        }
        a.block<3, 3>(0, 9) = Matrix3d::Identity();
        a.block<3, 3>(0, 12) = -s.T_base_flange.linear();
        ata.noalias() += a.transpose() * a;
        atb.noalias() += a.transpose() * s.T_base_flange.translation();
    }
    const Eigen::SelfAdjointEigenSolver<Matrix15> eigen(ata, Eigen::EigenvaluesOnly);
    const Vector15& values = eigen.eigenvalues();  // ascending
    if (!(values(0) > 1e-7 * values(14))) {
        solution.status = HandEyeStatus::degenerate;
        return solution;
    }
    const Vector15 x = ata.ldlt().solve(atb);
    Matrix3d m;
    for (int j = 0; j < 3; ++j) {
        m.col(j) = x.segment<3>(3 * j);
    }
    Matrix3d r = nearest_rotation(m / spread);

    // The translations again for that rotation: [I, -R_flange] (t, ball) =
    // t_flange - R c, six unknowns.
    Eigen::Matrix<double, 6, 6> ntn = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> ntb = Eigen::Matrix<double, 6, 1>::Zero();
    for (const BallSample& s : samples) {
        Eigen::Matrix<double, 3, 6> n;
        n << Matrix3d::Identity(), -s.T_base_flange.linear();
        ntn.noalias() += n.transpose() * n;
        ntb.noalias() += n.transpose() * (s.T_base_flange.translation() - r * s.centre_camera);
    }
    const Eigen::Matrix<double, 6, 1> translations = ntn.ldlt().solve(ntb);
    Vector3d t = translations.head<3>();
    Vector3d ball = translations.tail<3>();

    // Refinement: a few rounds, each re-centred on the last, so the final
    // round's rotation derivative is exact.
    for (int round = 0; round < 4; ++round) {
        HandEyeProblem problem{samples, r, t, ball};
        HandEyeProblem::Vector offsets = HandEyeProblem::Vector::Zero();
        const fit::LeastSquaresReport report = fit::solve_least_squares(problem, offsets, {.max_evaluations = 50});
        if (!report.ok) {
            break;
        }
        r = nearest_rotation(rotation_of(offsets.head<3>()) * r);
        t += offsets.segment<3>(3);
        ball += offsets.tail<3>();
        if (offsets.norm() < 1e-9) {
            break;
        }
    }

    solution.status = HandEyeStatus::solved;
    solution.T_base_camera = geom::Pose::Identity();
    solution.T_base_camera.linear() = r;
    solution.T_base_camera.translation() = t;
    solution.ball_flange = ball;
    double sum = 0.0;
    for (std::size_t k = 0; k < samples.size(); ++k) {
        const double e = residual(samples[k], r, t, ball).norm();
        sum += e * e;
        if (e > solution.worst_mm) {
            solution.worst_mm = e;
            solution.worst_sample = k;
        }
    }
    solution.rms_mm = std::sqrt(sum / static_cast<double>(samples.size()));
    return solution;
}

}  // namespace binlight::calib
