// The check of the MD's error bars (validation/bench_errors.hpp): the z-score RMS is computed as defined
// (against profiles built so that every z-score is known, and against an independent loop over the two
// ensembles of a small layer), the ensembles are independent and reused from their directory bitwise,
// and the raw per-block results give the very profile simulate_replicas gives.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "md/simulation.hpp"
#include "scratch_dir.hpp"
#include "small_layer_scene.hpp"
#include "shock/errors.hpp"
#include "shock/scene.hpp"
#include "validation/bench_errors.hpp"

using namespace granshock;
using namespace granshock::validation;
namespace fs = std::filesystem;

namespace {

ErrorsOptions options(const fs::path& dir) {
    ErrorsOptions o;
    // Frictional, so that Theta is checked too; 4 blocks of one cycle per replica.
    o.scenes = {granshock::testing::small_layer_scene(dir, true, "fine_phases = 50\n")};
    o.replicas = 2;
    o.cycles = 4;
    o.transient = 2;
    o.md_dir = (dir / "md").string();
    return o;
}

// The RMS of (a - b) / sqrt(ea^2 + eb^2) over the values that count, written out again here.
double rms_by_hand(const std::vector<double>& a, const std::vector<double>& ea, const std::vector<double>& b,
                   const std::vector<double>& eb, const std::vector<bool>& counts, int& n) {
    double s = 0;
    n = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double d = std::sqrt(ea[i] * ea[i] + eb[i] * eb[i]);
        if (!counts[i] || d == 0) continue;
        s += (a[i] - b[i]) * (a[i] - b[i]) / (d * d);
        ++n;
    }
    return std::sqrt(s / n);
}

const FieldAgreement& field(const std::vector<FieldAgreement>& f, const std::string& name) {
    for (const auto& x : f)
        if (x.field == name) return x;
    throw std::runtime_error("no field " + name);
}

} // namespace

// Two synthetic profiles: 2 x 3 bins, one of them below nu_min (left out), one with zero errors (left out).
TEST(ValidationBenchErrors, ZScoreRmsOfKnownDifferences) {
    Profile a, b;
    for (Profile* p : {&a, &b}) {
        p->nu = p->nu_err = p->nu_vol = p->nu_vol_err = p->T = p->T_err = p->w = p->w_err = Field2(2, 3);
        p->plate_pressure = p->plate_pressure_err = {0.0, 0.0, 0.0};
        p->z_cm = p->z_cm_err = {0.0, 0.0};
    }
    // nu: bins 0..5 with a's nu 0.3 except bin 2 (0.001, below nu_min in both) and bin 4 (zero errors).
    for (std::size_t i = 0; i < 6; ++i) {
        a.nu.v[i] = b.nu.v[i] = (i == 2 ? 0.001 : 0.3);
        a.nu_err.v[i] = 0.03;
        b.nu_err.v[i] = 0.04; // combined error 0.05
        a.T.v[i] = 1.0 + 0.05 * static_cast<double>(i); // z = i for T
        b.T.v[i] = 1.0;
        a.T_err.v[i] = b.T_err.v[i] = 0.05 / std::sqrt(2.0);
        a.w_err.v[i] = b.w_err.v[i] = a.nu_vol_err.v[i] = b.nu_vol_err.v[i] = 1.0;
    }
    a.nu.v[0] += 0.1; // z = 2 for nu in bin 0
    a.nu_err.v[4] = b.nu_err.v[4] = 0;
    a.T_err.v[4] = b.T_err.v[4] = 0;
    a.plate_pressure = {1.0, 2.0, 3.0};
    a.plate_pressure_err = {0.5, 0.0, 0.5};
    b.plate_pressure_err = {0.0, 0.0, 0.5}; // fine phase 1 has no error at all: left out
    b.plate_pressure = {0.0, 2.0, 3.0 - std::sqrt(0.5)};
    a.z_cm = {1.0, 1.0};
    b.z_cm = {1.0, 1.0};
    a.z_cm_err = b.z_cm_err = {0.1, 0.1};
    const auto f = error_agreement(a, b, 0.01, 0.7, 1.3);
    // nu: bins 0, 1, 3, 5 count; z = 2, 0, 0, 0: RMS 1.
    EXPECT_EQ(field(f, "nu").values, 4);
    EXPECT_NEAR(field(f, "nu").rms, 1.0, 1e-12);
    EXPECT_NEAR(field(f, "nu").max_abs, 2.0, 1e-12);
    EXPECT_TRUE(field(f, "nu").pass);
    // T: bins 0, 1, 3, 5; z = 0, 1, 3, 5: RMS sqrt(35 / 4).
    EXPECT_EQ(field(f, "T").values, 4);
    EXPECT_NEAR(field(f, "T").rms, std::sqrt(35.0 / 4.0), 1e-12);
    EXPECT_FALSE(field(f, "T").pass);
    // w and nu_vol: no difference at all, RMS 0 (fails the band: errors far too large).
    EXPECT_EQ(field(f, "w").values, 5);
    EXPECT_EQ(field(f, "w").rms, 0.0);
    EXPECT_FALSE(field(f, "w").pass);
    // plate pressure: phases 0 and 2; z = 2 and 1: RMS sqrt(5/2).
    EXPECT_EQ(field(f, "plate_pressure").values, 2);
    EXPECT_NEAR(field(f, "plate_pressure").rms, std::sqrt(2.5), 1e-12);
    EXPECT_EQ(field(f, "z_cm").values, 2);
    EXPECT_EQ(field(f, "z_cm").rms, 0.0);
    // Different grids are refused.
    b.nu = Field2(2, 2);
    EXPECT_THROW(error_agreement(a, b, 0.01, 0.7, 1.3), InputError);
}

