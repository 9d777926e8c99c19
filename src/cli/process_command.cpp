#include "cli/process_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/capture.hpp"
#include "cell/cell_config.hpp"
#include "cli/stripe_scan.hpp"
#include "geom/pose.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_finder.hpp"
#include "pick/part_model.hpp"
#include "pick/pick_planner.hpp"
#include "pick/pose_format.hpp"

namespace binlight::cli {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

nlohmann::json matrix_json(const Eigen::Isometry3d& pose) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& row : geom::to_rows(pose)) {
        rows.push_back(row);
    }
    return rows;
}

// The dims of a part as truth.json writes them for its type.
nlohmann::json dims_json(const pick::PartShape& shape) {
    switch (shape.primitive) {
    case pick::PartPrimitive::box:
        return {{"size_x", shape.size.x()}, {"size_y", shape.size.y()}, {"size_z", shape.size.z()}};
    case pick::PartPrimitive::cylinder:
    case pick::PartPrimitive::cone:
        return {{"radius", shape.radius}, {"length", shape.length}};
    case pick::PartPrimitive::sphere:
        return {{"radius", shape.radius}};
    case pick::PartPrimitive::shaft: {
        nlohmann::json sections = nlohmann::json::array();
        for (const pick::ShaftSection& s : shape.shaft_sections()) {
            sections.push_back({s.radius, s.length});
        }
        return {{"length", shape.length}, {"sections", sections}};
    }
    }
    return nlohmann::json::object();
}

// The white frame with the segments tinted, each detection's axes and each
// pick's number drawn, for a person.
void draw_picture(const fs::path& file, const StripeScan& scan, const pick::PartFinder& finder,
                  const pick::PickPlanner& planner) {
    const int width = scan.manifest.camera_width;
    const int height = scan.manifest.camera_height;
    cv::Mat grey(height, width, CV_8U, cv::Scalar(0));
    for (std::size_t i = 0; i < scan.white.size(); ++i) {
        grey.data[i] = static_cast<std::uint8_t>(std::clamp(std::lround(scan.white[i] * 255.0f), 0L, 255L));
    }
    cv::Mat image;
    cv::cvtColor(grey, image, cv::COLOR_GRAY2BGR);
    const int stride = finder.params().stride;
    const auto labels = finder.labels();
    const int grid_width = finder.working_cloud().width;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const std::int32_t label =
                labels[static_cast<std::size_t>(std::min(y / stride, finder.working_cloud().height - 1)) * grid_width +
                       std::min(x / stride, grid_width - 1)];
            if (label < 0) {
                continue;
            }
            // A colour per segment from its label, mixed into the picture.
            const std::uint32_t h = static_cast<std::uint32_t>(label) * 2654435761u;
            cv::Vec3b& pixel = image.at<cv::Vec3b>(y, x);
            pixel = cv::Vec3b(static_cast<std::uint8_t>((pixel[0] + (h & 0xff)) / 2),
                              static_cast<std::uint8_t>((pixel[1] + ((h >> 8) & 0xff)) / 2),
                              static_cast<std::uint8_t>((pixel[2] + ((h >> 16) & 0xff)) / 2));
        }
    }
    const geom::RigCalibration& rig = *scan.rig;
    const Eigen::Isometry3d T_camera_base = rig.T_base_camera.inverse();
    const auto to_pixel = [&](const Eigen::Vector3d& base) -> std::optional<cv::Point> {
        const auto p = rig.camera.project(T_camera_base * base);
        if (!p) {
            return std::nullopt;
        }
        return cv::Point(static_cast<int>(std::lround(p->x())), static_cast<int>(std::lround(p->y())));
    };
    for (const pick::Detection& d : finder.detections()) {
        const Eigen::Vector3d o = d.T_base_part.translation();
        const auto origin = to_pixel(o);
        if (!origin) {
            continue;
        }
        const cv::Scalar colours[3] = {{0, 0, 255}, {0, 200, 0}, {255, 80, 0}};
        for (int a = 0; a < 3; ++a) {
            if (const auto tip = to_pixel(o + d.T_base_part.linear().col(a) * 15.0)) {
                cv::line(image, *origin, *tip, colours[a], 2, cv::LINE_AA);
            }
        }
        const std::string name =
            finder.library().parts[static_cast<std::size_t>(d.part)].name + (d.complete ? "" : "?");
        cv::putText(image, name, *origin + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1,
                    cv::LINE_AA);
    }
    const auto picks = planner.picks();
    for (std::size_t k = 0; k < picks.size(); ++k) {
        const Eigen::Isometry3d& tool = picks[k].T_base_tool;
        const auto tcp = to_pixel(tool.translation());
        const auto back = to_pixel(tool.translation() - tool.linear().col(2) * 30.0);
        if (!tcp) {
            continue;
        }
        if (back) {
            cv::arrowedLine(image, *back, *tcp, {0, 255, 255}, 2, cv::LINE_AA, 0, 0.2);
        }
        cv::circle(image, *tcp, 5, {0, 255, 255}, 2, cv::LINE_AA);
        cv::putText(image, std::to_string(k + 1), *tcp + cv::Point(8, 16), cv::FONT_HERSHEY_SIMPLEX, 0.7, {0, 255, 255},
                    2, cv::LINE_AA);
    }
    if (!cv::imwrite(file.string(), image)) {
        throw capture::CaptureError(file.string() + ": cannot write the picture");
    }
}

