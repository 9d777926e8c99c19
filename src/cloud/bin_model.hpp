#pragma once
// The bin as the cloud shows it. The config says roughly where the bin
// stands; the floor and the four inner walls are then found in the data, the
// way planar bin picking finds its support planes: points whose normals lie
// within an angle of the expected plane normal (the normal-angle test), the
// lowest well-supported height for the floor and the innermost for each wall,
// each refined by a least-squares plane. A bin that moved a few centimetres,
// or a floor hidden under parts, still gives a usable model: what is not seen
// keeps the config's value, and the model says which parts came from data.
//
// Frames: the bin frame has its origin at the centre of the top of the floor,
// z up (into the bin's opening), x along `inner_x`.

#include <array>
#include <cstdint>
#include <span>

#include <Eigen/Geometry>

#include "cloud/normals.hpp"
#include "cloud/organised_cloud.hpp"

namespace binlight::cloud {

struct BinGeometry {
    Eigen::Isometry3d T_base_bin = Eigen::Isometry3d::Identity();
    double inner_x = 0.0;  // inside length along bin x, mm
    double inner_y = 0.0;  // inside width along bin y, mm
    double wall_height = 0.0;
};

struct BinSearchParams {
    // How far the data may put the floor and each wall from the config's
    // bin, mm.
    double search_mm = 40.0;
    // A surface's normal must lie within this angle of the plane's (degrees).
    double normal_angle_deg = 12.0;
    // Points this close to a plane (mm) refine it.
    double inlier_mm = 1.5;
    // A plane needs this many supporting points to count as seen.
    int min_points = 200;
    // Points this close to the walls (mm) are left out of the floor search,
    // so the wall foot does not tilt it.
    double wall_clearance_mm = 8.0;
};

struct BinModel {
    BinGeometry geometry;
    bool floor_seen = false;
    std::array<bool, 4> walls_seen{};  // -x, +x, -y, +y
    int floor_points = 0;
    double floor_rms_mm = 0.0;
};

// A point with a normal, both in the prior bin frame.
struct BinPoint {
    Eigen::Vector3d q;
    Eigen::Vector3d m;
};

// Finds the bin in a base-frame cloud with normals (one per point), looking
// at the points that have a normal (at most scratch.size() of them; the
// caller can compute normals on a sparse lattice for speed). Never fails:
// what is not found keeps `prior`'s value. Allocates nothing.
BinModel find_bin(const OrganisedCloud& cloud, std::span<const SurfaceNormal> normals, const BinGeometry& prior,
                  const BinSearchParams& params, std::span<BinPoint> scratch);

// What a point of the cloud is, relative to the bin.
enum class BinRole : std::uint8_t { none = 0, floor = 1, wall = 2, content = 3, outside = 4 };

struct ContentParams {
    double above_floor_mm = 2.0;    // points lower than this over the floor are floor
    double off_walls_mm = 2.0;      // points closer to a wall are wall
    double above_walls_mm = 150.0;  // content may stand this far above the wall tops
};

// One role per point into `roles`. Returns how many points are content.
std::size_t classify_bin_points(const OrganisedCloud& cloud, const BinGeometry& bin, const ContentParams& params,
                                std::span<BinRole> roles);

}  // namespace binlight::cloud
