// `granshock bench md-error` and `granshock bench accuracy` end to end: a short MD error-against-cycles run
// of a small layer prints its fits; the accuracy benchmark on the frictionless scene (--quick) prints the
// equal-accuracy table and writes it as JSON, which parses and holds one row per target; bad options
// are exit code 2 with an error line, before any run.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "cli_run_command.hpp"
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include "scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

using Result = granshock::testing::CommandResult;
Result run(const std::string& args) { return granshock::testing::run_granshock(args); }

const char* small_layer = "--set grains.count=400 --set box.lx=6.3738 --set box.ly=6.3738 --set sampling.phases=10";

TEST(CliBench, MdErrorPrintsTheFitsOfASmallLayer) {
    const Result r = run(std::string("bench md-error --case shock-frictionless --cycles 3,6,12 --transient 2 ") + small_layer);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("fit rse_nu"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("fit E_ref_inf"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("reference"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("N = 400"), std::string::npos) << r.out; // the overrides reached the runs
}

TEST(CliBench, BadOptionsAreInputErrorsBeforeAnyRun) {
    Result r = run("bench md-error --cycles 4,2,8");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("must increase"), std::string::npos) << r.out;
    r = run("bench md-error --cycles 2,4");
    EXPECT_EQ(r.code, 2) << r.out;
    r = run("bench md --json x.json");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("--json"), std::string::npos) << r.out;
    r = run(std::string("bench accuracy ") + small_layer);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("--set applies to md-error, continuum, fidelity, errors and patterns-ramp only"), std::string::npos) << r.out;
    r = run("bench md --md-dir x");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("apply to 'fidelity' and 'errors' only"), std::string::npos) << r.out;
    r = run("bench errors --variant drive.gamma=2.5");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("apply to 'fidelity' only"), std::string::npos) << r.out;
    r = run("bench errors --cycles 4,8");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("--cycles takes one number"), std::string::npos) << r.out;
    r = run("bench fidelity --quick");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("--md-dir is required"), std::string::npos) << r.out;
    r = run("bench md-error --cells 100 --quick");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("apply to 'continuum' only"), std::string::npos) << r.out;
    r = run("bench md-error --case no-such-scene --quick");
    EXPECT_EQ(r.code, 2) << r.out;
    // An override one of the ladder's backends cannot take: one error naming the run, before the
    // reference is computed.
    r = run("bench continuum --quick --case shock-frictionless --backend explicit,sundials "
            "--set continuum.explicit_scheme=euler");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("the sundials run of shock-frictionless"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("continuum.explicit_scheme"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("reference, sundials"), std::string::npos) << r.out;
}

TEST(CliBench, QuickAccuracyWritesTheEqualAccuracyTableAsJson) {
    const fs::path dir = granshock::testing::scratch_dir("granshock_cli_bench");
    fs::create_directories(dir);
    const fs::path json = dir / "accuracy.json";
    fs::remove(json);
    const Result r = run("bench accuracy --quick --case shock-frictionless --json " + json.string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("Cost to reach equal accuracy"), std::string::npos) << r.out;
    std::ifstream in(json);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["format"], "granshock-bench-accuracy");
    ASSERT_EQ(j["md"].size(), 1u);
    EXPECT_EQ(j["md"][0]["runs"].size(), 3u); // --quick: 2, 4, 8 cycles
    EXPECT_LT(j["md"][0]["fit_E_nu_stat"]["exponent"].get<double>(), 0.0); // errors fall with cycles
    ASSERT_EQ(j["equal_accuracy"].size(), 3u); // 5%, 2%, 1%
    for (const auto& row : j["equal_accuracy"]) {
        EXPECT_GT(row["md_cycles"].get<double>(), 0.0);
        EXPECT_GT(row["md_cpu_seconds"].get<double>(), 0.0);
    }
    // Smaller targets cost more MD cycles.
    EXPECT_LT(j["equal_accuracy"][0]["md_cycles"].get<double>(), j["equal_accuracy"][2]["md_cycles"].get<double>());
    EXPECT_GE(j["continuum"].size(), 3u); // the reference and the quick grids
    // The file is not replaced without --force.
    const Result again = run("bench accuracy --quick --case shock-frictionless --json " + json.string());
    EXPECT_EQ(again.code, 2) << again.out;
}

