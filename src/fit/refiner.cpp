// Total least squares for the plane; Levenberg-Marquardt with analytic
// Jacobians (fit/least_squares.hpp) for the sphere, cylinder and cone.
// Each problem works on offsets from the shape it is handed, so its
// parameters start near zero in mm and radians.

#include "fit/refiner.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "fit/least_squares.hpp"

namespace binlight::fit {

namespace {

// The points a problem is fitted to: points[indices].
struct Residuals {
    PointSpan points;
    std::span<const std::uint32_t> indices;

    Eigen::Vector3d point(std::size_t i) const { return to_double(points[indices[i]]); }
    std::size_t size() const { return indices.size(); }
};

// The unit vector of w, or zero for a point on the centre or the axis
// (where the distance has no gradient).
Eigen::Vector3d direction(const Eigen::Vector3d& w, double length) {
    return length > 0.0 ? Eigen::Vector3d(w / length) : Eigen::Vector3d::Zero();
}

// x = (centre offset, radius); r_i = |p_i - c| - r.
struct SphereResiduals : Residuals {
    Eigen::Vector3d centre0 = Eigen::Vector3d::Zero();

    static constexpr int kParams = 4;
    using Vector = Eigen::Matrix<double, kParams, 1>;
    using Row = Eigen::Matrix<double, 1, kParams>;

    template <typename Sink>
    void residuals(const Vector& x, Sink&& sink) const {
        const Eigen::Vector3d c = centre0 + x.head<3>();
        for (std::size_t i = 0; i < size(); ++i) {
            sink((point(i) - c).norm() - x(3));
        }
    }
    template <typename Sink>
    void jacobian(const Vector& x, Sink&& sink) const {
        const Eigen::Vector3d c = centre0 + x.head<3>();
        for (std::size_t i = 0; i < size(); ++i) {
            const Eigen::Vector3d w = point(i) - c;
            const double length = w.norm();
            const Eigen::Vector3d dir = direction(w, length);
            sink(length - x(3), Row(-dir.x(), -dir.y(), -dir.z(), -1.0));
        }
    }
};

// A line has four degrees of freedom; with the radius, five parameters in a
// frame fixed when the refinement starts (axis u0, point a0 on it nearest
// the points' centroid, e1 and e2 normal to u0):
//   u = (u0 + x0 e1 + x1 e2) / |...|,  a = a0 + x2 e1 + x3 e2,  r = x4.
// The point moves only in the plane normal to u0, so it cannot slide along
// the axis (a free 3-D point would leave the Jacobian rank-deficient), unit
// length needs no constraint, and the map is singular only for a 90 degree
// turn, far from any RANSAC start. Re-framing each iteration would mean
// restarting the solver; one fixed frame keeps it one solve.
// With q = p - a, h = q.u, w = q - h u and w^ = w/|w|, the residual is
// |w| - r and
//   d/dx0 = -h (w^.e1) / |u0 + ...|,  d/dx2 = -w^.e1  (e2 alike),  d/dx4 = -1.
struct CylinderResiduals : Residuals {
    Eigen::Vector3d u0 = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();
    Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();
    Eigen::Vector3d a0 = Eigen::Vector3d::Zero();

    static constexpr int kParams = 5;
    using Vector = Eigen::Matrix<double, kParams, 1>;
    using Row = Eigen::Matrix<double, 1, kParams>;

