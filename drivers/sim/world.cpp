#include "drivers/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/sim/random.hpp"

namespace binlight::sim {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

int band_count() {
    return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 8);
}

// Runs fn(band, first_row, end_row) on band_count() bands of rows, one thread
// each. The work of a row never depends on its band, so results do not
// depend on the number of cores.
template <typename Fn>
void for_row_bands(int height, Fn&& fn) {
    const int bands = band_count();
    const int rows = (height + bands - 1) / bands;
    std::vector<std::thread> workers;
    for (int band = 1; band < bands; ++band) {
        const int first = std::min(height, band * rows);
        const int end = std::min(height, first + rows);
        workers.emplace_back([&fn, band, first, end] { fn(band, first, end); });
    }
    fn(0, 0, std::min(height, rows));
    for (auto& worker : workers) {
        worker.join();
    }
}

// Standard normal deviates by table lookup: the inverse normal CDF at 2^16
// equally likely quantiles, four draws per 64 random bits. Tails end at 4.2
// sigma, beyond what a frame's statistics can tell apart, and it is ten
// times cheaper than Box-Muller for the million draws of a frame.
class NormalTable {
public:
    NormalTable() : quantiles_(kSize) {
        for (std::size_t i = 0; i < kSize; ++i) {
            const double p = (static_cast<double>(i) + 0.5) / kSize;
            quantiles_[i] = static_cast<float>(inverse_normal_cdf(p));
        }
    }
    const float* data() const { return quantiles_.data(); }
    static constexpr std::size_t kSize = 1 << 16;

private:
    // Bisection on the normal CDF 0.5 erfc(-x / sqrt 2): slow but sure,
    // and done once per process.
    static double inverse_normal_cdf(double p) {
        double lo = -10.0;
        double hi = 10.0;
        for (int iteration = 0; iteration < 48; ++iteration) {
            const double mid = 0.5 * (lo + hi);
            if (0.5 * std::erfc(-mid / std::numbers::sqrt2) < p) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        return 0.5 * (lo + hi);
    }
    std::vector<float> quantiles_;
};

const NormalTable& normal_table() {
    static const NormalTable table;
    return table;
}

bool ray_meets_sphere(const Vector3d& origin, const Vector3d& direction, const Vector3d& centre, double radius,
                      double t_max) {
    // Closest approach of the segment origin + t d, t in [0, t_max].
    const Vector3d oc = centre - origin;
    const double d2 = direction.squaredNorm();
    const double t = std::clamp(oc.dot(direction) / d2, 0.0, t_max);
    return (oc - t * direction).squaredNorm() <= radius * radius;
}

SceneObject make_object(SolidShape shape, const geom::Pose& pose, int part_id, double albedo, double specular,
                        double shininess) {
    SceneObject object;
    object.bounding_radius = shape.bounding_radius();
    object.shape = std::move(shape);
    object.T_base_object = pose;
    object.T_object_base = pose.inverse();
    object.part_id = part_id;
    object.albedo = albedo;
    object.specular = specular;
    object.shininess = shininess;
    return object;
}

geom::Pose translation(const Vector3d& t) {
    geom::Pose pose = geom::Pose::Identity();
    pose.translation() = t;
    return pose;
}

}  // namespace

RayHit cast_ray(const std::vector<SceneObject>& objects, const Vector3d& origin, const Vector3d& direction,
                double t_min, double t_max) {
    RayHit best;
    best.t = t_max;
    for (std::size_t i = 0; i < objects.size(); ++i) {
        const SceneObject& object = objects[i];
        if (!ray_meets_sphere(origin, direction, object.T_base_object.translation(), object.bounding_radius, best.t)) {
            continue;
        }
        const Vector3d o = object.T_object_base * origin;
        const Vector3d d = object.T_object_base.linear() * direction;
        if (auto hit = intersect(object.shape, o, d, t_min, best.t)) {
            best.t = hit->t;
            best.object = static_cast<int>(i);
            best.normal = object.T_base_object.linear() * hit->normal;
        }
    }
    return best;
}

SimWorld::SimWorld(SceneConfig scene) : scene_(std::move(scene)), rig_(rig_calibration(scene_)) {
    build(drop_pile(scene_));
}

