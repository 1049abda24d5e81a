#include "shock/sound_speed.hpp"

#include <cmath>
#include <limits>

namespace granshock::shock {

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
bool valid_nu(double nu) { return nu >= 0.0 && nu < physics::nu_max; }
} // namespace

double g0(double nu) {
    if (!valid_nu(nu)) return nan;
    return physics::g0(nu);
}

double G(double nu) { return nu * g0(nu); }

double dG_dnu(double nu) {
    if (!valid_nu(nu)) return nan;
    if (nu == 0.0) return 1.0; // g0(0) = 1 and nu g0' -> 0 (the power is > 1)
    // dG/dnu = g0 + nu dg0/dnu.
    const double q = physics::packing_term(nu);
    return physics::g0_of_q(q) + physics::nu_dg0_dnu_of_q(q);
}

double sound_speed(double nu, double T) {
    if (!valid_nu(nu) || !(T >= 0.0)) return nan;
    const double Gv = G(nu);
    const double c2 = T * (1.0 + 4.0 * Gv + 4.0 * nu * dG_dnu(nu) + (2.0 / 3.0) * (1.0 + 4.0 * Gv) * (1.0 + 4.0 * Gv));
    return std::sqrt(c2);
}

} // namespace granshock::shock
