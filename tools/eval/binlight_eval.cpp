// binlight-eval: the part finder held against the simulator's truth over
// many random bins. Each scene is the default cell with its own seed and a
// pile of 15..25 parts (drawn from the seed), scanned with the precise
// pattern set and decoded in memory; every detection is matched to the
// truth part it lies on and its errors measured modulo the part's symmetry.
//
//   binlight-eval [--scenes 50] [--first-seed 1] [--parts DIR] [--grippers DIR] [--json]
//
// Prints, per part type, the median and worst of each error, the detection
// rate over the parts at least 60 % visible, the false detections, and the
// finder's time per scene.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cloud/bin_model.hpp"
#include "drivers/sim/random.hpp"
#include "drivers/sim/sim_picking.hpp"
#include "drivers/sim/sim_scan.hpp"
#include "drivers/sim/solid.hpp"
#include "drivers/sim/world.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_finder.hpp"
#include "pick/part_model.hpp"
#include "pick/pick_planner.hpp"

namespace {

using namespace binlight;

constexpr double kDeg = 180.0 / M_PI;

// Errors of one kind, summarised as median and worst.
struct Errors {
    std::vector<double> values;
    void add(double v) { values.push_back(v); }
    double median() const {
        if (values.empty()) {
            return std::nan("");
        }
        std::vector<double> v = values;
        std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
        return v[v.size() / 2];
    }
    double worst() const { return values.empty() ? std::nan("") : *std::max_element(values.begin(), values.end()); }
};

struct PickStats {
    int offered = 0;
    int good = 0;
    std::map<std::string, int> failures;
    Errors tcp_error;   // suction: TCP from the true surface, mm
    Errors tilt_error;  // suction: cup axis from the true inward normal, degrees
};

struct TypeStats {
    std::map<std::string, Errors> errors;  // error name -> values
    int visible = 0;                       // truth parts at least 60 % visible
    int detected = 0;                      // of those, matched by a detection
    int detections = 0;
    int false_detections = 0;
    int incomplete = 0;
};

double axis_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool either_sign) {
    const double c = a.normalized().dot(b.normalized());
    return std::acos(std::clamp(either_sign ? std::abs(c) : c, -1.0, 1.0)) * kDeg;
}

double line_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& point, const Eigen::Vector3d& axis) {
    const Eigen::Vector3d q = p - point;
    return (q - axis.normalized() * axis.normalized().dot(q)).norm();
}

const char* type_name(sim::SolidType type) {
    switch (type) {
    case sim::SolidType::box:
        return "box";
    case sim::SolidType::cylinder:
        return "cylinder";
    case sim::SolidType::sphere:
        return "sphere";
    case sim::SolidType::cone:
        return "cone";
    case sim::SolidType::shaft:
        return "shaft";
    }
    return "?";
}

// For a part the finder missed: the segments lying mostly on it and what
// they were fitted as.
void print_segment(const pick::PartFinder& finder, int segment, int points, const std::string& on) {
    const pick::SegmentFit& f = finder.segment_fits()[static_cast<std::size_t>(segment)];
    std::fprintf(stderr, "    segment %d: %d points%s, %s, inliers %.2f, rms %.3f mm", segment, points, on.c_str(),
                 pick::fit_kind_name(f.kind), f.inlier_ratio, f.rms_mm);
    switch (f.kind) {
    case pick::FitKind::plane:
        std::fprintf(stderr, ", %.1f x %.1f mm, rectangularity %.3f", f.length1, f.length2, f.rectangularity);
        break;
    case pick::FitKind::sphere:
        std::fprintf(stderr, ", radius %.2f", f.sphere.radius);
        break;
    case pick::FitKind::cylinder:
        std::fprintf(stderr, ", radius %.2f, length %.1f", f.cylinder.radius, f.cylinder.length);
        break;
    case pick::FitKind::cone:
        std::fprintf(stderr, ", half-angle %.2f deg, %.1f..%.1f mm", f.cone.half_angle_rad * kDeg, f.cone.near_mm,
                     f.cone.far_mm);
        break;
    case pick::FitKind::none:
        break;
    }
    std::fprintf(stderr, "\n");
}

