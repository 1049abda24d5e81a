#pragma once
// Slope limiters of the finite-volume reconstruction, registered by name ([continuum] limiter).
// A limiter maps the one-sided differences of a cell, dl = q_i - q_{i-1} and dr = q_{i+1} - q_i, to a
// limited slope s (per cell width). Every registered limiter is TVD: s = 0 at an extremum and
// |s| <= 2 min(|dl|, |dr|), so the face values q_i +- s/2 lie between the neighbouring cell values.
// That bound is what keeps reconstructed densities and temperatures positive and below nu_max
// whenever the cell averages are (fv_scheme.hpp relies on it).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace granshock::continuum {

using SlopeLimiter = double (*)(double dl, double dr);

// The built-in limiters, visible here so that the scheme's slope loop can inline the one in use
// (fv_scheme.cpp); the registry holds these same functions.
namespace limiter_rules {

// Each rule is written without branches (every value computed, one selected), so that the scheme's slope
// loop, which runs over many cells at once, compiles to vector code; the selected value is the same.
inline double minmod(double dl, double dr) {
    const double s = dl > 0.0 ? std::min(dl, dr) : std::max(dl, dr);
    return dl * dr <= 0.0 ? 0.0 : s;
}

// Monotonised central (van Leer 1977): the central slope, limited by twice either one-sided slope.
inline double monotonized_central(double dl, double dr) {
    const double c = 0.5 * (dl + dr);
    const double s = dl > 0.0 ? 1.0 : -1.0;
    const double m = s * std::min(std::min(std::abs(c), 2.0 * std::abs(dl)), 2.0 * std::abs(dr));
    return dl * dr <= 0.0 ? 0.0 : m;
}

// Van Leer's harmonic limiter: smooth away from extrema, which the Newton solvers appreciate.
// (Where dl dr <= 0 the quotient may be 0/0; it is computed and discarded.)
inline double van_leer(double dl, double dr) {
    const double h = 2.0 * dl * dr / (dl + dr);
    return dl * dr <= 0.0 ? 0.0 : h;
}

} // namespace limiter_rules

// The limiter registered under `name`; throws std::invalid_argument naming the known ones.
SlopeLimiter find_limiter(const std::string& name);

// Adds (or replaces) a limiter. It must satisfy the TVD bound above; the scheme's positivity depends on it.
void register_limiter(const std::string& name, SlopeLimiter limiter);

std::vector<std::string> limiter_names(); // "mc", "minmod", "vanleer", ... (sorted)

} // namespace granshock::continuum
