#pragma once
// The scheme parameters a scene implies: grid (continuum.grid, grid.hpp), lid, floor, plate boundary, limiter and the plate-frame
// gravity g_eff(t) = -g [1 + Gamma cos(omega t)] (g = 1). Shared by solve(), the tests and the benchmarks.
#include <string>
#include <vector>

#include "continuum/fv_scheme.hpp"
#include "shock/scene.hpp"

namespace granshock::continuum {

// Throws std::invalid_argument on an unknown limiter, grid or plate boundary condition, or bad grid parameters.
SchemeSetup scheme_setup(const Scene& scene);

// The registered plate boundary conditions (continuum.plate_bc): "adiabatic", "inelastic" (sorted).
std::vector<std::string> plate_condition_names();

} // namespace granshock::continuum
