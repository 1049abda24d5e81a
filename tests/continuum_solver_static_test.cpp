// A static, elastic layer (Gamma = 0, e = 1): from the settled slab it must relax to hydrostatic
// equilibrium - at rest, isothermal, dp/dz = -n g - with the total mass exact at every step.
#include <gtest/gtest.h>

#include <string>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/grid.hpp"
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

// stretched: fine cells up to 20 (the layer, H ~ 9.8 at nu <= 0.65, sits below ~17), then cells growing
// up to the lid at 40, the top one 4 fine widths wide.
Relaxed relax(const std::string& integrator, int cells, double t_end, bool stretched = false) {
    const Scene scene = load_scene("shock-frictionless", {{"continuum.restitution", "constant"},
                                                          {"grain_grain.e0", "1.0"}, {"grain_wall.e0", "1.0"}});
    const std::unique_ptr<Closure> closure = make_closure(scene);
    SchemeSetup s;
    s.cells = cells;
    s.length = 40.0;
    if (stretched) {
        GridSpec g;
        g.cells = cells;
        g.length = s.length;
        g.fine_height = 20.0;
        g.stretch = 4.0;
        s.faces = stretched_faces(g);
    }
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
        for (int i = 0; i < cells; ++i) e += (V[i * 3 + 2] + V[i * 3] * sd.centre(i)) * sd.width(i);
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
        const double dc = sd.centre(i + 1) - sd.centre(i);
        num += std::abs((p[i + 1] - p[i]) / dc + nbar) * dc;
        den += nbar * dc;
    }
    r.T_spread = (Tmax - Tmin) / Tmax;
    r.residual = num / den;
    return r;
}

// A coarse and a fine relaxation: mass exact at every step (CVODE's projection restores what the inexact
// Newton solve leaves); at rest, isothermal, dp/dz = -n g up to discretisation errors that shrink with the
// grid. Measured on uniform grids (80 -> 160 cells): max|w| 1.7e-2 -> 7.4e-3, T spread 2.5e-2 -> 1.1e-2,
// residual 2.4e-3 -> 1.2e-3.
void expect_hydrostatic(const Relaxed& coarse, const Relaxed& fine, const std::string& what) {
    for (const auto& [name, r] : {std::pair{"coarse", coarse}, std::pair{"fine", fine}})
        std::printf("%s, %s: steps %ld, max|w| %.2e, T spread %.2e, hydrostatic residual %.2e, mass drift %.2e, "
                    "energy change %.3f\n", what.c_str(), name, r.steps, r.max_w, r.T_spread, r.residual, r.max_mass_drift,
                    r.energy_change);
    EXPECT_LT(coarse.max_mass_drift, 1e-13) << what;
    EXPECT_LT(fine.max_mass_drift, 1e-13) << what;
    EXPECT_LT(coarse.max_w, 0.03) << what;
    EXPECT_LT(coarse.T_spread, 0.04) << what;
    EXPECT_LT(coarse.residual, 5e-3) << what;
    EXPECT_LT(fine.max_w, 0.6 * coarse.max_w) << what;
    EXPECT_LT(fine.T_spread, 0.6 * coarse.T_spread) << what;
    EXPECT_LT(fine.residual, 0.7 * coarse.residual) << what;
}

TEST(StaticLayer, RelaxesToHydrostaticEquilibriumWithExactMass) {
    const Relaxed coarse = relax("sundials", 80, 400.0);
    const Relaxed fine = relax("sundials", 160, 400.0);
    expect_hydrostatic(coarse, fine, "uniform, 80 and 160 cells");
    // Known defect, measured rather than hidden: numerical mass diffusion at the free surface lifts mass
    // without work, so the elastic layer gains total energy, O(dz): +24% at 80 cells, +7% at 160.
    EXPECT_LT(std::abs(fine.energy_change), 0.5 * std::abs(coarse.energy_change));
}

TEST(StaticLayer, ExplicitConservesMassToRoundOff) {
    const Relaxed r = relax("explicit", 40, 20.0);
    std::printf("explicit, 40 cells: steps %ld, mass drift %.2e\n", r.steps, r.max_mass_drift);
    EXPECT_LT(r.max_mass_drift, 1e-13);
}

TEST(StaticLayer, StretchedGridRelaxesToHydrostaticEquilibriumWithExactMass) {
    // The same relaxation on stretched grids: the fine region (20 of the 40 sigma) holds the layer, so
    // 50 and 100 stretched cells resolve it like 80 and 160 uniform ones while the dilute top gets
    // growing cells. The same bounds as on the uniform grid, mass exact at every step.
    expect_hydrostatic(relax("sundials", 50, 400.0, true), relax("sundials", 100, 400.0, true), "stretched, 50 and 100 cells");
}

TEST(StaticLayer, StretchedGridExplicitConservesMassToRoundOff) {
    // No projection here: the flux form itself conserves sum n_i h_i on a grid of varying widths.
    const Relaxed r = relax("explicit", 30, 20.0, true);
    std::printf("explicit, 30 stretched cells: steps %ld, mass drift %.2e\n", r.steps, r.max_mass_drift);
    EXPECT_LT(r.max_mass_drift, 1e-13);
}

} // namespace
