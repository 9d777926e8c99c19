#include "light/triangulator.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "util/vector_kernel.hpp"

namespace binlight::light {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// A quintic numerator: the order of the radial k2 term, which a cubic leaves
// visible (0.06 mm at 0.8 m on a strongly distorted projector).
constexpr int kFitTerms = 6;

Eigen::Vector3d invalid_point() {
    return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
}

// Inverse depth from a decoded coordinate by the pixel's fit; points outside
// the working range are NaN.
// `coefficients` holds term k of pixel i at [k * stride + i].
BINLIGHT_VECTOR_KERNEL void fitted_points(const float* __restrict coordinate, const float* __restrict coefficients,
                                          std::size_t stride, const float* __restrict ray_x,
                                          const float* __restrict ray_y, std::size_t n, float centre,
                                          float inverse_half_extent, float pole_slope, float pole_offset,
                                          float min_inverse_depth, float max_inverse_depth,
                                          cloud::Point3f* __restrict out) {
    for (std::size_t i = 0; i < n; ++i) {
        const float t = (coordinate[i] - centre) * inverse_half_extent;
        float g = coefficients[(kFitTerms - 1) * stride + i];
        for (int k = kFitTerms - 2; k >= 0; --k) {
            g = g * t + coefficients[static_cast<std::size_t>(k) * stride + i];
        }
        const float w = g / (pole_slope * t + pole_offset);
        const bool in_range = w >= min_inverse_depth && w <= max_inverse_depth;  // false for NaN
        const float z = in_range ? 1.0f / w : kNaN;
        out[i].x = ray_x[i] * z;
        out[i].y = ray_y[i] * z;
        out[i].z = z;
    }
}

BINLIGHT_VECTOR_KERNEL void transform_points(const cloud::Point3f* __restrict in, std::size_t n, const float* m,
                                             cloud::Point3f* __restrict out) {
    for (std::size_t i = 0; i < n; ++i) {
        // NaN stays NaN through the transform.
        const float x = in[i].x;
        const float y = in[i].y;
        const float z = in[i].z;
        out[i].x = m[0] * x + m[1] * y + m[2] * z + m[3];
        out[i].y = m[4] * x + m[5] * y + m[6] * z + m[7];
        out[i].z = m[8] * x + m[9] * y + m[10] * z + m[11];
    }
}

}  // namespace

Triangulator::Triangulator(const geom::RigCalibration& rig, const TriangulationParams& params)
    : rig_(rig), params_(params) {
    if (!(params.min_depth_mm > 0.0) || !(params.max_depth_mm > params.min_depth_mm)) {
        throw std::invalid_argument("triangulation depth range must satisfy 0 < min_depth_mm < max_depth_mm");
    }
    const geom::Pose T_projector_camera = rig.T_camera_projector.inverse();
    R_pc_ = T_projector_camera.linear();
    t_pc_ = T_projector_camera.translation();
    const geom::LensModel& camera = rig.camera;
    const std::size_t pixels = static_cast<std::size_t>(camera.width) * camera.height;
    ray_x_.resize(pixels);
    ray_y_.resize(pixels);
    for (int row = 0; row < camera.height; ++row) {
        for (int col = 0; col < camera.width; ++col) {
            const Eigen::Vector3d ray = camera.ray({static_cast<double>(col), static_cast<double>(row)});
            const std::size_t i = static_cast<std::size_t>(row) * camera.width + col;
            ray_x_[i] = static_cast<float>(ray.x());
            ray_y_[i] = static_cast<float>(ray.y());
        }
    }
    if (params.columns) {
        prepare(0);
    }
    if (params.rows) {
        prepare(1);
    }
}

