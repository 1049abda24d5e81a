// The report end to end: synthetic MD-like and continuum-like profile files for both friction groups,
// write_report, then metrics.json (keys, numbers against the diagnostics and metrics computed directly,
// NaN as null) and index.html (self-contained, embedded PNG images, written atomically); a failing
// script is an exception carrying its stderr and leaves no index.html; an existing report is not
// replaced without force.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shock/errors.hpp"
#include "shock/profile_io.hpp"
#include "synthetic_shock.hpp"
#include "validation/metrics.hpp"
#include "validation/report.hpp"
#include "scratch_dir.hpp"
#include "small_layer_scene.hpp"
#include "cli_run_command.hpp"

using namespace granshock;
using namespace granshock::validation;
using granshock::testing::ToyShock;
using granshock::testing::make_toy_profile;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
    const fs::path d = granshock::testing::scratch_dir("granshock_report_test") / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

std::size_t count(const std::string& hay, const std::string& needle) {
    std::size_t n = 0;
    for (std::size_t pos = hay.find(needle); pos != std::string::npos; pos = hay.find(needle, pos + 1)) ++n;
    return n;
}

// Four files: MD-like (noisy, with errors) and continuum-like (10% denser, slightly faster front), for the
// frictionless and the frictional scene (friction: slower, cooler shock).
std::vector<ReportInput> make_inputs(const fs::path& dir) {
    std::vector<ReportInput> in;
    for (const bool friction : {false, true}) {
        for (const bool md : {true, false}) {
            ToyShock t;
            t.scene_name = friction ? "shock-frictional" : "shock-frictionless";
            t.ballistic = true;
            t.md_like = md;
            t.seed = friction ? 21 : 12;
            t.U = friction ? 6.5 : 8.0;
            t.T_behind = friction ? 2.5 : 4.0;
            if (!md) { t.U *= 1.05; t.nu_scale = 1.1; }
            Profile p = make_toy_profile(t);
            if (friction) {
                // Rotation: Theta = T / 3 (with errors for the MD-like file), so that the Theta panels are drawn.
                p.Theta = p.T;
                for (double& x : p.Theta.v) x /= 3.0;
                if (md) {
                    p.Theta_err = p.T_err;
                    for (double& x : p.Theta_err.v) x /= 3.0;
                }
            }
            const std::string name = std::string(md ? "md" : "continuum") + (friction ? "-frictional" : "-frictionless");
            const std::string path = (dir / (name + ".h5")).string();
            write_profile(p, path, true);
            ReportInput r;
            r.path = path;
            r.label = std::string(md ? "MD" : "continuum") + (friction ? ", frictional" : ", frictionless");
            r.role = md ? "md" : "continuum";
            r.friction_group = friction ? "frictional" : "frictionless";
            in.push_back(r);
        }
    }
    return in;
}

