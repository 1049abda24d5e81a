// Accuracy against cost (validation/bench_accuracy): the power-law fit on synthetic data with known
// exponents and residuals; the statistical error of a profile in closed form and as the expected E_nu of
// Gaussian noise; the log-log grid interpolation and the equal-accuracy table on constructed data; input
// checks of the MD error benchmark; a short MD run of a small layer whose errors follow 1/sqrt(cycles);
// and the main job's benchmark points from profile files.
#include <cmath>
#include <filesystem>
#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "shock/errors.hpp"
#include "shock/profile_io.hpp"
#include "synthetic_shock.hpp"
#include "validation/bench_accuracy.hpp"
#include "validation/metrics.hpp"
#include "scratch_dir.hpp"

using namespace granshock;
using namespace granshock::validation;
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------- power law

TEST(ValidationBenchAccuracy, PowerLawFitIsExactOnAPowerLaw) {
    const std::vector<double> x{5, 10, 20, 40, 80};
    std::vector<double> y;
    for (double v : x) y.push_back(0.3 * std::pow(v, -0.5));
    const PowerLawFit f = fit_power_law(x, y);
    EXPECT_NEAR(f.exponent, -0.5, 1e-12);
    EXPECT_NEAR(f.prefactor, 0.3, 1e-12);
    EXPECT_LT(f.exponent_err, 1e-10);
    EXPECT_EQ(f.points, 5u);
    EXPECT_NEAR(f.at(40), y[3], 1e-14);
    EXPECT_NEAR(f.solve_for(y[3]), 40.0, 1e-9);
    // Another exponent, to show the fit does not assume -1/2.
    std::vector<double> y2;
    for (double v : x) y2.push_back(7.0 * std::pow(v, -1.3));
    EXPECT_NEAR(fit_power_law(x, y2).exponent, -1.3, 1e-12);
}

TEST(ValidationBenchAccuracy, PowerLawSlopeErrorFromKnownResiduals) {
    // log x = 0, 1, 2, 3 and residuals (+d, -d, -d, +d), orthogonal to 1 and log x: the slope stays
    // exactly -0.5 and its standard error is sqrt(SSR / (n - 2) / Sxx) = sqrt(4 d^2 / 2 / 5).
    const double d = 0.05;
    const double r[4] = {d, -d, -d, d};
    std::vector<double> x, y;
    for (int i = 0; i < 4; ++i) {
        x.push_back(std::exp(double(i)));
        y.push_back(2.0 * std::exp(-0.5 * i + r[i]));
    }
    const PowerLawFit f = fit_power_law(x, y);
    EXPECT_NEAR(f.exponent, -0.5, 1e-12);
    EXPECT_NEAR(f.prefactor, 2.0, 1e-12);
    EXPECT_NEAR(f.exponent_err, d * std::sqrt(0.4), 1e-12);
    // Two points: an exact line and no residual to estimate the error from.
    EXPECT_TRUE(std::isnan(fit_power_law({1, 2}, {1, 0.5}).exponent_err));
}

TEST(ValidationBenchAccuracy, PowerLawBadInputIsAnError) {
    EXPECT_THROW(fit_power_law({1, 2, 3}, {1, 2}), std::invalid_argument);
    EXPECT_THROW(fit_power_law({1}, {1}), std::invalid_argument);
    EXPECT_THROW(fit_power_law({1, 2}, {1, 0}), std::invalid_argument);
    EXPECT_THROW(fit_power_law({1, -2}, {1, 1}), std::invalid_argument);
    EXPECT_THROW(fit_power_law({2, 2, 2}, {1, 2, 3}), std::invalid_argument);
    EXPECT_THROW(fit_power_law({1, 2}, {1, std::nan("")}), std::invalid_argument);
    const PowerLawFit rising = fit_power_law({1, 2}, {1, 2});
    EXPECT_THROW(rising.solve_for(0.5), std::domain_error); // an error that grows with cycles has no answer
}

// ---------------------------------------------------------------- statistical error

