// Positivity of the thermal energy in cold, fast gas: the semi-discrete thermal-energy rate of a cell
// must be O(T) (the velocity-slope bound of fv_scheme.cpp), or a dilute falling gas cools through
// T = 0 in finite time. Checked on the rate itself, at temperatures from 1e-4 down to 1e-12, and on
// the run that used to fail (vanleer, frictional scene, stretched grid).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/limiters.hpp"
#include "continuum/solver.hpp"
#include "continuum_test_setup.hpp"
#include "shock/run_control.hpp"
#include "shock/scene.hpp"

namespace {

using namespace granshock;
using namespace granshock::continuum;

// The largest relative loss rate -dE_th/dt / E_th over the interior cells of a dilute gas (nu ~ 5e-4)
// at temperature T0 falling at w = -5 + a z: a > 0 expands it (the upper gas falls slower), the case
// in which outflow of a face velocity below the cell mean takes kinetic energy from the thermal one.
double worst_relative_loss(const std::string& limiter, double T0, double a) {
    const Scene scene = load_scene("shock-frictionless", {});
    const std::unique_ptr<Closure> closure = make_closure(scene);
    const Semidiscretization sd(*closure, test_support::scheme_setup_for_test(40, 20.0, -1.0, limiter));
    const int d = sd.dof();
    std::vector<double> V(static_cast<std::size_t>(sd.size())), dV(V.size());
    const double n = 1e-3;
    for (int i = 0; i < sd.cells(); ++i) {
        const double w = -5.0 + a * sd.centre(i);
        V[i * d + 0] = n;
        V[i * d + 1] = n * w;
        V[i * d + 2] = 1.5 * n * T0;
    }
    EXPECT_TRUE(sd.rhs_internal(0.0, V.data(), dV.data()));
    double worst = 0;
    for (int i = 3; i < sd.cells() - 3; ++i) worst = std::max(worst, -dV[i * d + 2] / V[i * d + 2]);
    return worst;
}

TEST(ContinuumSchemePositivity, ColdExpandingGasLosesThermalEnergyNoFasterThanItFlushes) {
    // The flush rate of a cell is |w| / h = 5 / 0.5 = 10 per unit time; every O(T) loss is a few of
    // those. Without the bound the kinetic term alone grows as 1/T: measured 253, 2.6e6 at T = 1e-8,
    // 1e-12 for a = 0.05 and 2e6, 2e10 for a = 1 (every limiter: the slopes of a linear w are exact).
    for (const char* lim : {"vanleer", "minmod", "mc"}) {
        for (double a : {0.05, 0.2, 1.0}) {
            for (double T0 : {1e-4, 1e-8, 1e-12}) {
                const double loss = worst_relative_loss(lim, T0, a);
                EXPECT_LT(loss, 100.0) << lim << " a = " << a << " T = " << T0;
            }
        }
    }
}

TEST(ContinuumSchemePositivity, VanleerRunsTheFrictionalSceneOnAStretchedGrid) {
    // This run stopped in its fourth cycle with T <= 0 in the dilute falling gas at z' ~ 27 before the
    // velocity-slope bound.
    const Scene s = load_scene("shock-frictional", {{"continuum.grid", "stretched"}, {"continuum.limiter", "vanleer"},
                                                    {"continuum.cells", "200"}, {"continuum.rtol", "1e-3"},
                                                    {"continuum.atol", "1e-5"}, {"sampling.transient_cycles", "4"},
                                                    {"sampling.cycles", "1"}, {"sampling.phases", "4"}});
    Profile p;
    ASSERT_NO_THROW(p = continuum::solve(s, RunControl{}));
    EXPECT_GT(p.stats.at("min_temperature"), 0.0);
    EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-12);
}

} // namespace
