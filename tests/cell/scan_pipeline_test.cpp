// The scan pipeline against the offline chain: frames folded one by one
// as the cell receives them give the same cloud as the simulator's own
// in-memory scan, and picks on the parts the simulator placed; and once
// warm, whole cycles make no heap allocation.

#include "cell/scan_pipeline.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "drivers/sim/scene.hpp"
#include "drivers/sim/sim_devices.hpp"
#include "drivers/sim/sim_scan.hpp"
#include "pick/gripper_model.hpp"
#include "support/allocation_counter.hpp"
#include "support/malloc_counter.hpp"
#include "util/config_reader.hpp"

namespace binlight::cell {
namespace {

std::filesystem::path source_dir() {
    const char* dir = std::getenv("BINLIGHT_SOURCE_DIR");
    return dir != nullptr ? dir : ".";
}

sim::SceneConfig pipeline_scene() {
    toml::table document;
    apply_override(document, "pile.count=8");
    apply_override(document, "seed=21");
    sim::SceneConfig scene = sim::load_scene_table(document, "pipeline.toml");
    scene.patterns = sim::precise_pattern_set();
    return scene;
}

// The placed part whose centre is nearest the pick's detected centre.
const sim::PlacedPart& nearest_part(const sim::SimWorld& world, const PublishedPick& pick, double& distance) {
    const Eigen::Vector3d centre(pick.part_centre[0], pick.part_centre[1], pick.part_centre[2]);
    const sim::PlacedPart* nearest = &world.parts().front();
    distance = 1e9;
    for (const sim::PlacedPart& part : world.parts()) {
        const double d = (centre - part.T_base_part.translation()).norm();
        if (d < distance) {
            distance = d;
            nearest = &part;
        }
    }
    return *nearest;
}

ScanPipelineConfig pipeline_config(const sim::SceneConfig& scene, const sim::SimWorld& world) {
    ScanPipelineConfig config;
    config.rig = world.rig();
    config.patterns = scene.patterns;
    config.bit_depth = scene.sensor.bit_depth;
    config.bin.T_base_bin.translation() = scene.bin.floor_centre;
    config.bin.inner_x = scene.bin.inner_x;
    config.bin.inner_y = scene.bin.inner_y;
    config.bin.wall_height = scene.bin.wall_height;
    return config;
}

// The shipped parts and grippers, a pipeline for the scene's cell, and a
// simulated projector loaded with its sequence.
struct Bench {
    Bench(const sim::SceneConfig& scene, const sim::SimWorld& world)
        : grippers(pick::load_gripper_library(source_dir() / "firmware_config" / "grippers")),
          parts(pick::load_part_library(source_dir() / "firmware_config" / "parts", grippers)),
          pipeline(pipeline_config(scene, world), parts, grippers),
          projector(world.rig().projector.width, world.rig().projector.height) {
        const std::size_t image_bytes = static_cast<std::size_t>(projector.width()) * projector.height();
        images.resize(image_bytes * pipeline.frame_count());
        std::vector<hal::PatternImage> loaded;
        for (std::uint32_t k = 0; k < pipeline.frame_count(); ++k) {
            const std::span<std::uint8_t> image(images.data() + k * image_bytes, image_bytes);
            light::render_pattern(pipeline.sequence()[k], projector.width(), projector.height(), image);
            loaded.push_back({image});
        }
        EXPECT_EQ(projector.load(loaded), hal::Status::ok);
    }

    // One burst of `world` as the simulated camera delivers it (noise
    // index = frame id, so each burst has its own noise).
    std::vector<std::vector<std::uint8_t>> capture(const sim::SimWorld& world) {
        sim::SimCamera camera(world, projector, clock);
        hal::CameraSettings settings = camera.settings();
        settings.trigger = hal::TriggerSource::software;
        EXPECT_EQ(camera.configure(settings), hal::Status::ok);
        EXPECT_EQ(camera.arm(pipeline.frame_count()), hal::Status::ok);
        std::vector<std::vector<std::uint8_t>> frames(pipeline.frame_count());
        for (std::uint32_t k = 0; k < pipeline.frame_count(); ++k) {
            EXPECT_EQ(projector.show(k), hal::Status::ok);
            EXPECT_EQ(camera.trigger(), hal::Status::ok);
            frames[k].resize(camera.frame_bytes());
            EXPECT_TRUE(
                camera.receive({reinterpret_cast<std::byte*>(frames[k].data()), frames[k].size()}, clock.now()));
        }
        return frames;
    }

    bool run_cycle(const std::vector<std::vector<std::uint8_t>>& frames, ScanReport& report) {
        pipeline.begin();
        for (std::uint32_t k = 0; k < pipeline.frame_count(); ++k) {
            if (!pipeline.fold(k, frames[k])) {
                return false;
            }
        }
        return pipeline.finish(-1, report);
    }