Profile tiny_profile() {
    Profile p;
    p.phase = {0.0, 0.5};
    p.z = {0.5, 1.5, 2.5, 3.5};
    p.nu = Field2(2, 4);
    p.nu_err = Field2(2, 4);
    p.T = Field2(2, 4);
    p.T_err = Field2(2, 4);
    const double nu[2][4] = {{0.4, 0.2, 0.005, 0.0}, {0.1, 0.3, 0.1, 0.0}};
    const double ne[2][4] = {{0.02, 0.02, 0.002, 0.0}, {0.01, 0.03, 0.02, 0.0}};
    const double T[2][4] = {{1.0, 2.0, 4.0, NAN}, {1.0, 1.0, 1.0, NAN}};
    const double Te[2][4] = {{0.1, 0.1, 1.0, NAN}, {0.05, 0.1, 0.2, NAN}};
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 4; ++i) {
            p.nu(k, i) = nu[k][i];
            p.nu_err(k, i) = ne[k][i];
            p.T(k, i) = T[k][i];
            p.T_err(k, i) = Te[k][i];
        }
    return p;
}

TEST(ValidationBenchAccuracy, StatisticalErrorInClosedForm) {
    const Profile p = tiny_profile();
    const StatisticalError e = statistical_error(p, 0.01);
    const double c = std::sqrt(2.0 / M_PI);
    // Phase 0: sum nu = 0.605, sum err = 0.042; phase 0.5: 0.5 and 0.06.
    EXPECT_NEAR(e.E_nu, 0.5 * c * (0.042 / 0.605 + 0.06 / 0.5), 1e-14);
    // E_T: sum nu T_err / sum nu T: (0.04 + 0.02 + 0.005) / (0.4 + 0.4 + 0.02) and (0.005 + 0.03 + 0.02) / 0.5.
    EXPECT_NEAR(e.E_T, 0.5 * c * (0.065 / 0.82 + 0.055 / 0.5), 1e-14);
    // Layer bins (nu >= 0.01): 0.05, 0.1 (phase 0); 0.1, 0.1, 0.2 (phase 0.5). The 0.005 bin is outside.
    EXPECT_EQ(e.layer_bins, 5u);
    EXPECT_NEAR(e.rse_nu, (0.05 + 0.1 + 0.1 + 0.1 + 0.2) / 5, 1e-14);
    // A stricter layer threshold selects fewer bins.
    EXPECT_EQ(statistical_error(p, 0.25).layer_bins, 2u);
    // Without error bars (a continuum profile) or without any layer bin: an error, not a zero.
    Profile q = p;
    q.nu_err = Field2();
    EXPECT_THROW(statistical_error(q), std::invalid_argument);
    EXPECT_THROW(statistical_error(p, 0.9), std::invalid_argument);
}

TEST(ValidationBenchAccuracy, StatisticalErrorIsTheExpectedEnuOfGaussianNoise) {
    // Two independent noisy copies of one mean profile, each with its error bars: E_nu between them is
    // on average sqrt(2) E_nu_stat (independent errors add in quadrature). 40 x 172 bins of noise give
    // the mean |difference| to about 1%, so 4% is a 4-sigma tolerance.
    granshock::testing::ToyShock toy;
    const Profile mean = granshock::testing::make_toy_profile(toy);
    std::mt19937_64 rng(12345);
    std::normal_distribution<double> g(0.0, 1.0);
    auto noisy = [&]() {
        Profile p = mean;
        p.engine = "md";
        p.nu_err = Field2(p.nu.P, p.nu.Z);
        p.T_err = Field2(p.nu.P, p.nu.Z);
        for (std::size_t j = 0; j < p.nu.v.size(); ++j) {
            const double s = 0.03 * mean.nu.v[j] + 1e-4;
            p.nu_err.v[j] = s;
            p.nu.v[j] = mean.nu.v[j] + s * g(rng);
            p.T_err.v[j] = 0.05 * mean.T.v[j];
            p.T.v[j] = mean.T.v[j] + p.T_err.v[j] * g(rng);
        }
        return p;
    };
    const Profile a = noisy(), b = noisy();
    const StatisticalError ea = statistical_error(a), eb = statistical_error(b);
    const Comparison c = compare_profiles(a, b);
    EXPECT_NEAR(c.E_nu_mean / std::hypot(ea.E_nu, eb.E_nu), 1.0, 0.04);
    EXPECT_NEAR(c.E_T_mean / std::hypot(ea.E_T, eb.E_T), 1.0, 0.04);
    EXPECT_NEAR(ea.rse_nu, 0.03, 0.005); // 3% relative errors (plus the small absolute floor)
}

