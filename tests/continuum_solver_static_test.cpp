// A static, elastic layer (Gamma = 0, e = 1): from the settled slab it must relax to hydrostatic
// equilibrium - at rest, isothermal, dp/dz = -n g - with the total mass exact at every step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/initial_state.hpp"
#include "continuum/integrator.hpp"
#include "continuum/limiters.hpp"
#include "shock/scene.hpp"

namespace {

using namespace granshock;
using namespace granshock::continuum;

struct Relaxed {
    double max_w = 0, T_spread = 0, residual = 0, max_mass_drift = 0, energy_change = 0;
    long steps = 0;
};

Relaxed relax(const std::string& integrator, int cells, double t_end) {
    const Scene scene = load_scene("shock-frictionless", {{"continuum.restitution", "constant"},
                                                          {"grain_grain.e0", "1.0"}, {"grain_wall.e0", "1.0"}});
    const std::unique_ptr<Closure> closure = make_closure(scene);
    SchemeSetup s;
    s.cells = cells;
    s.length = 40.0;
    s.n_floor = 1e-6 * 6.0 / 3.141592653589793;
    s.limiter = find_limiter("minmod");
    s.gravity = [](double) { return -1.0; };
    const Semidiscretization sd(*closure, s);
    IntegratorSetup is;
    is.U0 = settled_slab(sd, SlabSpec{scene.depth()});
    is.rtol = 1e-7;
    is.atol = 1e-9;
    is.dt_max = 1.0;
    const double m0 = sd.mass(is.U0.data());
    EXPECT_NEAR(m0, scene.depth(), 1e-12 * scene.depth()) << "the slab holds exactly N/(lx ly)";
    auto integ = make_integrator(integrator, sd, is);
    Relaxed r;
    std::vector<double> U;
    while (integ->time() < t_end) {
        integ->step();
        integ->interpolate(integ->time(), U);
        r.max_mass_drift = std::max(r.max_mass_drift, std::abs(sd.mass(U.data()) - m0) / m0);
        ++r.steps;
    }
    integ->interpolate(t_end, U);
    // Total energy (thermal + kinetic + potential -g z per unit mass): conserved by the PDE here.
    auto energy = [&](const std::vector<double>& V) {
        double e = 0;
        for (int i = 0; i < cells; ++i) e += (V[i * 3 + 2] + V[i * 3] * (i + 0.5) * sd.dz()) * sd.dz();
        return e;
    };
    r.energy_change = energy(U) / energy(is.U0) - 1.0;
    // Bulk of the layer: cells denser than a tenth of the wall density (the free surface, where n
    // drops to the floor within a few cells, is excluded from the balance check).
    const double n_wall = U[0];
    double Tmin = 1e300, Tmax = 0, num = 0, den = 0;
    std::vector<double> p(static_cast<std::size_t>(cells));
    for (int i = 0; i < cells; ++i) {
        const Primitive q = sd.primitive(U.data(), i);
        p[i] = closure->eval(q.n, q.T).p;
        if (q.n < 0.1 * n_wall) continue;
        r.max_w = std::max(r.max_w, std::abs(q.w));
        Tmin = std::min(Tmin, q.T);
        Tmax = std::max(Tmax, q.T);
    }
    for (int i = 0; i + 1 < cells; ++i) {
        const double nl = U[i * 3], nr = U[(i + 1) * 3];
        if (std::min(nl, nr) < 0.1 * n_wall) continue;
        const double nbar = 0.5 * (nl + nr);
        num += std::abs((p[i + 1] - p[i]) / sd.dz() + nbar) * sd.dz();
        den += nbar * sd.dz();
    }
    r.T_spread = (Tmax - Tmin) / Tmax;
    r.residual = num / den;
    return r;
}

TEST(StaticLayer, RelaxesToHydrostaticEquilibriumWithExactMass) {
    const Relaxed coarse = relax("sundials", 80, 400.0);
    const Relaxed fine = relax("sundials", 160, 400.0);
    for (const auto& [name, r] : {std::pair{"80", coarse}, std::pair{"160", fine}})
        std::printf("%s cells: steps %ld, max|w| %.2e, T spread %.2e, hydrostatic residual %.2e, mass drift %.2e, "
                    "energy change %.3f\n", name, r.steps, r.max_w, r.T_spread, r.residual, r.max_mass_drift, r.energy_change);
    // Mass: exact at every step (CVODE's projection restores what the inexact Newton solve leaves).
    EXPECT_LT(coarse.max_mass_drift, 1e-13);
    EXPECT_LT(fine.max_mass_drift, 1e-13);
    // At rest, isothermal, dp/dz = -n g: discretisation errors that shrink with the grid. Measured
    // (80 -> 160 cells): max|w| 1.7e-2 -> 7.4e-3, T spread 2.5e-2 -> 1.1e-2, residual 2.4e-3 -> 1.2e-3.
    EXPECT_LT(coarse.max_w, 0.03);
    EXPECT_LT(coarse.T_spread, 0.04);
    EXPECT_LT(coarse.residual, 5e-3);
    EXPECT_LT(fine.max_w, 0.6 * coarse.max_w);
    EXPECT_LT(fine.T_spread, 0.6 * coarse.T_spread);
    EXPECT_LT(fine.residual, 0.7 * coarse.residual);
    // Known defect, measured rather than hidden: numerical mass diffusion at the free surface lifts mass
    // without work, so the elastic layer gains total energy, O(dz): +24% at 80 cells, +7% at 160.
    EXPECT_LT(std::abs(fine.energy_change), 0.5 * std::abs(coarse.energy_change));
}

TEST(StaticLayer, ExplicitConservesMassToRoundOff) {
    const Relaxed r = relax("explicit", 40, 20.0);
    std::printf("explicit, 40 cells: steps %ld, mass drift %.2e\n", r.steps, r.max_mass_drift);
    EXPECT_LT(r.max_mass_drift, 1e-13);
}

} // namespace
