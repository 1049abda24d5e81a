// Scene parsing: the embedded scenes, every class of bad input, overrides, and the effective-scene
// round trip.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "shock/scene.hpp"
#include "scratch_dir.hpp"

using namespace granshock;

namespace {

const std::string kBase = R"(name = "t"
[grains]
count = 100
[box]
lx = 5.0
ly = 5.0
[drive]
gamma = 3.0
fstar = 0.3
[grain_grain]
e0 = 0.9
mu = 0.5
beta0 = 0.35
[grain_wall]
e0 = 0.8
mu = 0.2
beta0 = 0.1
[sampling]
phases = 8
bin_width = 0.5
transient_cycles = 2
cycles = 4
[md]
seed = 7
)";

// Replace the first line that starts with `key =` in the base text.
std::string with(const std::string& key, const std::string& value, std::string text = kBase) {
    text = "\n" + text; // so the first line is found like the others
    auto pos = text.find("\n" + key + " =");
    if (pos == std::string::npos) throw std::logic_error("no key " + key);
    auto end = text.find('\n', pos + 1);
    text.replace(pos + 1, end - pos - 1, key + " = " + value);
    return text.substr(1);
}
std::string without(const std::string& key, std::string text = kBase) {
    auto pos = text.find("\n" + key + " =");
    auto end = text.find('\n', pos + 1);
    text.erase(pos + 1, end - pos);
    return text;
}

// Expect exactly one error line that mentions every fragment.
void expect_error(const std::string& text, std::initializer_list<std::string> fragments,
                  const std::vector<std::pair<std::string, std::string>>& ov = {}) {
    try {
        parse_scene(text, "test.toml", ov);
        FAIL() << "accepted a bad scene";
    } catch (const SceneError& e) {
        std::string msg = e.what();
        EXPECT_EQ(msg.find('\n'), std::string::npos) << "more than one error line: " << msg;
        for (const auto& f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
    }
}

} // namespace

TEST(Scene, EmbeddedDefaultsAreTheMossScenes) {
    ASSERT_EQ(embedded_scene_names().size(), 7u); // the two shock scenes and the five pattern scenes
    for (const char* name : {"shock-frictionless", "shock-frictional"}) {
        Scene s = load_scene(name);
        EXPECT_EQ(s.grains, 3938);
        EXPECT_DOUBLE_EQ(s.lx, 20.0);
        EXPECT_DOUBLE_EQ(s.ly, 20.0);
        EXPECT_DOUBLE_EQ(s.drive.gamma, 3.0);
        EXPECT_DOUBLE_EQ(s.drive.fstar, 0.3);
        EXPECT_DOUBLE_EQ(s.grain_grain.e0, 0.9);
        EXPECT_DOUBLE_EQ(s.grain_wall.e0, 0.9);
        EXPECT_EQ(s.sidewalls, Sidewalls::none);
    }
    Scene smooth = load_scene("shock-frictionless"), rough = load_scene("shock-frictional");
    EXPECT_TRUE(smooth.frictionless());
    EXPECT_EQ(smooth.continuum.friction, "none");
    EXPECT_FALSE(rough.frictionless());
    EXPECT_DOUBLE_EQ(rough.grain_grain.mu, 0.5);
    EXPECT_DOUBLE_EQ(rough.grain_grain.beta0, 0.35);
    EXPECT_DOUBLE_EQ(rough.grain_wall.mu, 0.5);
    EXPECT_DOUBLE_EQ(rough.grain_wall.beta0, 0.35);
    EXPECT_EQ(rough.continuum.friction, "effective-restitution");
}

TEST(Scene, EmbeddedPatternScenesAreTheIssuesLayers) {
    struct Want { const char* name; int grains; double lx, ly, fstar; bool friction; };
    const Want want[] = {
        {"pattern-quasi2d-frictional", 8900, 200, 10, 0.3, true},  {"pattern-quasi2d-frictionless", 8900, 200, 10, 0.3, false},
        {"pattern-square-frictional", 65500, 100, 100, 0.27, true}, {"pattern-square-frictionless", 65500, 100, 100, 0.27, false},
        {"pattern-large-square", 181390, 200, 200, 0.27, true},
    };
    for (const auto& w : want) {
        const Scene s = load_scene(w.name);
        EXPECT_EQ(s.grains, w.grains) << w.name;
        EXPECT_DOUBLE_EQ(s.lx, w.lx);
        EXPECT_DOUBLE_EQ(s.ly, w.ly);
        EXPECT_DOUBLE_EQ(s.drive.gamma, 3.0);
        EXPECT_DOUBLE_EQ(s.drive.fstar, w.fstar);
        EXPECT_EQ(s.sidewalls, Sidewalls::none);
        for (const CollisionParams* c : {&s.grain_grain, &s.grain_wall}) {
            EXPECT_DOUBLE_EQ(c->e0, 0.7) << w.name;
            EXPECT_DOUBLE_EQ(c->mu, w.friction ? 0.5 : 0.0) << w.name;
            EXPECT_DOUBLE_EQ(c->beta0, w.friction ? 0.35 : -1.0) << w.name;
        }
        EXPECT_EQ(s.frictionless(), !w.friction);
    }
}

