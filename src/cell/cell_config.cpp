#include "cell/cell_config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "util/config_reader.hpp"

namespace binlight::cell {

CellConfig parse_cell_config(std::string_view text, const std::string& file, const std::filesystem::path& base_dir) {
    const toml::table document = parse_toml_string(text, file);
    ConfigTable root = ConfigTable::root(document, file);
    CellConfig config;
    config.file = file;

    ConfigTable bin = root.table("bin");
    const std::vector<double> centre = bin.numbers("floor_centre", {600.0, 0.0, 50.0}, 3, -1e6, 1e6);
    config.bin.T_base_bin.translation() = Eigen::Vector3d(centre[0], centre[1], centre[2]);
    // A bin turned about the vertical, degrees; a tilted floor is found
    // from the data.
    const double yaw = bin.number("yaw_deg", 0.0, -180.0, 180.0) * M_PI / 180.0;
    config.bin.T_base_bin.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    config.bin.inner_x = bin.number("inner_x", 320.0, 20.0, 5000.0);
    config.bin.inner_y = bin.number("inner_y", 240.0, 20.0, 5000.0);
    config.bin.wall_height = bin.number("wall_height", 150.0, 0.0, 2000.0);
    bin.finish();

    ConfigTable models = root.table("models");
    config.parts_dir = base_dir / models.string("parts", "parts");
    config.grippers_dir = base_dir / models.string("grippers", "grippers");
    models.finish();

    ConfigTable finder = root.table("finder");
    pick::PartFinderParams& f = config.finder;
    f.stride = static_cast<int>(finder.integer("stride", f.stride, 1, 8));
    f.max_segments = static_cast<int>(finder.integer("max_segments", f.max_segments, 1, 4096));
    f.max_detections = static_cast<int>(finder.integer("max_detections", f.max_detections, 1, 1024));
    f.segmentation.max_step_mm =
        static_cast<float>(finder.number("max_step_mm", f.segmentation.max_step_mm, 0.1, 100.0));
    f.segmentation.fold_angle_deg =
        static_cast<float>(finder.number("fold_angle_deg", f.segmentation.fold_angle_deg, 1.0, 90.0));
    f.segmentation.min_points =
        static_cast<int>(finder.integer("min_segment_points", f.segmentation.min_points, 1, 1000000));
    f.ransac.max_iterations = static_cast<int>(finder.integer("ransac_iterations", f.ransac.max_iterations, 1, 100000));
    f.ransac.distance_threshold_mm = finder.number("inlier_mm", f.ransac.distance_threshold_mm, 0.01, 50.0);
    f.unknown_min_points = static_cast<int>(finder.integer("unknown_min_points", f.unknown_min_points, 1, 1000000));
    finder.finish();
    root.finish();
    return config;
}

CellConfig load_cell_config(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) {
        throw ConfigError(file.string() + ": cannot read the cell configuration");
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parse_cell_config(text.str(), file.string(), file.parent_path());
}

}  // namespace binlight::cell