TEST(ValidationReport, WritesMetricsAndASelfContainedPage) {
    const fs::path dir = fresh_dir("full");
    const auto inputs = make_inputs(dir);
    const fs::path out = dir / "report";
    ReportOptions opt;
    // Points as the main job passes them: a continuum series of two grids and its reference, an MD run with
    // its law; and one plain point without a series (the older form).
    opt.benchmark = nlohmann::json::array(
        {{{"label", "100 cells"}, {"series", "continuum, frictionless"}, {"engine", "continuum"}, {"kind", "run"},
          {"cells", 100}, {"wall_seconds", 1.0}, {"E_nu", 0.1}, {"E_T", 0.05}},
         {{"label", "200 cells"}, {"series", "continuum, frictionless"}, {"engine", "continuum"}, {"kind", "run"},
          {"cells", 200}, {"wall_seconds", 3.0}, {"E_nu", 0.04}, {"E_T", 0.03}},
         {{"label", "400 cells"}, {"series", "continuum, frictionless"}, {"engine", "continuum"}, {"kind", "reference"},
          {"cells", 400}, {"wall_seconds", 9.0}, {"E_nu", nullptr}, {"E_T", nullptr}},
         {{"label", "200 cycles"}, {"series", "MD, frictionless"}, {"engine", "md"}, {"kind", "run"}, {"cycles", 200},
          {"wall_seconds", 60.0}, {"E_nu", 0.01}, {"E_T", 0.02}},
         {{"label", ""}, {"series", "MD, frictionless"}, {"engine", "md"}, {"kind", "law"}, {"cycles", 50},
          {"wall_seconds", 15.0}, {"E_nu", 0.02}, {"E_T", 0.04}},
         {{"label", "continuum, 800 cells"}, {"wall_seconds", 80.0}, {"E_nu", 0.07}, {"E_T", 0.04}}});
    const ReportResult r = write_report(inputs, out.string(), opt);
    EXPECT_EQ(r.comparisons, 4u); // MD vs continuum in each group, and each engine across the groups
    EXPECT_TRUE(r.warnings.empty());

    // ---- metrics.json
    ASSERT_TRUE(fs::exists(out / "metrics.json"));
    const nlohmann::json m = nlohmann::json::parse(slurp(out / "metrics.json"));
    for (const char* key : {"format", "granshock_version", "title", "definitions", "inputs", "groups", "comparisons",
                            "warnings", "profile_phases", "benchmark"})
        EXPECT_TRUE(m.contains(key)) << key;
    ASSERT_EQ(m["inputs"].size(), 4u);
    ASSERT_EQ(m["comparisons"].size(), 4u);
    EXPECT_EQ(m["groups"], nlohmann::json::array({"frictionless", "frictional"}));
    EXPECT_GE(m["profile_phases"].size(), 4u);
    for (const char* key : {"E_nu", "E_T", "front", "mach", "impact_phase", "max_dev"})
        EXPECT_TRUE(m["definitions"].contains(key)) << key;

    // Every input's diagnostics are those of its file, computed here directly.
    for (std::size_t i = 0; i < inputs.size(); ++i) {
        const auto& j = m["inputs"][i];
        EXPECT_EQ(j["label"], inputs[i].label);
        EXPECT_EQ(j["role"], inputs[i].role);
        const Profile p = read_profile(inputs[i].path);
        const shock::ShockDiagnostics d = shock::diagnose(p);
        const auto& sc = j["diagnostics"]["scalars"];
        for (const auto& [name, e] : scalar_diagnostics(d)) {
            ASSERT_TRUE(sc.contains(name)) << name;
            if (std::isfinite(e.value)) EXPECT_DOUBLE_EQ(sc[name]["value"].get<double>(), e.value) << name;
            else EXPECT_TRUE(sc[name]["value"].is_null()) << name;
            if (std::isfinite(e.err)) EXPECT_DOUBLE_EQ(sc[name]["err"].get<double>(), e.err) << name;
            else EXPECT_TRUE(sc[name]["err"].is_null()) << name; // NaN is written as null
        }
        EXPECT_TRUE(std::isfinite(d.impact_phase.value));
        EXPECT_GE(j["diagnostics"]["front"]["points"].get<int>(), 3);
        EXPECT_EQ(j["diagnostics"]["front"]["height"].size(), d.front.height.size());
        EXPECT_EQ(j["stats"].size(), p.stats.size());
        if (inputs[i].role == "continuum") EXPECT_TRUE(sc["impact_phase"]["err"].is_null()); // no error bars in
        else EXPECT_TRUE(sc["impact_phase"]["err"].is_number());
    }

    // The comparisons: the expected pairs, and their numbers as compare_profiles gives them.
    struct Want { const char* kind; std::size_t a, b; SceneMatch match; };
    const Want want[] = {{"md_vs_continuum", 1, 0, SceneMatch::physical},
                         {"md_vs_continuum", 3, 2, SceneMatch::physical},
                         {"friction", 2, 0, SceneMatch::except_collisions},
                         {"friction", 3, 1, SceneMatch::except_collisions}};
    for (std::size_t c = 0; c < 4; ++c) {
        const auto& j = m["comparisons"][c];
        EXPECT_EQ(j["kind"], want[c].kind);
        EXPECT_EQ(j["a"].get<std::size_t>(), want[c].a);
        EXPECT_EQ(j["b"].get<std::size_t>(), want[c].b);
        CompareOptions co;
        co.match = want[c].match;
        const Comparison cmp = compare_profiles(read_profile(inputs[want[c].a].path), read_profile(inputs[want[c].b].path), co);
        ASSERT_EQ(j["per_phase"]["E_nu"].size(), cmp.E_nu.size());
        for (std::size_t k = 0; k < cmp.E_nu.size(); ++k) {
            EXPECT_DOUBLE_EQ(j["per_phase"]["E_nu"][k].get<double>(), cmp.E_nu[k]);
            EXPECT_DOUBLE_EQ(j["per_phase"]["E_T"][k].get<double>(), cmp.E_T[k]);
        }
        EXPECT_DOUBLE_EQ(j["summary"]["E_nu_mean"].get<double>(), cmp.E_nu_mean);
        EXPECT_EQ(j["diagnostics"].size(), cmp.diagnostics.size());
    }
    // The constructed difference: the continuum-like files are 10% denser than the MD-like ones.
    for (std::size_t c = 0; c < 2; ++c) {
        EXPECT_NEAR(m["comparisons"][c]["summary"]["E_nu_mean"].get<double>(), 0.10, 0.02);
        EXPECT_TRUE(m["comparisons"][c]["summary"]["max_dev"].is_number()); // MD errors: deviations exist
    }

    // ---- index.html
    ASSERT_TRUE(fs::exists(out / "index.html"));
    const std::string page = slurp(out / "index.html");
    EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
    EXPECT_NE(page.find("</html>"), std::string::npos);
    // 4 profile figures (nu, T, Theta, w), maps, pressure, front, metrics, benchmark.
    EXPECT_EQ(count(page, "src=\"data:image/png;base64,"), 9u);
    EXPECT_EQ(count(page, "src=\"http"), 0u);                   // nothing external
    for (const auto& i : inputs) EXPECT_NE(page.find(i.label), std::string::npos) << i.label;
    for (const char* s : {"Shock diagnostics", "Comparison metrics", "Run statistics", "Collision rates", "Run cost",
                          "Mach number", "Run time against error", "Rotational temperature profiles", "Velocity profiles",
                          "continuum cells with ν ≥ 0.001", "MD bins with ν ≥ 0.01", "1/√cycles law"})
        EXPECT_NE(page.find(s), std::string::npos) << s;
    // The first image decodes to a PNG (base64 of the PNG signature starts with iVBORw0KGgo).
    const std::size_t img = page.find("base64,");
    EXPECT_EQ(page.substr(img + 7, 11), "iVBORw0KGgo");
    for (const auto& e : fs::directory_iterator(out)) {
        const std::string n = e.path().filename().string();
        EXPECT_TRUE(n == "index.html" || n == "metrics.json" || n == "figures") << "left over: " << n;
    }
    for (const char* f : {"spacetime.png", "profiles_w.png", "profiles_Theta.png", "benchmark.png"})
        EXPECT_TRUE(fs::exists(out / "figures" / f)) << f;
    EXPECT_DOUBLE_EQ(m["plot_masks"]["continuum_nu_min"].get<double>(), 1e-3);
    EXPECT_DOUBLE_EQ(m["plot_masks"]["md_nu_min"].get<double>(), 0.01);
    EXPECT_EQ(m["benchmark"].size(), 6u);
    // The benchmark table lists the runs and the reference, not the law's points.
    EXPECT_NE(page.find("<td>reference</td>"), std::string::npos);
    EXPECT_EQ(page.find("<td>law</td>"), std::string::npos);

    // ---- an existing report is kept unless forced
    EXPECT_THROW(write_report(inputs, out.string(), opt), InputError);
    EXPECT_TRUE(fs::exists(out / "index.html"));
}