TEST(Scene, DriveIsDerivedConsistently) {
    Scene s = parse_scene(kBase, "t");
    const double H = 100.0 / 25.0;
    EXPECT_DOUBLE_EQ(s.depth(), H);
    EXPECT_NEAR(s.drive.frequency, 0.3 / std::sqrt(H), 1e-15);
    const double w = 2 * std::numbers::pi * s.drive.frequency;
    EXPECT_NEAR(s.drive.amplitude * w * w, 3.0, 1e-13);
    EXPECT_NEAR(s.drive.plate_z(0.0), 0.0, 1e-15);
    EXPECT_NEAR(s.drive.plate_z(0.5 * s.drive.period()), 2 * s.drive.amplitude, 1e-12);
    EXPECT_NEAR(s.drive.plate_a(0.0), 3.0, 1e-15);

    // The other pair gives the same drive.
    std::string ap = without("gamma", without("fstar"));
    ap.replace(ap.find("[drive]"), 7, "[drive]\namplitude = " + fmt::format("{}", s.drive.amplitude) + "\nfrequency = " +
                                         fmt::format("{}", s.drive.frequency));
    Scene t = parse_scene(ap, "t");
    EXPECT_FALSE(t.drive.given_as_gamma_fstar);
    EXPECT_NEAR(t.drive.gamma, 3.0, 1e-12);
    EXPECT_NEAR(t.drive.fstar, 0.3, 1e-12);
}

TEST(Scene, DefaultsAreFilledIn) {
    Scene s = parse_scene(kBase, "t");
    EXPECT_EQ(s.sidewalls, Sidewalls::none);
    EXPECT_EQ(s.sampling.fine_phases, 200);
    EXPECT_NEAR(s.sampling.z_max, 2 * s.drive.amplitude + 6 * s.depth() + 10, 1e-12);
    EXPECT_EQ(s.sampling.bins(), static_cast<int>(std::ceil(s.sampling.z_max / 0.5)));
    EXPECT_EQ(s.md.blocks, 4); // min(10, cycles)
    EXPECT_EQ(s.continuum.closure, "bougie");
    EXPECT_EQ(s.continuum.friction, "effective-restitution"); // grains are frictional
    EXPECT_GE(s.continuum.lid_height, 60.0);
    EXPECT_EQ(s.continuum.grid, "adapted");
    EXPECT_EQ(s.continuum.limiter, "vanleer");
    EXPECT_EQ(s.continuum.max_order, 5);
    EXPECT_EQ(s.source, kBase);
}

TEST(Scene, EffectiveSceneRoundTrips) {
    for (const std::string& text : {kBase, *embedded_scene_text("shock-frictional")}) {
        Scene a = parse_scene(text, "a", {{"md.tc", "1e-4"}, {"box.sidewalls", "xy"}});
        std::string eff = effective_toml(a);
        Scene b = parse_scene(eff, "b");
        EXPECT_EQ(effective_toml(b), eff);
        EXPECT_EQ(b.drive.amplitude, a.drive.amplitude); // bitwise: shortest round-trip printing
        EXPECT_EQ(b.sampling.z_max, a.sampling.z_max);
        EXPECT_EQ(b.sidewalls, Sidewalls::xy);
    }
}

TEST(Scene, OverridesApplyInOrder) {
    Scene s = parse_scene(kBase, "t", {{"drive.gamma", "2.5"}, {"box.sidewalls", "x"}, {"md.check", "true"},
                                       {"name", "\"renamed\""}, {"drive.gamma", "2.75"}, {"continuum.closure", "enskog"}});
    EXPECT_DOUBLE_EQ(s.drive.gamma, 2.75);
    EXPECT_EQ(s.sidewalls, Sidewalls::x);
    EXPECT_TRUE(s.md.check);
    EXPECT_EQ(s.name, "renamed");
    EXPECT_EQ(s.continuum.closure, "enskog");
    EXPECT_EQ(s.overrides.size(), 6u);
    // An integer given where a number is expected is fine.
    EXPECT_DOUBLE_EQ(parse_scene(kBase, "t", {{"box.lx", "6"}}).lx, 6.0);
    EXPECT_EQ(parse_override("a.b=c=d"), (std::pair<std::string, std::string>{"a.b", "c=d"}));
    EXPECT_THROW(parse_override("novalue"), SceneError);
    EXPECT_THROW(parse_override("=3"), SceneError);
}

TEST(Scene, BadOverridesNameTheOverride) {
    expect_error(kBase, {"--set drive.gamma=-1", "drive.gamma", "-1", "[0.001, 100]"}, {{"drive.gamma", "-1"}});
    expect_error(kBase, {"--set grain_grain.mu=abc", "grain_grain.mu", "\"abc\"", "a number"}, {{"grain_grain.mu", "abc"}});
    expect_error(kBase, {"drive.gama", "did you mean 'drive.gamma'"}, {{"drive.gama", "3"}});
    expect_error(kBase, {"malformed key"}, {{"drive..gamma", "3"}});
    expect_error(kBase, {"'name' is not a table"}, {{"name.x", "3"}});
}

