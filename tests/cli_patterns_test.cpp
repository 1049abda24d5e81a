// `granshock patterns` as a user meets it: a short run on a small layer and the file it writes, the
// stored scene, a resumed run bitwise equal to the uninterrupted one, and every refusal (exit 2, no file).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cli_run_command.hpp"
#include "scratch_dir.hpp"
#include "shock/errors.hpp"
#include "shock/pattern_file.hpp"
#include "shock/scene.hpp"

using namespace granshock;
namespace fs = std::filesystem;

namespace {

using Result = granshock::testing::CommandResult;
Result run(const std::string& args) { return granshock::testing::run_granshock(args); }

std::string scratch(const std::string& name) { return granshock::testing::scratch_path("granshock_cli_patterns", name); }

// 600 grains in a 60 x 5 strip (quasi-2D: one column across y), 2 transient and `cycles` recorded cycles.
std::string small(const std::string& scene, int cycles) {
    return scene + " --set grains.count=600 --set box.lx=60 --set box.ly=5 --set sampling.transient_cycles=2 --set sampling.cycles=" +
           std::to_string(cycles) + " -q";
}

TEST(CliPatterns, AShortRunWritesAValidPatternFile) {
    const std::string out = scratch("short.h5");
    const Result r = run("patterns " + small("pattern-quasi2d-frictionless", 5) + " -o " + out);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("pattern_kind"), std::string::npos) << r.out;
    const PatternFile f = read_pattern_file(out);
    EXPECT_EQ(f.envelope.nx, 60);
    EXPECT_EQ(f.envelope.ny, 1);
    EXPECT_EQ(f.envelope.cycles, 5);
    EXPECT_DOUBLE_EQ(f.envelope.lx, 60.0);
    EXPECT_DOUBLE_EQ(f.envelope_phase, 0.25);
    ASSERT_EQ(f.cycle.size(), 5u);
    EXPECT_EQ(f.cycle.front(), 2.0);
    EXPECT_EQ(f.cycle.back(), 6.0);
    for (const char* k : {"pattern_amplitude", "pattern_wavelength", "pattern_period", "collisions_per_second", "envelope_seconds"})
        EXPECT_EQ(f.stats.count(k), 1u) << k;
    EXPECT_EQ(f.stats_text.at("md_path"), "frictionless");
    // The same analysis from the stored envelope.
    const PatternAnalysis a = analyse_pattern(f.envelope);
    EXPECT_EQ(pattern_kind_name(a.kind), f.stats_text.at("pattern_kind"));
    EXPECT_EQ(a.amplitude, f.stats.at("pattern_amplitude"));
    // The stored scene is the run's, and `granshock scene` reads it back.
    EXPECT_EQ(parse_scene(f.scene, "stored").grains, 600);
    const Result sc = run("scene " + out);
    EXPECT_EQ(sc.code, 0) << sc.out;
    EXPECT_NE(sc.out.find("pattern-quasi2d-frictionless"), std::string::npos);
}

TEST(CliPatterns, AResumedRunEqualsTheUninterruptedOne) {
    const std::string a = scratch("whole.h5"), b = scratch("resumed.h5");
    // Seven cycles with a checkpoint every three: the last one left on disk is after cycle 6, mid-record.
    ASSERT_EQ(run("patterns " + small("pattern-quasi2d-frictional", 5) + " --checkpoint-every 3 -o " + a).code, 0);
    ASSERT_TRUE(fs::exists(a + ".ckpt"));
    const Result r = run("patterns " + small("pattern-quasi2d-frictional", 5) + " --resume " + a + ".ckpt -o " + b);
    ASSERT_EQ(r.code, 0) << r.out;
    const PatternFile x = read_pattern_file(a), y = read_pattern_file(b);
    EXPECT_EQ(x.envelope.h, y.envelope.h);
    EXPECT_EQ(x.cycle, y.cycle);
    EXPECT_EQ(x.stats.at("pattern_amplitude"), y.stats.at("pattern_amplitude"));
    // An md checkpoint holds no envelope record: refused, naming the checkpoint.
    const std::string m = scratch("md.h5");
    ASSERT_EQ(run("md " + small("pattern-quasi2d-frictional", 5) + " --checkpoint-every 3 -o " + m).code, 0);
    const std::string c = scratch("from-md.h5");
    const Result bad = run("patterns " + small("pattern-quasi2d-frictional", 5) + " --resume " + m + ".ckpt -o " + c);
    EXPECT_EQ(bad.code, 2) << bad.out;
    EXPECT_NE(bad.out.find(m + ".ckpt"), std::string::npos) << bad.out;
    EXPECT_FALSE(fs::exists(c));
}

