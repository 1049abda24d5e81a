// The main job's smoke version end to end: `granshock run --quick` runs both engines on both default
// scenes and writes a report whose metrics.json parses, holds every comparison, and whose page and
// figures exist.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

namespace fs = std::filesystem;

TEST(CliRun, QuickMainJobWritesACompleteReport) {
    const fs::path dir = fs::path(::testing::TempDir()) / "granshock_run_quick";
    fs::remove_all(dir);
    const std::string cmd = std::string(GRANSHOCK_BINARY) + " run --quick -o " + dir.string() + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    std::array<char, 4096> buf{};
    for (std::size_t n; (n = fread(buf.data(), 1, buf.size(), p)) > 0;) out.append(buf.data(), n);
    const int status = pclose(p);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
    EXPECT_NE(out.find("report: "), std::string::npos) << out; // says where the report is

    ASSERT_TRUE(fs::exists(dir / "index.html"));
    std::ifstream in(dir / "metrics.json");
    const nlohmann::json m = nlohmann::json::parse(in); // throws (fails the test) if it does not parse
    ASSERT_TRUE(m.contains("inputs"));
    EXPECT_EQ(m["inputs"].size(), 5u); // MD and continuum frictionless; MD and two continuum models frictional
    ASSERT_TRUE(m.contains("comparisons"));
    EXPECT_GE(m["comparisons"].size(), 3u); // MD against each continuum run at least
    for (const char* f : {"profiles_nu.png", "profiles_T.png", "spacetime.png", "pressure_com.png"})
        EXPECT_GT(fs::file_size(dir / "figures" / f), 10000u) << f;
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