    double decode(const Vector& x, Eigen::Vector3d& u, Eigen::Vector3d& a) const {
        const Eigen::Vector3d v = u0 + x(0) * e1 + x(1) * e2;
        const double length = v.norm();
        u = v / length;
        a = a0 + x(2) * e1 + x(3) * e2;
        return length;
    }
    template <typename Sink>
    void residuals(const Vector& x, Sink&& sink) const {
        Eigen::Vector3d u;
        Eigen::Vector3d a;
        decode(x, u, a);
        for (std::size_t i = 0; i < size(); ++i) {
            const Eigen::Vector3d q = point(i) - a;
            sink((q - u * u.dot(q)).norm() - x(4));
        }
    }
    template <typename Sink>
    void jacobian(const Vector& x, Sink&& sink) const {
        Eigen::Vector3d u;
        Eigen::Vector3d a;
        const double length = decode(x, u, a);
        for (std::size_t i = 0; i < size(); ++i) {
            const Eigen::Vector3d q = point(i) - a;
            const double h = u.dot(q);
            const Eigen::Vector3d w = q - u * h;
            const double rho = w.norm();
            const Eigen::Vector3d out = direction(w, rho);
            const double along1 = out.dot(e1);
            const double along2 = out.dot(e2);
            Row row;
            row << -h * along1 / length, -h * along2 / length, -along1, -along2, -1.0;
            sink(rho - x(4), row);
        }
    }
};

// x = (apex offset, 2 axis parameters as for the cylinder, half-angle t).
// In the half-plane through the axis and p (height h, radial distance rho,
// outward unit w^) the signed distance to the cone is rho cos t - h sin t:
//   d/dapex = -cos t w^ + sin t u,
//   d/dx3   = -(h cos t + rho sin t) (w^.e1) / |u0 + ...|  (x4 alike),
//   d/dt    = -(rho sin t + h cos t).
struct ConeResiduals : Residuals {
    Eigen::Vector3d apex0 = Eigen::Vector3d::Zero();
    Eigen::Vector3d u0 = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();
    Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();

    static constexpr int kParams = 6;
    using Vector = Eigen::Matrix<double, kParams, 1>;
    using Row = Eigen::Matrix<double, 1, kParams>;

    double decode(const Vector& x, Eigen::Vector3d& u, Eigen::Vector3d& apex) const {
        const Eigen::Vector3d v = u0 + x(3) * e1 + x(4) * e2;
        const double length = v.norm();
        u = v / length;
        apex = apex0 + x.head<3>();
        return length;
    }
    template <typename Sink>
    void residuals(const Vector& x, Sink&& sink) const {
        Eigen::Vector3d u;
        Eigen::Vector3d apex;
        decode(x, u, apex);
        const double cs = std::cos(x(5));
        const double sn = std::sin(x(5));
        for (std::size_t i = 0; i < size(); ++i) {
            const Eigen::Vector3d q = point(i) - apex;
            const double h = u.dot(q);
            sink((q - u * h).norm() * cs - h * sn);
        }
    }
    template <typename Sink>
    void jacobian(const Vector& x, Sink&& sink) const {
        Eigen::Vector3d u;
        Eigen::Vector3d apex;
        const double length = decode(x, u, apex);
        const double cs = std::cos(x(5));
        const double sn = std::sin(x(5));
        for (std::size_t i = 0; i < size(); ++i) {
            const Eigen::Vector3d q = point(i) - apex;
            const double h = u.dot(q);
            const Eigen::Vector3d w = q - u * h;
            const double rho = w.norm();
            const Eigen::Vector3d out = direction(w, rho);
            const Eigen::Vector3d d_apex = -cs * out + sn * u;
            const double slant = h * cs + rho * sn;
            Row row;
            row << d_apex.x(), d_apex.y(), d_apex.z(), -slant * out.dot(e1) / length, -slant * out.dot(e2) / length,
                -slant;
            sink(rho * cs - h * sn, row);
        }
    }
};

Eigen::Vector3d centroid(PointSpan points, std::span<const std::uint32_t> indices) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const std::uint32_t i : indices) {
        sum += to_double(points[i]);
    }
    return sum / static_cast<double>(indices.size());
}

// Stopping a millionth from the optimum: with m residuals of noise sigma, a
// relative cost step of 1e-6 leaves a parameter sqrt(1e-6 m) ~ 0.03 of its
// own standard error from it (m ~ 1000). Tighter bounds only spend further
// LM passes on digits the noise has already made meaningless.
constexpr double kRelativeTolerance = 1e-6;

