#pragma once
// The radial distribution at contact of the Jenkins-Richman closures (docs/physics.md §3),
//     g0(nu) = 1 / (1 - q),   q = (nu / nu_max)^(4 nu_max / 3),   nu_max = 0.65 (random close packing),
// and the pieces of its derivative. The continuum's closures (which compute q once per state and reuse
// it) and the shock diagnostics' sound speed (which needs G = nu g0 and dG/dnu for any profile) both
// use these. The functions assume 0 <= nu < nu_max; callers guard their own domains (the closures throw,
// the diagnostics return NaN), because what an out-of-range density means differs between them.
#include <cmath>

namespace granshock::physics {

inline constexpr double nu_max = 0.65;                    // random close packing, where g0 diverges
inline constexpr double g0_exponent = 4.0 * nu_max / 3.0; // the 4 nu_max / 3 of g0

// q = (nu/nu_max)^(4 nu_max/3), the packing term of g0.
inline double packing_term(double nu) { return std::pow(nu / nu_max, g0_exponent); }

// g0 from the packing term q.
inline double g0_of_q(double q) { return 1.0 / (1.0 - q); }

// nu dg0/dnu from q, written without the factor (nu/nu_max)^(a-1), which diverges at nu = 0 although
// its product with nu vanishes there: nu dg0/dnu = a g0^2 q.
inline double nu_dg0_dnu_of_q(double q) {
    const double g = g0_of_q(q);
    return g0_exponent * g * g * q;
}

// g0(nu) for 0 <= nu < nu_max.
inline double g0(double nu) { return g0_of_q(packing_term(nu)); }

} // namespace granshock::physics