TEST(CliBench, QuickContinuumWritesItsRowsAndTheParetoFigure) {
    const fs::path dir = granshock::testing::scratch_dir("granshock_cli_bench_continuum");
    fs::create_directories(dir);
    const fs::path json = dir / "continuum.json", png = dir / "pareto.png";
    const fs::path refs = dir / "refs";
    const Result r = run("bench continuum --quick --case shock-frictionless --backend sundials,explicit "
                         "--set continuum.grid=uniform --reference-dir " + refs.string() + " --json " + json.string());
    ASSERT_EQ(r.code, 0) << r.out;
    std::ifstream in(json);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["format"], "granshock-bench-continuum");
    ASSERT_EQ(j["overrides"].size(), 1u);
    EXPECT_EQ(j["overrides"][0], "continuum.grid=uniform");
    EXPECT_EQ(j["reference"]["cells"], 400); // --quick
    ASSERT_EQ(j["rows"].size(), 5u);          // the reference, then 100 and 200 cells with each backend
    EXPECT_EQ(j["rows"][0]["note"], "reference");
    for (std::size_t k = 1; k < j["rows"].size(); ++k) {
        const auto& row = j["rows"][k];
        EXPECT_GT(row["E_nu"].get<double>(), 0.0);
        EXPECT_LT(row["E_nu"].get<double>(), 0.5);
        EXPECT_GT(row["cpu_per_cycle"].get<double>(), 0.0);
        EXPECT_GT(row["steps"].get<double>(), 0.0);
    }
    // An override of the explicit backend alone (its scheme: forward Euler is the published runs' scheme; SSP-RK3,
    // the default, runs in a fraction of a second here) reaches the file too: the file names the ladder's
    // scheme from the scene its first run loads.
    const fs::path explicit_json = dir / "explicit.json";
    fs::remove(explicit_json);
    const Result e = run("bench continuum --quick --case shock-frictionless --backend explicit --cells 100 "
                         "--set continuum.explicit_scheme=ssprk3 --reference-dir " + refs.string() + " --json " + explicit_json.string());
    ASSERT_EQ(e.code, 0) << e.out;
    std::ifstream ein(explicit_json);
    const nlohmann::json je = nlohmann::json::parse(ein);
    ASSERT_EQ(je["overrides"].size(), 1u);
    EXPECT_EQ(je["overrides"][0], "continuum.explicit_scheme=ssprk3");
    EXPECT_TRUE(je["grid"].is_string());
    ASSERT_EQ(je["rows"].size(), 2u); // the reference (read back) and the one explicit run
    EXPECT_EQ(je["rows"][1]["integrator"], "explicit");
    EXPECT_GT(je["rows"][1]["E_nu"].get<double>(), 0.0);
    // The stored reference is the fine uniform solution whatever the default grid (stretched).
    ASSERT_EQ(std::distance(fs::directory_iterator(refs), fs::directory_iterator()), 1);
    const Result scene = run("scene " + fs::directory_iterator(refs)->path().string());
    EXPECT_NE(scene.out.find("grid = \"uniform\""), std::string::npos) << scene.out;
    EXPECT_NE(scene.out.find("limiter = \"minmod\""), std::string::npos) << scene.out;
    // The figure of docs/benchmarks.md is drawn from such files.
    const Result plot = granshock::testing::run_command("/usr/bin/python3 " GRANSHOCK_SOURCE_DIR
                                                        "/validation/report/plot_pareto.py " + png.string() + " " + json.string());
    ASSERT_EQ(plot.code, 0) << plot.out;
    EXPECT_GT(fs::file_size(png), 10000u);
    // Not a benchmark file: a clear error.
    std::ofstream(dir / "other.json") << "{\"format\": \"something-else\"}";
    const Result bad = granshock::testing::run_command("/usr/bin/python3 " GRANSHOCK_SOURCE_DIR
                                                       "/validation/report/plot_pareto.py " + png.string() + " " +
                                                       (dir / "other.json").string());
    EXPECT_NE(bad.code, 0);
    EXPECT_NE(bad.out.find("not a `granshock bench continuum --json` file"), std::string::npos) << bad.out;
}

} // namespace
