#pragma once
// Normal restitution laws seen by the continuum's cooling term and pressure (docs/physics.md §§2–3).
// A law answers three questions at temperature T: the loss factor (1 - e^2) of the cooling term, the
// e of the pressure's (1 + e), and the e of one collision with normal impact speed g_n (which the
// Maxwellian averaging of Walton's rule in friction.cpp needs). Laws are registered by name. The MD's
// velocity-dependent law e(v) itself is physics::restitution_of_speed (physics/walton.hpp).
#include <memory>
#include <string>
#include <vector>

namespace granshock {
namespace continuum {

// A value and its derivative with respect to T.
struct ValueSlope {
    double v = 0, dv = 0;
};

// Bougie's temperature law e(T) = max[e0, 1 - (1 - e0) T^(3/8)] (sqrt(T) standing for the impact
// speed), with its T-derivative (at the kink T = 1 that of the branch T >= 1, i.e. 0).
ValueSlope restitution_of_temperature(double e0, double T);

// Exact Maxwellian averages of the velocity-dependent law for a pair at temperature T (normal
// relative speed weighted by g^k exp(-g^2/4T)), via regularised incomplete gamma functions:
//   1 - e_eff^2(T) = <1 - e(g)^2> with k = 3 (energy lost: frequency g, energy g^2),
//   e_p(T)          = <e(g)>       with k = 2 (momentum transferred: frequency g, impulse g).
// Both carry their exact T-derivative. The small-T limit is the pure power law in T^(3/8), the
// large-T limit 1 - e0^2 (resp. e0) up to terms in exp(-1/4T) and T^-2.
ValueSlope maxwell_loss_exact(double e0, double T);
ValueSlope maxwell_pressure_e_exact(double e0, double T);

class RestitutionLaw {
public:
    virtual ~RestitutionLaw() = default;
    virtual std::string name() const = 0;
    double e0() const { return e0_; }
    // Loss factor (1 - e^2) of the frictionless cooling term, grain-grain, at temperature T.
    virtual ValueSlope loss(double T) const = 0;
    // e in the pressure's (1 + e).
    virtual ValueSlope pressure_e(double T) const = 0;
    // Loss factor of sphere-wall collisions (normal speed weighted by v^3 exp(-v^2/2T)).
    virtual double wall_loss(double T) const = 0;
    // e of a single collision with normal relative speed g_n in a gas at temperature T.
    virtual double collision_e(double g_n, double T) const = 0;
    // Temperature above which collision_e(g, T) no longer depends on T (0: never depends on T or
    // on the impact speed, so every average is T-independent; +inf: depends at every T).
    virtual double constant_above() const = 0;
    // Impact speed at which collision_e has a kink (the switch to e0), or 0 if it has none; the
    // quadratures of friction.cpp put a panel edge there.
    virtual double speed_kink() const { return 0.0; }

protected:
    explicit RestitutionLaw(double e0) : e0_(e0) {}
    double e0_;
};

// Build the law registered under `name` ("temperature", "constant", "maxwell") for restitution e0
// in [0, 1]; throws std::invalid_argument naming the allowed laws, or a bad e0.
std::unique_ptr<RestitutionLaw> make_restitution_law(const std::string& name, double e0);

} // namespace continuum
} // namespace granshock