// A capture coded by stripes alone (no phase shift) measures depth in steps
// of one stripe. Where a step is coarser than the finder's inlier distance no
// primitive fits the staircase and parts go unfound: the technician is told
// why, rather than left with an empty pick list. The step is that of a
// rectified pair at the cloud's median depth, z^2 stripe / (f b).
std::optional<std::string> coarse_depth_warning(const std::vector<light::PatternSpec>& sequence,
                                                const geom::RigCalibration& rig, const std::vector<float>& depth,
                                                double inlier_mm) {
    int stripe_px = 0;
    bool columns = false;
    for (const light::PatternSpec& spec : sequence) {
        if (spec.kind == light::PatternKind::phase || spec.kind == light::PatternKind::line) {
            return std::nullopt;
        }
        if (spec.kind == light::PatternKind::gray) {
            columns = columns || spec.axis == light::Axis::x;
            stripe_px = stripe_px == 0 ? spec.stripe_px : std::min(stripe_px, spec.stripe_px);
        }
    }
    std::vector<float> seen;
    for (std::size_t i = 0; i < depth.size(); i += 16) {
        if (std::isfinite(depth[i])) {
            seen.push_back(depth[i]);
        }
    }
    if (stripe_px == 0 || seen.empty()) {
        return std::nullopt;
    }
    const auto middle = seen.begin() + static_cast<std::ptrdiff_t>(seen.size() / 2);
    std::nth_element(seen.begin(), middle, seen.end());
    const double z = *middle;
    const Eigen::Vector3d baseline = rig.T_camera_projector.translation();
    const double across = std::abs(columns ? baseline.x() : baseline.y());
    const double focal = columns ? rig.projector.fx : rig.projector.fy;
    if (!(across > 0.0)) {
        return std::nullopt;
    }
    const double step_mm = z * z * stripe_px / (focal * across);
    if (step_mm <= inlier_mm) {
        return std::nullopt;
    }
    char text[400];
    std::snprintf(text, sizeof text,
                  "this capture is coded by stripes alone: at %.0f mm one stripe (%d projector px) is %.1f mm of "
                  "depth, coarser than finder.inlier_mm = %.2f mm, so most parts cannot be fitted; capture with a "
                  "phase shift (patterns.codec = \"gray+phase\")",
                  z, stripe_px, step_mm, inlier_mm);
    return std::string(text);
}

}  // namespace

