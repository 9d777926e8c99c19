// `binlight process` end to end on simulated captures: the JSON document
// every accuracy check reads, held against the capture's truth; the warning
// for a capture too coarse to fit parts in; the decoded products beside it;
// clear errors for bad input.

#include "cli/process_command.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/decode_command.hpp"
#include "drivers/sim/sim_capture.hpp"
#include "drivers/sim/world.hpp"
#include "util/config_reader.hpp"

namespace binlight::cli {
namespace {

namespace fs = std::filesystem;

// CTest sets BINLIGHT_SOURCE_DIR; run by hand, from the repository root.
fs::path cell_config() {
    const char* root = std::getenv("BINLIGHT_SOURCE_DIR");
    return fs::path(root != nullptr ? root : ".") / "firmware_config/sim-cell.toml";
}

// A quarter-size rig: captures the tests that need no full-size cloud write fast.
std::vector<std::string> quarter_size(std::vector<std::string> scene) {
    scene.insert(scene.begin(),
                 {"camera.width=320", "camera.height=256", "camera.fx=600", "camera.fy=600", "projector.width=256",
                  "projector.height=192", "projector.fx=450", "projector.fy=450"});
    return scene;
}

fs::path capture_of(const std::string& name, const std::vector<std::string>& assignments) {
    toml::table document;
    for (const std::string& assignment : assignments) {
        apply_override(document, assignment);
    }
    const sim::SimWorld world(sim::load_scene_table(document, name + ".toml"));
    const fs::path dir = fs::temp_directory_path() / ("binlight-process-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    sim::write_simulated_capture(world, dir, "test");
    return dir;
}

struct CommandRun {
    int status = 0;
    std::string out;
    std::string err;
};

CommandRun process(const fs::path& capture, const std::string& part = {}, const fs::path& decoded = {}) {
    ProcessCommandOptions options;
    options.capture = capture;
    options.config = cell_config();
    options.part = part;
    options.out = decoded;
    options.json = true;
    std::ostringstream out;
    std::ostringstream err;
    const int status = run_process(options, out, err);
    return {status, out.str(), err.str()};
}

Eigen::Vector3d translation_of(const nlohmann::json& matrix) {
    return {matrix[0][3].get<double>(), matrix[1][3].get<double>(), matrix[2][3].get<double>()};
}

// The cell's measuring patterns on a small pile: every detection is a true
// part of its model where the truth puts it, most parts are found, and each
// pick names a detection, carries its pose both ways and comes in the
// cell's order.
TEST(ProcessCommand, FindsTheTruePartsOfAPhaseShiftedCapture) {
    const fs::path capture = capture_of("phase", {"seed=21", "pile.count=6", "patterns.codec=\"gray+phase\"",
                                                  "patterns.gray_bits=10", "patterns.phase_period_px=6.0"});
    const CommandRun run = process(capture);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(run.err, "") << "no warning on the cell's own patterns";
    const nlohmann::json document = nlohmann::json::parse(run.out);
    EXPECT_TRUE(document["warnings"].empty());
    EXPECT_FALSE(document["empty"].get<bool>());
    EXPECT_EQ(document["unknown_objects"].get<int>(), 0);
    for (const char* stage : {"fold", "finish", "triangulate", "bin", "normals", "segment", "fit", "find", "plan",
                              "cloud_to_picks", "after_last_frame"}) {
        EXPECT_TRUE(document["timing_ms"].contains(stage)) << stage;
    }

    std::ifstream truth_file(capture / "truth.json");
    const nlohmann::json truth = nlohmann::json::parse(truth_file);
    int well_visible = 0;
    for (const nlohmann::json& part : truth["parts"]) {
        well_visible += part["visible_fraction"].get<double>() >= 0.6 ? 1 : 0;
    }
    const nlohmann::json& detections = document["detections"];
    int found = 0;
    for (const nlohmann::json& d : detections) {
        const Eigen::Vector3d centre = translation_of(d["T_base_part"]);
        double nearest = INFINITY;
        for (const nlohmann::json& part : truth["parts"]) {
            if (part["model"] == d["part"]) {
                nearest = std::min(nearest, (translation_of(part["T_base_part"]) - centre).norm());
            }
        }
        EXPECT_LT(nearest, 5.0) << d["part"] << " at " << centre.transpose() << ": no such part there";
        EXPECT_TRUE(d["dims"].is_object());
        EXPECT_GT(d["score"].get<double>(), 0.0);
        found += nearest < 5.0 ? 1 : 0;
    }
    EXPECT_GE(found, well_visible - 1) << "of " << well_visible << " parts at least 60 % visible";

    const nlohmann::json& picks = document["picks"];
    ASSERT_FALSE(picks.empty());
    for (std::size_t k = 0; k < picks.size(); ++k) {
        const nlohmann::json& p = picks[k];
        EXPECT_EQ(p["pick"].get<std::size_t>(), k + 1);
        EXPECT_LT(p["detection"].get<std::size_t>(), detections.size());
        EXPECT_EQ(p["pose_format"], "zyx_deg");
        ASSERT_EQ(p["pose"].size(), 6U);
        const Eigen::Vector3d at = translation_of(p["T_base_tool"]);
        EXPECT_NEAR(p["pose"][0].get<double>(), at.x(), 1e-9);
        EXPECT_NEAR(p["pose"][1].get<double>(), at.y(), 1e-9);
        EXPECT_NEAR(p["pose"][2].get<double>(), at.z(), 1e-9);
        EXPECT_LT(p["T_base_tool"][2][2].get<double>(), 0.0) << "the approach goes down into the bin";
        if (k > 0) {  // the cell's order: highest tool position first
            EXPECT_LE(at.z(), translation_of(picks[k - 1]["T_base_tool"]).z() + 1e-9);
        }
    }
    for (const nlohmann::json& r : document["rejected"]) {
        EXPECT_FALSE(r["reason"].get<std::string>().empty());
    }
    fs::remove_all(capture);
}

// Stripes alone measure depth one stripe at a time: the quarter-size rig's
// projector stripe is several millimetres of depth at the bin, and the
// technician is told so, in the document and on stderr, with what to do.
TEST(ProcessCommand, WarnsWhenStripesAloneAreTooCoarseToFitParts) {
    const fs::path capture = capture_of("stripes", quarter_size({"pile.count=4", "patterns.codec=\"gray\""}));
    const CommandRun run = process(capture);
    ASSERT_EQ(run.status, 0) << run.err;
    const nlohmann::json document = nlohmann::json::parse(run.out);
    ASSERT_EQ(document["warnings"].size(), 1U) << run.out;
    const std::string warning = document["warnings"][0].get<std::string>();
    EXPECT_NE(warning.find("coded by stripes alone"), std::string::npos) << warning;
    EXPECT_NE(warning.find("finder.inlier_mm = 0.50 mm"), std::string::npos) << warning;
    EXPECT_NE(warning.find("gray+phase"), std::string::npos) << warning;
    EXPECT_NE(run.err.find("warning: " + warning), std::string::npos) << run.err;
    fs::remove_all(capture);
}

std::string file_bytes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return bytes.str();
}

// --out: the decoded products of the same decode, byte for byte what
// `binlight decode` writes.
TEST(ProcessCommand, WritesTheDecodedProductsOfItsOwnDecode) {
    const fs::path capture = capture_of("out", quarter_size({"pile.count=3"}));
    const fs::path by_process = capture / "by-process";
    const fs::path by_decode = capture / "by-decode";
    const CommandRun run = process(capture, {}, by_process);
    ASSERT_EQ(run.status, 0) << run.err;
    DecodeCommandOptions decode;
    decode.capture = capture;
    decode.out = by_decode;
    std::ostringstream ignored;
    std::ostringstream error;
    ASSERT_EQ(run_decode(decode, ignored, error), 0) << error.str();
    for (const char* file :
         {"projector_x.tiff", "projector_y.tiff", "mask.png", "depth.tiff", "depth.png", "cloud.ply"}) {
        ASSERT_TRUE(fs::is_regular_file(by_process / file)) << file;
        EXPECT_EQ(file_bytes(by_process / file), file_bytes(by_decode / file)) << file;
    }
    fs::remove_all(capture);
}

TEST(ProcessCommand, BadInputsAreClearErrors) {
    CommandRun run = process(fs::temp_directory_path() / "binlight-process-nothing-here");
    EXPECT_EQ(run.status, 2);
    EXPECT_NE(run.err.find("binlight-process-nothing-here"), std::string::npos) << run.err;
    EXPECT_EQ(run.out, "");

    const fs::path capture = capture_of("bad", quarter_size({"pile.count=2"}));
    run = process(capture, "no_such_part");
    EXPECT_EQ(run.status, 2);
    EXPECT_NE(run.err.find("--part no_such_part: no such part model"), std::string::npos) << run.err;
    EXPECT_EQ(run.out, "");
    fs::remove_all(capture);
}

}  // namespace
}  // namespace binlight::cli
