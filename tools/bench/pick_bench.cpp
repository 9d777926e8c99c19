// From the organised cloud to the ordered picks, on the simulated default
// bin scanned with the precise pattern set (decoded in memory once): the
// whole part finder, the pick planner, and both, each on buffers sized once.
//
//   build/tools/pick_bench [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <memory>

#include "drivers/sim/sim_scan.hpp"
#include "drivers/sim/world.hpp"
#include "pick/gripper_model.hpp"
#include "pick/part_finder.hpp"
#include "pick/part_model.hpp"
#include "pick/pick_planner.hpp"

namespace {

using namespace binlight;

struct Bench {
    sim::SceneConfig scene = sim::default_scene();
    std::unique_ptr<sim::SimWorld> world;
    sim::SimScan scan;
    pick::GripperLibrary grippers;
    pick::PartLibrary parts;
    cloud::BinGeometry bin;
    std::unique_ptr<pick::PartFinder> finder;
    std::unique_ptr<pick::PickPlanner> planner;

    Bench() {
        scene.seed = 7;
        world = std::make_unique<sim::SimWorld>(scene);
        scan = sim::scan_simulated(*world, sim::precise_pattern_set());
        grippers = pick::load_gripper_library(BINLIGHT_SOURCE_DIR "/firmware_config/grippers");
        parts = pick::load_part_library(BINLIGHT_SOURCE_DIR "/firmware_config/parts", grippers);
        bin.T_base_bin.translation() = scene.bin.floor_centre;
        bin.inner_x = scene.bin.inner_x;
        bin.inner_y = scene.bin.inner_y;
        bin.wall_height = scene.bin.wall_height;
        finder = std::make_unique<pick::PartFinder>(scan.camera_cloud.width, scan.camera_cloud.height, parts);
        planner = std::make_unique<pick::PickPlanner>(parts, grippers, finder->working_cloud().points.size());
    }
    void find() { finder->find(scan.camera_cloud, scan.white, world->rig().T_base_camera, bin); }
};

Bench& bench() {
    static Bench b;
    return b;
}

void label(benchmark::State& state, const Bench& b) {
    state.SetLabel(std::to_string(b.scan.camera_cloud.width) + "x" + std::to_string(b.scan.camera_cloud.height) + ", " +
                   std::to_string(b.finder->detections().size()) + " detections, " +
                   std::to_string(b.planner->picks().size()) + " picks");
    const pick::FindTimings& t = b.finder->timings();
    state.counters["sample_ms"] = t.sample_ms;
    state.counters["bin_ms"] = t.bin_ms;
    state.counters["normals_ms"] = t.normals_ms;
    state.counters["segment_ms"] = t.segment_ms;
    state.counters["fit_ms"] = t.fit_ms;
}

void BM_FindParts(benchmark::State& state) {
    Bench& b = bench();
    for (auto _ : state) {
        b.find();
    }
    b.planner->plan(*b.finder);
    label(state, b);
}

void BM_PlanPicks(benchmark::State& state) {
    Bench& b = bench();
    b.find();
    for (auto _ : state) {
        b.planner->plan(*b.finder);
    }
    label(state, b);
}

void BM_CloudToPicks(benchmark::State& state) {
    Bench& b = bench();
    for (auto _ : state) {
        b.find();
        b.planner->plan(*b.finder);
    }
    label(state, b);
}

}  // namespace

BENCHMARK(BM_FindParts)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanPicks)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CloudToPicks)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