// For each segment, how many of its samples lie on each truth part (0:
// the bin).
std::map<int, std::map<int, int>> segment_truth(const pick::PartFinder& finder, const sim::SimWorld& world) {
    const sim::SurfaceMap& surface = world.surface();
    const int stride = finder.params().stride;
    const auto labels = finder.labels();
    const int width = finder.working_cloud().width;
    std::map<int, std::map<int, int>> counts;
    for (std::size_t i = 0; i < labels.size(); ++i) {
        if (labels[i] < 0) {
            continue;
        }
        const int col = static_cast<int>(i) % width;
        const int row = static_cast<int>(i) / width;
        const std::size_t pixel =
            static_cast<std::size_t>(std::min(row * stride + stride / 2, surface.height - 1)) * surface.width +
            std::min(col * stride + stride / 2, surface.width - 1);
        ++counts[labels[i]][surface.part_id[pixel]];
    }
    return counts;
}

int total_of(const std::map<int, int>& by_part) {
    int total = 0;
    for (const auto& [part, n] : by_part) {
        total += n;
    }
    return total;
}

// The segments mostly on one truth part.
void print_segments_of(const pick::PartFinder& finder, const sim::SimWorld& world, int part_id) {
    for (const auto& [segment, by_part] : segment_truth(finder, world)) {
        const int total = total_of(by_part);
        const auto on = by_part.find(part_id);
        if (on != by_part.end() && on->second >= 0.5 * total) {
            print_segment(finder, segment, total, "");
        }
    }
}