// ---------------------------------------------------------------- equal accuracy

// Error 5 / cells, cost 1e-5 cells^2: a first-order scheme with a quadratic cost.
std::vector<GridPoint> first_order() {
    std::vector<GridPoint> g;
    for (double c : {800.0, 100.0, 400.0, 200.0}) g.push_back({c, 5.0 / c, 1e-5 * c * c}); // unsorted on purpose
    return g;
}

TEST(ValidationBenchAccuracy, GridCostInterpolatesInLogLog) {
    GridCost g = interpolate_grid_cost(first_order(), 0.02); // between 200 (0.025) and 400 (0.0125)
    EXPECT_TRUE(g.reached);
    EXPECT_FALSE(g.extrapolated);
    EXPECT_FALSE(g.coarsest);
    EXPECT_NEAR(g.cells, 250.0, 1e-9);
    EXPECT_NEAR(g.cost, 1e-5 * 250.0 * 250.0, 1e-12);
    // On a grid point exactly.
    g = interpolate_grid_cost(first_order(), 0.0125);
    EXPECT_NEAR(g.cells, 400.0, 1e-9);
    // Below the finest grid's error: along the last segment, flagged.
    g = interpolate_grid_cost(first_order(), 0.004);
    EXPECT_TRUE(g.reached);
    EXPECT_TRUE(g.extrapolated);
    EXPECT_NEAR(g.cells, 1250.0, 1e-6);
    EXPECT_NEAR(g.cost, 1e-5 * 1250.0 * 1250.0, 1e-9);
    // Above the coarsest grid's error: the coarsest grid, an upper bound.
    g = interpolate_grid_cost(first_order(), 0.1);
    EXPECT_TRUE(g.reached && g.coarsest);
    EXPECT_DOUBLE_EQ(g.cells, 100.0);
    // A series that stops converging (the last grid no better) cannot be extrapolated.
    std::vector<GridPoint> stalled = {{100, 0.08, 0.1}, {200, 0.06, 0.3}, {400, 0.06, 1.0}};
    EXPECT_FALSE(interpolate_grid_cost(stalled, 0.01).reached);
    // A non-monotone series: the first crossing from above counts.
    std::vector<GridPoint> bumpy = {{100, 0.08, 0.1}, {200, 0.03, 0.3}, {400, 0.05, 1.0}, {800, 0.01, 3.0}};
    g = interpolate_grid_cost(bumpy, 0.04);
    EXPECT_GT(g.cells, 100.0);
    EXPECT_LT(g.cells, 200.0);
    EXPECT_THROW(interpolate_grid_cost({}, 0.01), std::invalid_argument);
    EXPECT_THROW(interpolate_grid_cost(first_order(), 0.0), std::invalid_argument);
    EXPECT_THROW(interpolate_grid_cost({{100, 0.0, 1.0}}, 0.01), std::invalid_argument);
}