    pick::GripperLibrary grippers;
    pick::PartLibrary parts;
    ScanPipeline pipeline;
    sim::SimClock clock;
    sim::SimProjector projector;
    std::vector<std::uint8_t> images;
};

TEST(ScanPipeline, FoldsABurstIntoTheSimulatorsCloudAndPicksItsParts) {
    const sim::SceneConfig scene = pipeline_scene();
    const sim::SimWorld world(scene);
    Bench bench(scene, world);
    ScanPipeline& pipeline = bench.pipeline;

    sim::SimCamera camera(world, bench.projector, bench.clock);
    hal::CameraSettings settings = camera.settings();
    settings.trigger = hal::TriggerSource::software;
    ASSERT_EQ(camera.configure(settings), hal::Status::ok);
    ASSERT_EQ(camera.arm(pipeline.frame_count()), hal::Status::ok);
    std::vector<std::uint8_t> frame(camera.frame_bytes());
    pipeline.begin();
    for (std::uint32_t k = 0; k < pipeline.frame_count(); ++k) {
        ASSERT_EQ(bench.projector.show(k), hal::Status::ok);
        ASSERT_EQ(camera.trigger(), hal::Status::ok);
        ASSERT_TRUE(camera.receive({reinterpret_cast<std::byte*>(frame.data()), frame.size()}, bench.clock.now()));
        if (k == 2) {
            EXPECT_FALSE(pipeline.fold(k + 1, frame)) << "a frame out of order is refused";
            ScanReport early;
            EXPECT_FALSE(pipeline.finish(-1, early)) << "an incomplete burst does not finish";
        }
        ASSERT_TRUE(pipeline.fold(k, frame));
    }
    ScanReport report;
    ASSERT_TRUE(pipeline.finish(-1, report));

    const sim::SimScan offline = sim::scan_simulated(world, scene.patterns);
    EXPECT_EQ(static_cast<int>(report.valid_points), offline.valid_points);
    EXPECT_GT(report.valid_points, 500'000U);
    ASSERT_EQ(report.outcome, ScanOutcome::picks);
    EXPECT_GE(report.pick_count, 3);
    EXPECT_LE(report.detections, world.parts().size() + 1);
    // Every pick is on a part the simulator placed: its detected centre
    // within 10 mm of one, and the part model's number that part's.
    for (std::uint16_t k = 0; k < report.pick_count; ++k) {
        const PublishedPick& pick = report.picks[k];
        double distance = 0.0;
        const sim::PlacedPart& part = nearest_part(world, pick, distance);
        const int number =
            bench.parts.find_name(scene.parts[static_cast<std::size_t>(part.template_index)].name)->number;
        EXPECT_LT(distance, 10.0) << "pick " << k + 1;
        EXPECT_EQ(pick.part_number, number) << "pick " << k + 1;
        EXPECT_GT(pick.score, 0.0f);
    }
    EXPECT_GT(report.timings.find_ms, 0.0f);
}

// Steady state: the pile as a cell sees it from scan to scan, one part
// fewer each time (the first pick's part taken, the pile settled), each
// burst with its own noise. After one warm-up cycle, 100 cycles over those
// bursts (decode, triangulate, find parts, plan picks) make no heap
// allocation, through operator new or malloc.
TEST(ScanPipeline, MakesNoHeapAllocationOverAHundredSteadyStateCycles) {
    const sim::SceneConfig scene = pipeline_scene();
    std::vector<sim::SimWorld> worlds;
    worlds.emplace_back(scene);
    Bench bench(scene, worlds.front());
    std::vector<std::vector<std::vector<std::uint8_t>>> bursts;
    for (int k = 0; k < 4; ++k) {
        bursts.push_back(bench.capture(worlds.back()));
        ScanReport report;
        ASSERT_TRUE(bench.run_cycle(bursts.back(), report));  // warm-up, and the part the robot takes
        ASSERT_EQ(report.outcome, ScanOutcome::picks) << "burst " << k;
        if (k + 1 < 4) {
            double distance = 0.0;
            const sim::PlacedPart& picked = nearest_part(worlds.back(), report.picks[0], distance);
            ASSERT_LT(distance, 10.0) << "burst " << k;
            worlds.push_back(worlds.back().without_part(picked.id));
        }
    }

#if defined(BINLIGHT_SANITIZED)
    const int steady_cycles = 12;  // memory errors show in a few cycles; the count is the optimised build's
#else
    const int steady_cycles = 100;
#endif
    const long news = testing::heap_allocations();
    const long mallocs = testing::malloc_calls();
    int cycles = 0;
    int with_picks = 0;
    for (int cycle = 0; cycle < steady_cycles; ++cycle) {
        ScanReport report;
        cycles += bench.run_cycle(bursts[static_cast<std::size_t>(cycle) % bursts.size()], report) ? 1 : 0;
        with_picks += report.outcome == ScanOutcome::picks ? 1 : 0;
    }
    const long cycle_news = testing::heap_allocations() - news;
    const long cycle_mallocs = testing::malloc_calls() - mallocs;
    std::printf("heap allocations over %d steady-state cycles: %ld new, %ld malloc%s\n", steady_cycles, cycle_news,
                cycle_mallocs, testing::malloc_counting() ? "" : " (malloc not counted in this build)");
    EXPECT_EQ(cycles, steady_cycles);
    EXPECT_EQ(with_picks, steady_cycles);
    EXPECT_EQ(cycle_news, 0);
    EXPECT_EQ(cycle_mallocs, 0);
}

}  // namespace
}  // namespace binlight::cell
