// ConfigTable: typed, range-checked reads of TOML tables with errors that
// name the file and the dotted key, to the first error or collecting them
// all (ConfigErrors); parsing and command-line overrides.

#include "util/config_reader.hpp"

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace binlight {
namespace {

constexpr const char* kFile = "cell.toml";

testing::AssertionResult contains(const std::string& text, const std::string& part) {
    if (text.find(part) != std::string::npos) {
        return testing::AssertionSuccess();
    }
    return testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

// The message of the ConfigError `fn` throws, or a marker if it throws none.
template <typename Fn>
std::string error_of(Fn&& fn) {
    try {
        fn();
    } catch (const ConfigError& error) {
        return error.what();
    }
    return "<no ConfigError thrown>";
}

TEST(ConfigTable, DefaultsWhenKeysOrSectionsAreMissing) {
    const toml::table document = parse_toml_string("[camera]\nwidth = 640\n", kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    ConfigTable camera = root.table("camera");
    EXPECT_EQ(camera.integer("width", 1280, 16, 16384), 640);
    EXPECT_EQ(camera.integer("height", 1024, 16, 16384), 1024);
    EXPECT_EQ(camera.number("fx", 2400.0, 1.0, 1e6), 2400.0);
    EXPECT_EQ(camera.boolean("mirrored", true), true);
    EXPECT_EQ(camera.string("vendor", "acme"), "acme");
    EXPECT_EQ(camera.numbers("offset", {1.0, 2.0, 3.0}, 3, -10.0, 10.0), (std::vector<double>{1.0, 2.0, 3.0}));
    EXPECT_TRUE(camera.number_rows("matrix", 4, -1.0, 1.0).empty());
    EXPECT_TRUE(camera.has("width"));
    EXPECT_FALSE(camera.has("height"));
    EXPECT_NO_THROW(camera.finish());

    // A whole missing section reads as defaults and has no keys.
    ConfigTable projector = root.table("projector");
    EXPECT_FALSE(projector.has("width"));
    EXPECT_EQ(projector.integer("width", 1024, 16, 16384), 1024);
    EXPECT_TRUE(projector.tables("lenses").empty());
    EXPECT_NO_THROW(projector.finish());
    EXPECT_NO_THROW(root.finish());
}

TEST(ConfigTable, ReadsPresentValues) {
    const toml::table document = parse_toml_string(
        "ratio = 0.25\nwhole = 3\ncount = -7\non = false\nname = \"bolt\"\nxyz = [1, 2.5, -3]\n", kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    EXPECT_EQ(root.number("ratio", 1.0, 0.0, 1.0), 0.25);
    EXPECT_EQ(root.number("whole", 0.0, 0.0, 10.0), 3.0);  // an integer is a number
    EXPECT_EQ(root.integer("count", 0, -10, 10), -7);
    EXPECT_EQ(root.boolean("on", true), false);
    EXPECT_EQ(root.string("name", "", {"bolt", "nut"}), "bolt");
    EXPECT_EQ(root.numbers("xyz", {}, 3, -5.0, 5.0), (std::vector<double>{1.0, 2.5, -3.0}));
    EXPECT_NO_THROW(root.finish());
}

TEST(ConfigTable, RangeErrorsNameFileKeyAndRange) {
    const toml::table document = parse_toml_string("[sensor]\ngain = 20.5\nbit_depth = 10\nbad_low = -1\n", kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    ConfigTable sensor = root.table("sensor");

    const std::string number_error = error_of([&] { sensor.number("gain", 1.0, 0.0, 12.5); });
    EXPECT_TRUE(contains(number_error, "cell.toml: sensor.gain"));
    EXPECT_TRUE(contains(number_error, "20.5"));
    EXPECT_TRUE(contains(number_error, "[0, 12.5]"));

    const std::string integer_error = error_of([&] { sensor.integer("bit_depth", 8, 12, 16); });
    EXPECT_TRUE(contains(integer_error, "cell.toml: sensor.bit_depth"));
    EXPECT_TRUE(contains(integer_error, "[12, 16]"));

    const std::string low_error = error_of([&] { sensor.integer("bad_low", 0, 0, 5); });
    EXPECT_TRUE(contains(low_error, "cell.toml: sensor.bad_low"));
    EXPECT_TRUE(contains(low_error, "-1"));

    // Bounds are inclusive.
    EXPECT_EQ(sensor.integer("bit_depth", 8, 10, 10), 10);
    EXPECT_EQ(sensor.number("gain", 1.0, 20.5, 20.5), 20.5);
}

TEST(ConfigTable, NonFiniteNumbersAreRejected) {
    const toml::table document = parse_toml_string("a = nan\nb = inf\n", kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    EXPECT_TRUE(contains(error_of([&] { root.number("a", 0.0, -1e300, 1e300); }), "cell.toml: a"));
    EXPECT_TRUE(contains(error_of([&] { root.number("b", 0.0, -1e300, 1e300); }), "cell.toml: b"));
}

TEST(ConfigTable, WrongTypesAreErrors) {
    const toml::table document = parse_toml_string(
        "count = 2.5\nratio = \"half\"\nflag = 1\nname = 7\nmode = \"fast\"\nsection = 3\nlist = 4\n", kFile);
    ConfigTable root = ConfigTable::root(document, kFile);

    const std::string integer_error = error_of([&] { root.integer("count", 0, 0, 10); });
    EXPECT_TRUE(contains(integer_error, "cell.toml: count"));
    EXPECT_TRUE(contains(integer_error, "expected an integer"));

    const std::string number_error = error_of([&] { root.number("ratio", 0.5, 0.0, 1.0); });
    EXPECT_TRUE(contains(number_error, "cell.toml: ratio"));
    EXPECT_TRUE(contains(number_error, "expected a number in [0, 1]"));

    const std::string boolean_error = error_of([&] { root.boolean("flag", false); });
    EXPECT_TRUE(contains(boolean_error, "cell.toml: flag"));
    EXPECT_TRUE(contains(boolean_error, "expected true or false"));

    const std::string string_error = error_of([&] { root.string("name", ""); });
    EXPECT_TRUE(contains(string_error, "cell.toml: name"));
    EXPECT_TRUE(contains(string_error, "expected a string"));

    const std::string choice_error = error_of([&] { root.string("mode", "slow", {"slow", "safe"}); });
    EXPECT_TRUE(contains(choice_error, "cell.toml: mode"));
    EXPECT_TRUE(contains(choice_error, "\"fast\""));
    EXPECT_TRUE(contains(choice_error, "\"slow\", \"safe\""));

    EXPECT_TRUE(contains(error_of([&] { root.table("section"); }), "cell.toml: section: expected a table"));
    EXPECT_TRUE(contains(error_of([&] { root.tables("list"); }), "cell.toml: list"));
}

TEST(ConfigTable, UnknownKeysAreRejectedByFinish) {
    const toml::table document = parse_toml_string(
        "top = 1\ntpyo = 2\n[camera]\nwidth = 640\nwidht = 640\n[camera.lens]\nfx = 1.0\nfxx = 2\n", kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    root.integer("top", 0, 0, 10);

    ConfigTable camera = root.table("camera");
    camera.integer("width", 0, 0, 10000);
    ConfigTable lens = camera.table("lens");
    lens.number("fx", 0.0, 0.0, 10.0);

    const std::string lens_error = error_of([&] { lens.finish(); });
    EXPECT_TRUE(contains(lens_error, "cell.toml: camera.lens.fxx: unknown key"));
    const std::string camera_error = error_of([&] { camera.finish(); });
    EXPECT_TRUE(contains(camera_error, "cell.toml: camera.widht: unknown key"));
    const std::string root_error = error_of([&] { root.finish(); });
    EXPECT_TRUE(contains(root_error, "cell.toml: tpyo: unknown key"));
}

TEST(ConfigTable, AKeyCountsAsKnownOnceRead) {
    const toml::table document = parse_toml_string("a = 1\nb = 2\n", kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    root.integer("a", 0, 0, 5);
    EXPECT_TRUE(contains(error_of([&] { root.finish(); }), "cell.toml: b: unknown key"));
    root.integer("b", 0, 0, 5);
    EXPECT_NO_THROW(root.finish());
}

TEST(ConfigTable, ArrayOfTablesPathsInMessages) {
    const toml::table document = parse_toml_string(
        "[[parts]]\ntype = \"sphere\"\nradius = 10\n"
        "[[parts]]\ntype = \"sphere\"\nradius = -4\n"
        "[[parts]]\ntype = \"box\"\ncolour = \"red\"\n",
        kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    std::vector<ConfigTable> parts = root.tables("parts");
    ASSERT_EQ(parts.size(), 3u);
    EXPECT_EQ(parts[0].number("radius", 1.0, 0.1, 100.0), 10.0);

    const std::string range_error = error_of([&] { parts[1].number("radius", 1.0, 0.1, 100.0); });
    EXPECT_TRUE(contains(range_error, "cell.toml: parts[1].radius"));
    EXPECT_TRUE(contains(range_error, "[0.1, 100]"));

    parts[2].string("type", "");
    const std::string unknown_error = error_of([&] { parts[2].finish(); });
    EXPECT_TRUE(contains(unknown_error, "cell.toml: parts[2].colour: unknown key"));

    EXPECT_EQ(parts[1].where("radius"), "cell.toml: parts[1].radius");
}

TEST(ConfigTable, NestedArrayOfTablesPaths) {
    const toml::table document =
        parse_toml_string("[cell]\n[[cell.stations]]\nname = \"a\"\n[[cell.stations]]\nname = 3\n", kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    ConfigTable cell = root.table("cell");
    std::vector<ConfigTable> stations = cell.tables("stations");
    ASSERT_EQ(stations.size(), 2u);
    EXPECT_EQ(stations[0].string("name", ""), "a");
    EXPECT_TRUE(contains(error_of([&] { stations[1].string("name", ""); }), "cell.toml: cell.stations[1].name"));
}

TEST(ConfigTable, TablesRejectsAnArrayOfNonTables) {
    const toml::table document = parse_toml_string("parts = [1, 2]\n", kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    const std::string message = error_of([&] { root.tables("parts"); });
    EXPECT_TRUE(contains(message, "cell.toml: parts"));
    EXPECT_TRUE(contains(message, "element 0 is not a table"));
}

TEST(ConfigTable, NumbersChecksLengthTypeAndRange) {
    const toml::table document = parse_toml_string(
        "short = [1, 2]\nlong = [1, 2, 3, 4]\nnot_array = 5\nwords = [1, \"two\", 3]\nbig = [1, 2, 300]\n"
        "ok = [0.5, 1, -2]\n",
        kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    for (const char* key : {"short", "long", "not_array", "words", "big"}) {
        const std::string message = error_of([&] { root.numbers(key, {}, 3, -100.0, 100.0); });
        EXPECT_TRUE(contains(message, std::string("cell.toml: ") + key));
        EXPECT_TRUE(contains(message, "expected an array of 3 numbers in [-100, 100]"));
    }
    EXPECT_EQ(root.numbers("ok", {}, 3, -100.0, 100.0), (std::vector<double>{0.5, 1.0, -2.0}));
}

TEST(ConfigTable, NumberRows) {
    const toml::table document = parse_toml_string(
        "good = [[1, 2], [3.5, -4]]\nragged = [[1, 2], [3]]\nflat = [1, 2]\nempty = []\nwide = [[1, 2, 3]]\n"
        "high = [[1, 2], [3, 99]]\ntext = [[1, \"x\"]]\n",
        kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    const std::vector<std::vector<double>> rows = root.number_rows("good", 2, -10.0, 10.0);
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[0], (std::vector<double>{1.0, 2.0}));
    EXPECT_EQ(rows[1], (std::vector<double>{3.5, -4.0}));
    for (const char* key : {"ragged", "flat", "empty", "wide", "high", "text"}) {
        const std::string message = error_of([&] { root.number_rows(key, 2, -10.0, 10.0); });
        EXPECT_TRUE(contains(message, std::string("cell.toml: ") + key)) << key;
        EXPECT_TRUE(contains(message, "rows")) << key;
    }
}

TEST(ConfigTable, StringsFromAnAllowedSet) {
    const toml::table document = parse_toml_string(
        "good = [\"+z\", \"-z\"]\nunknown = [\"+w\"]\ntwice = [\"+z\", \"+z\"]\nempty = []\nnumber = [1]\n"
        "flat = \"+z\"\nlong = [\"+x\", \"-x\", \"+z\"]\n",
        kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    const std::vector<std::string> allowed{"+x", "-x", "+z", "-z"};
    EXPECT_EQ(root.strings("good", {}, allowed, 2), (std::vector<std::string>{"+z", "-z"}));
    EXPECT_EQ(root.strings("absent", {"-x"}, allowed, 2), (std::vector<std::string>{"-x"}));
    EXPECT_TRUE(contains(error_of([&] { root.strings("unknown", {}, allowed, 2); }), "\"+w\" is not one of"));
    EXPECT_TRUE(contains(error_of([&] { root.strings("twice", {}, allowed, 2); }), "listed twice"));
    for (const char* key : {"empty", "number", "flat", "long"}) {
        const std::string message = error_of([&] { root.strings(key, {}, allowed, 2); });
        EXPECT_TRUE(contains(message, std::string("cell.toml: ") + key)) << key;
        EXPECT_TRUE(contains(message, "expected an array of 1 to 2 distinct strings")) << key;
    }
}

// The lines of a ConfigError's message.
std::vector<std::string> lines_of(const std::string& message) {
    std::vector<std::string> lines;
    std::size_t start = 0;
    while (start <= message.size()) {
        const std::size_t end = message.find('\n', start);
        lines.push_back(message.substr(start, end == std::string::npos ? std::string::npos : end - start));
        if (end == std::string::npos) {
            break;
        }
        start = end + 1;
    }
    return lines;
}

TEST(ConfigErrors, EveryBadKeyIsListedOncePerLineInFileOrder) {
    const toml::table document =
        parse_toml_string("[camera]\ngain_db = 60\n[cycle]\nmax_wait_ms = 2.5\n[picks]\norder = \"lowest\"\n", kFile);
    ConfigErrors errors;
    ConfigTable root = ConfigTable::root(document, kFile, errors);
    // Read in another order than the file's; each bad key reads as its fallback.
    ConfigTable picks = root.table("picks");
    EXPECT_EQ(picks.string("order", "highest", {"highest", "bin_centre", "score"}), "highest");
    ConfigTable camera = root.table("camera");
    EXPECT_EQ(camera.number("gain_db", 0.0, 0.0, 48.0), 0.0);
    ConfigTable cycle = root.table("cycle");
    EXPECT_EQ(cycle.integer("max_wait_ms", 30000, 0, 600000), 30000);
    picks.finish();
    camera.finish();
    cycle.finish();
    root.finish();
    EXPECT_EQ(errors.size(), 3u);

    const std::string message = error_of([&] { errors.throw_if_any(); });
    const std::vector<std::string> lines = lines_of(message);
    ASSERT_EQ(lines.size(), 3u) << message;
    EXPECT_TRUE(contains(lines[0], "cell.toml: camera.gain_db: value 60 is outside the allowed range [0, 48]"));
    EXPECT_TRUE(contains(lines[1], "cell.toml: cycle.max_wait_ms: expected an integer in [0, 600000]"));
    EXPECT_TRUE(contains(lines[2],
                         "cell.toml: picks.order: \"lowest\" is not one of \"highest\", \"bin_centre\", "
                         "\"score\""));

    // The same, one string each, for a caller that prints them its own way.
    try {
        errors.throw_if_any();
        ADD_FAILURE() << "no ConfigError thrown";
    } catch (const ConfigError& error) {
        EXPECT_EQ(error.errors(), lines);
    }
}

TEST(ConfigErrors, AnUnknownKeyAndABadValueInOneTable) {
    const toml::table document =
        parse_toml_string("[camera]\nexposure = 8000\ngain_db = -1\n[finder]\nstride = 3\n", kFile);
    ConfigErrors errors;
    ConfigTable root = ConfigTable::root(document, kFile, errors);
    ConfigTable camera = root.table("camera");
    EXPECT_EQ(camera.number("exposure_us", 8000.0, 1.0, 1e7), 8000.0);
    EXPECT_EQ(camera.number("gain_db", 0.0, 0.0, 48.0), 0.0);
    camera.finish();
    ConfigTable finder = root.table("finder");
    EXPECT_EQ(finder.integer("stride", 1, 1, 8), 3);
    finder.finish();
    root.finish();

    const std::vector<std::string> lines = lines_of(error_of([&] { errors.throw_if_any(); }));
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0], "cell.toml: camera.exposure: unknown key");
    EXPECT_EQ(lines[1], "cell.toml: camera.gain_db: value -1 is outside the allowed range [0, 48]");
}

TEST(ConfigErrors, ACustomCheckIsReportedAndReadingGoesOn) {
    const toml::table document =
        parse_toml_string("[patterns]\ncolumns = false\nrows = false\ngray_bits = 40\n", kFile);
    ConfigErrors errors;
    ConfigTable root = ConfigTable::root(document, kFile, errors);
    ConfigTable patterns = root.table("patterns");
    const bool columns = patterns.boolean("columns", true);
    const bool rows = patterns.boolean("rows", false);
    if (!columns && !rows) {
        patterns.report("columns", "at least one of columns and rows must be true");
    }
    EXPECT_EQ(patterns.integer("gray_bits", 0, 0, 16), 0);
    patterns.finish();

    EXPECT_TRUE(patterns.reported("columns"));
    EXPECT_TRUE(patterns.reported("gray_bits"));
    EXPECT_FALSE(patterns.reported("rows"));
    const std::vector<std::string> lines = lines_of(error_of([&] { errors.throw_if_any(); }));
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0], "cell.toml: patterns.columns: at least one of columns and rows must be true");
    EXPECT_EQ(lines[1], "cell.toml: patterns.gray_bits: value 40 is outside the allowed range [0, 16]");
}

TEST(ConfigErrors, NothingToThrowForAGoodDocument) {
    const toml::table document = parse_toml_string("[camera]\ngain_db = 6\n", kFile);
    ConfigErrors errors;
    ConfigTable root = ConfigTable::root(document, kFile, errors);
    ConfigTable camera = root.table("camera");
    EXPECT_EQ(camera.number("gain_db", 0.0, 0.0, 48.0), 6.0);
    camera.finish();
    root.finish();
    EXPECT_TRUE(errors.empty());
    EXPECT_NO_THROW(errors.throw_if_any());
}

TEST(ConfigErrors, BadStructureReadsAsDefaults) {
    const toml::table document = parse_toml_string(
        "camera = 3\nlinks = [{ port = 1 }, 7, { port = 99999 }]\nxyz = [1, 2]\nrows = [[1], [2, 3]]\n"
        "cpus = [1, \"two\"]\nnames = [\"a\", 2]\naxes = [\"+z\", \"+z\"]\nflag = \"yes\"\n",
        kFile);
    ConfigErrors errors;
    ConfigTable root = ConfigTable::root(document, kFile, errors);
    ConfigTable camera = root.table("camera");  // not a table: an empty one
    EXPECT_FALSE(camera.has("gain_db"));
    EXPECT_EQ(camera.number("gain_db", 1.5, 0.0, 48.0), 1.5);
    camera.finish();
    // The element that is not a table is left out; the others keep their index.
    std::vector<ConfigTable> links = root.tables("links");
    ASSERT_EQ(links.size(), 2u);
    EXPECT_EQ(links[0].integer("port", 50200, 1, 65535), 1);
    EXPECT_EQ(links[1].integer("port", 50200, 1, 65535), 50200);
    EXPECT_EQ(links[1].where("port"), "cell.toml: links[2].port");
    EXPECT_EQ(root.numbers("xyz", {1.0, 2.0, 3.0}, 3, -10.0, 10.0), (std::vector<double>{1.0, 2.0, 3.0}));
    EXPECT_TRUE(root.number_rows("rows", 2, -10.0, 10.0).empty());
    EXPECT_TRUE(root.integers("cpus", 8, 0, 1023).empty());
    EXPECT_TRUE(root.string_list("names", 8).empty());
    EXPECT_EQ(root.strings("axes", {"-z"}, {"+z", "-z"}, 2), (std::vector<std::string>{"-z"}));
    EXPECT_EQ(root.boolean("flag", true), true);
    root.finish();

    const std::vector<std::string> lines = lines_of(error_of([&] { errors.throw_if_any(); }));
    ASSERT_EQ(lines.size(), 9u);
    EXPECT_EQ(lines[0], "cell.toml: camera: expected a table");
    EXPECT_EQ(lines[1], "cell.toml: links: element 1 is not a table");
    EXPECT_TRUE(contains(lines[2], "cell.toml: links[2].port: value 99999 is outside the allowed range [1, 65535]"));
    EXPECT_TRUE(contains(lines[3], "cell.toml: xyz: expected an array of 3 numbers in [-10, 10]"));
    EXPECT_TRUE(contains(lines[4], "cell.toml: rows: "));
    EXPECT_TRUE(contains(lines[5], "cell.toml: cpus: expected an array of at most 8 integers in [0, 1023]"));
    EXPECT_TRUE(contains(lines[6], "cell.toml: names: "));
    EXPECT_TRUE(contains(lines[7], "cell.toml: axes: \"+z\" is listed twice"));
    EXPECT_EQ(lines[8], "cell.toml: flag: expected true or false");
}

TEST(ConfigErrors, ValuesFromOverridesComeAfterTheFilesErrors) {
    toml::table document = parse_toml_string("[camera]\ngain_db = 60\n[cycle]\nbudget_ms = 5\n", kFile);
    apply_override(document, "camera.exposure_us=0");
    ConfigErrors errors;
    ConfigTable root = ConfigTable::root(document, kFile, errors);
    ConfigTable camera = root.table("camera");
    camera.number("exposure_us", 8000.0, 1.0, 1e7);
    camera.number("gain_db", 0.0, 0.0, 48.0);
    camera.finish();
    ConfigTable cycle = root.table("cycle");
    cycle.number("budget_ms", 10000.0, 10.0, 600000.0);
    cycle.finish();

    const std::vector<std::string> lines = lines_of(error_of([&] { errors.throw_if_any(); }));
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_TRUE(contains(lines[0], "camera.gain_db"));
    EXPECT_TRUE(contains(lines[1], "cycle.budget_ms"));
    EXPECT_TRUE(contains(lines[2], "camera.exposure_us: value 0 is outside the allowed range [1, 1e+07]"));
}

TEST(ConfigErrors, FailStopsWithEveryErrorSoFar) {
    const toml::table document = parse_toml_string("a = 20\nb = 1\n", kFile);
    ConfigErrors errors;
    ConfigTable root = ConfigTable::root(document, kFile, errors);
    root.integer("a", 0, 0, 10);
    const std::vector<std::string> lines =
        lines_of(error_of([&] { root.fail("b", "nothing after this can be read"); }));
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0], "cell.toml: a: value 20 is outside the allowed range [0, 10]");
    EXPECT_EQ(lines[1], "cell.toml: b: nothing after this can be read");
}

TEST(ConfigErrors, WithoutErrorsToCollectTheFirstThrows) {
    const toml::table document = parse_toml_string("a = 20\nb = 30\n", kFile);
    ConfigTable root = ConfigTable::root(document, kFile);
    EXPECT_EQ(error_of([&] { root.integer("a", 0, 0, 10); }),
              "cell.toml: a: value 20 is outside the allowed range [0, 10]");
    EXPECT_EQ(error_of([&] { root.report("b", "a custom check"); }), "cell.toml: b: a custom check");
    EXPECT_FALSE(root.reported("a"));
}

TEST(ParseToml, SyntaxErrorsCarryLineAndColumn) {
    const std::string message = error_of([] { parse_toml_string("a = 1\nb = = 2\n", "broken.toml"); });
    EXPECT_TRUE(contains(message, "broken.toml:2:"));
    // "name:line:column: description"
    const std::size_t line_end = message.find(':', std::string("broken.toml:2:").size());
    ASSERT_NE(line_end, std::string::npos) << message;
    const std::string column =
        message.substr(std::string("broken.toml:2:").size(), line_end - std::string("broken.toml:2:").size());
    ASSERT_FALSE(column.empty()) << message;
    for (char c : column) {
        EXPECT_TRUE(c >= '0' && c <= '9') << message;
    }

    const std::string third_line = error_of([] { parse_toml_string("a = 1\nb = 2\nc = [1, 2\n", "list.toml"); });
    EXPECT_TRUE(contains(third_line, "list.toml:"));
    const std::string duplicate = error_of([] { parse_toml_string("a = 1\na = 2\n", "dup.toml"); });
    EXPECT_TRUE(contains(duplicate, "dup.toml:2:"));
}

TEST(ParseToml, MissingFileIsAConfigError) {
    const std::string message = error_of([] { parse_toml_file("/nonexistent/binlight/cell.toml"); });
    EXPECT_TRUE(contains(message, "/nonexistent/binlight/cell.toml"));
    EXPECT_TRUE(contains(message, "cannot open"));
}

TEST(ApplyOverride, SetsNestedKeysWithTomlValues) {
    toml::table document = parse_toml_string("[camera]\nwidth = 1280\nname = \"cam\"\n", kFile);
    apply_override(document, "camera.width=320");
    apply_override(document, "camera.fx=600.5");
    apply_override(document, "pile.count=5");
    apply_override(document, "a.b.c.d=true");
    apply_override(document, "bin.floor_centre=[600, 0, 50.5]");
    apply_override(document, "camera.name=basler");
    apply_override(document, "camera.model=\"a2A 1920\"");
    apply_override(document, "note=two words");

    ConfigTable root = ConfigTable::root(document, kFile);
    ConfigTable camera = root.table("camera");
    EXPECT_EQ(camera.integer("width", 0, 0, 100000), 320);
    EXPECT_EQ(camera.number("fx", 0.0, 0.0, 10000.0), 600.5);
    EXPECT_EQ(camera.string("name", ""), "basler");
    EXPECT_EQ(camera.string("model", ""), "a2A 1920");
    EXPECT_NO_THROW(camera.finish());
    ConfigTable pile = root.table("pile");
    EXPECT_EQ(pile.integer("count", 0, 0, 100), 5);
    ConfigTable d_parent = root.table("a").table("b").table("c");
    EXPECT_EQ(d_parent.boolean("d", false), true);
    ConfigTable bin = root.table("bin");
    EXPECT_EQ(bin.numbers("floor_centre", {}, 3, -1e6, 1e6), (std::vector<double>{600.0, 0.0, 50.5}));
    EXPECT_EQ(root.string("note", ""), "two words");

    // The types are TOML's: an integer stays an integer, a bare word a string.
    ASSERT_NE(document["camera"]["width"].as_integer(), nullptr);
    ASSERT_NE(document["camera"]["fx"].as_floating_point(), nullptr);
    ASSERT_NE(document["camera"]["name"].as_string(), nullptr);
    ASSERT_NE(document["a"]["b"]["c"]["d"].as_boolean(), nullptr);
    ASSERT_NE(document["bin"]["floor_centre"].as_array(), nullptr);
}

TEST(ApplyOverride, ReplacesAnExistingValueAndKeepsSiblings) {
    toml::table document = parse_toml_string("[sensor]\nbit_depth = 8\ngamma = 1.0\n", kFile);
    apply_override(document, "sensor.bit_depth=12");
    ConfigTable sensor = ConfigTable::root(document, kFile).table("sensor");
    EXPECT_EQ(sensor.integer("bit_depth", 0, 0, 16), 12);
    EXPECT_EQ(sensor.number("gamma", 0.0, 0.0, 10.0), 1.0);
}

TEST(ApplyOverride, RejectsMalformedAssignments) {
    toml::table document = parse_toml_string("count = 3\n[camera]\nwidth = 5\n", kFile);
    const std::string no_value = error_of([&] { apply_override(document, "novalue"); });
    EXPECT_TRUE(contains(no_value, "novalue"));
    EXPECT_TRUE(contains(no_value, "expected section.key=value"));
    EXPECT_TRUE(contains(error_of([&] { apply_override(document, "=3"); }), "expected section.key=value"));

    const std::string through_value = error_of([&] { apply_override(document, "count.sub=1"); });
    EXPECT_TRUE(contains(through_value, "\"count\" is not a table"));
    const std::string through_nested = error_of([&] { apply_override(document, "camera.width.bits=1"); });
    EXPECT_TRUE(contains(through_nested, "\"width\" is not a table"));

    EXPECT_TRUE(contains(error_of([&] { apply_override(document, "camera..width=1"); }), "empty key"));
    EXPECT_TRUE(contains(error_of([&] { apply_override(document, "camera.=1"); }), "empty key"));

    // Nothing was changed by the failed overrides.
    ConfigTable root = ConfigTable::root(document, kFile);
    EXPECT_EQ(root.integer("count", 0, 0, 10), 3);
    EXPECT_EQ(root.table("camera").integer("width", 0, 0, 10), 5);
}

}  // namespace
}  // namespace binlight
