#pragma once
// The scheme parameters a scene implies: grid, lid, floor, plate boundary, limiter and the plate-frame
// gravity g_eff(t) = -g [1 + Gamma cos(omega t)] (g = 1). Shared by solve(), the tests and the benchmarks.
#include "continuum/fv_scheme.hpp"
#include "shock/scene.hpp"

namespace granshock::continuum {

// Throws std::invalid_argument on an unknown limiter or plate boundary condition.
SchemeSetup scheme_setup(const Scene& scene);

} // namespace granshock::continuum