TEST(Scene, EachBadValueGetsOneClearLine) {
    expect_error(with("e0", "1.5"), {"grain_grain.e0", "1.5", "[0, 1]"});
    expect_error(with("e0", "-0.1"), {"grain_grain.e0", "-0.1", "[0, 1]"});
    expect_error(with("mu", "-0.5"), {"grain_grain.mu", "-0.5", "[0, 100]"});
    expect_error(with("beta0", "1.2"), {"grain_grain.beta0", "1.2", "[-1, 1]"});
    expect_error(with("beta0", "-1.01"), {"grain_grain.beta0", "-1.01", "[-1, 1]"});
    expect_error(with("count", "0"), {"grains.count", "0", "from 1"});
    expect_error(with("count", "-5"), {"grains.count", "-5"});
    expect_error(with("count", "100.5"), {"grains.count", "100.5", "an integer"});
    expect_error(with("gamma", "0.0"), {"drive.gamma", "0.0", "[0.001, 100]"});
    expect_error(with("gamma", "-3"), {"drive.gamma", "-3"});
    expect_error(with("gamma", "\"three\""), {"drive.gamma", "\"three\"", "must be a number"});
    expect_error(with("gamma", "nan"), {"drive.gamma", "nan"});
    expect_error(with("gamma", "inf"), {"drive.gamma", "inf"});
    expect_error(with("fstar", "true"), {"drive.fstar", "true", "a number"});
    expect_error(with("lx", "0.5"), {"box.lx", "0.5", "[1, 1e6]"});
    expect_error(with("phases", "0"), {"sampling.phases", "0"});
    expect_error(with("bin_width", "0"), {"sampling.bin_width", "> 0"});
    expect_error(with("cycles", "0"), {"sampling.cycles", "0"});
    expect_error(with("transient_cycles", "-1"), {"sampling.transient_cycles", "-1"});
    expect_error(with("seed", "-1"), {"md.seed", "-1"});
    expect_error(with("name", "\"\""), {"name", "non-empty"});
    expect_error(with("name", "3"), {"name", "a string"});
}

// The name names output files (the main job's profiles): a path, a hidden name or an odd character in it
// could write outside the report, so only plain file names pass.
TEST(Scene, TheNameIsAPlainFileName) {
    for (const char* bad : {"\"../../escaped\"", "\"/etc/passwd\"", "\"a/b\"", "\".hidden\"", "\"..\"", "\"a b\"",
                            "\"-dash-first\"", "\"tab\\there\"", "\"\\u00e9t\u00e9\""})
        expect_error(with("name", bad), {"name", "letters, digits"});
    expect_error(with("name", "\"" + std::string(101, 'n') + "\""), {"name", "at most 100"});
    for (const char* good : {"shock-frictionless", "b", "Gamma2.5_f0.3+mu0.5", "1998-run"})
        EXPECT_EQ(parse_scene(with("name", std::string("\"") + good + "\""), "t").name, good);
    EXPECT_EQ(parse_scene(kBase, "t", {{"name", "\"ok-name\""}}).name, "ok-name");
    EXPECT_THROW(parse_scene(kBase, "t", {{"name", "\"../x\""}}), SceneError);
}

TEST(Scene, BoxTooSmallForN) {
    expect_error(with("count", "100000"), {"too small", "grains.count = 100000", "depth"});
}

TEST(Scene, DrivePairs) {
    expect_error(without("gamma", without("fstar")), {"[drive]", "exactly one pair"});
    expect_error(without("fstar"), {"gamma without fstar"});
    std::string both = kBase;
    both.replace(both.find("[drive]"), 7, "[drive]\namplitude = 1.0\nfrequency = 0.1");
    expect_error(both, {"both", "exactly one pair"});
    std::string half = without("gamma", without("fstar"));
    half.replace(half.find("[drive]"), 7, "[drive]\namplitude = 1.0");
    expect_error(half, {"amplitude without frequency"});
}

TEST(Scene, MissingAndUnknownKeys) {
    expect_error(without("e0"), {"missing required key 'grain_grain.e0'"});
    expect_error(without("seed"), {"missing required key 'md.seed'"});
    expect_error(kBase + "colour = \"red\"\n", {"unknown key 'md.colour'"}); // lands in [md]
    expect_error(kBase + "[grain_gran]\ne0 = 0.9\n", {"unknown key 'grain_gran.e0'", "did you mean 'grain_grain.e0'"});
    expect_error(with("seed", "7\nsede = 8"), {"unknown key 'md.sede'"});
    expect_error(kBase + "[continuum]\nclosure = \"nope\"\n", {"continuum.closure", "\"nope\"", "\"bougie\""});
    expect_error(kBase + "[box.extra]\nx = 1\n", {"box.extra"});
}

TEST(Scene, SeveralProblemsAreSeveralLines) {
    try {
        parse_scene(with("e0", "2", with("mu", "-1")), "t");
        FAIL();
    } catch (const SceneError& e) {
        std::string m = e.what();
        EXPECT_NE(m.find("grain_grain.e0"), std::string::npos);
        EXPECT_NE(m.find("grain_grain.mu"), std::string::npos);
        EXPECT_EQ(std::count(m.begin(), m.end(), '\n'), 1);
    }
}

