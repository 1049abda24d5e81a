// The granshock command as a user meets it: exit codes, one clear error line per problem, no output
// file on bad input, --set, --force, and the check subcommand on real profile files.
#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cli_run_command.hpp"
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "cli/progress.hpp"
#include "shock/profile_io.hpp"
#include "shock/scene.hpp"
#include "scratch_dir.hpp"

using namespace granshock;
namespace fs = std::filesystem;

namespace {

using Result = granshock::testing::CommandResult;
Result run(const std::string& args) { return granshock::testing::run_granshock(args); }

std::string scratch(const std::string& name) { return granshock::testing::scratch_path("granshock_cli", name); }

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
    EXPECT_EQ(run("scene --list").out, "pattern-large-square\npattern-quasi2d-frictional\npattern-quasi2d-frictionless\n"
                                       "pattern-square-frictional\npattern-square-frictionless\nshock-frictional\nshock-frictionless\n");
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

namespace {

// How many lines of `out` start with `prefix`.
std::size_t lines_starting(const std::string& out, const std::string& prefix) {
    std::size_t n = 0;
    for (std::size_t p = 0; p < out.size();) {
        const std::size_t e = std::min(out.find('\n', p), out.size());
        if (out.compare(p, prefix.size(), prefix) == 0) ++n;
        p = e + 1;
    }
    return n;
}

// The small scene of the reliability probes (300 grains, 6 x 6, 1 + N cycles, 10 phases).
std::string small_scene_file(const std::string& name) {
    const std::string path = scratch(name);
    std::ofstream(path) << "name = \"b\"\n[grains]\ncount = 300\n[box]\nlx = 6.0\nly = 6.0\n[drive]\ngamma = 3.0\n"
                           "fstar = 0.3\n[grain_grain]\ne0 = 0.9\nmu = 0.0\nbeta0 = -1.0\n[grain_wall]\ne0 = 0.9\n"
                           "mu = 0.0\nbeta0 = -1.0\n[sampling]\nphases = 10\nbin_width = 0.5\ntransient_cycles = 1\n"
                           "cycles = 20\n[md]\nseed = 1\n";
    return path;
}

} // namespace

// An unknown subcommand is named as such, with the list of the real ones; no arguments give a usage.
TEST(Cli, AnUnknownSubcommandIsNamedWithTheSubcommandsThereAre) {
    Result r = run("frobnicate");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(lines_starting(r.out, "granshock: error: "), 1u) << r.out;
    EXPECT_NE(r.out.find("unknown subcommand 'frobnicate'"), std::string::npos) << r.out;
    for (const char* sub : {"scene", "md", "continuum", "run", "compare", "check", "bench"})
        EXPECT_NE(r.out.find(sub), std::string::npos) << sub << ": " << r.out;
    Result typo = run("chek a.h5 b.h5");
    EXPECT_EQ(typo.code, 2);
    EXPECT_NE(typo.out.find("did you mean 'check'"), std::string::npos) << typo.out;
    Result none = run("");
    EXPECT_EQ(none.code, 2);
    EXPECT_NE(none.out.find("usage: granshock SUBCOMMAND"), std::string::npos) << none.out;
    EXPECT_NE(none.out.find("continuum"), std::string::npos) << none.out;
    Result opt = run("--bogus");
    EXPECT_EQ(opt.code, 2);
    EXPECT_NE(opt.out.find("unknown option '--bogus'"), std::string::npos) << opt.out;
}

// A result that cannot be written (a full disk) is an error, not exit code 0 with nothing printed.
TEST(Cli, AResultThatCannotBeWrittenIsAnError) {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
    const std::string g = GRANSHOCK_BINARY;
    for (const std::string args : {"scene shock-frictional", "scene --list", "--help"}) {
        // stdout to /dev/full, stderr to the test.
        Result r = granshock::testing::run_command("{ " + g + " " + args + " >/dev/full; }");
        EXPECT_EQ(r.code, 1) << args << ": " << r.out;
        EXPECT_NE(r.out.find("cannot write the output: No space left on device"), std::string::npos) << args << ": " << r.out;
    }
    const std::string a = scratch("full_a.h5");
    write_profile(small_profile("md", 0.0), a, false);
    Result c = granshock::testing::run_command("{ " + g + " check " + a + " " + a + " >/dev/full; }");
    EXPECT_EQ(c.code, 1) << c.out;
    EXPECT_NE(c.out.find("cannot write the output"), std::string::npos) << c.out;
}

TEST(Cli, CheckOnADirectorySaysItIsADirectory) {
    const std::string dir = scratch("a_directory.h5");
    fs::create_directories(dir);
    Result r = run("check " + dir + " " + dir);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("is a directory"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("no such file"), std::string::npos) << r.out;
    Result missing = run("check " + dir + "/absent.h5 " + dir);
    EXPECT_EQ(missing.code, 2);
    EXPECT_NE(missing.out.find("absent.h5: no such file"), std::string::npos) << missing.out;
}

// The checkpoint is the output path with .ckpt appended (run.h5.ckpt), as the help says.
TEST(Cli, MdHelpNamesTheCheckpointItWrites) {
    Result r = run("md --help");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(r.out.find("OUT.ckpt"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("run.h5.ckpt"), std::string::npos) << r.out;
}

// An MD file against a continuum file of the same scene is no regression check: not comparable (exit
// 2), naming each file's engine, whichever way round.
TEST(Cli, CheckRefusesFilesOfDifferentEngines) {
    const std::string m = scratch("engine_md.h5"), c = scratch("engine_continuum.h5");
    write_profile(small_profile("md", 0.0), m, false);
    write_profile(small_profile("continuum", 0.0), c, false);
    for (const auto& [x, y] : {std::pair{m, c}, std::pair{c, m}}) {
        Result r = run("check " + x + " " + y);
        EXPECT_EQ(r.code, 2) << r.out;
        EXPECT_EQ(lines_starting(r.out, "granshock: error: "), 1u) << r.out;
        EXPECT_NE(r.out.find("not comparable"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("an MD run"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("a continuum run"), std::string::npos) << r.out;
        EXPECT_EQ(r.out.find("PASS"), std::string::npos) << r.out;
        EXPECT_EQ(r.out.find("FAIL"), std::string::npos) << r.out;
    }
}

// Two real MD runs that differ only in md.seed are the same scene with independent noise: compared
// by the statistical rule (here they agree), not refused as different scenes.
TEST(Cli, CheckComparesMdRunsOfDifferentSeedsStatistically) {
    const std::string scene = small_scene_file("seeds.toml");
    const std::string s1 = scratch("seed1.h5"), s2 = scratch("seed2.h5");
    ASSERT_EQ(run("md " + scene + " -q -o " + s1).code, 0);
    ASSERT_EQ(run("md " + scene + " -q -o " + s2 + " --set md.seed=2").code, 0);
    Result r = run("check " + s2 + " " + s1);
    EXPECT_TRUE(r.code == 0 || r.code == 1) << r.out; // comparable: pass or fail, never exit 2
    EXPECT_EQ(r.out.find("not comparable"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.rfind("statistical check of ", 0), 0u) << r.out;
    // A physical difference is still a different scene.
    const std::string s3 = scratch("gamma.h5");
    ASSERT_EQ(run("md " + scene + " -q -o " + s3 + " --set md.seed=2 --set drive.gamma=2.5").code, 0);
    Result bad = run("check " + s3 + " " + s1);
    EXPECT_EQ(bad.code, 2) << bad.out;
    EXPECT_NE(bad.out.find("different scenes"), std::string::npos) << bad.out;
}

// Under mpiexec -n 2 a refused input is said once (by rank 0), whether it is refused before MPI
// starts (a bad scene) or after (a checkpoint of another replica count), and every rank exits 2.
TEST(Cli, ErrorsUnderMpiexecArePrintedOnce) {
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    if (granshock::testing::run_command("command -v mpiexec").code != 0) GTEST_SKIP() << "no mpiexec";
    const std::string scene = small_scene_file("mpi.toml");
    const std::string mpi = "mpiexec --oversubscribe -n 2 " + std::string(GRANSHOCK_BINARY);
    const std::string out = scratch("mpi_never.h5");
    Result r = granshock::testing::run_command(mpi + " md " + scene + " -q -o " + out + " --set grains.count=0");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(lines_starting(r.out, "granshock: error: "), 1u) << r.out;
    EXPECT_NE(r.out.find("grains.count"), std::string::npos) << r.out;
    Result u = granshock::testing::run_command(mpi + " frobnicate");
    EXPECT_EQ(u.code, 2) << u.out;
    EXPECT_EQ(lines_starting(u.out, "granshock: error: "), 1u) << u.out;
    // A one-replica checkpoint resumed by two ranks: refused once MPI runs.
    const std::string first = scratch("mpi_one.h5");
    ASSERT_EQ(run("md " + scene + " -q --set sampling.cycles=2 --checkpoint-every 1 -o " + first).code, 0);
    Result c = granshock::testing::run_command(mpi + " md " + scene + " -q --set sampling.cycles=2 --resume " + first +
                                               ".ckpt -o " + out);
    EXPECT_EQ(c.code, 2) << c.out;
    EXPECT_EQ(lines_starting(c.out, "granshock: error: "), 1u) << c.out;
    EXPECT_NE(c.out.find("holds 1 replica"), std::string::npos) << c.out;
    EXPECT_FALSE(fs::exists(out));
}

// The progress bar's ETA: none ("?") until 5 % of the run and 10 s have passed, then the rest at the
// rate so far.
TEST(Cli, ProgressEtaWaitsForEnoughOfTheRun) {
    using granshock::cli::eta_text;
    EXPECT_EQ(eta_text(0.0, 0.0), "?");
    EXPECT_EQ(eta_text(0.01, 100.0), "?"); // 1 % done: the first cycles say little about the rest
    EXPECT_EQ(eta_text(0.5, 3.0), "?");    // 3 s: too short to trust a rate
    EXPECT_EQ(eta_text(0.5, 20.0), "0:20");
    EXPECT_EQ(eta_text(0.05, 10.0), "3:10");
    EXPECT_EQ(eta_text(0.1, 3600.0), "9:00:00");
    EXPECT_EQ(eta_text(1.0, 1.0), "0:00"); // done
}

// --json: the run's statistics and check's outcome, machine-readable; the path is checked before the run.
TEST(Cli, JsonStatisticsOfARunAndACheck) {
    const std::string dir = scratch("json");
    fs::create_directories(dir);
    const std::string small = " --set grains.count=300 --set box.lx=6.0 --set box.ly=6.0 --set sampling.phases=10 "
                              "--set sampling.transient_cycles=1 --set sampling.cycles=2 -q";
    const std::string out = dir + "/c.h5", js = dir + "/c.json";
    Result r = run("continuum shock-frictionless" + small + " -o " + out + " --json " + js);
    ASSERT_EQ(r.code, 0) << r.out;
    std::ifstream in(js);
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j["format"], "granshock-run-statistics");
    EXPECT_EQ(j["engine"], "continuum");
    const Profile p = read_profile(out);
    ASSERT_FALSE(p.stats.empty());
    for (const auto& [k, v] : p.stats)
        if (std::isfinite(v)) {
            EXPECT_EQ(j["stats"][k].get<double>(), v) << k;
        }
    // check --json.
    const std::string cj = dir + "/check.json";
    r = run("check " + out + " " + out + " --json " + cj);
    ASSERT_EQ(r.code, 0) << r.out;
    std::ifstream cin(cj);
    const auto c = nlohmann::json::parse(cin);
    EXPECT_TRUE(c["passed"].get<bool>());
    EXPECT_GT(c["compared"].get<long>(), 0);
    // A JSON path that cannot be written is refused before the run: no profile appears.
    r = run("continuum shock-frictionless" + small + " -o " + dir + "/d.h5 --json /proc/granshock-x.json");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_FALSE(fs::exists(dir + "/d.h5"));
}
