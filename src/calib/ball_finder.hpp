#pragma once
// Finds the calibration ball in a camera-frame cloud: a sphere of known
// radius near where the current calibration puts it. Points within the
// search radius of that prediction vote for centres (a point and its
// normal from the image neighbourhood give one: p - r n), the
// best-supported centre is refined by least squares with the radius held
// at the ball's. Only points on the side of the ball the camera can see
// count. Two checks tell the ball from other surfaces that
// touch such a sphere: the points must cover a cap of it, and a
// free-radius fit must come out at the ball's radius. Every
// buffer is sized in the constructor.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "cloud/organised_cloud.hpp"
#include "fit/refiner.hpp"

namespace binlight::calib {

struct BallSearch {
    Eigen::Vector3d predicted_centre = Eigen::Vector3d::Zero();  // camera frame, mm
    double search_radius_mm = 100.0;                             // how far the centre may be from it
    double radius_mm = 25.0;                                     // the ball's, as made
    double focal_px = 2400.0;                                    // the camera's, for the ball's size in the image
};

struct BallParams {
    double inlier_mm = 0.75;         // a point within this of the sphere supports it
    int min_points = 200;            // fewer supporting points: not found
    double radius_tolerance = 0.08;  // the free fit's radius within this fraction of the ball's
    // The supporting points must cover a cap of the ball, not a patch a
    // flat or cylindrical surface shares with it: the directions from the
    // centre to them, across the line of sight, spread at least this much
    // (standard deviation, in the narrower direction; a whole visible
    // hemisphere spreads 0.5).
    double min_spread = 0.25;
    // ... and be at least this fraction of the pixels the ball covers in
    // the image (the stalk and shadows hide some).
    double min_coverage = 0.3;
    int hypotheses = 400;
    std::uint64_t seed = 1;
};

struct BallMeasurement {
    bool found = false;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // camera frame, mm
    double fitted_radius_mm = 0.0;                     // the free-radius fit
    double rms_mm = 0.0;                               // of the points about the ball
    double spread = 0.0;                               // of the points over the ball, see BallParams
    double coverage = 0.0;                             // points over the ball's pixels in the image
    int points = 0;                                    // supporting the ball
};

class BallFinder {
public:
    BallFinder(int width, int height);
    ~BallFinder();
    BallFinder(const BallFinder&) = delete;
    BallFinder& operator=(const BallFinder&) = delete;

    // Throws std::invalid_argument for a cloud of another size.
    BallMeasurement find(const cloud::OrganisedCloud& cloud, const BallSearch& search, const BallParams& params);

    // At most this many points near the prediction are used (evenly
    // spread over them when there are more): a 25 mm ball at a metre is
    // about 15,000 pixels of a 2400 px focal length camera.
    static constexpr std::size_t kMaxCandidates = 200000;

private:
    int support(const cloud::OrganisedCloud& cloud, const Eigen::Vector3d& centre, double radius, double band,
                std::size_t stride) const;
    void collect(const cloud::OrganisedCloud& cloud, const Eigen::Vector3d& centre, double radius, double band);
    double spread_of(const Eigen::Vector3d& centre) const;

    int width_ = 0;
    int height_ = 0;
    std::vector<std::uint32_t> candidates_;  // pixel indices near the prediction
    std::size_t count_ = 0;
    std::vector<Eigen::Vector3f> inlier_points_;  // the points on the ball
    std::size_t inlier_count_ = 0;
    std::vector<std::uint32_t> inliers_;  // 0, 1, 2, ...: inlier_points_ in order, for the free fit
    std::unique_ptr<fit::Refiner> refiner_;
};

}  // namespace binlight::calib