TEST(Scene, NotTomlIsOneClearError) {
    expect_error("name = \n", {"test.toml:1", "not valid TOML"});
    expect_error(std::string("name = \"a\0b\"", 12), {"NUL"});
    expect_error("[[[", {"not valid TOML"});
}

TEST(Scene, CrossKeyRules) {
    expect_error(kBase + "blocks = 5\n", {"md.blocks = 5", "at most sampling.cycles = 4"});
    expect_error(kBase + "[continuum]\nlid_height = 5.0\n", {"continuum.lid_height = 5", "at least"});
    expect_error(kBase + "[continuum]\nmax_order = 6\n", {"continuum.max_order = 6", "from 1 to 5"});
    expect_error(kBase + "[continuum]\nintegrator = \"petsc\"\nmax_order = 2\n",
                 {"continuum.max_order", "sundials integrator only", "petsc"});
    EXPECT_EQ(parse_scene(kBase + "[continuum]\nmax_order = 2\n", "t").continuum.max_order, 2);
    expect_error(kBase + "[continuum]\nexplicit_scheme = \"euler\"\n",
                 {"continuum.explicit_scheme", "explicit integrator only", "sundials"});
    expect_error(kBase + "[continuum]\nintegrator = \"explicit\"\nexplicit_scheme = \"rk4\"\n",
                 {"continuum.explicit_scheme", "rk4", "ssprk3"});
    {
        const Scene e = parse_scene(kBase + "[continuum]\nintegrator = \"explicit\"\nexplicit_scheme = \"euler\"\n", "t");
        EXPECT_EQ(e.continuum.explicit_scheme, "euler");
        EXPECT_NE(effective_toml(e).find("explicit_scheme = \"euler\""), std::string::npos);
    }
    // A sampled range that ends below the plate's top (+ one diameter) would hold no grain at that phase.
    const Scene ok = parse_scene(kBase, "test.toml");
    const double top = 2.0 * ok.drive.amplitude + 1.0;
    expect_error(with("bin_width", "0.5\nz_max = 0.1"), {"sampling.z_max = 0.1", "2A + 1", "highest point"});
    expect_error(with("bin_width", "0.5\nz_max = " + std::to_string(top * 0.999)), {"sampling.z_max", "2A + 1"});
    EXPECT_NO_THROW(parse_scene(with("bin_width", "0.5\nz_max = " + std::to_string(top * 1.01)), "test.toml"));
    // An absurd drive is refused as such, not blamed on the bins its default range would need.
    expect_error(with("fstar", "1e-9"), {"drive.fstar = 1e-9", "[0.01, 100]"});
    // A drive in range whose default range still needs too many bins: the message says where z_max comes from.
    expect_error(with("bin_width", "0.00001"), {"sampling.bin_width = 0.00001", "10^6 bins", "plate amplitude A", "drive"});
}

TEST(Scene, LoadsFilesAndRejectsMissingOnes) {
    const std::string path = (granshock::testing::scratch_dir("granshock_scene_test") / "scene_test.toml").string();
    { std::ofstream(path) << kBase; }
    EXPECT_EQ(load_scene(path).name, "t");
    EXPECT_THROW(load_scene("/nonexistent/scene.toml"), SceneError);
    try {
        load_scene("no-such-scene");
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("shock-frictional"), std::string::npos); // lists what exists
    }
}

namespace {

// load_scene(path) in a child process held to 1 GiB of address space and 30 s, so that a reader that
// blocks on a FIFO or reads /dev/zero without end fails the test instead of the machine. Returns
// "SceneError: <message>", or what else happened.
std::string load_bounded(const std::string& path) {
    int fds[2];
    if (::pipe(fds) != 0) return "pipe failed";
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::close(fds[0]);
        const rlimit r{1ul << 30, 1ul << 30};
        ::setrlimit(RLIMIT_AS, &r);
        ::alarm(30);
        std::string out;
        try {
            load_scene(path);
            out = "accepted";
        } catch (const SceneError& e) {
            out = std::string("SceneError: ") + e.what();
        } catch (const std::exception& e) {
            out = std::string("other exception: ") + e.what();
        }
        [[maybe_unused]] const ssize_t w = ::write(fds[1], out.data(), out.size());
        ::_exit(0);
    }
    ::close(fds[1]);
    std::string msg;
    char buf[4096];
    ssize_t n;
    while ((n = ::read(fds[0], buf, sizeof buf)) > 0) msg.append(buf, static_cast<std::size_t>(n));
    ::close(fds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFSIGNALED(status)) msg += fmt::format(" (child killed by signal {})", WTERMSIG(status));
    return msg;
}

void expect_refused_file(const std::string& path, std::initializer_list<std::string> fragments) {
    const std::string m = load_bounded(path);
    EXPECT_EQ(m.rfind("SceneError: ", 0), 0u) << path << ": " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    for (const auto& f : fragments) EXPECT_NE(m.find(f), std::string::npos) << "'" << f << "' not in: " << m;
}

