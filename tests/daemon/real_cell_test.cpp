// The real cell's configuration (aravis camera, gpiod projector), the
// example real cell shipped in firmware_config/, the real cell's devices
// failing with the reason when they are not there, and `binlight patterns`,
// which writes the images its projector is flashed with.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include <toml++/toml.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/capture.hpp"
#include "cell/cell_config.hpp"
#include "cli/diagnostic_commands.hpp"
#include "cli/patterns_command.hpp"
#include "daemon/real_cell.hpp"
#include "drivers/system/system_clock.hpp"
#include "light/pattern.hpp"
#include "support/fake_gv_camera.hpp"
#include "util/config_reader.hpp"

namespace binlight::daemon {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = BINLIGHT_SOURCE_DIR;
const fs::path kExampleCell = kSource / "firmware_config/example-cell.toml";

class TempDir {
public:
    TempDir() {
        char name[] = "/tmp/binlight-real-XXXXXX";
        path_ = ::mkdtemp(name);
    }
    ~TempDir() { fs::remove_all(path_); }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

// The errors of a configuration that does not read, one per line.
std::string config_errors(const std::string& text) {
    try {
        (void)cell::parse_cell_config(text, "cell.toml", kSource / "firmware_config");
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

const std::string kRealDevices = R"([camera]
driver = "aravis"
calibration = "calibration/example-rig.toml"
[projector]
driver = "gpiod"
gpio_chip = "gpiochip0"
trigger_line = 1
advance_line = 2
ready_line = 3
stored_patterns = 26
)";

TEST(RealCellConfig, TheExampleCellIsValid) {
    const cell::CellConfig config = cell::load_cell_config(kExampleCell);
    EXPECT_EQ(config.camera.driver, "aravis");
    EXPECT_EQ(config.camera.calibration, kSource / "firmware_config/calibration/example-rig.toml");
    EXPECT_EQ(config.projector.driver, "gpiod");
    ASSERT_EQ(config.links.size(), 3u);
    EXPECT_EQ(config.links[1].type, cell::LinkType::modbus_tcp);
    EXPECT_EQ(config.links[2].type, cell::LinkType::serial);
    // As `binlight config check` and `binlightd --check` read it.
    std::ostringstream out;
    std::ostringstream err;
    EXPECT_EQ(cli::run_config_check(kExampleCell, {}, out, err), 0) << err.str();
    EXPECT_NE(out.str().find("configuration valid: 5 part models, 3 links"), std::string::npos) << out.str();
    const std::string command = std::string(BINLIGHTD_PATH) + " --config " + kExampleCell.native() + " --check 2>&1";
    FILE* pipe = ::popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char line[512] = {};
    const std::string said = std::fgets(line, sizeof line, pipe) != nullptr ? line : "";
    EXPECT_EQ(::pclose(pipe), 0) << said;
    EXPECT_NE(said.find("configuration valid"), std::string::npos) << said;
}

TEST(RealCellConfig, TheRealDevicesReadWithTheirDefaults) {
    const cell::CellConfig config = cell::parse_cell_config(kRealDevices, "cell.toml", kSource / "firmware_config");
    EXPECT_EQ(config.camera.pixel_format, "mono8");
    EXPECT_EQ(config.camera.trigger_source, "Line0");
    EXPECT_EQ(config.camera.packet_size, 0);
    EXPECT_EQ(config.camera.stream_buffers, 8);
    EXPECT_EQ(config.projector.ready_signal, "line");
    EXPECT_EQ(config.projector.advance_pulse_us, 20.0);
}

TEST(RealCellConfig, AnAravisCameraNeedsItsCalibrationAndTheGpiodProjector) {
    const std::string errors = config_errors("[camera]\ndriver = \"aravis\"\n");
    EXPECT_NE(errors.find("cell.toml: camera.calibration: the aravis camera needs the rig calibration"),
              std::string::npos)
        << errors;
    EXPECT_NE(errors.find("cell.toml: projector.driver: the aravis camera goes with the gpiod projector"),
              std::string::npos)
        << errors;
    const std::string gpiod_alone = config_errors("[projector]\ndriver = \"gpiod\"\n");
    EXPECT_NE(gpiod_alone.find("projector.driver: the gpiod projector goes with the aravis camera"), std::string::npos)
        << gpiod_alone;
}

TEST(RealCellConfig, TheGpiodProjectorNeedsItsChipLinesAndPatternCount) {
    const std::string errors = config_errors(
        "[camera]\ndriver = \"aravis\"\ncalibration = \"c.toml\"\n"
        "[projector]\ndriver = \"gpiod\"\n");
    for (const char* key : {"projector.gpio_chip", "projector.trigger_line", "projector.advance_line",
                            "projector.ready_line", "projector.stored_patterns"}) {
        EXPECT_NE(errors.find(std::string("cell.toml: ") + key + ": "), std::string::npos) << key << "\n" << errors;
    }
    // Without a ready line, none is needed.
    const std::string no_ready = config_errors(
        "[camera]\ndriver = \"aravis\"\ncalibration = \"c.toml\"\n[projector]\ndriver = \"gpiod\"\n"
        "gpio_chip = \"gpiochip0\"\ntrigger_line = 1\nadvance_line = 2\nready_signal = \"none\"\n"
        "stored_patterns = 26\n");
    EXPECT_EQ(no_ready, "");
}

TEST(RealCellConfig, ValuesOutOfRangeAndOneLineTwiceAreRefused) {
    const std::string errors = config_errors(
        "[camera]\ndriver = \"aravis\"\ncalibration = \"c.toml\"\npixel_format = \"mono10\"\n"
        "packet_size = 100\nstream_buffers = 1\ntrigger_source = \"\"\n"
        "[projector]\ndriver = \"gpiod\"\ngpio_chip = \"gpiochip0\"\ntrigger_line = 4\n"
        "advance_line = 4\nready_line = 2000\nstored_patterns = 26\nready_signal = \"edge\"\n");
    EXPECT_NE(errors.find("camera.pixel_format: \"mono10\" is not one of \"mono8\", \"mono12\", \"mono16\""),
              std::string::npos)
        << errors;
    EXPECT_NE(errors.find("camera.packet_size: 0 (negotiated) or 576 .. 16384 bytes"), std::string::npos) << errors;
    EXPECT_NE(errors.find("camera.stream_buffers: value 1 is outside the allowed range [2, 64]"), std::string::npos)
        << errors;
    EXPECT_NE(errors.find("camera.trigger_source: "), std::string::npos) << errors;
    EXPECT_NE(errors.find("projector.advance_line: line 4 is already the trigger_line"), std::string::npos) << errors;
    EXPECT_NE(errors.find("projector.ready_line: value 2000 is outside the allowed range [-1, 1023]"),
              std::string::npos)
        << errors;
    EXPECT_NE(errors.find("projector.ready_signal: \"edge\" is not one of \"line\", \"none\""), std::string::npos)
        << errors;
}

cell::CellConfig real_config(const std::string& extra = "") {
    return cell::parse_cell_config(kRealDevices + extra, "cell.toml", kSource / "firmware_config");
}

TEST(RealCell, AMissingCalibrationIsAConfigError) {
    drivers::SystemClock clock;
    cell::CellConfig config = real_config();
    config.camera.calibration = "/nonexistent/rig.toml";
    try {
        RealCell cell(config, clock);
        FAIL() << "built without a calibration";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("cell.toml: camera.calibration: "), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.toml"), std::string::npos) << e.what();
    }
}

TEST(RealCell, AnAbsentCameraStopsTheCellWithTheReason) {
    drivers::SystemClock clock;
    cell::CellConfig config = real_config();
    config.camera.device = "Binlight-Absent-0";
    try {
        RealCell cell(config, clock);
        FAIL() << "built without its camera";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind("camera: ", 0), 0u) << what;
        EXPECT_TRUE(what.find("Binlight-Absent-0") != std::string::npos ||
                    what.find("no GigE Vision or USB3 Vision camera found") != std::string::npos)
            << what;
    }
    // Through make_cell_devices, as binlightd builds it.
    const pick::GripperLibrary grippers = pick::load_gripper_library(config.grippers_dir);
    const pick::PartLibrary parts = pick::load_part_library(config.parts_dir, grippers);
    EXPECT_THROW((void)make_cell_devices(config, parts, grippers, clock), std::runtime_error);
}

// With the fake GigE Vision camera there, the cell gets as far as the GPIO
// chip, which this machine's kernel does not have.
TEST(RealCell, WithTheCameraThereTheGpioChipIsNext) {
    if (!test::FakeGvCamera::installed()) {
        GTEST_SKIP() << test::kFakeGvCamera << " is not installed (Debian: aravis-tools)";
    }
    test::FakeGvCamera fake("BLREALCELL");
    drivers::SystemClock clock;
    // The fake camera's sensor is 512x512: a calibration of that size.
    TempDir dir;
    geom::RigCalibration rig = capture::read_calibration(kSource / "firmware_config/calibration/example-rig.toml");
    rig.camera.width = 320;
    rig.camera.height = 240;
    capture::write_calibration(dir.path() / "rig.toml", rig);
    cell::CellConfig config = real_config();
    config.camera.calibration = dir.path() / "rig.toml";
    config.camera.device = fake.device_id();
    config.camera.trigger_source = "Software";
    config.camera.exposure_us = 10000.0;
    config.projector.gpio_chip = "binlight-no-such-chip";
    std::string what;
    for (int attempt = 0; attempt < 30; ++attempt) {
        try {
            RealCell cell(config, clock);
            FAIL() << "built without a GPIO chip";
        } catch (const std::runtime_error& e) {
            what = e.what();
        }
        if (what.rfind("projector: ", 0) == 0) {
            break;
        }
        ::usleep(100000);  // the fake camera not discovered yet
    }
    if (what.rfind("camera: ", 0) == 0) {
        GTEST_SKIP() << "the fake GigE Vision camera is not discovered on 127.0.0.1: " << what;
    }
    EXPECT_NE(what.find("projector: GPIO chip binlight-no-such-chip: "), std::string::npos) << what;
}

// `binlight patterns`: the example cell's sequence for its projector.
TEST(PatternsCommand, WritesTheSequenceToFlashInDisplayOrder) {
    TempDir dir;
    cli::PatternsCommandOptions options;
    options.config = kExampleCell;
    options.out = dir.path() / "flash";
    std::ostringstream out;
    std::ostringstream err;
    ASSERT_EQ(cli::run_patterns(options, out, err), 0) << err.str();
    const cell::CellConfig config = cell::load_cell_config(kExampleCell);
    const geom::RigCalibration rig = capture::read_calibration(config.camera.calibration);
    const std::vector<light::PatternSpec> sequence =
        light::build_sequence(config.patterns, rig.projector.width, rig.projector.height);
    // The example's stored_patterns is what it makes.
    EXPECT_EQ(static_cast<std::size_t>(config.projector.stored_patterns), sequence.size());
    EXPECT_NE(out.str().find("set projector.stored_patterns = " + std::to_string(sequence.size())), std::string::npos)
        << out.str();

    const toml::table manifest = toml::parse_file((options.out / "patterns.toml").native());
    EXPECT_EQ(manifest["format"].value_or(std::string()), "binlight-patterns");
    EXPECT_EQ(manifest["count"].value_or(0), static_cast<int>(sequence.size()));
    EXPECT_EQ(manifest["width"].value_or(0), rig.projector.width);
    EXPECT_EQ(manifest["pattern_set"]["codec"].value_or(std::string()), "gray+phase");
    const toml::array* listed = manifest["patterns"].as_array();
    ASSERT_NE(listed, nullptr);
    ASSERT_EQ(listed->size(), sequence.size());

    const light::PatternRenderer renderer(rig.projector);
    std::vector<std::uint8_t> expected(static_cast<std::size_t>(rig.projector.width) * rig.projector.height);
    for (std::size_t k = 0; k < sequence.size(); ++k) {
        const toml::table& entry = *listed->at(k).as_table();
        const std::string file = entry["file"].value_or(std::string());
        EXPECT_EQ(entry["index"].value_or(-1), static_cast<int>(k));
        EXPECT_EQ(entry["pattern"].value_or(std::string()), light::describe(sequence[k]));
        const cv::Mat image = cv::imread((options.out / file).native(), cv::IMREAD_UNCHANGED);
        ASSERT_EQ(image.type(), CV_8UC1) << file;
        ASSERT_EQ(image.cols, rig.projector.width);
        ASSERT_EQ(image.rows, rig.projector.height);
        renderer.render(sequence[k], expected);
        EXPECT_EQ(std::memcmp(image.data, expected.data(), expected.size()), 0) << file << " is not pattern " << k;
    }
    EXPECT_EQ(cv::imread((options.out / "pattern_000.png").native(), cv::IMREAD_UNCHANGED).at<std::uint8_t>(0, 0),
              255);  // the white reference first
}

TEST(PatternsCommand, WithoutACalibrationTheProjectorSizeIsGiven) {
    TempDir dir;
    cli::PatternsCommandOptions options;
    options.config = kSource / "firmware_config/sim-cell.toml";
    options.out = dir.path() / "flash";
    std::ostringstream out;
    std::ostringstream err;
    EXPECT_EQ(cli::run_patterns(options, out, err), 2);
    EXPECT_NE(err.str().find("give the projector's --width and --height"), std::string::npos) << err.str();
    options.width = 640;
    options.height = 360;
    ASSERT_EQ(cli::run_patterns(options, out, err), 0) << err.str();
    const cv::Mat image = cv::imread((options.out / "pattern_005.png").native(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(image.cols, 640);
    EXPECT_EQ(image.rows, 360);
    options.overrides = {"patterns.codec=laser"};
    EXPECT_EQ(cli::run_patterns(options, out, err), 2);
    EXPECT_NE(err.str().find("patterns.codec"), std::string::npos) << err.str();
}

}  // namespace
}  // namespace binlight::daemon
