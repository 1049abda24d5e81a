#include "shock/sound_speed.hpp"

#include <cmath>
#include <limits>

namespace granshock::shock {

namespace {
constexpr double exponent = 4.0 * nu_max_rcp / 3.0;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
bool valid_nu(double nu) { return nu >= 0.0 && nu < nu_max_rcp; }
} // namespace

double g0(double nu) {
    if (!valid_nu(nu)) return nan;
    return 1.0 / (1.0 - std::pow(nu / nu_max_rcp, exponent));
}

double G(double nu) { return nu * g0(nu); }

double dG_dnu(double nu) {
    if (!valid_nu(nu)) return nan;
    if (nu == 0.0) return 1.0; // g0(0) = 1 and nu g0' -> 0 (the power is > 1)
    // x = (nu/nu_max)^a, g0 = 1/(1-x), dg0/dnu = g0^2 a x / nu, so dG/dnu = g0 + nu dg0/dnu = g0 + g0^2 a x.
    const double x = std::pow(nu / nu_max_rcp, exponent);
    const double g = 1.0 / (1.0 - x);
    return g + g * g * exponent * x;
}

double sound_speed(double nu, double T) {
    if (!valid_nu(nu) || !(T >= 0.0)) return nan;
    const double Gv = G(nu);
    const double c2 = T * (1.0 + 4.0 * Gv + 4.0 * nu * dG_dnu(nu) + (2.0 / 3.0) * (1.0 + 4.0 * Gv) * (1.0 + 4.0 * Gv));
    return std::sqrt(c2);
}

} // namespace granshock::shock