// For each pixel: where along its ray the projector image is (a coarse scan
// of the undistorted projection, cheap), then exact projections at samples
// across that part of the working range, a least-squares fit through
// them, and the fit checked halfway between the samples. The polynomial fits
// inverse depth times the pinhole denominator, exact without projector
// distortion; the polynomial only has to follow the distortion.
void Triangulator::prepare(int axis) {
    const geom::LensModel& projector = rig_.projector;
    InverseDepthFit& fit = fits_[axis];
    const int extent = axis == 0 ? projector.width : projector.height;
    fit.prepared = true;
    fit.centre = 0.5f * static_cast<float>(extent - 1);
    fit.inverse_half_extent = 2.0f / static_cast<float>(extent);
    // The pinhole part: w = (a_axis - a_z n) / (T_z n - T_axis), n the
    // normalised coordinate; the denominator is the same for every pixel.
    const double focal = axis == 0 ? projector.fx : projector.fy;
    const double principal = axis == 0 ? projector.cx : projector.cy;
    const double half_extent = 1.0 / fit.inverse_half_extent;
    fit.pole_slope = static_cast<float>(t_pc_.z() * half_extent / focal);
    fit.pole_offset = static_cast<float>(t_pc_.z() * (fit.centre - principal) / focal - t_pc_[axis]);
    auto pole = [&](double t) { return fit.pole_slope * t + fit.pole_offset; };
    const std::size_t pixels = ray_x_.size();
    fit.coefficients.assign(kFitTerms * pixels, kNaN);
    const double w_min = 1.0 / params_.max_depth_mm;
    const double w_max = 1.0 / params_.min_depth_mm;
    constexpr int kScan = 64;
    constexpr int kSamples = 16;
    constexpr double kMarginPx = 2.0;
    auto inside = [&](const Eigen::Vector2d& pixel) {
        return pixel.x() > -kMarginPx && pixel.y() > -kMarginPx && pixel.x() < projector.width - 1 + kMarginPx &&
               pixel.y() < projector.height - 1 + kMarginPx;
    };
    // The projector pixel that sees inverse depth w on direction a (a / w
    // in the projector frame, up to its translation).
    auto seen_at = [&](const Eigen::Vector3d& a, double w) -> std::optional<Eigen::Vector2d> {
        return projector.project(a / w + t_pc_);
    };
    double worst_error_mm = fit_error_mm_;
    for (std::size_t i = 0; i < pixels; ++i) {
        const Eigen::Vector3d a = R_pc_ * Eigen::Vector3d(ray_x_[i], ray_y_[i], 1.0);
        // Coarse: the scan steps whose pinhole projection lands within a
        // tenth of the image around it. Along a + t_pc w the projection is a
        // ratio of linear functions of w, so q.z > 0 and each image edge bound
        // w from one side: the steps inside form one run, found in closed form.
        double w_lo = -std::numeric_limits<double>::infinity();
        double w_hi = std::numeric_limits<double>::infinity();
        auto positive = [&](double alpha, double beta) {  // alpha + beta w > 0
            if (beta > 0.0) {
                w_lo = std::max(w_lo, -alpha / beta);
            } else if (beta < 0.0) {
                w_hi = std::min(w_hi, -alpha / beta);
            } else if (alpha <= 0.0) {
                w_hi = -std::numeric_limits<double>::infinity();
            }
        };
        positive(a.z(), t_pc_.z());
        for (int image_axis = 0; image_axis < 2; ++image_axis) {
            const double f = image_axis == 0 ? projector.fx : projector.fy;
            const double c = image_axis == 0 ? projector.cx : projector.cy;
            const double size = image_axis == 0 ? projector.width : projector.height;
            const double low_edge = -0.1 * size - c;
            const double high_edge = 1.1 * size - c;
            positive(f * a[image_axis] - low_edge * a.z(), f * t_pc_[image_axis] - low_edge * t_pc_.z());
            positive(high_edge * a.z() - f * a[image_axis], high_edge * t_pc_.z() - f * t_pc_[image_axis]);
        }
        const double step = (w_max - w_min) / (kScan - 1);
        const double first = std::max(0.0, std::floor((w_lo - w_min) / step) + 1.0);
        const double last = std::min(kScan - 1.0, std::ceil((w_hi - w_min) / step) - 1.0);
        if (!(first <= last)) {
            continue;
        }
        const double lo = std::max(w_min, w_min + (first - 1) * step);
        const double hi = std::min(w_max, w_min + (last + 1) * step);
        double t[kSamples];
        double w[kSamples];
        bool kept[kSamples];
        int count = 0;
        // The basis is the powers of t, so the normal matrix is Hankel: its
        // entries are the power sums of t up to twice the degree.
        using Basis = Eigen::Matrix<double, kFitTerms, 1>;
        double power_sums[2 * kFitTerms - 1] = {};
        Basis rhs = Basis::Zero();
        for (int k = 0; k < kSamples; ++k) {
            w[k] = lo + (hi - lo) * k / (kSamples - 1);
            const auto pixel = seen_at(a, w[k]);
            kept[k] = pixel.has_value() && inside(*pixel);
            if (!kept[k]) {
                continue;
            }
            t[k] = ((*pixel)[axis] - fit.centre) * fit.inverse_half_extent;
            const double target = w[k] * pole(t[k]);
            double power = 1.0;
            for (int j = 0; j < 2 * kFitTerms - 1; ++j) {
                power_sums[j] += power;
                if (j < kFitTerms) {
                    rhs[j] += power * target;
                }
                power *= t[k];
            }
            ++count;
        }
        if (count < 6) {
            continue;
        }
        Eigen::Matrix<double, kFitTerms, kFitTerms> normal;
        for (int r = 0; r < kFitTerms; ++r) {
            for (int c = 0; c < kFitTerms; ++c) {
                normal(r, c) = power_sums[r + c];
            }
        }
        const Basis c = normal.ldlt().solve(rhs);
        for (int j = 0; j < kFitTerms; ++j) {
            fit.coefficients[static_cast<std::size_t>(j) * pixels + i] = static_cast<float>(c[j]);
        }
        for (int k = 0; k + 1 < kSamples; ++k) {
            if (!kept[k] || !kept[k + 1]) {
                continue;
            }
            const double w_mid = 0.5 * (w[k] + w[k + 1]);
            const auto pixel = seen_at(a, w_mid);
            if (!pixel) {
                continue;
            }
            const double tm = ((*pixel)[axis] - fit.centre) * fit.inverse_half_extent;
            double numerator = c[kFitTerms - 1];
            for (int j = kFitTerms - 2; j >= 0; --j) {
                numerator = numerator * tm + c[j];
            }
            const double fitted = numerator / pole(tm);
            worst_error_mm = std::max(worst_error_mm, std::abs(1.0 / fitted - 1.0 / w_mid));
        }
    }
    fit_error_mm_ = worst_error_mm;
}