// The page leads with its verdict: <section id="verdict"> right after the title, before every other section
// heading, with the medians of E_nu and E_T in percent, the targets, pass/fail as text, what friction changes,
// the warnings (an MD error note, a skipped comparison) and a definition of each metric; then the contents.
TEST(ValidationReport, PageLeadsWithItsVerdict) {
    const fs::path dir = fresh_dir("verdict");
    auto inputs = make_inputs(dir);
    {   // The frictionless MD file says its error bars may be too small.
        Profile p = read_profile(inputs[0].path);
        p.stats_text["md_error_note"] = "3 blocks per run are too few for the blocking analysis";
        write_profile(p, inputs[0].path, true);
    }
    ToyShock t;   // a continuum of another drive: its comparisons are skipped with a warning
    t.overrides = {{"drive.gamma", "2.5"}};
    const std::string other = (dir / "other.h5").string();
    write_profile(make_toy_profile(t), other, true);
    inputs.push_back(ReportInput{other, "continuum, Gamma 2.5", "continuum", "frictionless"});
    const fs::path out = dir / "report";
    const ReportResult r = write_report(inputs, out.string(), ReportOptions{});
    ASSERT_EQ(r.warnings.size(), 2u);
    const nlohmann::json m = nlohmann::json::parse(slurp(out / "metrics.json"));
    const std::string page = slurp(out / "index.html");

    const std::size_t at = page.find("<section id=\"verdict\">");
    ASSERT_NE(at, std::string::npos);
    const std::size_t end = page.find("</section>", at);
    ASSERT_NE(end, std::string::npos);
    EXPECT_LT(page.find("<h1>"), at);
    EXPECT_EQ(page.find("<h2"), page.find("<h2", at)) << "a section heading before the verdict";
    const std::size_t first_other = page.find("<h2", page.find("<h2", at) + 1); // after the verdict's own heading
    EXPECT_GT(first_other, end) << "the verdict's section is not closed before the next section";
    EXPECT_LT(page.find("<h2 id=\"inputs\">"), std::string::npos);
    EXPECT_GT(page.find("<h2 id=\"inputs\">"), end);
    const std::string v = page.substr(at, end - at);

    // The metrics, in percent, with the targets and pass/fail as text.
    for (const char* s : {"E_ν", "E_T", "%", "≤ 7 %", "≤ 12 %", "≤ 25 %", "pass", "FAIL", "plate-pressure peak",
                          "impact phase", "What friction changes", "collision-rate ratio", "plate-pressure peak ratio"})
        EXPECT_NE(v.find(s), std::string::npos) << s;
    // The medians over phases as the page prints them (one decimal): the continuum-like files are 10 % denser,
    // so the frictionless pair misses its 7 % and the frictional pair meets its 12 %.
    for (std::size_t c = 0; c < 2; ++c) {
        const auto& j = m["comparisons"][c];
        ASSERT_EQ(j["kind"], "md_vs_continuum");
        std::vector<double> e;
        for (const auto& x : j["per_phase"]["E_nu"]) if (x.is_number()) e.push_back(x.get<double>());
        ASSERT_FALSE(e.empty());
        std::sort(e.begin(), e.end());
        const std::size_t n = e.size();
        const double med = n % 2 ? e[n / 2] : 0.5 * (e[n / 2 - 1] + e[n / 2]);
        EXPECT_NEAR(med, 0.10, 0.02);
        const std::string want = fmt::format("{:.1f} % (≤ {} %) <span class=\"{}</span>", 100 * med, c == 0 ? 7 : 12,
                                             c == 0 ? "fail\">✗ FAIL" : "pass\">✓ pass");
        EXPECT_NE(v.find(want), std::string::npos) << want << "\n" << v;
    }
    // Warnings: the MD error note and the skipped comparisons.
    EXPECT_NE(v.find("3 blocks per run are too few"), std::string::npos);
    EXPECT_NE(v.find("comparison skipped"), std::string::npos);
    EXPECT_NE(v.find("drive.gamma"), std::string::npos);
    // A definition of each metric, right there.
    for (const char* s : {"<dt>E_ν</dt>", "<dt>E_T</dt>", "sphere-volume fraction", "ν ≥ 0.01"})
        EXPECT_NE(v.find(s), std::string::npos) << s;
    // The contents follow the verdict and link to the sections.
    const std::size_t toc = page.find("<nav id=\"toc\">");
    ASSERT_NE(toc, std::string::npos);
    EXPECT_GT(toc, end);
    EXPECT_LT(toc, page.find("<h2 id=\"inputs\">"));
    for (const char* s : {"href=\"#verdict\"", "href=\"#inputs\"", "href=\"#metrics\"", "href=\"#definitions\""})
        EXPECT_NE(page.find(s, toc), std::string::npos) << s;
}

