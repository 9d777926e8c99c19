#pragma once
// The capture folder: what a scan saw, readable by anyone (docs/capture-format.md).
//
//   manifest.toml      pattern set, camera and projector, one entry per frame
//   calibration.toml   both lenses, projector pose, camera pose in the base frame
//   frames/*.png       lossless frames, 8-bit, or 16-bit holding the raw codes
//   truth.json         simulated captures: every part's pose and dimensions
//   truth_depth.tiff   simulated: camera-frame z per pixel, mm, NaN where nothing
//   truth_part_id.png  simulated: 16-bit part id per pixel, 0 bin or background
//   truth_projector_x.tiff, truth_projector_y.tiff
//                      simulated: projector pixel lighting each camera pixel, NaN unlit
//   truth_depth.png    simulated: false-colour depth for a person
//   scene.toml         simulated: the scene, every key, to render it again
//
// Start-up and tool code: errors throw CaptureError naming file and key.

#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "geom/pose.hpp"
#include "geom/rig.hpp"
#include "light/pattern.hpp"
#include "util/toml_writer.hpp"

namespace cv {
class Mat;
}

namespace binlight::capture {

class CaptureError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

inline constexpr int kFormatVersion = 1;

struct FrameRecord {
    std::string file;  // relative to the manifest's folder joined with frame_root
    light::PatternSpec pattern;
    std::uint64_t frame_id = 0;
    std::int64_t timestamp_ns = 0;
};

struct Manifest {
    std::string source = "simulated";  // simulated | recorded | imported
    std::string created_by;
    std::string calibration;  // file name; empty: none
    std::string truth;        // empty: none
    std::string frame_root = ".";
    int camera_width = 0;
    int camera_height = 0;
    int bit_depth = 8;
    int projector_width = 0;
    int projector_height = 0;
    light::PatternSetSpec pattern_set;
    std::vector<FrameRecord> frames;
};

struct TruthPart {
    int id = 0;
    std::string type;   // box | cylinder | sphere | cone | shaft
    std::string model;  // the part template's name
    // Named dimensions (mm) as truth.json writes them; shafts use sections.
    std::vector<std::pair<std::string, double>> dims;
    std::vector<std::array<double, 2>> sections;  // shaft: [radius, length] from -z
    geom::Pose T_base_part = geom::Pose::Identity();
    double visible_fraction = 0.0;
    double lit_fraction = 0.0;
};

struct Truth {
    geom::Pose T_base_camera = geom::Pose::Identity();
    geom::Pose T_base_projector = geom::Pose::Identity();
    std::vector<TruthPart> parts;
};

void write_manifest(const std::filesystem::path& file, const Manifest& manifest);
// The [pattern_set] table a manifest has, for any file that names the
// pattern sequence it holds.
void write_pattern_set(TomlWriter& out, const light::PatternSetSpec& patterns);
Manifest read_manifest(const std::filesystem::path& file);

void write_calibration(const std::filesystem::path& file, const geom::RigCalibration& rig);
geom::RigCalibration read_calibration(const std::filesystem::path& file);

// The camera's pose in the robot base frame as CAL SOLVE stores it, with
// what it was solved from (docs/calibration.md).
struct HandEye {
    geom::Pose T_base_camera = geom::Pose::Identity();
    Eigen::Vector3d ball_flange = Eigen::Vector3d::Zero();  // the ball's centre on the tool, mm
    int samples = 0;
    double rms_mm = 0.0;
    double worst_mm = 0.0;
    std::string solved;  // UTC, ISO 8601
};
// Written beside and renamed over the file, so a reader never sees half
// of one.
void write_hand_eye(const std::filesystem::path& file, const HandEye& hand_eye);
HandEye read_hand_eye(const std::filesystem::path& file);

// The calibration a manifest names: binlight's TOML, or an OpenCV
// FileStorage file (.xml, .yml) from procam-calibration (cam_int, proj_int,
// roration, translation) or SLStudio (Kc, Kp, Rp, Tp), whose lens sizes come
// from the manifest. The base frame of an OpenCV calibration is the camera.
// Throws CaptureError for a calibration whose camera is not the frames' size.
geom::RigCalibration load_calibration(const std::filesystem::path& manifest_file, const Manifest& manifest);

void write_truth(const std::filesystem::path& file, const Truth& truth);
Truth read_truth(const std::filesystem::path& file);

// Frames: 8-bit data as 8-bit PNG; deeper data as 16-bit PNG of raw codes.
void write_frame(const std::filesystem::path& file, const cv::Mat& frame);
// Reads and checks size and depth against the manifest.
cv::Mat read_frame(const std::filesystem::path& file, const Manifest& manifest);
// Every frame of a capture, in order.
std::vector<cv::Mat> read_frames(const std::filesystem::path& manifest_file, const Manifest& manifest);
// The pattern of every frame, in order: the sequence to decode.
std::vector<light::PatternSpec> pattern_sequence(const Manifest& manifest);

// Where a frame's file is, for a manifest read from `manifest_file`.
std::filesystem::path frame_path(const std::filesystem::path& manifest_file, const Manifest& manifest,
                                 const FrameRecord& frame);

// 32-bit float TIFF (depth maps); 16-bit PNG (id maps).
void write_float_tiff(const std::filesystem::path& file, const cv::Mat& image);
// A false-colour picture of a depth map for a person, NaN black.
void write_depth_preview(const std::filesystem::path& file, const cv::Mat& depth);

}  // namespace binlight::capture