bool Triangulator::in_range(const Eigen::Vector3d& point) const {
    return point.z() >= params_.min_depth_mm && point.z() <= params_.max_depth_mm && (R_pc_ * point + t_pc_).z() > 0.0;
}

// Along the camera ray P(t) = t r, the projector sees Q(t) = t R r + T. The
// undistorted plane of projector column (axis 0) or row (axis 1) `measured`
// gives t in closed form; Newton's method on the distorted projection then
// lands on the measured coordinate exactly.
Eigen::Vector3d Triangulator::plane_point(const Eigen::Vector3d& ray, double measured, int axis) const {
    const geom::LensModel& projector = rig_.projector;
    const double focal = axis == 0 ? projector.fx : projector.fy;
    const double centre = axis == 0 ? projector.cx : projector.cy;
    const Eigen::Vector3d a = R_pc_ * ray;
    const double normalised = (measured - centre) / focal;
    const double denominator = a[axis] - normalised * a.z();
    if (std::abs(denominator) < 1e-12) {
        return invalid_point();
    }
    double t = (normalised * t_pc_.z() - t_pc_[axis]) / denominator;
    if (projector.has_distortion()) {
        auto residual = [&](double along) {
            const Eigen::Vector3d q = along * a + t_pc_;
            const Eigen::Vector2d d = projector.distort({q.x() / q.z(), q.y() / q.z()});
            return focal * d[axis] + centre - measured;
        };
        for (int iteration = 0; iteration < 5 && t > 0.0; ++iteration) {
            const double g = residual(t);
            if (std::abs(g) < 1e-5) {
                break;
            }
            const double h = 1e-4 * t;
            const double slope = (residual(t + h) - g) / h;
            if (slope == 0.0) {
                break;
            }
            t -= g / slope;
        }
    }
    return t * ray;
}

// Both coordinates: the projector pixel's own ray, and the point midway
// between the two rays where they pass closest (the least-squares point).
Eigen::Vector3d Triangulator::both_point(const Eigen::Vector3d& ray, double u, double v) const {
    const Eigen::Vector3d projector_ray_p = rig_.projector.ray({u, v});
    const Eigen::Matrix3d R_cp = R_pc_.transpose();
    const Eigen::Vector3d origin = -(R_cp * t_pc_);
    const Eigen::Vector3d d = R_cp * projector_ray_p;
    // Minimise |s r - (origin + t d)|^2.
    const double rr = ray.dot(ray);
    const double dd = d.dot(d);
    const double rd = ray.dot(d);
    const double denominator = rr * dd - rd * rd;
    if (std::abs(denominator) < 1e-12) {
        return invalid_point();
    }
    const double ro = ray.dot(origin);
    const double od = origin.dot(d);
    const double s = (ro * dd - rd * od) / denominator;
    const double t = (rd * ro - rr * od) / denominator;
    return 0.5 * (s * ray + origin + t * d);
}

Triangulator::Span Triangulator::span_of(const RowBand& rows) const {
    const auto width = static_cast<std::size_t>(rig_.camera.width);
    const int count = rows.rows < 0 ? rig_.camera.height - rows.first_row : rows.rows;
    assert(rows.first_row >= 0 && count >= 0 && rows.first_row + count <= rig_.camera.height);
    return {static_cast<std::size_t>(rows.first_row) * width, static_cast<std::size_t>(count) * width};
}