std::vector<Fixture> calibration_tool(const geom::Pose& T_base_flange, const Vector3d& ball_flange,
                                      double ball_radius_mm) {
    constexpr double kPlateRadius = 31.5;
    constexpr double kPlateThickness = 12.0;
    constexpr double kStalkRadius = 6.0;
    std::vector<Fixture> tool;
    tool.push_back({SolidShape::cylinder(kPlateRadius, kPlateThickness),
                    T_base_flange * translation({0.0, 0.0, 0.5 * kPlateThickness}), 0.3});
    // The stalk from the plate's face to the ball's centre.
    const Vector3d from(0.0, 0.0, kPlateThickness);
    const Vector3d along = ball_flange - from;
    if (along.norm() > ball_radius_mm) {
        geom::Pose stalk = geom::Pose::Identity();
        stalk.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), along).toRotationMatrix();
        stalk.translation() = from + 0.5 * along;
        tool.push_back({SolidShape::cylinder(kStalkRadius, along.norm()), T_base_flange * stalk, 0.3});
    }
    tool.push_back({SolidShape::sphere(ball_radius_mm), T_base_flange * translation(ball_flange), 0.6});
    return tool;
}

SimWorld::SimWorld(SceneConfig scene, PileResult pile) : SimWorld(std::move(scene), std::move(pile), {}) {}

SimWorld::SimWorld(SceneConfig scene, PileResult pile, std::vector<Fixture> fixtures)
    : scene_(std::move(scene)), rig_(rig_calibration(scene_)), fixtures_(std::move(fixtures)) {
    // The surface map holds ids as 16 bits, 0 being the bin.
    std::vector<int> ids;
    for (const PlacedPart& part : pile.parts) {
        ids.push_back(part.id);
    }
    std::sort(ids.begin(), ids.end());
    if (!ids.empty() &&
        (ids.front() < 1 || ids.back() > 65535 || std::adjacent_find(ids.begin(), ids.end()) != ids.end())) {
        throw std::invalid_argument("SimWorld: part ids must be unique and in 1..65535");
    }
    build(std::move(pile));
}

SimWorld SimWorld::without_part(int part_id) const {
    return SimWorld(scene_, PileResult{take_from_pile(scene_, parts_, part_id), not_placed_}, fixtures_);
}

SimWorld SimWorld::with_fixtures(std::vector<Fixture> fixtures) const {
    return SimWorld(scene_, PileResult{parts_, not_placed_}, std::move(fixtures));
}

void SimWorld::build(PileResult pile) {
    parts_ = std::move(pile.parts);
    not_placed_ = pile.not_placed;
    build_objects();
    cast();
}

void SimWorld::build_objects() {
    const BinConfig& bin = scene_.bin;
    const Vector3d c = bin.floor_centre;
    const double outer_x = bin.inner_x + 2.0 * bin.wall_thickness;
    const double outer_y = bin.inner_y + 2.0 * bin.wall_thickness;
    const double wall_z = c.z() + 0.5 * (bin.wall_height - bin.floor_thickness);
    const double wall_h = bin.wall_height + bin.floor_thickness;
    const double wx = 0.5 * (bin.inner_x + bin.wall_thickness);
    const double wy = 0.5 * (bin.inner_y + bin.wall_thickness);
    objects_.push_back(make_object(SolidShape::box(outer_x, outer_y, bin.floor_thickness),
                                   translation({c.x(), c.y(), c.z() - 0.5 * bin.floor_thickness}), 0, bin.albedo, 0,
                                   1));
    for (double side : {-1.0, 1.0}) {
        objects_.push_back(make_object(SolidShape::box(bin.wall_thickness, outer_y, wall_h),
                                       translation({c.x() + side * wx, c.y(), wall_z}), 0, bin.albedo, 0, 1));
        objects_.push_back(make_object(SolidShape::box(bin.inner_x, bin.wall_thickness, wall_h),
                                       translation({c.x(), c.y() + side * wy, wall_z}), 0, bin.albedo, 0, 1));
    }
    if (bin.ground) {
        const double size = 4.0 * std::max({outer_x, outer_y, scene_.camera_position.z() - c.z()});
        objects_.push_back(make_object(SolidShape::box(size, size, 10.0),
                                       translation({c.x(), c.y(), c.z() - bin.floor_thickness - 5.0}), 0,
                                       bin.ground_albedo, 0, 1));
    }
    for (const Fixture& fixture : fixtures_) {
        objects_.push_back(make_object(fixture.shape, fixture.T_base_object, 0, fixture.albedo, 0, 1));
    }
    for (const PlacedPart& part : parts_) {
        objects_.push_back(
            make_object(part.shape, part.T_base_part, part.id, part.albedo, part.specular, part.shininess));
    }
}

