#include "continuum/scheme_setup.hpp"

#include "continuum/grid.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granshock::continuum {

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
    if (cs.plate_bc == "adiabatic") s.inelastic_wall = false;
    else if (cs.plate_bc == "inelastic") s.inelastic_wall = true;
    else
        throw std::invalid_argument("continuum.plate_bc = \"" + cs.plate_bc + "\": unknown; known: adiabatic, inelastic");
    s.limiter = find_limiter(cs.limiter);
    const double gamma = scene.drive.gamma, omega = scene.drive.omega();
    s.gravity = [gamma, omega](double t) { return -(1.0 + gamma * std::cos(omega * t)); };
    return s;
}

} // namespace granshock::continuum