// One segment, with the truth parts its samples lie on.
void print_segment_on(const pick::PartFinder& finder, const sim::SimWorld& world, const sim::SceneConfig& scene,
                      int segment) {
    const auto counts = segment_truth(finder, world);
    const auto it = counts.find(segment);
    if (it == counts.end()) {
        return;
    }
    std::string on = " (on";
    for (const auto& [part, n] : it->second) {
        std::string name = "bin";
        for (const sim::PlacedPart& p : world.parts()) {
            if (p.id == part) {
                name = scene.parts[static_cast<std::size_t>(p.template_index)].name + " " + std::to_string(part);
            }
        }
        on += " " + name;
        on += ": " + std::to_string(n);
    }
    print_segment(finder, segment, total_of(it->second), on + ")");
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"binlight-eval: the part finder against the simulator's truth over random bins"};
    int scenes = 50;
    std::uint64_t first_seed = 1;
    std::string parts_dir = std::string(BINLIGHT_SOURCE_DIR) + "/firmware_config/parts";
    std::string grippers_dir = std::string(BINLIGHT_SOURCE_DIR) + "/firmware_config/grippers";
    bool json = false;
    bool verbose = false;
    app.add_option("--scenes", scenes, "random bins to evaluate")->check(CLI::Range(1, 100000));
    app.add_option("--first-seed", first_seed, "seed of the first bin; the others follow");
    app.add_option("--parts", parts_dir, "part models folder")->check(CLI::ExistingDirectory);
    app.add_option("--grippers", grippers_dir, "gripper models folder")->check(CLI::ExistingDirectory);
    app.add_flag("--json", json, "print one JSON document instead of the table");
    app.add_flag("--verbose", verbose, "print every false detection and every missed part");
    CLI11_PARSE(app, argc, argv);

    const pick::GripperLibrary grippers = pick::load_gripper_library(grippers_dir);
    const pick::PartLibrary library = pick::load_part_library(parts_dir, grippers);
    std::map<std::string, TypeStats> stats;
    std::vector<double> find_ms;
    std::map<std::string, std::vector<double>> stage_ms;
    std::unique_ptr<pick::PartFinder> finder;
    std::unique_ptr<pick::PickPlanner> planner;
    std::vector<double> plan_ms;
    PickStats picks;

    for (int scene_index = 0; scene_index < scenes; ++scene_index) {
        sim::SceneConfig scene = sim::default_scene();
        scene.seed = first_seed + static_cast<std::uint64_t>(scene_index);
        sim::Random count_random(sim::Random::mix(scene.seed, 0x5eedc0deULL));
        scene.pile.count = 15 + static_cast<int>(count_random.next() % 11);
        const sim::SimWorld world(scene);
        const sim::SimScan scan = sim::scan_simulated(world, sim::precise_pattern_set());
        if (!finder) {
            finder = std::make_unique<pick::PartFinder>(scan.camera_cloud.width, scan.camera_cloud.height, library);
            planner = std::make_unique<pick::PickPlanner>(library, grippers, finder->working_cloud().points.size());
        }
        const cloud::BinGeometry prior = sim::bin_geometry(scene.bin);
        const auto start = std::chrono::steady_clock::now();
        finder->find(scan.camera_cloud, scan.white, world.rig().T_base_camera, prior);
        find_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
        const pick::FindTimings& t = finder->timings();
        stage_ms["sample"].push_back(t.sample_ms);
        stage_ms["bin"].push_back(t.bin_ms);
        stage_ms["normals"].push_back(t.normals_ms);
        stage_ms["segment"].push_back(t.segment_ms);
        stage_ms["fit"].push_back(t.fit_ms);
        stage_ms["match"].push_back(t.match_ms);

        // Truth parts by template name; each matched at most once.
        const std::vector<sim::PlacedPart>& truth = world.parts();
        std::vector<bool> taken(truth.size(), false);
        std::vector<int> truth_of(finder->detections().size(), -1);
        for (const pick::Detection& d : finder->detections()) {
            const pick::PartModel& part = library.parts[static_cast<std::size_t>(d.part)];
            TypeStats& s = stats[part.name];
            ++s.detections;
            s.incomplete += d.complete ? 0 : 1;
            const Eigen::Vector3d origin = d.T_base_part.translation();
            const Eigen::Vector3d z = d.T_base_part.linear().col(2);
            const bool axial = d.type == pick::PartPrimitive::cylinder || d.type == pick::PartPrimitive::shaft;
            int best = -1;
            double best_distance = std::numeric_limits<double>::infinity();
            for (std::size_t k = 0; k < truth.size(); ++k) {
                if (taken[k] || scene.parts[static_cast<std::size_t>(truth[k].template_index)].name != part.name) {
                    continue;
                }
                const Eigen::Vector3d t_origin = truth[k].T_base_part.translation();
                const double reach = part.shape.bounding_radius();
                // Where along its axis a cylinder lies may be open: match
                // it by its axis.
                const double distance =
                    axial && !d.complete
                        ? line_distance(t_origin, origin, z) + std::max(0.0, std::abs(z.dot(t_origin - origin)) - reach)
                        : (t_origin - origin).norm();
                if (distance < std::min(0.5 * reach, 10.0) && distance < best_distance) {
                    best = static_cast<int>(k);
                    best_distance = distance;
                }
            }
            if (best < 0) {
                ++s.false_detections;
                if (verbose) {
                    // The nearest part of this model, to tell a duplicate or a
                    // misplaced detection from a phantom.
                    int nearest = -1;
                    double nearest_distance = std::numeric_limits<double>::infinity();
                    for (std::size_t k = 0; k < truth.size(); ++k) {
                        const double distance = (truth[k].T_base_part.translation() - origin).norm();
                        if (scene.parts[static_cast<std::size_t>(truth[k].template_index)].name == part.name &&
                            distance < nearest_distance) {
                            nearest = static_cast<int>(k);
                            nearest_distance = distance;
                        }
                    }
                    std::fprintf(stderr, "seed %llu: false %s at (%.1f, %.1f, %.1f)%s, segment %d",
                                 static_cast<unsigned long long>(scene.seed), part.name.c_str(), origin.x(), origin.y(),
                                 origin.z(), d.complete ? "" : " (incomplete)", d.segment);
                    if (nearest >= 0) {
                        std::fprintf(stderr, "; nearest %s %d %.1f mm away%s", part.name.c_str(), nearest,
                                     nearest_distance,
                                     taken[static_cast<std::size_t>(nearest)] ? ", already matched" : "");
                    }
                    std::fputc('\n', stderr);
                    print_segment_on(*finder, world, scene, d.segment);
                }
                continue;
            }
            taken[static_cast<std::size_t>(best)] = true;
            s.errors["fit_rms_mm"].add(d.residual_mm);
            truth_of[static_cast<std::size_t>(&d - finder->detections().data())] = best;
            const sim::PlacedPart& tp = truth[static_cast<std::size_t>(best)];
            const Eigen::Vector3d t_origin = tp.T_base_part.translation();
            const Eigen::Matrix3d t_rotation = tp.T_base_part.linear();
            switch (d.type) {
            case pick::PartPrimitive::cylinder:
            case pick::PartPrimitive::shaft: {
                s.errors["axis_deg"].add(axis_angle_deg(z, t_rotation.col(2), d.type == pick::PartPrimitive::cylinder));
                s.errors["axis_position_mm"].add(line_distance(t_origin, origin, z));
                if (d.complete) {
                    s.errors["centre_mm"].add((t_origin - origin).norm());
                }
                if (d.type == pick::PartPrimitive::cylinder) {
                    s.errors["radius_mm"].add(std::abs(d.dims.radius - tp.shape.radius));
                }
                break;
            }
            case pick::PartPrimitive::box: {
                // The visible face: the detected axis nearest straight up,
                // against the truth axis nearest to it.
                int up = 0;
                for (int a = 1; a < 3; ++a) {
                    if (std::abs(d.T_base_part.linear().col(a).z()) > std::abs(d.T_base_part.linear().col(up).z())) {
                        up = a;
                    }
                }
                const Eigen::Vector3d normal = d.T_base_part.linear().col(up);
                double angle = 180.0;
                for (int a = 0; a < 3; ++a) {
                    angle = std::min(angle, axis_angle_deg(normal, t_rotation.col(a), true));
                }
                s.errors["face_normal_deg"].add(angle);
                if (d.complete) {
                    s.errors["centre_mm"].add((t_origin - origin).norm());
                }
                break;
            }
            case pick::PartPrimitive::sphere:
                s.errors["centre_mm"].add((t_origin - origin).norm());
                s.errors["radius_mm"].add(std::abs(d.dims.radius - tp.shape.radius));
                break;
            case pick::PartPrimitive::cone:
                s.errors["centre_mm"].add((t_origin - origin).norm());
                s.errors["axis_deg"].add(axis_angle_deg(z, t_rotation.col(2), false));
                break;
            }
        }
        for (std::size_t k = 0; k < truth.size(); ++k) {
            const sim::PartVisibility& v = world.visibility()[k];
            if (v.silhouette_pixels == 0 || v.visible_pixels < 0.6 * v.silhouette_pixels) {
                continue;
            }
            const std::string& name = scene.parts[static_cast<std::size_t>(truth[k].template_index)].name;
            TypeStats& s = stats[name];
            ++s.visible;
            s.detected += taken[k] ? 1 : 0;
            if (!taken[k] && verbose) {
                const Eigen::Vector3d o = truth[k].T_base_part.translation();
                std::fprintf(stderr, "seed %llu: missed %s %d (%s) at (%.1f, %.1f, %.1f), %.0f%% visible\n",
                             static_cast<unsigned long long>(scene.seed), name.c_str(), truth[k].id,
                             type_name(truth[k].shape.type), o.x(), o.y(), o.z(),
                             100.0 * v.visible_pixels / v.silhouette_pixels);
                print_segments_of(*finder, world, truth[k].id);
            }
        }
        // Picks, against the truth: on the part the detection matched,
        // the tool where the gripper holds it, and nothing the truth has in
        // the way.
        const auto plan_start = std::chrono::steady_clock::now();
        planner->plan(*finder);
        plan_ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - plan_start).count());
        for (const pick::PickCandidate& c : planner->picks()) {
            ++picks.offered;
            const int matched = truth_of[static_cast<std::size_t>(c.detection)];
            const pick::Detection& d = finder->detections()[static_cast<std::size_t>(c.detection)];
            const pick::PartModel& part = library.parts[static_cast<std::size_t>(d.part)];
            const pick::GraspModel& grasp = part.grasps[static_cast<std::size_t>(c.grasp)];
            const pick::GripperModel& gripper = grippers.grippers[grasp.gripper_index];
            std::string failure;
            if (matched < 0) {
                failure = "no such part";
            } else {
                const sim::PickJudgment judgment = sim::judge_pick_on(truth, static_cast<std::size_t>(matched),
                                                                      scene.bin, c.T_base_tool, grasp, gripper);
                if (grasp.kind == pick::GraspKind::suction) {
                    picks.tcp_error.add(std::abs(judgment.surface_distance_mm));
                    picks.tilt_error.add(judgment.tilt_deg);
                }
                if (judgment.outcome != sim::PickOutcome::held) {
                    failure = sim::pick_outcome_name(judgment.outcome);
                }
            }
            if (failure.empty()) {
                ++picks.good;
            } else if (verbose) {
                const Eigen::Vector3d p = c.T_base_tool.translation();
                std::fprintf(stderr, "seed %llu: bad pick of %s (%s) at (%.1f, %.1f, %.1f): %s\n",
                             static_cast<unsigned long long>(scene.seed), part.name.c_str(), grasp.name.c_str(), p.x(),
                             p.y(), p.z(), failure.c_str());
            }
            ++picks.failures[failure.empty() ? "good" : failure];
        }

        if (!json) {
            std::fprintf(stderr, "scene %d/%d (seed %llu, %zu parts): %zu detections, %d unknown, %.1f ms\n",
                         scene_index + 1, scenes, static_cast<unsigned long long>(scene.seed), truth.size(),
                         finder->detections().size(), finder->unknown_objects(), find_ms.back());
        }
    }

    Errors time;
    time.values = find_ms;
    nlohmann::json out;
    out["scenes"] = scenes;
    out["first_seed"] = first_seed;
    out["find_ms"] = {{"median", time.median()}, {"worst", time.worst()}};
    for (const auto& [stage, values] : stage_ms) {
        Errors e;
        e.values = values;
        out["stage_ms"][stage] = e.median();
    }
    int visible = 0;
    int detected = 0;
    int detections = 0;
    int false_detections = 0;
    for (const auto& [name, s] : stats) {
        nlohmann::json& j = out["parts"][name];
        j["visible"] = s.visible;
        j["detected"] = s.detected;
        j["detections"] = s.detections;
        j["false_detections"] = s.false_detections;
        j["incomplete"] = s.incomplete;
        for (const auto& [error, values] : s.errors) {
            j["errors"][error] = {{"median", values.median()}, {"worst", values.worst()}, {"n", values.values.size()}};
        }
        visible += s.visible;
        detected += s.detected;
        detections += s.detections;
        false_detections += s.false_detections;
    }
    Errors plan_time;
    plan_time.values = plan_ms;
    out["plan_ms"] = {{"median", plan_time.median()}, {"worst", plan_time.worst()}};
    out["picks"] = {{"offered", picks.offered},
                    {"good", picks.good},
                    {"good_rate", picks.offered > 0 ? static_cast<double>(picks.good) / picks.offered : 0.0},
                    {"failures", picks.failures},
                    {"suction_tcp_mm", {{"median", picks.tcp_error.median()}, {"worst", picks.tcp_error.worst()}}},
                    {"suction_tilt_deg", {{"median", picks.tilt_error.median()}, {"worst", picks.tilt_error.worst()}}}};
    out["detection_rate"] = visible > 0 ? static_cast<double>(detected) / visible : 0.0;
    out["false_detection_rate"] = detections > 0 ? static_cast<double>(false_detections) / detections : 0.0;
    if (json) {
        std::cout << out.dump(1) << "\n";
        return 0;
    }
    std::printf("%d scenes from seed %llu; finder %.1f ms median, %.1f ms worst (", scenes,
                static_cast<unsigned long long>(first_seed), time.median(), time.worst());
    for (const auto& [stage, values] : out["stage_ms"].items()) {
        std::printf(" %s %.2f", stage.c_str(), values.get<double>());
    }
    std::printf(" )\n");
    for (const auto& [name, s] : stats) {
        std::printf("%-10s detected %d of %d well visible (%.1f%%), %d detections, %d false, %d incomplete\n",
                    name.c_str(), s.detected, s.visible, 100.0 * s.detected / std::max(1, s.visible), s.detections,
                    s.false_detections, s.incomplete);
        for (const auto& [error, values] : s.errors) {
            std::printf("    %-18s median %8.4f  worst %8.4f  (n %zu)\n", error.c_str(), values.median(),
                        values.worst(), values.values.size());
        }
    }
    std::printf(
        "picks: %d offered, %d good (%.2f%%); planner %.2f ms median; suction TCP off the surface median %.3f "
        "worst %.3f mm, tilt median %.2f worst %.2f deg\n",
        picks.offered, picks.good, 100.0 * picks.good / std::max(1, picks.offered), plan_time.median(),
        picks.tcp_error.median(), picks.tcp_error.worst(), picks.tilt_error.median(), picks.tilt_error.worst());
    for (const auto& [failure, count] : picks.failures) {
        std::printf("    %-22s %d\n", failure.c_str(), count);
    }
    std::printf("all: detected %.2f%%, false detections %.2f%%\n", 100.0 * out["detection_rate"].get<double>(),
                100.0 * out["false_detection_rate"].get<double>());
    return 0;
}