TEST(ValidationReport, MasksAreOptionsAndThetaOnlyWhereRotationExists) {
    const fs::path dir = fresh_dir("masks");
    auto inputs = make_inputs(dir);
    inputs.resize(2); // the frictionless pair: no input carries Theta
    const fs::path out = dir / "report";
    ReportOptions opt;
    opt.mask_nu_continuum = 0.002;
    opt.mask_nu_md = 0.05;
    write_report(inputs, out.string(), opt);
    const nlohmann::json m = nlohmann::json::parse(slurp(out / "metrics.json"));
    EXPECT_DOUBLE_EQ(m["plot_masks"]["continuum_nu_min"].get<double>(), 0.002);
    const std::string page = slurp(out / "index.html");
    EXPECT_NE(page.find("continuum cells with ν ≥ 0.002"), std::string::npos);
    EXPECT_NE(page.find("MD bins with ν ≥ 0.05"), std::string::npos);
    EXPECT_EQ(page.find("Rotational temperature profiles"), std::string::npos);
    EXPECT_FALSE(fs::exists(out / "figures" / "profiles_Theta.png"));
    EXPECT_TRUE(fs::exists(out / "figures" / "profiles_w.png"));
    EXPECT_FALSE(fs::exists(out / "figures" / "benchmark.png")); // no benchmark data, no figure
    // Bad masks and malformed benchmark data are input errors.
    opt.mask_nu_md = -1;
    EXPECT_THROW(report_metrics(inputs, opt), InputError);
    opt.mask_nu_md = 0.01;
    opt.benchmark = nlohmann::json::object({{"label", "not an array"}});
    EXPECT_THROW(report_metrics(inputs, opt), InputError);
    opt.benchmark = nlohmann::json::array({{{"wall_seconds", 1.0}}});
    EXPECT_THROW(report_metrics(inputs, opt), InputError);
}