template <typename Problem>
RefineReport minimise(const Problem& problem, typename Problem::Vector& x, int max_evaluations) {
    const LeastSquaresReport solved = solve_least_squares(
        problem, x,
        {.max_evaluations = max_evaluations, .x_tolerance = kRelativeTolerance, .cost_tolerance = kRelativeTolerance});
    return {.ok = solved.ok, .iterations = solved.iterations};
}

}  // namespace

struct Refiner::Solvers {
    SphereResiduals sphere;
    CylinderResiduals cylinder;
    ConeResiduals cone;
};

Refiner::Refiner() : solvers_(std::make_unique<Solvers>()) {}
Refiner::~Refiner() = default;

RefineReport Refiner::refine(const PlaneModel&, PointSpan points, std::span<const std::uint32_t> indices, Plane& shape,
                             int) {
    if (indices.size() < 3) {
        return {};
    }
    const Eigen::Vector3d mean = centroid(points, indices);
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const std::uint32_t i : indices) {
        const Eigen::Vector3d d = to_double(points[i]) - mean;
        scatter.noalias() += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
    Eigen::Vector3d normal = eigen.eigenvectors().col(0);
    if (eigen.info() != Eigen::Success || !is_finite(normal)) {
        return {};
    }
    if (normal.dot(shape.normal) < 0.0) {
        normal = -normal;
    }
    shape.normal = normal;
    shape.d = normal.dot(mean);
    return {.ok = true, .iterations = 1};
}

RefineReport Refiner::refine(const SphereModel&, PointSpan points, std::span<const std::uint32_t> indices,
                             Sphere& shape, int max_evaluations) {
    SphereResiduals& f = solvers_->sphere;
    if (indices.size() < static_cast<std::size_t>(f.kParams)) {
        return {};
    }
    f.points = points;
    f.indices = indices;
    f.centre0 = shape.centre;
    SphereResiduals::Vector x;
    x << 0.0, 0.0, 0.0, shape.radius;
    const RefineReport report = minimise(f, x, max_evaluations);
    if (report.ok) {
        shape.centre = f.centre0 + x.head<3>();
        shape.radius = x(3);
    }
    return report;
}

RefineReport Refiner::refine(const CylinderModel&, PointSpan points, std::span<const std::uint32_t> indices,
                             Cylinder& shape, int max_evaluations) {
    CylinderResiduals& f = solvers_->cylinder;
    if (indices.size() < static_cast<std::size_t>(f.kParams)) {
        return {};
    }
    f.points = points;
    f.indices = indices;
    f.u0 = shape.axis.normalized();
    orthonormal_basis(f.u0, f.e1, f.e2);
    const Eigen::Vector3d mean = centroid(points, indices);
    f.a0 = shape.point + f.u0 * f.u0.dot(mean - shape.point);
    CylinderResiduals::Vector x;
    x << 0.0, 0.0, 0.0, 0.0, shape.radius;
    const RefineReport report = minimise(f, x, max_evaluations);
    if (report.ok) {
        f.decode(x, shape.axis, shape.point);
        shape.radius = x(4);
    }
    return report;
}

RefineReport Refiner::refine(const ConeModel&, PointSpan points, std::span<const std::uint32_t> indices, Cone& shape,
                             int max_evaluations) {
    ConeResiduals& f = solvers_->cone;
    if (indices.size() < static_cast<std::size_t>(f.kParams)) {
        return {};
    }
    f.points = points;
    f.indices = indices;
    f.apex0 = shape.apex;
    f.u0 = shape.axis.normalized();
    orthonormal_basis(f.u0, f.e1, f.e2);
    ConeResiduals::Vector x;
    x << 0.0, 0.0, 0.0, 0.0, 0.0, shape.half_angle_rad;
    const RefineReport report = minimise(f, x, max_evaluations);
    if (report.ok) {
        f.decode(x, shape.axis, shape.apex);
        shape.half_angle_rad = x(5);
    }
    return report;
}

}  // namespace binlight::fit
