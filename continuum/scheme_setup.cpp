#include "continuum/scheme_setup.hpp"

#include "continuum/grid.hpp"
#include "continuum/named_registry.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granshock::continuum {

namespace {

// A plate condition sets the wall's heat flux in the scheme (docs/physics.md §3): none (adiabatic), or
// the energy the inelastic plate absorbs.
using PlateCondition = void (*)(SchemeSetup&);

const NamedRegistry<PlateCondition>& plate_conditions() {
    static const NamedRegistry<PlateCondition> r(
        "continuum.plate_bc", "plate condition",
        {{"adiabatic", +[](SchemeSetup& s) { s.inelastic_wall = false; }},
         {"inelastic", +[](SchemeSetup& s) { s.inelastic_wall = true; }}});
    return r;
}

} // namespace

std::vector<std::string> plate_condition_names() { return plate_conditions().names(); }

SchemeSetup scheme_setup(const Scene& scene) {
    const ContinuumSettings& cs = scene.continuum;
    SchemeSetup s;
    s.cells = cs.cells;
    s.length = cs.lid_height;
    if (cs.grid != "uniform") {
        GridSpec g;
        g.cells = cs.cells;
        g.length = cs.lid_height;
        g.fine_height = cs.fine_height > 0.0 ? cs.fine_height : default_fine_height(scene);
        g.stretch = cs.stretch;
        // A fine region reaching the lid is the uniform grid.
        if (g.fine_height < g.length) s.faces = make_faces(cs.grid, g);
    }
    s.n_floor = cs.density_floor * 6.0 / std::numbers::pi;
    plate_conditions().at(cs.plate_bc)(s);
    s.limiter = find_limiter(cs.limiter);
    const double gamma = scene.drive.gamma, omega = scene.drive.omega();
    s.gravity = [gamma, omega](double t) { return -(1.0 + gamma * std::cos(omega * t)); };
    return s;
}

} // namespace granshock::continuum
