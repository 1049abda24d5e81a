// The sweep's planner (validation/sweep.hpp), with the scene parser on an embedded scene's text and no
// file touched: value lists and ranges (floating steps, refusals of empty, inverted and non-dividing
// ranges), the product and --zip, labels (safe, unique, stable), the checks before any run (unknown keys,
// values a scene refuses, duplicate points, keys both varied and set), the runs' arguments, the resume
// decisions and the sweep's identity.
#include <set>

#include <gtest/gtest.h>

#include "shock/errors.hpp"
#include "shock/scene.hpp"
#include "validation/sweep.hpp"
#include "validation/sweep_snakefile.hpp"

using namespace granshock;
using namespace granshock::validation;

namespace {

Scene check_embedded(const std::string& name, const SceneOverrides& ov) {
    const std::string* text = embedded_scene_text(name);
    if (!text) throw InputError("no such scene " + name);
    return parse_scene(*text, name, ov);
}

SweepSpec spec_of(std::vector<std::string> vary, bool zip = false) {
    SweepSpec s;
    s.scenes = {"shock-frictionless"};
    s.vary = std::move(vary);
    s.zip = zip;
    s.engines = {"md", "continuum"};
    return s;
}

std::string error_of(const SweepSpec& s) {
    try {
        plan_sweep(s, check_embedded);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(ValidationSweep, ValueListsKeepTheirTextInOrder) {
    const SweepAxis a = parse_vary("drive.gamma=2.5,3,3.5e0");
    EXPECT_EQ(a.key, "drive.gamma");
    EXPECT_EQ(a.values, (std::vector<std::string>{"2.5", "3", "3.5e0"}));
    EXPECT_EQ(parse_vary("continuum.closure=bougie").values, (std::vector<std::string>{"bougie"}));
}

TEST(ValidationSweep, RangesIncludeTheStopAndPrintFloatingStepsCleanly) {
    EXPECT_EQ(parse_vary("grain_grain.e0=0.5:0.9:0.1").values, (std::vector<std::string>{"0.5", "0.6", "0.7", "0.8", "0.9"}));
    EXPECT_EQ(parse_vary("x=0:0.3:0.1").values, (std::vector<std::string>{"0", "0.1", "0.2", "0.3"}));
    EXPECT_EQ(parse_vary("continuum.cells=100:400:100").values, (std::vector<std::string>{"100", "200", "300", "400"}));
    EXPECT_EQ(parse_vary("x=-0.2:0.2:0.2").values, (std::vector<std::string>{"-0.2", "0", "0.2"}));
    EXPECT_EQ(parse_vary("x=1:2:0.25").values.size(), 5u);
}

TEST(ValidationSweep, BadRangesAndListsAreRefusedByName) {
    auto msg = [](const std::string& s) {
        try {
            parse_vary(s);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(msg("x=3:2:0.5").find("inverted"), std::string::npos);
    EXPECT_NE(msg("x=2:2:0.5").find("empty"), std::string::npos);
    EXPECT_NE(msg("x=0:1:0.3").find("does not divide"), std::string::npos);
    EXPECT_NE(msg("x=0:1:0").find("positive"), std::string::npos);
    EXPECT_NE(msg("x=0:1:-0.5").find("positive"), std::string::npos);
    EXPECT_NE(msg("x=0:a:1").find("not a number"), std::string::npos);
    EXPECT_NE(msg("x=0:1").find("START:STOP:STEP"), std::string::npos);
    EXPECT_NE(msg("x=1,,2").find("empty value"), std::string::npos);
    EXPECT_NE(msg("x=").find("no values"), std::string::npos);
    EXPECT_NE(msg("novalue").find("KEY=V1"), std::string::npos);
}

TEST(ValidationSweep, TheProductVariesTheLastKeyFastest) {
    const SweepPlan p = plan_sweep(spec_of({"drive.gamma=2.5,3", "continuum.cells=100,200,300"}), check_embedded);
    ASSERT_EQ(p.points.size(), 6u);
    EXPECT_EQ(p.points[0].overrides, (SceneOverrides{{"drive.gamma", "2.5"}, {"continuum.cells", "100"}}));
    EXPECT_EQ(p.points[1].overrides, (SceneOverrides{{"drive.gamma", "2.5"}, {"continuum.cells", "200"}}));
    EXPECT_EQ(p.points[5].overrides, (SceneOverrides{{"drive.gamma", "3"}, {"continuum.cells", "300"}}));
    // Two engines per point, the MD's first.
    ASSERT_EQ(p.runs.size(), 12u);
    for (std::size_t i = 0; i < 6; ++i) {
        EXPECT_EQ(p.runs[i].engine, "md");
        EXPECT_EQ(p.runs[i + 6].engine, "continuum");
        EXPECT_EQ(p.runs[i].point, i);
    }
    EXPECT_EQ(p.runs[7].path, p.points[1].label + "/continuum.h5");
    EXPECT_EQ(p.runs[7].log, p.points[1].label + "/continuum.log");
}

TEST(ValidationSweep, ZipPairsEqualLengthListsAndRefusesOthers) {
    const SweepPlan p = plan_sweep(spec_of({"drive.gamma=2.5,3", "continuum.cells=100,200"}, true), check_embedded);
    ASSERT_EQ(p.points.size(), 2u);
    EXPECT_EQ(p.points[1].overrides, (SceneOverrides{{"drive.gamma", "3"}, {"continuum.cells", "200"}}));
    const std::string e = error_of(spec_of({"drive.gamma=2.5,3", "continuum.cells=100,200,300"}, true));
    EXPECT_NE(e.find("--zip"), std::string::npos) << e;
    EXPECT_NE(e.find("continuum.cells has 3"), std::string::npos) << e;
}

TEST(ValidationSweep, LabelsAreSafeUniqueAndStable) {
    EXPECT_EQ(point_label("shock-frictionless", {{"drive.gamma", "2.5"}, {"continuum.cells", "100"}}),
              "shock-frictionless_drive.gamma-2.5_continuum.cells-100");
    // Unsafe bytes as +XX, '+' and '_' included, so that no two values share a label.
    EXPECT_EQ(point_label("s", {{"name", "a b/c"}}), "s_name-a+20b+2Fc");
    EXPECT_NE(point_label("s", {{"name", "a_b"}}), point_label("s", {{"name", "a+5Fb"}}));
    const SweepPlan p = plan_sweep(spec_of({"grain_grain.e0=0.5:0.9:0.1", "continuum.closure=bougie,enskog"}), check_embedded);
    std::set<std::string> labels;
    for (const auto& pt : p.points) {
        for (char c : pt.label) EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' || c == '+') << pt.label;
        labels.insert(pt.label);
    }
    EXPECT_EQ(labels.size(), p.points.size());
    // The same point has the same label in a larger sweep.
    const SweepPlan q = plan_sweep(spec_of({"grain_grain.e0=0.5:0.9:0.1", "continuum.closure=bougie,enskog,garzo-dufty"}),
                                   check_embedded);
    EXPECT_EQ(q.points[0].label, p.points[0].label);
    EXPECT_EQ(q.identity, p.identity); // more values extend the same sweep
}

TEST(ValidationSweep, EverythingIsCheckedBeforeAnyRun) {
    // An unknown key: the scene parser's message, with the point.
    std::string e = error_of(spec_of({"drive.gama=2.5,3"}));
    EXPECT_NE(e.find("drive.gama"), std::string::npos) << e;
    // A value the scene refuses at one point only: that point is named.
    e = error_of(spec_of({"grain_grain.e0=0.9,1.5"}));
    EXPECT_NE(e.find("grain_grain.e0=1.5"), std::string::npos) << e;
    EXPECT_EQ(e.find("grain_grain.e0=0.9 "), std::string::npos) << e;
    // The same scene twice: "3" and "3.0" are one point.
    e = error_of(spec_of({"drive.gamma=3,3.0"}));
    EXPECT_NE(e.find("same scene"), std::string::npos) << e;
    // A key varied twice, or varied and set.
    e = error_of(spec_of({"drive.gamma=2.5,3", "drive.gamma=4"}));
    EXPECT_NE(e.find("varied twice"), std::string::npos) << e;
    SweepSpec s = spec_of({"drive.gamma=2.5,3"});
    s.sets = {"drive.gamma=4"};
    e = error_of(s);
    EXPECT_NE(e.find("both varied"), std::string::npos) << e;
    s = spec_of({"drive.gamma=2.5,3"});
    s.engines = {"md", "lammps"};
    EXPECT_NE(error_of(s).find("unknown engine 'lammps'"), std::string::npos);
    s.engines = {};
    EXPECT_NE(error_of(s).find("--engines"), std::string::npos);
    EXPECT_NE(error_of(spec_of({})).find("nothing varied"), std::string::npos);
}

TEST(ValidationSweep, RunArgumentsCarryTheCommonSetsThenThePointsOwn) {
    SweepSpec s = spec_of({"drive.gamma=2.5,3"});
    s.sets = {"sampling.cycles=2"};
    s.replicas = 3;
    const SweepPlan p = plan_sweep(s, check_embedded);
    const auto md = sweep_run_args(p, p.runs[0], "out");
    EXPECT_EQ(md, (std::vector<std::string>{"md", "shock-frictionless", "--quiet", "--force", "-o", "out/" + p.runs[0].path,
                                            "--set", "sampling.cycles=2", "--set", "drive.gamma=2.5", "--replicas", "3"}));
    const auto co = sweep_run_args(p, p.runs[3], "out/");
    EXPECT_EQ(co.back(), "drive.gamma=3");
    EXPECT_EQ(co[5], "out/" + p.runs[3].path);
}

TEST(ValidationSweep, FinishedRunsOfTheSameSceneAreKeptAndOthersRunAgain) {
    const SweepPlan p = plan_sweep(spec_of({"drive.gamma=2.5,3"}), check_embedded);
    const SweepRun& r = p.runs[0]; // md, gamma 2.5
    EXPECT_EQ(decide_resume(p, r, std::nullopt).action, ResumeAction::run);
    ExistingProfile e{true, "md", p.points[0].effective_scene};
    EXPECT_EQ(decide_resume(p, r, e).action, ResumeAction::keep);
    EXPECT_EQ(decide_resume(p, p.runs[1], e).action, ResumeAction::run); // gamma 3's run finds gamma 2.5's scene
    e.engine = "continuum";
    EXPECT_EQ(decide_resume(p, r, e).action, ResumeAction::run);
    e = {false, "", ""};
    EXPECT_EQ(decide_resume(p, r, e).action, ResumeAction::run);
}

TEST(ValidationSweep, IdentityChangesWithWhatMakesAnotherSweep) {
    const SweepPlan a = plan_sweep(spec_of({"drive.gamma=2.5,3"}), check_embedded);
    SweepSpec s = spec_of({"drive.gamma=2.5,3"});
    s.engines = {"continuum"};
    EXPECT_NE(plan_sweep(s, check_embedded).identity, a.identity);
    s = spec_of({"drive.gamma=2.5,3"});
    s.sets = {"sampling.cycles=3"};
    EXPECT_NE(plan_sweep(s, check_embedded).identity, a.identity);
    EXPECT_NE(plan_sweep(spec_of({"drive.fstar=0.3,0.4"}), check_embedded).identity, a.identity);
    // The recorded spec plans the same sweep again.
    const SweepSpec back = sweep_spec_from_json(nlohmann::json::parse(sweep_spec_json(a.spec).dump()));
    EXPECT_EQ(plan_sweep(back, check_embedded).identity, a.identity);
    EXPECT_THROW(sweep_spec_from_json(nlohmann::json::parse("{\"scenes\": 3}")), InputError);
}

TEST(ValidationSweep, TheSnakefileHasARulePerRunAndTheTableLast) {
    SweepSpec s = spec_of({"drive.gamma=2.5,3"});
    s.replicas = 2;
    const SweepPlan p = plan_sweep(s, check_embedded);
    const std::string text = sweep_snakefile(p, "/opt/bin/granshock", "/data/sw");
    for (std::size_t i = 0; i < p.runs.size(); ++i) EXPECT_NE(text.find("rule run_" + std::to_string(i) + ":"), std::string::npos);
    EXPECT_NE(text.find("mpiexec -n 2 '/opt/bin/granshock' 'md'"), std::string::npos) << text;
    EXPECT_EQ(text.find("'--replicas' '2' >"), std::string::npos) << text; // under mpiexec, ranks are the replicas
    EXPECT_NE(text.find("threads: 2"), std::string::npos);
    EXPECT_NE(text.find("\"/data/sw/sweep.csv\""), std::string::npos);
    EXPECT_NE(text.find("'--collect'"), std::string::npos);
    EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
}
