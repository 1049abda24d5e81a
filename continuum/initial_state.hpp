#pragma once
// The initial state of a continuum run: a settled slab at rest on the wall. Uniform volume fraction
// nu_slab and temperature T0 up to the height that holds exactly `depth` grains per area (the top cell
// partly filled), the density floor everywhere, so that sum n_i h_i = depth to round-off.
#include <vector>

#include "continuum/fv_scheme.hpp"

namespace granshock::continuum {

struct SlabSpec {
    double depth = 0;      // H = N / (lx ly), grains per area
    double nu_slab = 0.5;  // volume fraction of the slab
    double T0 = 1.0;       // initial temperature
    double Theta0 = 0.3;   // initial rotational temperature (two-temperature model only)
};

// Conserved state, cell-major. Throws std::invalid_argument if the slab does not fit below the lid.
std::vector<double> settled_slab(const Semidiscretization& sd, const SlabSpec& spec);

} // namespace granshock::continuum
