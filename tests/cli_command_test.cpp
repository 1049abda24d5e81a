// The granshock command as a user meets it: exit codes, one clear error line per problem, no output
// file on bad input, --set, --force, and the check subcommand on real profile files.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cli_run_command.hpp"
#include <sys/wait.h>

#include "shock/profile_io.hpp"
#include "shock/scene.hpp"
#include "scratch_dir.hpp"

using namespace granshock;
namespace fs = std::filesystem;

namespace {

using Result = granshock::testing::CommandResult;
Result run(const std::string& args) { return granshock::testing::run_granshock(args); }

std::string scratch(const std::string& name) {
    fs::path dir = granshock::testing::scratch_dir("granshock_cli");
    fs::create_directories(dir);
    fs::remove_all(dir / name);
    return (dir / name).string();
}

Profile small_profile(const std::string& engine, double shift) {
    Scene s = load_scene("shock-frictionless", {{"sampling.phases", "4"}, {"sampling.z_max", "20.0"}});
    Profile p;
    p.engine = engine;
    p.scene = effective_toml(s);
    p.scene_source = s.source;
    p.granshock_version = GRANSHOCK_VERSION;
    p.phase = phase_grid(s.sampling.phases);
    p.z = z_grid(s);
    p.nu = Field2(p.P(), p.Z(), 0.3);
    p.T = Field2(p.P(), p.Z(), 1.0);
    p.w = Field2(p.P(), p.Z(), 0.0);
    p.nu(2, 3) += shift;
    if (engine == "md") {
        p.nu_err = Field2(p.P(), p.Z(), 0.01);
        p.T_err = Field2(p.P(), p.Z(), 0.05);
        p.w_err = Field2(p.P(), p.Z(), 0.02);
    }
    p.phase_fine = fine_phase_grid(s.sampling.fine_phases);
    p.plate_pressure.assign(p.phase_fine.size(), 1.0);
    p.z_cm.assign(p.P(), 3.0);
    return p;
}

} // namespace

TEST(Cli, HelpForEverySubcommand) {
    for (const char* sub : {"scene", "md", "continuum", "run", "compare", "check", "bench"}) {
        Result r = run(std::string(sub) + " --help");
        EXPECT_EQ(r.code, 0) << sub << ": " << r.out;
        EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
    }
    EXPECT_EQ(run("--help").code, 0);
    EXPECT_EQ(run("").code, 2);          // a subcommand is required
    EXPECT_EQ(run("frobnicate").code, 2);
}

TEST(Cli, ScenePrintsTheEffectiveScene) {
    Result r = run("scene shock-frictional --set drive.gamma=2.5");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("gamma = 2.5"), std::string::npos);
    EXPECT_NE(r.out.find("lid_height"), std::string::npos); // defaults filled in
    // What it prints is itself a valid scene.
    const std::string path = scratch("effective.toml");
    { std::ofstream(path) << r.out; }
    Result again = run("scene " + path);
    EXPECT_EQ(again.code, 0) << again.out;
    EXPECT_EQ(again.out, r.out);
    EXPECT_EQ(run("scene --list").out, "shock-frictional\nshock-frictionless\n");
}

TEST(Cli, BadInputIsExitCodeTwoWithOneLinePerProblem) {
    Result r = run("scene shock-frictional --set grain_grain.e0=1.5 --set drive.gama=3");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("granshock: error: --set grain_grain.e0=1.5: grain_grain.e0 = 1.5: must be a number in [0, 1]"),
              std::string::npos) << r.out;
    EXPECT_NE(r.out.find("granshock: error: --set drive.gama=3: unknown key 'drive.gama' (did you mean 'drive.gamma'?)"),
              std::string::npos) << r.out;
    EXPECT_EQ(run("scene no-such-scene").code, 2);
    EXPECT_EQ(run("scene shock-frictional --set novalue").code, 2);
    EXPECT_EQ(run("check /nonexistent/a.h5 /nonexistent/b.h5").code, 2);
}

TEST(Cli, BadSceneWritesNoOutput) {
    const std::string out = scratch("never.h5");
    for (const char* engine : {"md", "continuum"}) {
        Result r = run(std::string(engine) + " shock-frictional --set grains.count=0 -o " + out);
        EXPECT_EQ(r.code, 2) << r.out;
        EXPECT_NE(r.out.find("grains.count"), std::string::npos) << r.out;
        EXPECT_FALSE(fs::exists(out));
    }
}

TEST(Cli, OutputsAreNeverOverwrittenWithoutForce) {
    const std::string out = scratch("precious.h5");
    { std::ofstream(out) << "precious"; }
    for (const char* engine : {"md", "continuum"}) {
        Result r = run(std::string(engine) + " shock-frictional --quiet -o " + out);
        EXPECT_EQ(r.code, 2) << r.out;
        EXPECT_NE(r.out.find("--force"), std::string::npos) << r.out;
    }
    std::ifstream in(out);
    std::string content;
    in >> content;
    EXPECT_EQ(content, "precious");
}

TEST(Cli, CheckPassesOnIdenticalFilesAndFailsOnAPerturbedOne) {
    const std::string a = scratch("a.h5"), b = scratch("b.h5"), c = scratch("c.h5"), d = scratch("d.h5");
    write_profile(small_profile("md", 0.0), a, false);
    write_profile(small_profile("md", 0.0), b, false);
    write_profile(small_profile("md", 0.2), c, false); // 0.2 = 14 combined standard errors off
    Result same = run("check " + a + " " + b);
    EXPECT_EQ(same.code, 0) << same.out;
    EXPECT_NE(same.out.find("PASS"), std::string::npos);
    Result off = run("check " + c + " " + b);
    EXPECT_EQ(off.code, 1) << off.out;
    EXPECT_NE(off.out.find("FAIL"), std::string::npos);
    EXPECT_NE(off.out.find("nu"), std::string::npos);     // names the worst value
    EXPECT_NE(off.out.find("phase 0.5000"), std::string::npos) << off.out;
    EXPECT_EQ(run("check -k 20 " + c + " " + b).code, 0); // a looser k lets it through
    // Deterministic inputs: relative tolerance.
    write_profile(small_profile("continuum", 1e-9), d, false);
    const std::string e = scratch("e.h5");
    write_profile(small_profile("continuum", 0.0), e, false);
    EXPECT_EQ(run("check " + d + " " + e).code, 0);
    EXPECT_EQ(run("check --rtol 1e-12 --atol 0 " + d + " " + e).code, 1);
    EXPECT_EQ(run("check --rtol 0 --atol 0 " + e + " " + e).code, 0); // identical files pass a zero tolerance
    // Different scenes are not comparable.
    Profile other = small_profile("md", 0.0);
    other.scene = effective_toml(load_scene("shock-frictional", {{"sampling.phases", "4"}, {"sampling.z_max", "20.0"}}));
    const std::string f = scratch("f.h5");
    write_profile(other, f, false);
    Result bad = run("check " + f + " " + b);
    EXPECT_EQ(bad.code, 2) << bad.out;
    EXPECT_NE(bad.out.find("not comparable"), std::string::npos);
}
