#pragma once
// Slope limiters of the finite-volume reconstruction, registered by name ([continuum] limiter).
// A limiter maps the one-sided differences of a cell, dl = q_i - q_{i-1} and dr = q_{i+1} - q_i, to a
// limited slope s (per cell width). Every registered limiter is TVD: s = 0 at an extremum and
// |s| <= 2 min(|dl|, |dr|), so the face values q_i +- s/2 lie between the neighbouring cell values.
// That bound is what keeps reconstructed densities and temperatures positive and below nu_max
// whenever the cell averages are (fv_scheme.hpp relies on it).
#include <string>
#include <vector>

namespace granshock::continuum {

using SlopeLimiter = double (*)(double dl, double dr);

// The limiter registered under `name`; throws std::invalid_argument naming the known ones.
SlopeLimiter find_limiter(const std::string& name);

// Adds (or replaces) a limiter. It must satisfy the TVD bound above; the scheme's positivity depends on it.
void register_limiter(const std::string& name, SlopeLimiter limiter);

std::vector<std::string> limiter_names(); // "mc", "minmod", "vanleer", ... (sorted)

} // namespace granshock::continuum
