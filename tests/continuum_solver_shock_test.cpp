// Short shock runs of the default scenes: the three integrators agree within their tolerances, and
// every accepted step of every run is admissible (no NaN, n > 0, T > 0, nu < nu_max) with exact mass.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "continuum/closures.hpp"
#include "continuum/solver.hpp"
#include "shock/scene.hpp"

namespace {

using namespace granshock;

struct Watch {
    double min_n = 1e300, min_T = 1e300, max_nu = 0, max_drift = 0, mass0 = -1;
    long steps = 0;
    bool finite = true;
};

Profile run(const std::string& scene_name, const std::string& integrator, int cells, Watch& watch,
            std::vector<std::pair<std::string, std::string>> extra = {}) {
    std::vector<std::pair<std::string, std::string>> ov = {
        {"continuum.integrator", integrator}, {"continuum.cells", std::to_string(cells)},
        {"sampling.transient_cycles", "1"}, {"sampling.cycles", "1"}, {"sampling.phases", "10"},
        {"sampling.fine_phases", "50"}, {"continuum.rtol", "1e-5"}, {"continuum.atol", "1e-7"}};
    ov.insert(ov.end(), extra.begin(), extra.end());
    const Scene s = load_scene(scene_name, ov);
    // The mass from the widths of the grid the state lives on (an adapted grid moves).
    return continuum::solve(s, RunControl{}, [&](double, const std::vector<double>& U, const continuum::Semidiscretization& sd) {
        const int d = static_cast<int>(U.size()) / cells;
        double m = 0;
        for (int i = 0; i < cells; ++i) {
            const double* u = &U[static_cast<std::size_t>(i) * d];
            for (int k = 0; k < d; ++k) watch.finite = watch.finite && std::isfinite(u[k]);
            const double T = (u[2] - 0.5 * u[1] * u[1] / u[0]) / (1.5 * u[0]);
            watch.min_n = std::min(watch.min_n, u[0]);
            watch.min_T = std::min(watch.min_T, T);
            watch.max_nu = std::max(watch.max_nu, continuum::volume_fraction(u[0]));
            m += u[0] * sd.width(i);
        }
        if (watch.mass0 < 0) watch.mass0 = s.depth();
        watch.max_drift = std::max(watch.max_drift, std::abs(m - watch.mass0) / watch.mass0);
        ++watch.steps;
    });
}

// E_nu = int |nu_a - nu_b| dz / int nu_b dz and E_T = int nu_b |T_a - T_b| dz / int nu_b T_b dz,
// averaged over phases (the benchmark's error measures).
std::pair<double, double> profile_error(const Profile& a, const Profile& b) {
    double enu = 0, eT = 0;
    for (std::size_t k = 0; k < a.P(); ++k) {
        double n1 = 0, d1 = 0, n2 = 0, d2 = 0;
        for (std::size_t z = 0; z < a.Z(); ++z) {
            n1 += std::abs(a.nu(k, z) - b.nu(k, z));
            d1 += b.nu(k, z);
            n2 += b.nu(k, z) * std::abs(a.T(k, z) - b.T(k, z));
            d2 += b.nu(k, z) * b.T(k, z);
        }
        enu += n1 / d1;
        eT += n2 / d2;
    }
    return {enu / a.P(), eT / a.P()};
}

void expect_admissible(const Watch& w, const Profile& p, const std::string& what) {
    EXPECT_TRUE(w.finite) << what;
    EXPECT_GT(w.steps, 10) << what;
    EXPECT_GT(w.min_n, 0.0) << what;
    EXPECT_GT(w.min_T, 0.0) << what;
    EXPECT_LT(w.max_nu, continuum::nu_max) << what;
    EXPECT_LT(w.max_drift, 1e-12) << what << ": mass must be exact at every step";
    EXPECT_EQ(p.engine, "continuum");
    EXPECT_EQ(p.stats.at("min_density"), w.min_n) << what;
    for (const char* k : {"solver_steps", "solver_rhs_evals", "wall_seconds", "wall_seconds_per_cycle"})
        EXPECT_GT(p.stats.at(k), 0.0) << what << ": " << k;
    EXPECT_FALSE(p.stats_text.at("integrator").empty());
}

TEST(ShockRun, ThreeIntegratorsAgree) {
    std::map<std::string, Profile> prof;
    for (const char* integ : {"explicit", "sundials", "petsc"}) {
        Watch w;
        prof[integ] = run("shock-frictionless", integ, 120, w);
        expect_admissible(w, prof[integ], integ);
        std::printf("%s: steps %ld, rhs %g, jac %g, wall/cycle %.3f s, max nu %.4f, min T %.3g\n", integ, w.steps,
                    prof[integ].stats["solver_rhs_evals"], prof[integ].stats["solver_jac_evals"],
                    prof[integ].stats["wall_seconds_per_cycle"], w.max_nu, w.min_T);
    }
    const Profile& ref = prof["explicit"];
    ASSERT_EQ(ref.P(), 10u);
    ASSERT_EQ(ref.plate_pressure.size(), 50u);
    for (const char* integ : {"sundials", "petsc"}) {
        const auto [enu, eT] = profile_error(prof[integ], ref);
        std::printf("%s vs explicit: E_nu %.2e, E_T %.2e\n", integ, enu, eT);
        // rtol 1e-5 against a CFL-limited third-order reference: time errors far below the space error.
        EXPECT_LT(enu, 2e-3) << integ;
        EXPECT_LT(eT, 5e-3) << integ;
        double pmax = 0, dmax = 0;
        for (std::size_t b = 0; b < ref.plate_pressure.size(); ++b) {
            pmax = std::max(pmax, ref.plate_pressure[b]);
            dmax = std::max(dmax, std::abs(prof[integ].plate_pressure[b] - ref.plate_pressure[b]));
        }
        EXPECT_LT(dmax, 0.02 * pmax) << integ << ": plate pressure";
    }
}

TEST(ShockRun, ProfileIsPhysical) {
    Watch w;
    const Profile p = run("shock-frictionless", "sundials", 120, w);
    expect_admissible(w, p, "sundials");
    // The layer holds its mass in the lab frame: sum of nu over the bins times bin volume = H pi/6.
    const double bw = p.bin_width();
    for (std::size_t k = 0; k < p.P(); ++k) {
        double m = 0;
        for (std::size_t z = 0; z < p.Z(); ++z) m += p.nu(k, z) * bw;
        EXPECT_NEAR(m * 6.0 / 3.141592653589793, 9.845, 0.05) << "phase " << k;
        EXPECT_GT(p.z_cm[k], 0.5);
    }
    // The plate pressure has a single strong maximum (the impact) well above the static weight H g.
    const double pmax = *std::max_element(p.plate_pressure.begin(), p.plate_pressure.end());
    double mean = 0;
    for (double v : p.plate_pressure) mean += v / p.plate_pressure.size();
    EXPECT_GT(pmax, 3.0 * 9.845);
    // Averaged over a cycle the plate carries the weight (momentum balance of a periodic state), within
    // the transient of one cycle.
    EXPECT_NEAR(mean, 9.845, 0.25 * 9.845);
    EXPECT_TRUE(p.Theta.empty());
}

TEST(ShockRun, FrictionalScenesRun) {
    for (const char* model : {"effective-restitution", "two-temperature"}) {
        Watch w;
        const Profile p = run("shock-frictional", "sundials", 100, w, {{"continuum.friction", model}});
        expect_admissible(w, p, model);
        EXPECT_EQ(p.stats_text.at("friction"), model);
        if (std::string(model) == "two-temperature") {
            ASSERT_FALSE(p.Theta.empty());
            double th = 0;
            for (double v : p.Theta.v) { EXPECT_GE(v, 0.0); th = std::max(th, v); }
            EXPECT_GT(th, 0.0);
            EXPECT_EQ(p.rotational_energy.size(), p.P());
        } else {
            EXPECT_TRUE(p.Theta.empty());
        }
    }
}

} // namespace