TEST(ValidationReport, FailingScriptIsAnExceptionWithItsStderrAndLeavesTheOldReport) {
    const fs::path dir = fresh_dir("failing");
    auto inputs = make_inputs(dir);
    inputs.resize(2);
    const fs::path out = dir / "report";
    fs::create_directories(out);
    std::ofstream(out / "index.html") << "<html>an old, complete-looking page</html>";
    const fs::path script = dir / "broken.py";
    std::ofstream(script) << "import sys\nopen(sys.argv[1] + '/index.html.partial', 'w').write('half')\n"
                             "sys.stderr.write('deliberate failure: figure 3 broke\\n')\nsys.exit(3)\n";
    ReportOptions opt;
    opt.force = true;
    opt.script = script.string();
    try {
        write_report(inputs, out.string(), opt);
        FAIL() << "expected an exception";
    } catch (const InputError&) {
        FAIL() << "a script failure is not an input error";
    } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("deliberate failure: figure 3 broke"), std::string::npos) << msg;
        EXPECT_NE(msg.find("exit code 3"), std::string::npos) << msg;
    }
    // The old report stays as it was: the new one is moved in only when complete, so nothing of the failed
    // run (its metrics, its half-written page, its stderr, its staging directory) is left beside it.
    std::ifstream old(out / "index.html");
    std::string page((std::istreambuf_iterator<char>(old)), std::istreambuf_iterator<char>());
    EXPECT_EQ(page, "<html>an old, complete-looking page</html>");
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(out)) left.push_back(e.path().filename().string());
    EXPECT_EQ(left, std::vector<std::string>{"index.html"});
}

TEST(ValidationReport, BadInputsAreInputErrorsAndTouchNothing) {
    const fs::path dir = fresh_dir("bad");
    auto inputs = make_inputs(dir);
    const fs::path out = dir / "report";
    ReportOptions opt;
    std::vector<ReportInput> bad = inputs;
    bad[1].path = (dir / "missing.h5").string();
    EXPECT_THROW(write_report(bad, out.string(), opt), InputError);
    EXPECT_FALSE(fs::exists(out / "metrics.json"));
    bad = inputs;
    bad[1].role = "experiment";
    EXPECT_THROW(report_metrics(bad, opt), InputError);
    bad = inputs;
    bad[1].label = bad[0].label;
    EXPECT_THROW(report_metrics(bad, opt), InputError);
    EXPECT_THROW(report_metrics({}, opt), InputError);
    opt.script = (dir / "no-such-script.py").string();
    EXPECT_THROW(write_report(inputs, out.string(), opt), InputError);
}

