#pragma once
// The simulated cell's physics: the bin and the pile, ray-cast once from the
// camera (first surface per pixel, whether the projector sees it, which
// projector pixel lights it, how strongly), then any projector image shaded
// through it into a camera frame with defocus, noise and quantisation.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "drivers/sim/pile.hpp"
#include "drivers/sim/scene.hpp"
#include "drivers/sim/solid.hpp"
#include "geom/rig.hpp"

namespace binlight::sim {

// One solid of the world: a part (part_id >= 1) or a piece of the bin (0).
struct SceneObject {
    SolidShape shape;
    geom::Pose T_base_object = geom::Pose::Identity();
    geom::Pose T_object_base = geom::Pose::Identity();
    int part_id = 0;
    double albedo = 0.5;
    double specular = 0.0;
    double shininess = 20.0;
    double bounding_radius = 0.0;
};

// A solid in the scene for a while that is neither a part nor the bin:
// the robot's tool holding the calibration ball. It counts as the bin in
// the truth's part ids (0).
struct Fixture {
    SolidShape shape;
    geom::Pose T_base_object = geom::Pose::Identity();
    double albedo = 0.6;
};

// The calibration tool at a flange pose: the flange plate (ISO 9409-1-50,
// 63 mm across), a 12 mm stalk and the ball at `ball_flange` in the
// flange frame. A camera looking down the tool sees the ball only where
// it stands out sideways beyond the plate.
std::vector<Fixture> calibration_tool(const geom::Pose& T_base_flange, const Eigen::Vector3d& ball_flange,
                                      double ball_radius_mm);

enum class PixelLight : std::uint8_t {
    nothing,  // the ray leaves the scene
    shadow,   // a surface the projector does not reach: ambient light only
    lit,      // a surface lit by the projector
};

// Per camera pixel, row-major.
struct SurfaceMap {
    int width = 0;
    int height = 0;
    std::vector<float> depth;  // camera-frame z, mm; NaN where nothing
    std::vector<std::uint16_t> part_id;
    std::vector<PixelLight> light;
    std::vector<float> projector_x;  // projector pixel lighting it; NaN unless lit
    std::vector<float> projector_y;
    std::vector<float> albedo;
    std::vector<float> diffuse_gain;  // projector irradiance factor: power cos(theta) (d_ref / d)^2
    std::vector<float> specular_gain;
    std::vector<float> defocus_sigma;  // projector blur at that depth, projector pixels
};

struct PartVisibility {
    int silhouette_pixels = 0;  // pixels whose ray meets the part at all
    int visible_pixels = 0;     // pixels where the part is the first surface
    int lit_pixels = 0;         // visible and lit by the projector
};

class SimWorld {
public:
    // Drops the pile and ray-casts the scene.
    explicit SimWorld(SceneConfig scene);
    // Ray-casts the scene with these parts as they lie, ids kept (unique,
    // 1..65535, else std::invalid_argument); scene.pile is not used.
    SimWorld(SceneConfig scene, PileResult pile);
    // Both, with fixtures in the scene as well.
    SimWorld(SceneConfig scene, PileResult pile, std::vector<Fixture> fixtures);

    // This world after part `part_id` is picked: the pile settled as
    // take_from_pile leaves it, ray-cast again. Throws std::invalid_argument
    // if there is no such part.
    SimWorld without_part(int part_id) const;
    // This world with these fixtures in place of any it had, ray-cast again.
    SimWorld with_fixtures(std::vector<Fixture> fixtures) const;

    const SceneConfig& scene() const { return scene_; }
    const geom::RigCalibration& rig() const { return rig_; }
    const std::vector<PlacedPart>& parts() const { return parts_; }
    int parts_not_placed() const { return not_placed_; }
    const std::vector<SceneObject>& objects() const { return objects_; }
    const std::vector<Fixture>& fixtures() const { return fixtures_; }
    const SurfaceMap& surface() const { return surface_; }
    // Indexed like parts().
    const std::vector<PartVisibility>& visibility() const { return visibility_; }

    // One frame, as FrameRenderer::render makes it, with working images of
    // its own: a burst should keep a FrameRenderer instead.
    void render(std::span<const std::uint8_t> projector_image, std::uint64_t frame_index, std::span<std::uint16_t> out,
                double signal_scale = 1.0) const;
    void render(std::span<const std::uint8_t> projector_image, std::uint64_t frame_index, std::span<std::uint8_t> out,
                double signal_scale = 1.0) const;

    // The projector blur over the lit pixels, projector pixels.
    float min_defocus_sigma() const { return min_sigma_; }
    float max_defocus_sigma() const { return max_sigma_; }

private:
    void build(PileResult pile);
    void build_objects();
    void cast();

    SceneConfig scene_;
    geom::RigCalibration rig_;
    std::vector<PlacedPart> parts_;
    int not_placed_ = 0;
    std::vector<Fixture> fixtures_;
    std::vector<SceneObject> objects_;
    SurfaceMap surface_;
    std::vector<PartVisibility> visibility_;
    float min_sigma_ = 0.0f;
    float max_sigma_ = 0.0f;
};

// Renders camera frames of a world, keeping its working images from frame to
// frame so a burst allocates once. Not shared between threads.
class FrameRenderer {
public:
    explicit FrameRenderer(const SimWorld& world);
    ~FrameRenderer();
    FrameRenderer(const FrameRenderer&) = delete;
    FrameRenderer& operator=(const FrameRenderer&) = delete;

    // The camera frame seen while the projector shows `projector_image`
    // (8-bit, projector width x height). `frame_index` selects the noise, so
    // the same index renders the same frame. Values are 0..2^bit_depth - 1.
    // `signal_scale` multiplies the collected light (exposure time, gain).
    // Throws std::invalid_argument when a size does not match the rig.
    void render(std::span<const std::uint8_t> projector_image, std::uint64_t frame_index, std::span<std::uint16_t> out,
                double signal_scale = 1.0);
    void render(std::span<const std::uint8_t> projector_image, std::uint64_t frame_index, std::span<std::uint8_t> out,
                double signal_scale = 1.0);

private:
    struct Images;
    template <typename Pixel>
    void render_into(std::span<const std::uint8_t> projector_image, std::uint64_t frame_index, std::span<Pixel> out,
                     double signal_scale);

    const SimWorld& world_;
    std::unique_ptr<Images> images_;
};

// First surface along a ray in the base frame, for tests and tools.
struct RayHit {
    double t = 0.0;
    int object = -1;  // index into objects, -1 when nothing is hit
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};
RayHit cast_ray(const std::vector<SceneObject>& objects, const Eigen::Vector3d& origin,
                const Eigen::Vector3d& direction, double t_min, double t_max);

}  // namespace binlight::sim