// The message of the SceneError parse_scene throws (all its lines), or "" if it accepts.
std::string error_of(const std::string& text, const std::vector<std::pair<std::string, std::string>>& ov = {}) {
    try {
        parse_scene(text, "test.toml", ov);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

} // namespace

// Only a regular file of at most 1 MiB is a scene, and the type and size are checked before reading:
// /dev/zero once grew the process to 24 GB, a 3 GB sparse file took 7.4 GB, and a FIFO blocks on open.
TEST(Scene, OnlySmallRegularFilesAreRead) {
    const auto dir = granshock::testing::scratch_dir("granshock_scene_files");
    expect_refused_file("/dev/zero", {"/dev/zero", "character device", "regular file"});
    const std::string fifo = (dir / "fifo.toml").string();
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    expect_refused_file(fifo, {"fifo.toml", "FIFO"});
    std::filesystem::create_directory(dir / "adir.toml");
    expect_refused_file((dir / "adir.toml").string(), {"adir.toml", "directory"});
    std::filesystem::create_symlink("/dev/zero", dir / "zero.toml");
    expect_refused_file((dir / "zero.toml").string(), {"zero.toml", "character device"});
    // A 2 GB sparse file (no disk used): refused by its size, without reading it.
    const std::string sparse = (dir / "sparse.toml").string();
    { std::ofstream(sparse) << kBase; }
    std::filesystem::resize_file(sparse, 2ull << 30);
    const auto t0 = std::chrono::steady_clock::now();
    expect_refused_file(sparse, {"sparse.toml", "2.14748e+09 bytes", "at most 1 MiB"});
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
    // The limit is exact: 1 MiB loads, one byte more does not.
    const std::string at_limit = (dir / "at_limit.toml").string(), over = (dir / "over.toml").string();
    std::string text = kBase + "# " + std::string((1u << 20) - kBase.size() - 3, 'x') + "\n";
    ASSERT_EQ(text.size(), 1u << 20);
    { std::ofstream(at_limit, std::ios::binary) << text; }
    EXPECT_EQ(load_bounded(at_limit), "accepted");
    { std::ofstream(over, std::ios::binary) << text << "\n"; }
    expect_refused_file(over, {"over.toml", "1.04858e+06 bytes", "at most 1 MiB"});
}

// Every drive the scene accepts is one both engines can run: Gamma and f* in documented ranges (also
// when the other pair is given), the plate amplitude at most 1e4 diameters, every derived value finite
// and positive. f* = 1e308 used to pass as "amplitude 0.0" and stop md with "plate_time: non-finite
// input", continuum with CVODE's "hmin > hmax".
TEST(Scene, TheDriveIsOneTheEnginesCanRun) {
    expect_error(kBase, {"--set drive.fstar=1e308", "drive.fstar = 1e308", "[0.01, 100]"}, {{"drive.fstar", "1e308"}});
    expect_error(kBase, {"drive.fstar = 0.009", "[0.01, 100]"}, {{"drive.fstar", "0.009"}});
    expect_error(kBase, {"drive.fstar = 101", "[0.01, 100]"}, {{"drive.fstar", "101"}});
    expect_error(kBase, {"drive.gamma = 1e300", "[0.001, 100]"}, {{"drive.gamma", "1e300"}});
    expect_error(kBase, {"drive.gamma = 0.0009", "[0.001, 100]"}, {{"drive.gamma", "0.0009"}});
    expect_error(kBase, {"drive.gamma = 100.5", "[0.001, 100]"}, {{"drive.gamma", "100.5"}});
    // Gamma = 1e6 and f* = 1e-6 are the drive's fault, not sampling.bin_width's.
    for (auto [k, v] : {std::pair{"drive.gamma", "1e6"}, std::pair{"drive.fstar", "1e-6"}}) {
        const std::string m = error_of(kBase, {{k, v}});
        EXPECT_NE(m.find(std::string(k) + " = " + v), std::string::npos) << m;
        EXPECT_EQ(m.find("bin_width"), std::string::npos) << m;
    }
    // The amplitude: Gamma H / (2 pi f*)^2 at most 1e4 (H = 4 here: Gamma = 100, f* = 0.01 gives 1.01e5).
    expect_error(kBase, {"drive.gamma = 100", "drive.fstar = 0.01", "amplitude A", "101321", "at most 10000"},
                 {{"drive.gamma", "100"}, {"drive.fstar", "0.01"}});
    // The other pair: its Gamma and f* must be in range too, and the amplitude at most 1e4.
    const std::string ap = [] {
        std::string t = without("gamma", without("fstar"));
        t.replace(t.find("[drive]"), 7, "[drive]\namplitude = 1.0\nfrequency = 0.2");
        return t;
    }();
    EXPECT_NO_THROW(parse_scene(ap, "t"));
    expect_error(ap, {"--set drive.frequency=1e308", "drive.amplitude = 1.0", "drive.frequency = 1e308",
                      "Gamma = A (2 pi f)^2 / g = inf must be in [0.001, 100]", "f* = f sqrt(H / g) = inf"},
                 {{"drive.frequency", "1e308"}});
    expect_error(ap, {"drive.frequency = 1e-5", "f* = f sqrt(H / g) = 2e-05 (depth H = 4) must be in [0.01, 100]"},
                 {{"drive.frequency", "1e-5"}, {"drive.amplitude", "1e4"}});
    expect_error(ap, {"drive.frequency = 0.5", "Gamma = A (2 pi f)^2 / g = 394.784 must be in [0.001, 100]"},
                 {{"drive.frequency", "0.5"}, {"drive.amplitude", "40"}});
    expect_error(ap, {"drive.amplitude = 1e5", "(0, 10000]"}, {{"drive.amplitude", "1e5"}});
    // The corners of the ranges are accepted, with every derived value finite and positive.
    for (auto [gm, fs] : {std::pair{"0.001", "0.01"}, std::pair{"0.001", "100"}, std::pair{"100", "100"}, std::pair{"3", "0.01"}}) {
        const Scene s = parse_scene(kBase, "t", {{"drive.gamma", gm}, {"drive.fstar", fs}});
        const Drive& d = s.drive;
        for (double v : {d.gamma, d.fstar, d.amplitude, d.frequency, d.omega(), d.period()})
            EXPECT_TRUE(std::isfinite(v) && v > 0) << gm << ", " << fs << ": " << v;
        EXPECT_LE(d.amplitude, 1e4);
    }
}

// The MD engine's box rules (md/engine_config.cpp, md/engine.cpp), checked where the scene is read:
// box.lx = 1.5 used to pass `scene` and stop `md` with "a periodic side must be at least 3 sigma".
TEST(Scene, TheBoxIsOneTheMdEngineCanHold) {
    expect_error(kBase, {"--set box.lx=1.5", "box.lx = 1.5", "at least 3", "box.sidewalls = \"none\""}, {{"box.lx", "1.5"}});
    expect_error(kBase, {"box.ly = 2.999", "at least 3"}, {{"box.ly", "2.999"}});
    EXPECT_NO_THROW(parse_scene(kBase, "t", {{"box.lx", "3"}, {"box.ly", "3"}, {"grains.count", "9"}}));
    // A walled side may be down to 1 diameter: x walls lx only, xy both.
    EXPECT_NO_THROW(parse_scene(kBase, "t", {{"box.lx", "1.5"}, {"box.sidewalls", "x"}}));
    expect_error(kBase, {"box.ly = 1.5", "at least 3", "box.sidewalls = \"x\""}, {{"box.ly", "1.5"}, {"box.sidewalls", "x"}});
    EXPECT_NO_THROW(parse_scene(kBase, "t", {{"box.lx", "1"}, {"box.ly", "1.5"}, {"box.sidewalls", "xy"}, {"grains.count", "1"}}));
    // The cell grid: at most 4e8 cells (a 1e5 x 1e5 box needs 2e11).
    expect_error(kBase, {"box.lx x box.ly = 1e5 x 1e5", "MD cell grid", "more than 4e+08"},
                 {{"box.lx", "1e5"}, {"box.ly", "1e5"}, {"grains.count", "10000000"}});
}

// The TC rule's range: tc below 1e-8 would overflow the MD stall guard's event budget (2 period / tc
// per grain and cycle), which then silently switches off; 0 is off; -0 is 0.
TEST(Scene, TcIsOffOrInItsRange) {
    expect_error(kBase, {"md.tc = 1e-9", "0 (the TC rule off) or a number in [1e-8, 1]"}, {{"md.tc", "1e-9"}});
    expect_error(kBase, {"md.tc = 2", "[1e-8, 1]"}, {{"md.tc", "2"}});
    expect_error(kBase, {"md.tc = 1e300", "[1e-8, 1]"}, {{"md.tc", "1e300"}});
    EXPECT_DOUBLE_EQ(parse_scene(kBase, "t", {{"md.tc", "1e-8"}}).md.tc, 1e-8);
    const Scene z = parse_scene(kBase, "t", {{"md.tc", "-0.0"}});
    EXPECT_FALSE(std::signbit(z.md.tc));
    EXPECT_NE(effective_toml(z).find("tc = 0.0\n"), std::string::npos);
}

// A run that would need more memory than 8 GiB (or the machine has) is refused up front, naming the
// keys: phases = 10000 with bin_width = 0.0001 used to end in a bare std::bad_alloc.
TEST(Scene, ARunThatCannotFitInMemoryIsRefused) {
    const std::string m = error_of(kBase, {{"sampling.phases", "10000"}, {"sampling.bin_width", "0.0001"}});
    for (const char* f : {"--set sampling.bin_width=0.0001", "sampling.phases = 10000", "sampling.bin_width = 0.0001",
                          "sampling.z_max", "md.blocks = 4", "grains.count = 100", "GiB of memory", "8 GiB allowed"})
        EXPECT_NE(m.find(f), std::string::npos) << "'" << f << "' not in: " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    // Blocks alone can do it too.
    expect_error(kBase, {"md.blocks = 1000000", "GiB of memory"},
                 {{"sampling.cycles", "1000000"}, {"md.blocks", "1000000"}, {"sampling.phases", "1000"}});
    // A large but reasonable run passes: 1000 phases x 816 bins x 4 blocks.
    EXPECT_NO_THROW(parse_scene(kBase, "t", {{"sampling.phases", "1000"}, {"sampling.bin_width", "0.05"}}));
}

// The continuum's initial slab must fit: the density floor over the whole column holds less than the layer.
TEST(Scene, TheContinuumSlabFitsAboveTheFloor) {
    expect_error(kBase, {"continuum.lid_height = 1000", "continuum.density_floor = 0.01", "floor alone"},
                 {{"continuum.density_floor", "0.01"}, {"continuum.lid_height", "1000"}});
    EXPECT_NO_THROW(parse_scene(kBase, "t", {{"continuum.density_floor", "0.01"}, {"continuum.lid_height", "100"}}));
}

// Every key's "allowed" text states its real range: a value just outside each bound is refused with a
// line that quotes the bound, and the bound itself is accepted.
TEST(Scene, EveryAllowedTextStatesTheRealRange) {
    struct Case {
        const char* key;
        const char* bad;
        const char* good;
        const char* says;
    };
    const Case cases[] = {
        {"grains.count", "10000001", "1", "from 1 to 10000000"},
        {"box.lx", "1.0000001e6", "1e5", "[1, 1e6]"}, // 1e6 itself: below, with more grains
        {"box.lx", "0.999", "3", "[1, 1e6]"},
        {"drive.gamma", "100.0001", "100", "[0.001, 100]"},
        {"drive.gamma", "0.000999", "0.001", "[0.001, 100]"},
        {"drive.fstar", "100.0001", "100", "[0.01, 100]"},
        {"drive.fstar", "0.00999", "0.01", "[0.01, 100]"},
        {"grain_grain.e0", "1.0001", "1", "[0, 1]"},
        {"grain_grain.mu", "100.0001", "100", "[0, 100]"},
        {"grain_wall.mu", "-0.0001", "0", "[0, 100]"},
        {"grain_wall.beta0", "-1.0001", "-1", "[-1, 1]"},
        {"sampling.phases", "10001", "10000", "from 1 to 10000"},
        {"sampling.transient_cycles", "100000001", "0", "from 0 to 100000000"},
        {"sampling.cycles", "100000001", "1", "from 1 to 100000000"},
        {"sampling.fine_phases", "1000001", "1", "from 1 to 1000000"},
        {"sampling.bin_width", "0", "1e300", "> 0"},
        {"md.seed", "-1", "9223372036854775807", "from 0 to 9223372036854775807"},
        {"md.max_overlap", "0.5001", "0.5", "(0, 0.5]"},
        {"md.tc", "1.0001", "1", "[1e-8, 1]"},
        {"continuum.cells", "9", "10", "from 10 to 1000000"},
        {"continuum.cells", "1000001", "1000000", "from 10 to 1000000"},
        {"continuum.stretch", "1", "1000", "(1, 1000]"},
        {"continuum.rtol", "0.1001", "0.1", "(0, 0.1]"},
        {"continuum.atol", "0", "0.1", "(0, 0.1]"},
        {"continuum.density_floor", "0.0101", "0.01", "(0, 0.01]"},
        {"continuum.cfl", "1.0001", "1", "(0, 1]"},
        {"continuum.max_order", "0", "1", "from 1 to 5"},
        {"continuum.fine_height", "-0.0001", "0", ">= 0"},
    };
    for (const Case& c : cases) {
        expect_error(kBase, {std::string(c.key) + " = " + c.bad, c.says}, {{c.key, c.bad}});
        EXPECT_NO_THROW(parse_scene(kBase, "t", {{c.key, c.good}})) << c.key << " = " << c.good << ": " << error_of(kBase, {{c.key, c.good}});
    }
    expect_error(kBase, {"box.lx = 1e7", "[1, 1e6]"}, {{"box.lx", "1e7"}});
    EXPECT_NO_THROW(parse_scene(kBase, "t", {{"box.lx", "1e6"}, {"grains.count", "1000000"}}));
}

// Values in messages are compact: a number given with 300 digits is shown as 1e+300, a long --set
// value by its start and length, never in full.
TEST(Scene, ValuesInMessagesAreCompact) {
    const std::regex long_digits("[0-9]{30}");
    const std::string big_int(300, '9'), big_float = "1" + std::string(300, '0') + ".0";
    for (const auto& [k, v] : {std::pair<std::string, std::string>{"grains.count", big_int}, {"md.seed", big_int},
                               {"box.lx", big_float}, {"drive.gamma", "1e300"}, {"drive.gamma", big_float},
                               {"sampling.z_max", big_float}}) {
        const std::string m = error_of(kBase, {{k, v}});
        ASSERT_FALSE(m.empty()) << k;
        EXPECT_FALSE(std::regex_search(m, long_digits)) << m;
        EXPECT_LT(m.size(), 400u) << m;
        EXPECT_NE(m.find(k), std::string::npos) << m;
    }
    // An integer beyond 64 bits is named as such, with the key's range (not "must be an integer" of a string).
    expect_error(kBase, {"grains.count = 999999999999999999999999...(300 characters)", "64-bit", "from 1 to 10000000"},
                 {{"grains.count", big_int}});
    expect_error(kBase, {"box.lx = 1e+300", "[1, 1e6]"}, {{"box.lx", big_float}});
    // In a file, the same integer names its key and line.
    expect_error(with("count", big_int), {"test.toml:3", "grains.count", "integer out of range", "(300 characters)"});
    // Long keys and values in --set are shortened too.
    const std::string m = error_of(kBase, {{std::string(5000, 'k'), "1"}});
    EXPECT_LT(m.size(), 300u) << m;
    EXPECT_NE(m.find("(5000 characters)"), std::string::npos) << m;
}

// A --set value that starts with a quote is a string and must be a valid one: --set 'name="abc' used to
// keep the stray quote as part of a bare word.
TEST(Scene, AQuotedOverrideMustBeAValidString) {
    expect_error(kBase, {"--set name=\"abc", "name", "unterminated string"}, {{"name", "\"abc"}});
    expect_error(kBase, {"name", "unterminated string"}, {{"name", "'abc"}});
    expect_error(kBase, {"name", "after the value"}, {{"name", "\"a\"b"}});
    expect_error(kBase, {"box.sidewalls", "unknown escape"}, {{"box.sidewalls", "\"x\\q\""}});
    // Bare words are still strings, including ones that start with a digit.
    EXPECT_EQ(parse_scene(kBase, "t", {{"name", "1998-run"}}).name, "1998-run");
    EXPECT_EQ(parse_scene(kBase, "t", {{"box.sidewalls", "xy"}}).sidewalls, Sidewalls::xy);
    EXPECT_EQ(parse_scene(kBase, "t", {{"name", "'lit'"}}).name, "lit");
    EXPECT_EQ(parse_scene(kBase, "t", {{"name", std::string(30, '7')}}).name, std::string(30, '7')); // a word of digits
}

// Hostile scene text is refused with one line, quickly: keys nested thousands deep (once 18 s and 2.5 GB
// for 100 kB), a 100 kB key, thousands of unknown keys (at most 20 lines and a count).
TEST(Scene, HostileTextIsRefusedQuickly) {
    std::string deep = "[a";
    for (int i = 0; i < 50000; ++i) deep += ".a";
    deep += "]\nx = 1\n";
    const auto t0 = std::chrono::steady_clock::now();
    expect_error(deep, {"test.toml:1", "nested deeper than 8 levels"});
    expect_error(std::string(100000, 'k') + " = 1\n", {"test.toml:1", "longer than 256 characters", "(100000 characters)"});
    expect_error(kBase + "[zz]\n" + std::string(100000, 'z') + " = 1\n", {"longer than 256"});
    expect_error("name = \"" + std::string(100000, 'n') + "\"\n" + kBase.substr(kBase.find('\n') + 1),
                 {"name = \"nnnnnnnnnn", "at most 100"});
    std::string many = kBase + "[junk]\n";
    for (int i = 0; i < 5000; ++i) many += fmt::format("k{} = {}\n", i, i);
    const std::string m = error_of(many);
    EXPECT_EQ(std::count(m.begin(), m.end(), '\n'), 20) << m.substr(0, 500);
    EXPECT_NE(m.find("(and 4980 more problems)"), std::string::npos);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
    // Keys of up to 8 levels are read (and then refused as unknown, by name).
    expect_error(kBase + "[a.b.c.d.e.f.g]\nh = 1\n", {"unknown key 'a.b.c.d.e.f.g.h'"});
}

// The key reference (docs/scene-keys.md) is made from the schema: every key is in it once, with its
// default as the effective scene shows it.
TEST(Scene, TheKeyReferenceListsEveryKeyWithItsDefault) {
    const std::string md = scene_keys_markdown();
    const Scene s = parse_scene(kBase, "t");
    const std::string eff = effective_toml(s);
    for (const char* key : {"name", "grains.count", "box.sidewalls", "drive.gamma", "sampling.fine_phases", "md.tc",
                            "md.max_overlap", "continuum.closure", "continuum.grid", "continuum.rtol",
                            "continuum.explicit_scheme"})
        EXPECT_NE(md.find(std::string("| `") + key + "` |"), std::string::npos) << key;
    // Literal defaults appear in the reference as the effective scene prints them.
    for (const auto& [key, shown] : std::vector<std::pair<std::string, std::string>>{
             {"continuum.grid", "\"adapted\""}, {"continuum.cells", "400"}, {"md.check", "false"},
             {"continuum.rtol", "1e-05"}, {"box.sidewalls", "\"none\""}}) {
        EXPECT_NE(md.find("| `" + key + "` | "), std::string::npos) << key;
        const std::string leaf = key.substr(key.find('.') + 1);
        EXPECT_NE(eff.find(leaf + " = " + shown), std::string::npos) << key << " in\n" << eff;
        const std::size_t row = md.find("| `" + key + "` | ");
        EXPECT_NE(md.substr(row, md.find('\n', row) - row).find("`" + shown + "`"), std::string::npos) << key;
    }
}