TEST(ValidationReport, DefaultsAndUncomparablePairs) {
    const fs::path dir = fresh_dir("defaults");
    auto inputs = make_inputs(dir);
    // Labels, roles and groups left empty are taken from the files.
    for (auto& i : inputs) { i.label.clear(); i.role.clear(); i.friction_group.clear(); }
    ReportOptions opt;
    nlohmann::ordered_json m = report_metrics(inputs, opt);
    EXPECT_EQ(m["inputs"][0]["label"], "MD, frictionless");
    EXPECT_EQ(m["inputs"][3]["label"], "continuum, frictional");
    EXPECT_EQ(m["inputs"][2]["friction_group"], "frictional");
    EXPECT_EQ(m["comparisons"].size(), 4u);
    // A continuum file of another drive in the same group: its comparison is skipped with a warning.
    ToyShock t;
    t.overrides = {{"drive.gamma", "2.5"}};
    const std::string other = (dir / "other.h5").string();
    write_profile(make_toy_profile(t), other, true);
    inputs.push_back(ReportInput{other, "continuum, Gamma 2.5", "continuum", "frictionless"});
    m = report_metrics(inputs, opt);
    ASSERT_EQ(m["warnings"].size(), 2u); // against the frictionless MD, and across groups against the frictional continuum
    EXPECT_NE(m["warnings"][0].get<std::string>().find("drive.gamma"), std::string::npos);
    EXPECT_EQ(m["comparisons"].size(), 4u);
}

} // namespace

namespace {

// validation/report/error_map.py: where a profile's error in nu sits. A copy of a toy profile with nu
// raised by 2 % only at z' in [10, 15) must show all of its E_nu in that band, and E_nu itself.
TEST(ValidationReport, ErrorMapPutsTheErrorInItsBand) {
    const fs::path dir = fresh_dir("error-map");
    ToyShock t;
    const Profile ref = make_toy_profile(t);
    Profile run = ref;
    double diff = 0, mass = 0;
    for (std::size_t p = 0; p < ref.P(); ++p)
        for (std::size_t k = 0; k < ref.Z(); ++k) {
            mass += ref.nu(p, k);
            if (ref.z[k] >= 10.0 && ref.z[k] < 15.0) {
                run.nu(p, k) *= 1.02;
                diff += run.nu(p, k) - ref.nu(p, k);
            }
        }
    ASSERT_GT(diff, 1e-4 * mass); // the band holds mass in the toy
    write_profile(ref, (dir / "ref.h5").string(), true);
    write_profile(run, (dir / "run.h5").string(), true);
    const std::string script = "/usr/bin/python3 " GRANSHOCK_SOURCE_DIR "/validation/report/error_map.py ";
    const auto r = granshock::testing::run_command(script + (dir / "ref.h5").string() + " " + (dir / "run.h5").string());
    ASSERT_EQ(r.code, 0) << r.out;
    // The number printed after a label, in percent (NaN if the label is missing).
    auto value_after = [&](const std::string& label) {
        const std::size_t at = r.out.find(label);
        return at == std::string::npos ? std::nan("") : std::stod(r.out.substr(at + label.size()));
    };
    const double total = 100 * diff / mass;
    EXPECT_NEAR(value_after("E_nu = "), total, 6e-4) << r.out; // printed to 3 decimals
    EXPECT_NEAR(value_after("[10, 15): "), total, 6e-4) << r.out;
    EXPECT_EQ(value_after("[0, 2): "), 0.0) << r.out;
    EXPECT_EQ(value_after("[15, 20): "), 0.0) << r.out;
    // Profiles on different phases are not comparable: an error, not a number.
    ToyShock t2;
    t2.overrides = {{"sampling.phases", "10"}};
    write_profile(make_toy_profile(t2), (dir / "other.h5").string(), true);
    const auto bad = granshock::testing::run_command(script + (dir / "ref.h5").string() + " " + (dir / "other.h5").string());
    EXPECT_NE(bad.code, 0);
    EXPECT_NE(bad.out.find("phases or z bins differ"), std::string::npos) << bad.out;
}

} // namespace