TEST(ValidationBenchAccuracy, EqualAccuracyTableOnConstructedData) {
    MdErrorScene md;
    md.scene = "shock-frictionless";
    md.transient = 20;
    md.cpu_per_cycle = 0.5;
    for (int n : {5, 10, 20, 40, 80}) {
        MdErrorRow r;
        r.cycles = n;
        md.rows.push_back(r);
    }
    md.E_stat_fit.exponent = -0.5;
    md.E_stat_fit.prefactor = 0.2; // E = 0.2 / sqrt(n): 2% at 100 cycles
    std::vector<ContinuumBenchRow> rows;
    auto add = [&](const std::string& scene, const std::string& integ, double rtol, int cells, double E, double cost,
                   const std::string& note = "") {
        ContinuumBenchRow r;
        r.scene = scene;
        r.integrator = integ;
        r.rtol = rtol;
        r.cells = cells;
        r.E_nu = E;
        r.cpu_per_cycle = cost;
        r.note = note;
        rows.push_back(r);
    };
    for (const auto& p : first_order()) {
        add("shock-frictionless", "sundials", 1e-4, int(p.cells), p.error, p.cost);
        add("shock-frictionless", "explicit", 0, int(p.cells), p.error, 10 * p.cost); // same error, 10x the cost
        add("shock-frictional", "sundials", 1e-4, int(p.cells), p.error / 10, p.cost / 10); // another scene: ignored
    }
    add("shock-frictionless", "sundials", 1e-7, 1600, 1e-9, 1e-9, "reference"); // not a point of any series
    const auto t = equal_accuracy(md, rows, {0.02, 0.001}, 12);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_NEAR(t[0].md_cycles, 100.0, 1e-9);
    EXPECT_NEAR(t[0].md_cpu_seconds, (20 + 100) * 0.5, 1e-9);
    EXPECT_TRUE(t[0].md_extrapolated); // 100 cycles lie beyond the measured 5..80
    EXPECT_EQ(t[0].continuum_series, "sundials rtol 1e-04");
    EXPECT_NEAR(t[0].continuum.cells, 250.0, 1e-9);
    EXPECT_NEAR(t[0].continuum_cpu_seconds, 12 * 0.625, 1e-9);
    EXPECT_NEAR(t[0].md_over_continuum, 60.0 / 7.5, 1e-9);
    // 0.1%: MD needs 40,000 cycles; the continuum only by extrapolation (5000 cells), flagged.
    EXPECT_NEAR(t[1].md_cycles, 40000.0, 1e-6);
    EXPECT_TRUE(t[1].continuum.extrapolated);
    EXPECT_NEAR(t[1].continuum.cells, 5000.0, 1e-6);
    EXPECT_NE(format_equal_accuracy(t).find("extrapolated"), std::string::npos);
    EXPECT_EQ(t[0].md_law, "error bars"); // no direct fit given: the error bars' law
    // With a direct fit (against an independent run) that one decides: E = 0.4 / sqrt(n) -> 400 cycles at 2%.
    MdErrorScene md2 = md;
    md2.E_ref_fit.exponent = -0.5;
    md2.E_ref_fit.prefactor = 0.4;
    md2.E_ref_fit.points = 4;
    const auto t2 = equal_accuracy(md2, rows, {0.02}, 12);
    EXPECT_EQ(t2[0].md_law, "direct");
    EXPECT_NEAR(t2[0].md_cycles, 400.0, 1e-9);
    EXPECT_NEAR(t2[0].md_cpu_seconds, (20 + 400) * 0.5, 1e-9);
    // A direct error that does not fall (independent runs that disagree by a floor): no cycle count is
    // extrapolated; targets below the floor are unreachable, those above every measured error need
    // the fewest cycles measured.
    MdErrorScene md3 = md;
    md3.E_ref_fit.exponent = -0.06;
    md3.E_ref_fit.exponent_err = 0.10;
    md3.E_ref_fit.prefactor = 0.12;
    md3.E_ref_fit.points = 4;
    for (std::size_t k = 0; k < md3.rows.size(); ++k) {
        md3.rows[k].reference = k + 1 == md3.rows.size();
        md3.rows[k].E_nu_ref_inf = md3.rows[k].reference ? std::nan("") : 0.09 + 0.01 * double(k % 3);
    }
    const auto t3 = equal_accuracy(md3, rows, {0.2, 0.05}, 12);
    EXPECT_EQ(t3[0].md_law, "direct, flat");
    EXPECT_NEAR(t3[0].md_floor, 0.09, 1e-12);
    EXPECT_EQ(t3[0].md_cycles, 5.0); // 20 % is above every measured error (at most 11 %): the fewest cycles
    EXPECT_TRUE(std::isnan(t3[1].md_cycles)); // 5 % is below the 9 % floor
    EXPECT_TRUE(std::isnan(t3[1].md_over_continuum));
    EXPECT_NE(format_equal_accuracy(t3).find("more replicas, not more cycles"), std::string::npos);
    // A falling direct error (md2: -0.5) has no floor.
    EXPECT_TRUE(std::isnan(t2[0].md_floor));
    // No continuum series converging: not reached, and no ratio.
    std::vector<ContinuumBenchRow> flat;
    for (int c : {100, 200}) {
        ContinuumBenchRow r;
        r.scene = md.scene;
        r.integrator = "sundials";
        r.cells = c;
        r.E_nu = 0.05;
        r.cpu_per_cycle = 0.1;
        flat.push_back(r);
    }
    const auto u = equal_accuracy(md, flat, {0.01}, 12);
    EXPECT_FALSE(u[0].continuum.reached);
    EXPECT_TRUE(std::isnan(u[0].md_over_continuum));
    EXPECT_NE(format_equal_accuracy(u).find("not reached"), std::string::npos);
}