int run_process(const ProcessCommandOptions& options, std::ostream& out, std::ostream& err) {
    try {
        const cell::CellConfig config = cell::load_cell_config(options.config);
        const pick::GripperLibrary grippers = pick::load_gripper_library(config.grippers_dir);
        const pick::PartLibrary parts = pick::load_part_library(config.parts_dir, grippers);
        int only_part = -1;
        if (!options.part.empty()) {
            const pick::PartModel* part = parts.lookup(options.part);
            if (part == nullptr) {
                throw std::invalid_argument("--part " + options.part + ": no such part model in " +
                                            config.parts_dir.string());
            }
            only_part = static_cast<int>(part - parts.parts.data());
        }
        const fs::path manifest_file = manifest_of(options.capture);
        const capture::Manifest manifest = capture::read_manifest(manifest_file);
        const std::vector<light::PatternSpec> sequence = capture::pattern_sequence(manifest);
        if (manifest.calibration.empty()) {
            throw capture::CaptureError(manifest_file.string() +
                                        ": names no calibration; finding parts needs the cloud in the base frame");
        }
        const StripeScan scan = decode_stripe_capture(manifest_file, manifest, sequence, {});
        if (!options.out.empty()) {
            write_decoded_products(scan, options.out);
        }
        // Set up once per cell, not part of a scan.
        pick::PartFinder finder(manifest.camera_width, manifest.camera_height, parts, config.finder);
        pick::PickPlanner planner(parts, grippers, finder.working_cloud().points.size());

        const Clock::time_point find_start = Clock::now();
        finder.find(scan.camera_cloud, scan.white, scan.rig->T_base_camera, config.bin, only_part);
        const Clock::time_point plan_start = Clock::now();
        planner.plan(finder);
        const Clock::time_point plan_end = Clock::now();

        nlohmann::json document;
        document["capture"] = manifest_file.string();
        document["warnings"] = nlohmann::json::array();
        if (const auto coarse =
                coarse_depth_warning(sequence, *scan.rig, scan.depth, config.finder.ransac.distance_threshold_mm)) {
            document["warnings"].push_back(*coarse);
            err << "warning: " << *coarse << "\n";
        }
        document["detections"] = nlohmann::json::array();
        for (const pick::Detection& d : finder.detections()) {
            const pick::PartModel& part = parts.parts[static_cast<std::size_t>(d.part)];
            document["detections"].push_back({{"part", part.name},
                                              {"number", part.number},
                                              {"type", pick::primitive_name(d.type)},
                                              {"T_base_part", matrix_json(d.T_base_part)},
                                              {"dims", dims_json(d.dims)},
                                              {"residual_mm", d.residual_mm},
                                              {"score", d.score},
                                              {"complete", d.complete}});
        }
        document["picks"] = nlohmann::json::array();
        const auto picks = planner.picks();
        for (std::size_t k = 0; k < picks.size(); ++k) {
            const pick::PickCandidate& c = picks[k];
            const pick::Detection& d = finder.detections()[static_cast<std::size_t>(c.detection)];
            const pick::PartModel& part = parts.parts[static_cast<std::size_t>(d.part)];
            const Eigen::Vector3d t = c.T_base_tool.translation();
            const Eigen::Vector3d abc = pick::to_zyx_deg(c.T_base_tool.linear());
            document["picks"].push_back({{"pick", k + 1},
                                         {"detection", c.detection},
                                         {"part", part.name},
                                         {"grasp", part.grasps[static_cast<std::size_t>(c.grasp)].name},
                                         {"gripper", part.grasps[static_cast<std::size_t>(c.grasp)].gripper},
                                         {"T_base_tool", matrix_json(c.T_base_tool)},
                                         {"pose", {t.x(), t.y(), t.z(), abc.x(), abc.y(), abc.z()}},
                                         {"pose_format", "zyx_deg"},
                                         {"score", c.score}});
        }
        document["rejected"] = nlohmann::json::array();
        for (const pick::PickCandidate& c : planner.rejected()) {
            const pick::Detection& d = finder.detections()[static_cast<std::size_t>(c.detection)];
            const pick::PartModel& part = parts.parts[static_cast<std::size_t>(d.part)];
            nlohmann::json r = {{"detection", c.detection},
                                {"grasp", part.grasps[static_cast<std::size_t>(c.grasp)].name},
                                {"T_base_tool", matrix_json(c.T_base_tool)},
                                {"reason", pick::reject_reason_name(c.reason)}};
            if (c.reason == pick::RejectReason::collision_cloud) {
                r["points"] = c.colliding_points;
            }
            if (c.reason == pick::RejectReason::collision_part) {
                r["with_detection"] = c.colliding_part;
            }
            document["rejected"].push_back(r);
        }
        int sizeable = 0;
        for (const cloud::Segment& s : finder.segments()) {
            sizeable += s.points >= config.finder.unknown_min_points ? 1 : 0;
        }
        document["empty"] = finder.detections().empty() && sizeable == 0;
        document["unknown_objects"] = finder.unknown_objects();
        const cloud::BinModel& bin = finder.bin();
        document["bin"] = {
            {"T_base_bin", matrix_json(bin.geometry.T_base_bin)},
            {"inner_x", bin.geometry.inner_x},
            {"inner_y", bin.geometry.inner_y},
            {"floor_seen", bin.floor_seen},
            {"walls_seen", {bin.walls_seen[0], bin.walls_seen[1], bin.walls_seen[2], bin.walls_seen[3]}}};
        const pick::FindTimings& t = finder.timings();
        const double find_ms = ms_between(find_start, plan_start);
        const double plan_ms = ms_between(plan_start, plan_end);
        document["timing_ms"] = {{"fold", scan.fold_ms},
                                 {"finish", scan.finish_ms},
                                 {"triangulate", scan.triangulate_ms},
                                 {"sample", t.sample_ms},
                                 {"bin", t.bin_ms},
                                 {"normals", t.normals_ms},
                                 {"segment", t.segment_ms},
                                 {"fit", t.fit_ms},
                                 {"match", t.match_ms},
                                 {"find", find_ms},
                                 {"plan", plan_ms},
                                 {"cloud_to_picks", find_ms + plan_ms},
                                 {"after_last_frame", scan.finish_ms + scan.triangulate_ms + find_ms + plan_ms}};
        if (!options.png.empty()) {
            draw_picture(options.png, scan, finder, planner);
        }
        if (options.json) {
            out << document.dump(1) << "\n";
        } else {
            char line[256];
            std::snprintf(line, sizeof line,
                          "processed %s: %zu detections, %zu picks, %zu rejected candidates, %d unknown objects%s; "
                          "cloud to picks %.2f ms",
                          manifest_file.string().c_str(), finder.detections().size(), picks.size(),
                          planner.rejected().size(), finder.unknown_objects(),
                          document["empty"].get<bool>() ? ", empty" : "", find_ms + plan_ms);
            out << line << "\n";
            for (std::size_t k = 0; k < picks.size(); ++k) {
                const auto& p = document["picks"][k];
                std::snprintf(line, sizeof line,
                              "  pick %zu: %s at (%.2f, %.2f, %.2f) zyx (%.2f, %.2f, %.2f) score %.2f", k + 1,
                              p["part"].get<std::string>().c_str(), p["pose"][0].get<double>(),
                              p["pose"][1].get<double>(), p["pose"][2].get<double>(), p["pose"][3].get<double>(),
                              p["pose"][4].get<double>(), p["pose"][5].get<double>(), p["score"].get<double>());
                out << line << "\n";
            }
        }
        return 0;
    } catch (const std::exception& error) {
        err << "binlight process: " << error.what() << "\n";
        return 2;
    }
}

}  // namespace binlight::cli