// A short MD run (a few cycles, too few for the stationarity tests) carries its series and its verdict
// "not tested": the report warns in its verdict and draws the series; an MD file without series (an older
// file) says so and gets no warning; a continuum-only report has neither.
TEST(ValidationReport, SeriesAndStationarityOfMdInputs) {
    const fs::path dir = fresh_dir("series");
    const std::string scene = granshock::testing::small_layer_scene(dir, false);
    const std::string md = (dir / "md.h5").string();
    const auto run = granshock::testing::run_granshock(fmt::format("md {} -o {} --force", scene, md));
    ASSERT_EQ(run.code, 0) << run.out;
    const Profile p = read_profile(md);
    ASSERT_FALSE(p.series.empty());
    ASSERT_EQ(p.stats.at("stationary"), 0.0);
    const std::string evidence = p.stats_text.at("stationarity_evidence");
    ASSERT_EQ(evidence.rfind("not tested", 0), 0u) << evidence;
    ASSERT_TRUE(p.stats_text.count("md_error_note"));

    const auto toys = make_inputs(dir); // MD-like files without series, continuum-like files
    std::vector<ReportInput> in{ReportInput{md, "MD, short", "md", "frictionless"}, toys[0]};
    write_report(in, (dir / "md").string(), ReportOptions{});
    const std::string page = slurp(dir / "md" / "index.html");
    const std::size_t at = page.find("<section id=\"verdict\">"), end = page.find("</section>", at);
    ASSERT_NE(at, std::string::npos);
    ASSERT_NE(end, std::string::npos);
    const std::string v = page.substr(at, end - at);
    EXPECT_NE(v.find("<b>MD, short</b>: not shown to be stationary"), std::string::npos) << v;
    EXPECT_NE(v.find(evidence), std::string::npos) << v;
    EXPECT_NE(v.find("<b>MD, short</b>: MD error bars may be too small"), std::string::npos) << v;
    EXPECT_EQ(count(v, "not shown to be stationary"), 1u) << "the file without series has no verdict to warn of";
    const std::size_t series = page.find("<h2 id=\"series\">Series</h2>");
    ASSERT_NE(series, std::string::npos);
    EXPECT_NE(page.find("href=\"#series\""), std::string::npos) << "the Series section is not in the contents";
    EXPECT_NE(page.find("alt=\"series_0\" src=\"data:image/png;base64,", series), std::string::npos);
    EXPECT_TRUE(fs::exists(dir / "md" / "figures" / "series_0.png"));
    EXPECT_EQ(page.find("alt=\"series_1\""), std::string::npos) << "a figure for the file without series";
    EXPECT_NE(page.find("No series in this file", series), std::string::npos);

    write_report({toys[1], toys[3]}, (dir / "continuum").string(), ReportOptions{});
    const std::string cpage = slurp(dir / "continuum" / "index.html");
    EXPECT_EQ(cpage.find("id=\"series\""), std::string::npos);
    EXPECT_EQ(cpage.find("stationary"), std::string::npos);
    EXPECT_EQ(cpage.find("No series in this file"), std::string::npos);
}

// The "Reproduce" block: version, date, host and the command lines, quoted so that a shell reads them back.
TEST(ValidationReport, ReproduceBlockHoldsTheCommandLines) {
    EXPECT_EQ(shell_command_line({"granshock", "compare", "a.h5", "--label", "MD, it's", "--report", "r dir", ""}),
              "granshock compare a.h5 --label 'MD, it'\\''s' --report 'r dir' ''");
    const fs::path dir = fresh_dir("reproduce");
    const auto in = make_inputs(dir);
    const auto r = granshock::testing::run_granshock(fmt::format("compare {} {} --label 'MD, x' --label 'co x' --report {}",
                                                                 in[0].path, in[1].path, (dir / "r").string()));
    ASSERT_EQ(r.code, 0) << r.out;
    const nlohmann::json m = nlohmann::json::parse(slurp(dir / "r" / "metrics.json"));
    const std::string cmd = fmt::format("granshock compare {} {} --label 'MD, x' --label 'co x' --report {}", in[0].path,
                                        in[1].path, (dir / "r").string());
    ASSERT_EQ(m["reproduce"]["commands"], nlohmann::json::array({cmd}));
    EXPECT_EQ(m["reproduce"]["granshock_version"], m["granshock_version"]);
    const std::string date = m["reproduce"]["date"];
    EXPECT_EQ(date.size(), 20u) << date; // 2026-01-02T03:04:05Z
    EXPECT_EQ(date.back(), 'Z');
    EXPECT_FALSE(m["reproduce"]["host"].get<std::string>().empty());
    const std::string page = slurp(dir / "r" / "index.html");
    const std::size_t at = page.find("<h2 id=\"reproduce\">Reproduce</h2>");
    ASSERT_NE(at, std::string::npos);
    EXPECT_NE(page.find("href=\"#reproduce\""), std::string::npos);
    EXPECT_NE(page.find("granshock compare " + in[0].path, at), std::string::npos);
    EXPECT_NE(page.find("--label &#x27;MD, x&#x27;", at), std::string::npos);
    EXPECT_NE(page.find(date, at), std::string::npos);
}
