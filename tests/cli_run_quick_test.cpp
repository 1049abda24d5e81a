// The main job's smoke version end to end: `granshock run --quick` runs both engines on both default
// scenes and writes a report whose metrics.json parses, holds every comparison and the run-time-against-
// error points, and whose page and figures (the Theta, w and benchmark figures among them) exist.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "cli_run_command.hpp"
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include "scratch_dir.hpp"

namespace fs = std::filesystem;

TEST(CliRun, QuickMainJobWritesACompleteReport) {
    const fs::path dir = granshock::testing::scratch_dir("granshock_run_quick");
    fs::remove_all(dir);
    const auto r = granshock::testing::run_granshock("run --quick -o " + dir.string());
    const std::string& out = r.out;
    ASSERT_EQ(r.code, 0) << out;
    EXPECT_NE(out.find("report: "), std::string::npos) << out; // says where the report is

    ASSERT_TRUE(fs::exists(dir / "index.html"));
    std::ifstream in(dir / "metrics.json");
    const nlohmann::json m = nlohmann::json::parse(in); // throws (fails the test) if it does not parse
    // How to make it again: the job's command line, then every engine run's.
    ASSERT_TRUE(m.contains("reproduce"));
    const auto& cmds = m["reproduce"]["commands"];
    ASSERT_GE(cmds.size(), 6u) << m["reproduce"].dump();
    EXPECT_EQ(cmds[0].get<std::string>(), "granshock run -o " + dir.string() + " -j 2 --quick");
    for (std::size_t i = 1; i < cmds.size(); ++i)
        EXPECT_EQ(cmds[i].get<std::string>().rfind("granshock ", 0), 0u) << cmds[i];
    {   // The quick MD runs average 6 cycles: too few to test stationarity, which the verdict says; the series are drawn.
        std::ifstream pf(dir / "index.html");
        const std::string page((std::istreambuf_iterator<char>(pf)), std::istreambuf_iterator<char>());
        const std::size_t end = page.find("</section>", page.find("<section id=\"verdict\">"));
        EXPECT_NE(page.substr(0, end).find("not shown to be stationary"), std::string::npos);
        EXPECT_NE(page.find("<h2 id=\"series\">Series</h2>"), std::string::npos);
        EXPECT_NE(page.find("<h2 id=\"reproduce\">Reproduce</h2>"), std::string::npos);
        EXPECT_TRUE(fs::exists(dir / "figures" / "series_0.png"));
        EXPECT_TRUE(fs::exists(dir / "figures" / "series_1.png"));
    }
    ASSERT_TRUE(m.contains("inputs"));
    EXPECT_EQ(m["inputs"].size(), 5u); // MD and continuum frictionless; MD and two continuum models frictional
    ASSERT_TRUE(m.contains("comparisons"));
    EXPECT_GE(m["comparisons"].size(), 3u); // MD against each continuum run at least
    for (const char* f : {"profiles_nu.png", "profiles_T.png", "profiles_Theta.png", "profiles_w.png", "spacetime.png",
                          "pressure_com.png", "benchmark.png"})
        EXPECT_GT(fs::file_size(dir / "figures" / f), 10000u) << f;
    // The run-time-against-error points: each MD run (its own error at its wall time, and its law), and each
    // continuum run on two coarser grids against itself (the reference).
    ASSERT_TRUE(m.contains("benchmark"));
    int md_runs = 0, md_law = 0, c_runs = 0, c_refs = 0;
    for (const auto& b : m["benchmark"]) {
        const std::string kind = b["kind"];
        if (b["engine"] == "md") {
            (kind == "run" ? md_runs : md_law)++;
        } else if (kind == "reference") {
            ++c_refs;
            EXPECT_TRUE(b["E_nu"].is_null());
        } else {
            ++c_runs;
        }
        if (kind != "reference") {
            EXPECT_GT(b["E_nu"].get<double>(), 0.0) << b.dump();
            EXPECT_GT(b["wall_seconds"].get<double>(), 0.0) << b.dump();
        }
    }
    EXPECT_EQ(md_runs, 2);      // frictionless and frictional
    EXPECT_GT(md_law, 10);
    EXPECT_EQ(c_refs, 3);       // one per continuum run (frictionless; frictional with two models)
    EXPECT_EQ(c_runs, 6);       // two coarser grids each
    for (const auto& e : fs::directory_iterator(dir / "profiles")) {
        if (e.path().extension() == ".h5") {
            EXPECT_GT(fs::file_size(e.path()), 1000u);
        }
    }
    // A second run into the same directory is refused without --force.
    const std::string again = std::string(GRANSHOCK_BINARY) + " run --quick -o " + dir.string() + " >/dev/null 2>&1";
    const int st2 = std::system(again.c_str());
    EXPECT_TRUE(WIFEXITED(st2) && WEXITSTATUS(st2) == 2);
}