// Both coordinates, as the projection equations of the two lenses: for the
// camera [I | 0] and the projector [R | T], each normalised (undistorted)
// coordinate gives one homogeneous linear equation in the point X,
// x (P3 . X) - P1 . X = 0. The four are solved in the least-squares sense by
// the right singular vector of the smallest singular value.
Eigen::Vector3d Triangulator::linear_point(const Eigen::Vector3d& ray, double u, double v) const {
    const Eigen::Vector3d projector_ray = rig_.projector.ray({u, v});
    Eigen::Matrix<double, 3, 4> P;
    P << R_pc_, t_pc_;
    Eigen::Matrix4d A;
    A.row(0) << -1.0, 0.0, ray.x(), 0.0;
    A.row(1) << 0.0, -1.0, ray.y(), 0.0;
    A.row(2) = projector_ray.x() * P.row(2) - P.row(0);
    A.row(3) = projector_ray.y() * P.row(2) - P.row(1);
    const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
    const Eigen::Vector4d X = svd.matrixV().col(3);
    if (std::abs(X.w()) < 1e-15) {
        return invalid_point();
    }
    return X.head<3>() / X.w();
}

void Triangulator::triangulate(std::span<const float> projector_x, std::span<const float> projector_y,
                               TriangulationMethod method, cloud::OrganisedCloud& camera, const RowBand& rows) const {
    const int axis = method == TriangulationMethod::column ? 0 : method == TriangulationMethod::row ? 1 : -1;
    if (axis < 0 || !fits_[axis].prepared) {
        triangulate_exact(projector_x, projector_y, method, camera, rows);
        return;
    }
    const InverseDepthFit& fit = fits_[axis];
    const std::span<const float> coordinate = axis == 0 ? projector_x : projector_y;
    const Span band = span_of(rows);
    fitted_points(coordinate.data(), fit.coefficients.data() + band.offset, ray_x_.size(), ray_x_.data() + band.offset,
                  ray_y_.data() + band.offset, band.count, fit.centre, fit.inverse_half_extent, fit.pole_slope,
                  fit.pole_offset, static_cast<float>(1.0 / params_.max_depth_mm),
                  static_cast<float>(1.0 / params_.min_depth_mm), camera.points.data() + band.offset);
}

void Triangulator::triangulate_exact(std::span<const float> projector_x, std::span<const float> projector_y,
                                     TriangulationMethod method, cloud::OrganisedCloud& camera,
                                     const RowBand& rows) const {
    const Span band = span_of(rows);
    for (std::size_t j = 0; j < band.count; ++j) {
        const std::size_t i = band.offset + j;
        cloud::Point3f& out = camera.points[i];
        const float u = projector_x.empty() ? kNaN : projector_x[j];
        const float v = projector_y.empty() ? kNaN : projector_y[j];
        Eigen::Vector3d point = invalid_point();
        const Eigen::Vector3d ray(ray_x_[i], ray_y_[i], 1.0);
        switch (method) {
        case TriangulationMethod::column:
            if (!std::isnan(u)) {
                point = plane_point(ray, u, 0);
            }
            break;
        case TriangulationMethod::row:
            if (!std::isnan(v)) {
                point = plane_point(ray, v, 1);
            }
            break;
        case TriangulationMethod::both:
            if (!std::isnan(u) && !std::isnan(v)) {
                point = both_point(ray, u, v);
            }
            break;
        case TriangulationMethod::linear:
            if (!std::isnan(u) && !std::isnan(v)) {
                point = linear_point(ray, u, v);
            }
            break;
        }
        if (!point.allFinite() || !in_range(point)) {
            out = cloud::Point3f{};
            continue;
        }
        out = {static_cast<float>(point.x()), static_cast<float>(point.y()), static_cast<float>(point.z())};
    }
}

void Triangulator::to_base(const cloud::OrganisedCloud& camera, cloud::OrganisedCloud& base,
                           const RowBand& rows) const {
    const Eigen::Matrix<float, 3, 4, Eigen::RowMajor> m = rig_.T_base_camera.matrix().topRows<3>().cast<float>();
    const Span band = span_of(rows);
    transform_points(camera.points.data() + band.offset, band.count, m.data(), base.points.data() + band.offset);
}

void Triangulator::depth(const cloud::OrganisedCloud& camera, std::span<float> depth, const RowBand& rows) {
    const auto width = static_cast<std::size_t>(camera.width);
    const std::size_t first = static_cast<std::size_t>(rows.first_row) * width;
    const std::size_t end = rows.rows < 0 ? camera.points.size() : first + static_cast<std::size_t>(rows.rows) * width;
    for (std::size_t i = first; i < end; ++i) {
        depth[i] = camera.points[i].z;
    }
}

}  // namespace binlight::light
