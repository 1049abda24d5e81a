// `granshock sweep` on tiny sweeps of the small example scene (a few continuum cycles on a coarse grid,
// one MD point of a few cycles): the profiles, table and page it writes; the table's numbers against the
// profiles' own and `granshock compare`'s; resuming (a second invocation runs nothing, a deleted or
// damaged profile is run again, more values run only the new points, another sweep's directory is refused); and bad input, refused with exit 2 and nothing
// written.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run_command.hpp"
#include "scratch_dir.hpp"
#include "shock/profile_io.hpp"
#include "shock/scene.hpp"

namespace fs = std::filesystem;
using granshock::testing::run_granshock;
using granshock::testing::scratch_dir;

namespace {

const std::string kScene = std::string(GRANSHOCK_SOURCE_DIR) + "/examples/small-frictionless.toml";
// A continuum run of about a second: few cycles on a coarse grid.
const std::string kFast = " --set sampling.transient_cycles=2 --set sampling.cycles=1 --set continuum.cells=60";

nlohmann::json read_json(const fs::path& p) {
    std::ifstream f(p);
    return nlohmann::json::parse(f);
}

std::string read_text(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

std::string sweep2x2(const fs::path& dir) {
    return "sweep " + kScene + " --vary drive.gamma=2.5,3 --vary grain_grain.e0=0.85:0.9:0.05 --engines continuum" + kFast +
           " -j 2 -o " + dir.string();
}

} // namespace

TEST(CliSweep, TwoByTwoContinuumSweepResumesAndRedoesOnlyWhatIsMissing) {
    const fs::path d = scratch_dir("cli_sweep_2x2") / "sw";
    const fs::path j = d.parent_path() / "table.json";
    auto r = run_granshock(sweep2x2(d) + " --json " + j.string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("4 points, 4 engine runs (0 done earlier)"), std::string::npos) << r.out;

    const nlohmann::json t = read_json(d / "sweep.json");
    ASSERT_EQ(t["rows"].size(), 4u);
    EXPECT_EQ(read_json(j), t);
    const std::vector<std::pair<std::string, std::string>> expect = {{"2.5", "0.85"}, {"2.5", "0.9"}, {"3", "0.85"}, {"3", "0.9"}};
    for (std::size_t i = 0; i < 4; ++i) {
        const auto& row = t["rows"][i];
        EXPECT_EQ(row["drive.gamma"], expect[i].first);
        EXPECT_EQ(row["grain_grain.e0"], expect[i].second);
        const std::string label = row["label"];
        EXPECT_EQ(label, "small-frictionless_drive.gamma-" + expect[i].first + "_grain_grain.e0-" + expect[i].second);
        // The profile records the point's overrides in its scene, and the table its stats.
        const granshock::Profile p = granshock::read_profile((d / label / "continuum.h5").string());
        const granshock::Scene s = granshock::parse_scene(p.scene, "profile");
        EXPECT_DOUBLE_EQ(s.drive.gamma, std::stod(expect[i].first));
        EXPECT_DOUBLE_EQ(s.grain_grain.e0, std::stod(expect[i].second));
        EXPECT_DOUBLE_EQ(row["continuum.wall_seconds"].get<double>(), p.stats.at("wall_seconds"));
        EXPECT_TRUE(row["continuum.plate_pressure_peak"].is_number()) << row.dump();
        EXPECT_TRUE(row["continuum.impact_phase"].is_number()) << row.dump();
        EXPECT_FALSE(row.contains("E_nu")); // one engine: nothing compared
    }
    // The CSV: a header and a line per point, the same labels.
    const std::string csv = read_text(d / "sweep.csv");
    EXPECT_EQ(csv.rfind("label,scene,drive.gamma,grain_grain.e0,continuum.impact_phase,", 0), 0u) << csv;
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
    EXPECT_NE(csv.find("\nsmall-frictionless_drive.gamma-3_grain_grain.e0-0.9,small-frictionless,3,0.9,"), std::string::npos);
    const std::string page = read_text(d / "report" / "index.html");
    EXPECT_NE(page.find("granshock sweep: 4 points"), std::string::npos);
    EXPECT_NE(page.find("data:image/png;base64"), std::string::npos);

    // Again: nothing runs, nothing changes.
    const auto before = fs::last_write_time(d / t["rows"][0]["label"].get<std::string>() / "continuum.h5");
    r = run_granshock(sweep2x2(d));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("4 engine runs (4 done earlier)"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find(" done in "), std::string::npos) << r.out;
    EXPECT_EQ(fs::last_write_time(d / t["rows"][0]["label"].get<std::string>() / "continuum.h5"), before);
    EXPECT_EQ(read_json(d / "sweep.json"), t);

    // A deleted profile is run again, and only it; the continuum is deterministic: the same table.
    const std::string gone = t["rows"][2]["label"];
    fs::remove(d / gone / "continuum.h5");
    r = run_granshock(sweep2x2(d));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("4 engine runs (3 done earlier)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(gone + " continuum"), std::string::npos) << r.out;
    nlohmann::json again = read_json(d / "sweep.json");
    for (auto& row : again["rows"]) row.erase("continuum.wall_seconds");
    nlohmann::json first = t;
    for (auto& row : first["rows"]) row.erase("continuum.wall_seconds");
    EXPECT_EQ(again, first);

    // A damaged profile is run again too.
    const std::string damaged = t["rows"][1]["label"];
    std::ofstream(d / damaged / "continuum.h5", std::ios::trunc) << "not an HDF5 file\n";
    r = run_granshock(sweep2x2(d));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("4 engine runs (3 done earlier)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(damaged + " continuum"), std::string::npos) << r.out;

    // More values extend the sweep: only the new points run.
    r = run_granshock("sweep " + kScene + " --vary drive.gamma=2.5,3,3.5 --vary grain_grain.e0=0.85:0.9:0.05 --engines continuum" +
                      kFast + " -j 2 -o " + d.string() + " --no-report");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("6 points, 6 engine runs (4 done earlier)"), std::string::npos) << r.out;

    // Another sweep's directory is refused (exit 2, nothing run), unless --force.
    r = run_granshock("sweep " + kScene + " --vary drive.fstar=0.3,0.35 --engines continuum" + kFast + " -o " + d.string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("holds another sweep"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(d / "small-frictionless_drive.fstar-0.3"));
}

TEST(CliSweep, MdAndContinuumAtOnePointAreComparedAsCompareDoes) {
    const fs::path base = scratch_dir("cli_sweep_md");
    const fs::path d = base / "sw";
    const std::string sets = " --set sampling.transient_cycles=2 --set sampling.cycles=2 --set md.blocks=2 --set continuum.cells=60";
    auto r = run_granshock("sweep " + kScene + " --vary drive.gamma=3 -q -o " + d.string() + sets);
    ASSERT_EQ(r.code, 0) << r.out;
    const nlohmann::json t = read_json(d / "sweep.json");
    ASSERT_EQ(t["rows"].size(), 1u);
    const auto& row = t["rows"][0];
    const std::string label = row["label"];
    ASSERT_TRUE(fs::exists(d / label / "md.h5"));
    ASSERT_TRUE(fs::exists(d / label / "continuum.h5"));
    EXPECT_TRUE(row["md.collisions_per_grain_per_cycle_gg"].get<double>() > 0) << row.dump();
    ASSERT_TRUE(row["E_nu"].is_number()) << row.dump();
    // granshock compare on the same two files: the same E_nu and E_T.
    r = run_granshock("compare " + (d / label / "md.h5").string() + " " + (d / label / "continuum.h5").string() +
                      " --report " + (base / "cmp").string());
    ASSERT_EQ(r.code, 0) << r.out;
    const nlohmann::json m = read_json(base / "cmp" / "metrics.json");
    ASSERT_EQ(m["comparisons"].size(), 1u);
    EXPECT_DOUBLE_EQ(row["E_nu"].get<double>(), m["comparisons"][0]["summary"]["E_nu_mean"].get<double>());
    EXPECT_DOUBLE_EQ(row["E_T"].get<double>(), m["comparisons"][0]["summary"]["E_T_mean"].get<double>());
}

TEST(CliSweep, BadInputIsRefusedWithExitTwoAndNothingWritten) {
    const fs::path base = scratch_dir("cli_sweep_bad");
    const fs::path d = base / "sw";
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--vary drive.gama=2.5,3", "drive.gama"},
        {"--vary grain_grain.e0=0.9,1.5", "grain_grain.e0=1.5"},
        {"--vary drive.gamma=3:2:0.5", "inverted"},
        {"--vary drive.gamma=2:2:0.5", "empty"},
        {"--vary drive.gamma=2:3:0.3", "does not divide"},
        {"--vary drive.gamma=3,3.0", "same scene"},
        {"--vary drive.gamma=2.5,3 --vary grain_grain.e0=0.8 --zip", "--zip"},
        {"--vary drive.gamma=2.5,3 --engines md,lammps", "unknown engine"},
        {"--vary drive.gamma=2.5,3 --set drive.gamma=4", "both varied"},
    };
    for (const auto& [args, says] : cases) {
        const auto r = run_granshock("sweep " + kScene + " " + args + kFast + " -o " + d.string());
        EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
        EXPECT_NE(r.out.find("granshock: error:"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find(says), std::string::npos) << args << "\n" << r.out;
        EXPECT_FALSE(fs::exists(d)) << args;
    }
    // --collect with runs missing names them and writes nothing; --collect and --snakefile together are refused.
    auto r = run_granshock("sweep " + kScene + " --vary drive.gamma=2.5,3 --engines continuum" + kFast + " --collect -o " + d.string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("2 of the sweep's runs are not in"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("small-frictionless_drive.gamma-3/continuum.h5: not run yet"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(d));
    r = run_granshock("sweep " + kScene + " --vary drive.gamma=2.5,3" + kFast + " --collect --snakefile " + (base / "wf").string() +
                      " -o " + d.string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_FALSE(fs::exists(base / "wf"));
    EXPECT_FALSE(fs::exists(d));

    // A directory that is no sweep's is refused, and left as it was.
    fs::create_directories(d);
    std::ofstream(d / "notes.txt") << "mine\n";
    r = run_granshock("sweep " + kScene + " --vary drive.gamma=2.5,3" + kFast + " -o " + d.string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("not a sweep's directory"), std::string::npos) << r.out;
    EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);
}
