#pragma once
// The equation of state of the Jenkins-Richman continuum seen by a shock (docs/physics.md §3), with the
// elastic value of (1 + e) in the pressure, p = n T [1 + 4 G(nu)], and its adiabatic sound speed
//   c^2 = T [1 + 4G + 4 nu G'(nu) + (2/3)(1 + 4G)^2]   (-> 5T/3 as nu -> 0).
// The shock diagnostics need it for Mach numbers of fronts found in any profile (MD or continuum), so it
// lives here and not in the continuum solver (which has its own closure sets); both take g0 from
// physics/radial_distribution.hpp.
#include "physics/radial_distribution.hpp"

namespace granshock::shock {

// Radial distribution at contact, g0 = [1 - (nu/nu_max)^(4 nu_max/3)]^-1; NaN unless 0 <= nu < nu_max.
double g0(double nu);
// G = nu g0(nu) and its derivative dG/dnu (NaN outside 0 <= nu < nu_max).
double G(double nu);
double dG_dnu(double nu);
// Adiabatic sound speed c(nu, T). NaN unless 0 <= nu < nu_max and T >= 0 (callers see why in their notes).
double sound_speed(double nu, double T);

} // namespace granshock::shock