TEST(ValidationBenchErrors, TwoIndependentEnsemblesOfASmallLayer) {
    const fs::path dir = granshock::testing::scratch_dir("bench_errors");
    const ErrorsOptions o = options(dir);
    const ErrorsResult r = bench_errors(o);
    ASSERT_EQ(r.scenes.size(), 1u);
    const ErrorsScene& s = r.scenes[0];
    EXPECT_EQ(s.seed_a, 5u);
    EXPECT_EQ(s.seed_b, 5u + 7919u);
    EXPECT_GT(s.wall_seconds, 0);
    EXPECT_TRUE(fs::exists(s.path_a) && fs::exists(s.path_b) && s.path_a != s.path_b);
    ASSERT_FALSE(s.a.Theta.empty());
    EXPECT_NE(s.a.nu.v, s.b.nu.v); // other seeds: other trajectories
    EXPECT_EQ(s.a.stats.at("replicas"), 2);
    EXPECT_EQ(s.a.stats.at("cycles_averaged"), 4);

    // Every field's RMS, again by hand from the two profiles.
    std::vector<bool> dense(s.a.nu.v.size());
    for (std::size_t i = 0; i < dense.size(); ++i) dense[i] = 0.5 * (s.a.nu.v[i] + s.b.nu.v[i]) > 0.01;
    struct Two {
        const char* name;
        const Field2 &a, &ea, &b, &eb;
    };
    const std::vector<Two> two = {{"nu", s.a.nu, s.a.nu_err, s.b.nu, s.b.nu_err},
                                  {"nu_vol", s.a.nu_vol, s.a.nu_vol_err, s.b.nu_vol, s.b.nu_vol_err},
                                  {"T", s.a.T, s.a.T_err, s.b.T, s.b.T_err},
                                  {"w", s.a.w, s.a.w_err, s.b.w, s.b.w_err},
                                  {"Theta", s.a.Theta, s.a.Theta_err, s.b.Theta, s.b.Theta_err}};
    ASSERT_EQ(s.fields.size(), 7u);
    for (const Two& t : two) {
        int n = 0;
        const double want = rms_by_hand(t.a.v, t.ea.v, t.b.v, t.eb.v, dense, n);
        EXPECT_GT(n, 10) << t.name;
        EXPECT_EQ(field(s.fields, t.name).values, n) << t.name;
        EXPECT_NEAR(field(s.fields, t.name).rms, want, 1e-12 * want) << t.name;
        EXPECT_EQ(field(s.fields, t.name).pass, want >= 0.7 && want <= 1.3) << t.name;
    }
    int n = 0;
    const double pp = rms_by_hand(s.a.plate_pressure, s.a.plate_pressure_err, s.b.plate_pressure, s.b.plate_pressure_err,
                                  std::vector<bool>(s.a.plate_pressure.size(), true), n);
    EXPECT_GT(n, 0);
    EXPECT_NEAR(field(s.fields, "plate_pressure").rms, pp, 1e-12 * pp);
    const double zc = rms_by_hand(s.a.z_cm, s.a.z_cm_err, s.b.z_cm, s.b.z_cm_err, std::vector<bool>(s.a.z_cm.size(), true), n);
    EXPECT_EQ(n, 10);
    EXPECT_NEAR(field(s.fields, "z_cm").rms, zc, 1e-12 * zc);

    // The raw results give the profile simulate_replicas gives, bitwise.
    const Scene sa = load_scene(o.scenes[0], {{"sampling.cycles", "4"}, {"sampling.transient_cycles", "2"}});
    const Profile direct = md::simulate_replicas(sa, RunControl{}, 0, 2);
    EXPECT_EQ(direct.nu.v, s.a.nu.v);
    EXPECT_EQ(direct.nu_err.v, s.a.nu_err.v);
    EXPECT_EQ(direct.T_err.v, s.a.T_err.v);
    EXPECT_EQ(direct.plate_pressure_err, s.a.plate_pressure_err);
    EXPECT_EQ(direct.stats.at("collisions_per_grain_per_cycle_gg"), s.a.stats.at("collisions_per_grain_per_cycle_gg"));

    // Again: both ensembles from the cache, bitwise the same numbers; a damaged cache file is run again.
    const ErrorsResult again = bench_errors(o);
    EXPECT_EQ(again.scenes[0].wall_seconds, 0.0);
    for (std::size_t i = 0; i < s.fields.size(); ++i) EXPECT_EQ(again.scenes[0].fields[i].rms, s.fields[i].rms);
    fs::resize_file(s.path_b, fs::file_size(s.path_b) / 2);
    const ErrorsResult mended = bench_errors(o);
    EXPECT_GT(mended.scenes[0].wall_seconds, 0.0);
    EXPECT_EQ(mended.scenes[0].b.nu_err.v, s.b.nu_err.v);

    const auto doc = errors_json(r, o);
    EXPECT_EQ(doc["scenes"][0]["fields"].size(), 7u);
    EXPECT_EQ(doc["scenes"][0]["label"], "small");
    EXPECT_NE(format_bench_errors(r, o).find("plate_pressure"), std::string::npos);
}

TEST(ValidationBenchErrors, BadScenesAreRefusedBeforeAnyRun) {
    const fs::path dir = granshock::testing::scratch_dir("bench_errors_bad");
    ErrorsOptions o = options(dir);
    o.scenes.push_back("no-such-scene");
    EXPECT_THROW(bench_errors(o), InputError);
    o = options(dir);
    o.replicas = 1;
    EXPECT_THROW(bench_errors(o), InputError);
    EXPECT_FALSE(fs::exists(dir / "md"));
}