// ---------------------------------------------------------------- the MD benchmark itself

TEST(ValidationBenchAccuracy, MdErrorOptionsAreChecked) {
    MdErrorOptions o;
    o.cycles = {5, 10};
    EXPECT_THROW(bench_md_error(o), InputError); // two points need a third run as reference
    o.cycles = {5, 5, 10};
    EXPECT_THROW(bench_md_error(o), InputError);
    o.cycles = {1, 5, 10};
    EXPECT_THROW(bench_md_error(o), InputError);
    o.cycles = {2, 4, 8};
    o.scenes = {"no-such-scene"};
    EXPECT_THROW(bench_md_error(o), InputError);
}

TEST(ValidationBenchAccuracy, SmallLayerErrorsFallAsOneOverSqrtCycles) {
    // 400 grains at the default scene's depth (H = 9.85): about 0.03 s per cycle.
    MdErrorOptions o;
    o.scenes = {"shock-frictionless"};
    o.overrides = {{"grains.count", "400"}, {"box.lx", "6.3738"}, {"box.ly", "6.3738"}, {"sampling.phases", "20"}};
    o.cycles = {4, 8, 16, 32, 64};
    o.transient_cycles = 5;
    const auto res = bench_md_error(o);
    ASSERT_EQ(res.size(), 1u);
    const MdErrorScene& r = res[0];
    ASSERT_EQ(r.rows.size(), 5u);
    EXPECT_TRUE(r.rows.back().reference);
    EXPECT_TRUE(std::isnan(r.rows.back().E_nu_ref));
    for (std::size_t i = 0; i + 1 < r.rows.size(); ++i) {
        EXPECT_EQ(r.rows[i].seed, r.rows[0].seed + i);
        EXPECT_GT(r.rows[i].stat.rse_nu, r.rows[i + 1].stat.rse_nu) << i; // more cycles, smaller errors
        // The direct error against the reference agrees with the error bars' prediction.
        EXPECT_NEAR(r.rows[i].E_nu_ref / r.rows[i].E_nu_predicted, 1.0, 0.35) << i;
    }
    // The exponents. Measured over six seeds (11..66) of this set-up: rse_nu -0.481 +- 0.005, E_nu_stat
    // -0.466 +- 0.009 (both a little shallower than -1/2: with md.blocks = min(10, cycles) the blocks grow
    // from one cycle, whose correlations the jackknife misses, to several), E_ref_inf -0.499 +- 0.05.
    // Tolerances: at least 4 standard deviations around -1/2 plus that bias.
    EXPECT_NEAR(r.rse_fit.exponent, -0.5, 0.06);
    EXPECT_NEAR(r.E_stat_fit.exponent, -0.5, 0.08);
    EXPECT_NEAR(r.E_ref_fit.exponent, -0.5, 0.2);
    EXPECT_GT(r.cpu_per_cycle, 0.0);
    const std::string text = format_bench_md_error(res);
    EXPECT_NE(text.find("exponent"), std::string::npos);
}

