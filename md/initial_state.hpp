#pragma once
// Initial states for the MD engine, from the portable generator in md/rng.hpp only, so a seed gives
// the same state on every platform.
#include <vector>

#include "md/engine_config.hpp"
#include "md/rng.hpp"
#include "md/vec3.hpp"

namespace granshock::md {

struct InitialState {
    std::vector<Vec3> r, v, w; // w empty: no spin
};

// Plate mode: random sequential placement of non-overlapping spheres above the plate at rest
// (plate at its lowest, t = 0), filling a slab at volume fraction about 0.25 (the slab grows if
// placement gets hard), with small random velocities (each component uniform in [-0.1, 0.1]).
InitialState random_layer(const EngineConfig& c, Rng& rng);

// Cube mode: an FCC lattice (the first N sites of the smallest FCC block holding N) with Gaussian
// velocities at temperature T, zero total momentum. Throws std::invalid_argument if the density
// is too high for the lattice to be overlap-free.
InitialState cube_lattice(const EngineConfig& c, Rng& rng, double T = 1.0);

} // namespace granshock::md