void SimWorld::cast() {
    const geom::LensModel& camera = rig_.camera;
    const geom::LensModel& projector = rig_.projector;
    const int width = camera.width;
    const int height = camera.height;
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    SurfaceMap& s = surface_;
    s.width = width;
    s.height = height;
    s.depth.assign(pixels, kNaN);
    s.part_id.assign(pixels, 0);
    s.light.assign(pixels, PixelLight::nothing);
    s.projector_x.assign(pixels, kNaN);
    s.projector_y.assign(pixels, kNaN);
    s.albedo.assign(pixels, 0.0f);
    s.diffuse_gain.assign(pixels, 0.0f);
    s.specular_gain.assign(pixels, 0.0f);
    s.defocus_sigma.assign(pixels, 0.0f);

    const geom::Pose T_base_projector = rig_.T_base_projector();
    const geom::Pose T_projector_base = T_base_projector.inverse();
    const Vector3d camera_centre = rig_.T_base_camera.translation();
    const Vector3d projector_centre = T_base_projector.translation();
    const Eigen::Matrix3d R_base_camera = rig_.T_base_camera.linear();
    const LightConfig& light = scene_.light;
    const DefocusConfig& defocus = scene_.defocus;
    const std::size_t part_count = parts_.size();

    // Parts are the last objects, in parts_ order; their ids need not be
    // 1..n once parts have been picked.
    const std::size_t first_part_object = objects_.size() - part_count;
    const int bands = band_count();
    std::vector<std::vector<PartVisibility>> band_visibility(bands, std::vector<PartVisibility>(part_count));
    std::vector<std::pair<float, float>> band_sigma(bands, {std::numeric_limits<float>::infinity(), 0.0f});

    for_row_bands(height, [&](int band, int first_row, int end_row) {
        std::vector<PartVisibility>& visibility = band_visibility[static_cast<std::size_t>(band)];
        auto& [sigma_lo, sigma_hi] = band_sigma[static_cast<std::size_t>(band)];
        std::vector<char> met(part_count);
        for (int row = first_row; row < end_row; ++row) {
            for (int col = 0; col < width; ++col) {
                const std::size_t i = static_cast<std::size_t>(row) * width + col;
                const Vector3d ray_camera =
                    camera.ray({static_cast<double>(col), static_cast<double>(row)}).normalized();
                const Vector3d direction = R_base_camera * ray_camera;

                // First hit, and every part the ray meets on its way.
                RayHit best;
                best.t = std::numeric_limits<double>::infinity();
                std::fill(met.begin(), met.end(), 0);
                for (std::size_t k = 0; k < objects_.size(); ++k) {
                    const SceneObject& object = objects_[k];
                    if (!ray_meets_sphere(camera_centre, direction, object.T_base_object.translation(),
                                          object.bounding_radius, 1e9)) {
                        continue;
                    }
                    const Vector3d o = object.T_object_base * camera_centre;
                    const Vector3d d = object.T_object_base.linear() * direction;
                    const double limit = object.part_id > 0 ? 1e9 : best.t;
                    if (auto hit = intersect(object.shape, o, d, 0.0, limit)) {
                        if (object.part_id > 0) {
                            met[k - first_part_object] = 1;
                        }
                        if (hit->t < best.t) {
                            best.t = hit->t;
                            best.object = static_cast<int>(k);
                            best.normal = object.T_base_object.linear() * hit->normal;
                        }
                    }
                }
                for (std::size_t p = 0; p < part_count; ++p) {
                    visibility[p].silhouette_pixels += met[p];
                }
                if (best.object < 0) {
                    continue;
                }
                const SceneObject& object = objects_[static_cast<std::size_t>(best.object)];
                const Vector3d point = camera_centre + best.t * direction;
                s.depth[i] = static_cast<float>(best.t * ray_camera.z());
                s.part_id[i] = static_cast<std::uint16_t>(object.part_id);
                s.albedo[i] = static_cast<float>(object.albedo);
                s.light[i] = PixelLight::shadow;
                PartVisibility* seen = object.part_id > 0
                                           ? &visibility[static_cast<std::size_t>(best.object) - first_part_object]
                                           : nullptr;
                if (seen) {
                    ++seen->visible_pixels;
                }

                // Does the projector see this point, and through which pixel?
                const Vector3d in_projector = T_projector_base * point;
                const auto projected = projector.project(in_projector);
                if (!projected || !projector.contains(*projected)) {
                    continue;
                }
                const Vector3d to_projector = projector_centre - point;
                const double distance = to_projector.norm();
                const Vector3d l = to_projector / distance;
                const double cosine = best.normal.dot(l);
                if (cosine <= 0.0) {
                    continue;
                }
                if (cast_ray(objects_, point, to_projector, 1e-7, 1.0 - 1e-9).object >= 0) {
                    continue;
                }
                const double falloff = light.projector_power * std::pow(light.reference_distance_mm / distance, 2);
                s.light[i] = PixelLight::lit;
                s.projector_x[i] = static_cast<float>(projected->x());
                s.projector_y[i] = static_cast<float>(projected->y());
                s.diffuse_gain[i] = static_cast<float>(falloff * cosine);
                if (object.specular > 0.0) {
                    const Vector3d half = (l - direction).normalized();
                    s.specular_gain[i] = static_cast<float>(
                        falloff * object.specular * std::pow(std::max(0.0, best.normal.dot(half)), object.shininess));
                }
                const double d = in_projector.z();
                const double blur = defocus.aperture_px * std::abs(d - defocus.focus_distance_mm) / d;
                const float sigma = static_cast<float>(std::hypot(defocus.sigma_at_focus_px, blur));
                s.defocus_sigma[i] = sigma;
                sigma_lo = std::min(sigma_lo, sigma);
                sigma_hi = std::max(sigma_hi, sigma);
                if (seen) {
                    ++seen->lit_pixels;
                }
            }
        }
    });

    visibility_.assign(part_count, PartVisibility{});
    min_sigma_ = std::numeric_limits<float>::infinity();
    max_sigma_ = 0.0f;
    for (int band = 0; band < bands; ++band) {
        for (std::size_t p = 0; p < part_count; ++p) {
            visibility_[p].silhouette_pixels += band_visibility[band][p].silhouette_pixels;
            visibility_[p].visible_pixels += band_visibility[band][p].visible_pixels;
            visibility_[p].lit_pixels += band_visibility[band][p].lit_pixels;
        }
        min_sigma_ = std::min(min_sigma_, band_sigma[band].first);
        max_sigma_ = std::max(max_sigma_, band_sigma[band].second);
    }
    if (min_sigma_ > max_sigma_) {
        min_sigma_ = max_sigma_ = static_cast<float>(defocus.sigma_at_focus_px);
    }
}