// ---------------------------------------------------------------- the main job's points

TEST(ValidationBenchAccuracy, MainJobBenchmarkPoints) {
    const fs::path dir = granshock::testing::scratch_dir("granshock_bench_accuracy_test");
    fs::remove_all(dir);
    fs::create_directories(dir);
    granshock::testing::ToyShock mdt;
    mdt.md_like = true;
    Profile md = granshock::testing::make_toy_profile(mdt);
    md.stats["wall_seconds"] = 100.0;
    const std::string mdpath = (dir / "md.h5").string();
    write_profile(md, mdpath, true);
    std::vector<std::string> cpaths;
    const double scale[3] = {1.04, 1.02, 1.0}; // 100, 200, 400 cells: 4% and 2% denser than the finest
    const int cells[3] = {100, 200, 400};
    for (int i = 0; i < 3; ++i) {
        granshock::testing::ToyShock t;
        t.overrides = {{"continuum.cells", std::to_string(cells[i])}};
        t.nu_scale = scale[i];
        Profile p = granshock::testing::make_toy_profile(t);
        p.stats["wall_seconds"] = 1.0 * (i + 1);
        cpaths.push_back((dir / fmt::format("c{}.h5", cells[i])).string());
        write_profile(p, cpaths.back(), true);
    }
    const auto j = main_job_benchmark({{mdpath, "MD, frictionless", "frictionless"}},
                                      {{"continuum, frictionless", "frictionless", {cpaths[1], cpaths[2], cpaths[0]}}});
    const StatisticalError se = statistical_error(read_profile(mdpath));
    const Scene s = parse_scene(md.scene, "md");
    int runs = 0, laws = 0, refs = 0;
    for (const auto& e : j) {
        const std::string kind = e["kind"];
        if (e["engine"] == "md") {
            EXPECT_EQ(e["series"], "MD, frictionless");
            const double n = e["cycles"].get<double>();
            // E ~ n^(-1/2) through the run; wall ~ (transient + n).
            EXPECT_NEAR(e["E_nu"].get<double>() * std::sqrt(n / s.sampling.cycles), se.E_nu, 1e-12 * se.E_nu);
            EXPECT_NEAR(e["wall_seconds"].get<double>(),
                        100.0 * (s.sampling.transient_cycles + n) / (s.sampling.transient_cycles + s.sampling.cycles), 1e-9);
            if (kind == "run") { ++runs; EXPECT_EQ(e["label"], fmt::format("{} cycles", s.sampling.cycles)); }
            else { EXPECT_EQ(kind, "law"); ++laws; }
        } else {
            EXPECT_EQ(e["engine"], "continuum");
            const int c = e["cells"];
            if (c == 400) {
                EXPECT_EQ(kind, "reference");
                EXPECT_TRUE(e["E_nu"].is_null());
                ++refs;
            } else {
                EXPECT_EQ(kind, "run");
                EXPECT_NEAR(e["E_nu"].get<double>(), c == 100 ? 0.04 : 0.02, 1e-6) << c; // to 1e-5 relative
                EXPECT_DOUBLE_EQ(e["wall_seconds"].get<double>(), c == 100 ? 1.0 : 2.0);
            }
        }
    }
    EXPECT_EQ(runs, 1);
    EXPECT_GE(laws, 20);
    EXPECT_EQ(refs, 1);
    EXPECT_EQ(j.size(), 1u + laws + 3u);
    // A continuum series needs two grids; an MD input needs error bars.
    EXPECT_THROW(main_job_benchmark({}, {{"c", "frictionless", {cpaths[0]}}}), std::invalid_argument);
    EXPECT_THROW(main_job_benchmark({{cpaths[0], "not MD", "frictionless"}}, {}), std::invalid_argument);
    EXPECT_THROW(main_job_benchmark({{(dir / "missing.h5").string(), "MD", "frictionless"}}, {}), InputError);
}

} // namespace