TEST(CliPatterns, BadInputIsExitTwoAndWritesNothing) {
    const std::string out = scratch("refused.h5");
    struct Case { std::string args, says; };
    const Case cases[] = {
        {small("pattern-quasi2d-frictional", 3) + " --set box.sidewalls=x", "sidewalls"},
        {small("pattern-quasi2d-frictional", 3) + " --set grain_grain.e0=1.5", "e0"},
        {"no-such-scene -q", "no-such-scene"},
    };
    for (const auto& c : cases) {
        const Result r = run("patterns " + c.args + " -o " + out);
        EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
        EXPECT_NE(r.out.find(c.says), std::string::npos) << r.out;
        EXPECT_FALSE(fs::exists(out)) << c.args;
    }
    // An existing output is kept without --force.
    { std::ofstream(out) << "keep"; }
    const Result r = run("patterns " + small("pattern-quasi2d-frictional", 3) + " -o " + out);
    EXPECT_EQ(r.code, 2) << r.out;
    std::ifstream in(out);
    std::string text;
    in >> text;
    EXPECT_EQ(text, "keep");
}

TEST(CliPatterns, TheRampRefusesBadOptions) {
    const Result a = run("bench md --case cube-4000 --ramp 2,3,0.1");
    EXPECT_EQ(a.code, 2) << a.out;
    EXPECT_NE(a.out.find("--ramp"), std::string::npos) << a.out;
    const Result b = run("bench patterns-ramp --ramp 3,2,0.1");
    EXPECT_EQ(b.code, 2) << b.out;
    EXPECT_NE(b.out.find("range"), std::string::npos) << b.out;
    const Result c = run("bench patterns-ramp --ramp 2.4,3.0,0.2 --ramp-cycles 1,0");
    EXPECT_EQ(c.code, 2) << c.out;
    EXPECT_NE(c.out.find("average"), std::string::npos) << c.out;
}

// A good file, then the same file with one thing broken: the reader names the object (exit 2 from the CLI).
PatternFile good_file() {
    PatternFile f;
    f.scene = effective_toml(load_scene("pattern-quasi2d-frictional"));
    f.scene_source = "name = \"x\"";
    f.granshock_version = GRANSHOCK_VERSION;
    f.envelope.nx = 4;
    f.envelope.ny = 3;
    f.envelope.lx = 40;
    f.envelope.ly = 30;
    f.envelope.cycles = 2;
    f.envelope.h.assign(24, 5.0);
    f.cycle = {10, 11};
    f.stats = {{"pattern_amplitude", 0.0}, {"pattern_wavelength", 0.0}, {"pattern_period", 0.0}};
    f.stats_text = {{"pattern_kind", "flat"}};
    return f;
}

TEST(CliPatterns, TheReaderNamesWhatIsWrongInABadFile) {
    const std::string path = scratch("bad.h5");
    write_pattern_file(good_file(), path, true);
    const PatternFile back = read_pattern_file(path);
    EXPECT_EQ(back.envelope.ny, 3);
    EXPECT_EQ(back.envelope.h, good_file().envelope.h);
    struct Case { void (*edit)(PatternFile&); std::string says; };
    const Case cases[] = {
        {[](PatternFile& f) { f.envelope.h[5] = -1.0; }, "/envelope"},
        {[](PatternFile& f) { f.cycle = {11, 10}; }, "/cycle"},
        {[](PatternFile& f) { f.stats_text["pattern_kind"] = "blobs"; }, "pattern_kind"},
        {[](PatternFile& f) { f.stats.erase("pattern_amplitude"); }, "pattern_amplitude"},
        {[](PatternFile& f) { f.stats["pattern_period"] = 3; }, "pattern_period"},
        {[](PatternFile& f) { f.envelope.lx = -1; }, "lx"},
    };
    for (const auto& c : cases) {
        PatternFile f = good_file();
        c.edit(f);
        write_pattern_file(f, path, true);
        try {
            read_pattern_file(path);
            ADD_FAILURE() << "accepted a file that should name " << c.says;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
        }
        const Result r = run("scene " + path);
        EXPECT_EQ(r.code, 2) << r.out;
        EXPECT_NE(r.out.find(c.says), std::string::npos) << r.out;
    }
    { std::ofstream(path) << "not hdf5"; }
    EXPECT_THROW(read_pattern_file(path), InputError);
}

} // namespace