void SimWorld::render(std::span<const std::uint8_t> projector_image, std::uint64_t frame_index,
                      std::span<std::uint16_t> out, double signal_scale) const {
    FrameRenderer(*this).render(projector_image, frame_index, out, signal_scale);
}

void SimWorld::render(std::span<const std::uint8_t> projector_image, std::uint64_t frame_index,
                      std::span<std::uint8_t> out, double signal_scale) const {
    FrameRenderer(*this).render(projector_image, frame_index, out, signal_scale);
}

struct FrameRenderer::Images {
    cv::Mat radiance;              // the projector image as radiance
    std::vector<cv::Mat> blurred;  // ... at each defocus level
    cv::Mat scene_radiance;        // the radiance reaching each camera pixel
};

FrameRenderer::FrameRenderer(const SimWorld& world) : world_(world), images_(std::make_unique<Images>()) {}

FrameRenderer::~FrameRenderer() = default;

void FrameRenderer::render(std::span<const std::uint8_t> projector_image, std::uint64_t frame_index,
                           std::span<std::uint16_t> out, double signal_scale) {
    render_into(projector_image, frame_index, out, signal_scale);
}

void FrameRenderer::render(std::span<const std::uint8_t> projector_image, std::uint64_t frame_index,
                           std::span<std::uint8_t> out, double signal_scale) {
    render_into(projector_image, frame_index, out, signal_scale);
}

template <typename Pixel>
void FrameRenderer::render_into(std::span<const std::uint8_t> projector_image, std::uint64_t frame_index,
                                std::span<Pixel> out, double signal_scale) {
    const geom::LensModel& projector = world_.rig().projector;
    const SurfaceMap& s = world_.surface();
    const SceneConfig& scene = world_.scene();
    const float min_sigma = world_.min_defocus_sigma();
    const float max_sigma = world_.max_defocus_sigma();
    if (projector_image.size() != static_cast<std::size_t>(projector.width) * projector.height ||
        out.size() != static_cast<std::size_t>(s.width) * s.height) {
        throw std::invalid_argument("SimWorld::render: projector image or frame size does not match the rig");
    }
    const LightConfig& light = scene.light;
    const SensorConfig& sensor = scene.sensor;

    // Projector radiance, blurred at a ladder of defocus levels spanning the
    // scene's depth range; each pixel blends the two levels around its own.
    cv::Mat pattern(projector.height, projector.width, CV_8U, const_cast<std::uint8_t*>(projector_image.data()));
    cv::Mat& radiance = images_->radiance;
    pattern.convertTo(radiance, CV_32F, (1.0 - light.black_level) / 255.0, light.black_level);
    constexpr float kLevelStep = 0.25f;
    const int levels = 1 + static_cast<int>(std::ceil((max_sigma - min_sigma) / kLevelStep));
    std::vector<cv::Mat>& blurred = images_->blurred;
    blurred.resize(static_cast<std::size_t>(levels));
    for (int level = 0; level < levels; ++level) {
        const double sigma = min_sigma + kLevelStep * level;
        if (sigma < 0.05) {
            blurred[level] = radiance;
        } else {
            cv::GaussianBlur(radiance, blurred[level], cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
        }
    }
    auto sample = [&](const cv::Mat& image, float x, float y) {
        // Bilinear, pixel centres at integers, clamped at the border.
        const float fx = std::clamp(x, 0.0f, static_cast<float>(image.cols - 1));
        const float fy = std::clamp(y, 0.0f, static_cast<float>(image.rows - 1));
        const int x0 = std::min(static_cast<int>(fx), image.cols - 2 < 0 ? 0 : image.cols - 2);
        const int y0 = std::min(static_cast<int>(fy), image.rows - 2 < 0 ? 0 : image.rows - 2);
        const float ax = fx - x0;
        const float ay = fy - y0;
        const float* r0 = image.ptr<float>(y0);
        const float* r1 = image.ptr<float>(std::min(y0 + 1, image.rows - 1));
        const int x1 = std::min(x0 + 1, image.cols - 1);
        return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x1]);
    };

    cv::Mat& scene_radiance = images_->scene_radiance;
    scene_radiance.create(s.height, s.width, CV_32F);
    const float ambient = static_cast<float>(light.ambient);
    for_row_bands(s.height, [&](int, int first_row, int end_row) {
        for (int row = first_row; row < end_row; ++row) {
            float* line = scene_radiance.ptr<float>(row);
            for (int col = 0; col < s.width; ++col) {
                const std::size_t i = static_cast<std::size_t>(row) * s.width + col;
                float value = s.albedo[i] * ambient;
                if (s.light[i] == PixelLight::lit) {
                    const float level = (s.defocus_sigma[i] - min_sigma) / kLevelStep;
                    const int lo = std::clamp(static_cast<int>(level), 0, levels - 1);
                    const int hi = std::min(lo + 1, levels - 1);
                    const float blend = std::clamp(level - lo, 0.0f, 1.0f);
                    const float x = s.projector_x[i];
                    const float y = s.projector_y[i];
                    const float projected = (1 - blend) * sample(blurred[lo], x, y) + blend * sample(blurred[hi], x, y);
                    value += projected * (s.albedo[i] * s.diffuse_gain[i] + s.specular_gain[i]);
                }
                line[col] = value;
            }
        }
    });
    if (sensor.blur_sigma_px > 0.05) {
        cv::GaussianBlur(scene_radiance, scene_radiance, cv::Size(0, 0), sensor.blur_sigma_px, sensor.blur_sigma_px,
                         cv::BORDER_REPLICATE);
    }

    // Sensor: electrons with shot and read noise, full-well clipping, gamma,
    // quantisation to the bit depth.
    const double max_code = static_cast<double>((1 << sensor.bit_depth) - 1);
    const double electrons_per_unit = sensor.exposure_e * signal_scale;
    const double inverse_gamma = 1.0 / sensor.gamma;
    const std::uint64_t frame_seed = Random::mix(Random::mix(scene.seed, 0x6672616d65), frame_index);
    const float* quantiles = normal_table().data();
    const double read_variance = sensor.read_noise_e * sensor.read_noise_e;
    for_row_bands(s.height, [&](int, int first_row, int end_row) {
        for (int row = first_row; row < end_row; ++row) {
            Random random(Random::mix(frame_seed, static_cast<std::uint64_t>(row)));
            const float* line = scene_radiance.ptr<float>(row);
            Pixel* target = out.data() + static_cast<std::size_t>(row) * s.width;
            std::uint64_t bits = 0;
            for (int col = 0; col < s.width; ++col) {
                if ((col & 3) == 0) {
                    bits = random.next();
                }
                const float deviate = quantiles[bits & 0xffff];
                bits >>= 16;
                const double electrons = line[col] * electrons_per_unit;
                const double sigma = std::sqrt(std::max(0.0, electrons) + read_variance);
                const double noisy = std::clamp(electrons + sigma * deviate, 0.0, sensor.full_well_e);
                double level = noisy / sensor.full_well_e;
                if (inverse_gamma != 1.0) {
                    level = std::pow(level, inverse_gamma);
                }
                target[col] = static_cast<Pixel>(level * max_code + 0.5);  // level >= 0: rounds
            }
        }
    });
}

}  // namespace binlight::sim
