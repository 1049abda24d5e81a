// Constitutive closures of the 1D Jenkins-Richman equations (docs/physics.md §§3–4).
//
// A closure is assembled from three independently registered parts, each chosen by name from the
// scene's [continuum] table:
//   closure set  ("bougie", "enskog", "garzo-dufty") - the transport forms: pressure, viscosities,
//                                        conductivity (and, for "garzo-dufty", the heat flux -mu dn/dz);
//   restitution  ("temperature", ...)   - the normal restitution law seen by the cooling term;
//   friction     ("none", ...)          - how Walton's tangential rule enters the cooling/exchange.
// Each registry is a map from name to factory, so adding a model is one function plus one line in
// its table. The finite-volume core sees only the Closure interface of closures.hpp.
#include "continuum/closures.hpp"

#include "continuum/friction.hpp"
#include "continuum/garzo_dufty.hpp"
#include "continuum/named_registry.hpp"
#include "continuum/restitution.hpp"
#include "shock/scene.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace granshock {
namespace continuum {

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double sqrt_pi = 1.77245385090551602730;
// g0 and its pieces (physics/radial_distribution.hpp): eval() and exchange() compute the packing term
// q, the one pow() of a state, once and build g0 and nu dg0/dnu from it.
using physics::g0_exponent;
using physics::nu_dg0_dnu_of_q;
using physics::packing_term;

void check_volume_fraction(double nu, const char* who) {
    if (!(nu >= 0.0)) { // also catches NaN
        std::ostringstream os;
        os << who << ": volume fraction nu = " << nu << " is negative or not a number";
        throw std::domain_error(os.str());
    }
}

[[noreturn, gnu::noinline, gnu::cold]] void throw_jammed(double n, const char* who) {
    std::ostringstream os;
    os.precision(17);
    os << who << ": number density n = " << n << " gives volume fraction nu = " << volume_fraction(n)
       << " >= nu_max = " << nu_max << ", where g0 diverges (the solver must keep nu < nu_max)";
    throw std::domain_error(os.str());
}

[[noreturn, gnu::noinline, gnu::cold]] void throw_bad_state(double n, double T, const char* who) {
    std::ostringstream os;
    os.precision(17);
    os << who << ": needs finite n > 0 and T > 0, got n = " << n << ", T = " << T;
    throw std::domain_error(os.str());
}

// Called once per cell and right-hand side: the test is inlined, the messages are built out of line.
inline void check_state(double n, double T, const char* who) {
    if (!(n > 0.0) || !std::isfinite(n) || !(T > 0.0) || !std::isfinite(T)) throw_bad_state(n, T, who);
    if (volume_fraction(n) >= nu_max) throw_jammed(n, who);
}

// ---------------------------------------------------------------------------------------------
// Closure sets: the transport forms of docs/physics.md §3.

// The Jenkins-Richman forms ("bougie", "enskog") differ in two switches; "garzo-dufty" is a model of
// its own (GarzoDuftyClosure below, formulas in garzo_dufty.cpp).
enum class TransportModel { jenkins_richman, garzo_dufty };

struct TransportSet {
    std::string name;
    bool elastic_pressure = true; // pressure's (1 + e) taken as 2 (Bougie et al. 2002)
    bool kinetic_terms = false;   // add the purely kinetic Enskog parts of eta and kappa
    TransportModel model = TransportModel::jenkins_richman;
};

TransportSet make_bougie() { return {"bougie", true, false}; }
TransportSet make_enskog() { return {"enskog", false, true}; }
// Garzo & Dufty (1999): inelastic Enskog transport, inelastic pressure, full kinetic parts.
TransportSet make_garzo_dufty() { return {"garzo-dufty", false, true, TransportModel::garzo_dufty}; }

const NamedRegistry<std::function<TransportSet()>>& closure_sets() {
    static const NamedRegistry<std::function<TransportSet()>> r("continuum.closure", "closure set",
                                                                {{"bougie", make_bougie},
                                                                 {"enskog", make_enskog},
                                                                 {"garzo-dufty", make_garzo_dufty}});
    return r;
}

// ---------------------------------------------------------------------------------------------
// Shared by every transport model: the two-temperature collisional exchange and the plate's absorption.

Exchange collisional_exchange(const CoolingModel& cooling, double n, double T, double Theta) {
    if (!cooling.has_rotation()) return {};
    check_state(n, T, "Closure::exchange");
    if (!(Theta >= 0.0) || !std::isfinite(Theta)) {
        std::ostringstream os;
        os << "Closure::exchange: needs finite rotational temperature Theta >= 0, got " << Theta;
        throw std::domain_error(os.str());
    }
    const double nu = volume_fraction(n);
    const double q = packing_term(nu);
    const double G = nu / (1.0 - q);
    const double nuGp = G + nu * nu_dg0_dnu_of_q(q);
    const RotationalRates r = cooling.rates(T, Theta);
    // Collision rate per volume (12/sqrt(pi)) n G sqrt(T) times the per-collision averages.
    const double R = 12.0 / sqrt_pi * n * G * std::sqrt(T);
    const double dR_dn = 12.0 / sqrt_pi * (G + nuGp) * std::sqrt(T);
    const double dR_dT = 0.5 * R / T;
    Exchange e;
    e.dET = R * r.tr;
    e.dETheta = R * r.rot;
    e.dET_dn = dR_dn * r.tr;
    e.dETheta_dn = dR_dn * r.rot;
    e.dET_dT = dR_dT * r.tr + R * r.tr_T;
    e.dETheta_dT = dR_dT * r.rot + R * r.rot_T;
    e.dET_dTheta = R * r.tr_Theta;
    e.dETheta_dTheta = R * r.rot_Theta;
    return e;
}

double plate_absorption(const CoolingModel& cooling, double n_w, double T_w) {
    check_state(n_w, T_w, "Closure::wall_absorption");
    const double chi = g0(volume_fraction(n_w));
    const double L = cooling.wall_loss(T_w);
    return chi * L * n_w * T_w * std::sqrt(T_w) / std::sqrt(2.0 * pi);
}

// ---------------------------------------------------------------------------------------------
// The closure: a transport set plus a cooling model (restitution law with or without friction). What
// every set shares is here; each set's eval() is its own. CRTP, so that sound_speed2's eval() is a direct
// (inlinable) call, as it was in each set's class.

template <class Set>
class TransportClosure : public Closure {
public:
    TransportClosure(TransportSet set, std::unique_ptr<CoolingModel> cooling)
        : set_(std::move(set)), cooling_(std::move(cooling)) {}

    std::string name() const override {
        return set_.name + "/" + cooling_->restitution_name() + "/" + cooling_->friction_name();
    }

    // Adiabatic sound speed: with internal energy (3/2) T per unit mass and no dissipation,
    // n D(3T/2)/Dt = -p div w = (p/n) Dn/Dt, so (dT/dn)_s = 2p/(3 n^2) and
    // c^2 = (dp/dn)_T + (dp/dT)_n 2p/(3 n^2). For p = nT(1+4G) this is the c^2 of docs/physics.md §3,
    // T [1 + 4G + 4 nu G' + (2/3)(1+4G)^2]; for "enskog" and "garzo-dufty" the same with their own (1+e),
    // including de/dT when the restitution law depends on T.
    double sound_speed2(double n, double T) const override {
        const Coefficients c = static_cast<const Set*>(this)->Set::eval(n, T);
        return c.dp_dn + c.dp_dT * 2.0 * c.p / (3.0 * n * n);
    }

    bool has_rotation() const override { return cooling_->has_rotation(); }

    Exchange exchange(double n, double T, double Theta) const override {
        return collisional_exchange(*cooling_, n, T, Theta);
    }

    double wall_absorption(double n_w, double T_w) const override {
        return plate_absorption(*cooling_, n_w, T_w);
    }

protected:
    TransportSet set_;
    std::unique_ptr<CoolingModel> cooling_;
};

class JenkinsRichmanClosure final : public TransportClosure<JenkinsRichmanClosure> {
public:
    using TransportClosure::TransportClosure;

    Coefficients eval(double n, double T) const override {
        check_state(n, T, "Closure::eval");
        const double nu = volume_fraction(n);
        const double q = packing_term(nu);
        const double g0v = physics::g0_of_q(q);
        const double G = nu * g0v;
        const double nuGp = G + nu * nu_dg0_dnu_of_q(q); // nu G'(nu) = n dG/dn
        const double dnG = G + nuGp;                 // d(nG)/dn
        const double sT = std::sqrt(T);

        Coefficients c;
        // Pressure p = n T [1 + 2 (1 + e) G]; e from the restitution law unless taken elastic.
        double one_plus_e = 2.0, d_one_plus_e = 0.0;
        if (!set_.elastic_pressure) {
            const ValueSlope ep = cooling_->pressure_restitution(T);
            one_plus_e = 1.0 + ep.v;
            d_one_plus_e = ep.dv;
        }
        c.p = n * T * (1.0 + 2.0 * one_plus_e * G);
        c.dp_dn = T * (1.0 + 2.0 * one_plus_e * dnG);
        c.dp_dT = n * (1.0 + 2.0 * one_plus_e * G) + 2.0 * n * T * G * d_one_plus_e;

        // Dense transport forms; the kinetic Enskog parts go as 1/G and dominate in the vacuum.
        c.eta = sqrt_pi / 6.0 * n * sT * (1.0 + 0.8 * (1.0 + 12.0 / pi) * G);
        c.lambda = 8.0 / (3.0 * sqrt_pi) * n * sT * G;
        c.kappa = 15.0 * sqrt_pi / 16.0 * n * sT * (1.0 + 1.2 * (1.0 + 32.0 / (9.0 * pi)) * G);
        if (set_.kinetic_terms) {
            // n / G = 6 / (pi g0): the dilute Chapman-Enskog values divided by g0.
            const double n_over_G = 6.0 / (pi * g0v);
            c.eta += 5.0 * sqrt_pi / 96.0 * n_over_G * sT;
            c.kappa += 25.0 * sqrt_pi / 128.0 * n_over_G * sT;
        }

        // Cooling gamma = (12/sqrt(pi)) (1 - e_eff^2) n G T^(3/2). The two-temperature model
        // carries all collisional losses in exchange() instead (see closures.hpp).
        if (!cooling_->has_rotation()) {
            const ValueSlope L = cooling_->loss(T);
            const double pre = 12.0 / sqrt_pi;
            const double T32 = T * sT;
            c.gamma = pre * L.v * n * G * T32;
            c.dgamma_dn = pre * L.v * T32 * dnG;
            c.dgamma_dT = pre * n * G * (1.5 * L.v * sT + L.dv * T32);
        }
        return c;
    }

};

// Garzo & Dufty (1999), garzo_dufty.hpp: the transport of the inelastic Enskog equation at the normal
// restitution alpha = e(T) of the restitution law (pressure_restitution: the e of the normal impulse),
// with the same g0 as the other sets. The energy sink keeps the cooling model's loss factor (so the
// friction models' effective restitution still enters it) times GD's Sonine factor (1 + 3 c*/32):
//   gamma = (3/2) n T nu0 zeta* = (12/sqrt(pi)) (1 - e_eff^2) n G T^(3/2) (1 + 3 c*(alpha)/32).
// The transport coefficients use GD's own zeta* at alpha (mixing a frictional 1 - e_eff^2 into the
// collision frequencies could make nu_kappa* - 2 zeta* vanish). With rotation (two-temperature friction)
// the exchange is that of the other sets and gamma = 0, as for them.
class GarzoDuftyClosure final : public TransportClosure<GarzoDuftyClosure> {
public:
    using TransportClosure::TransportClosure;

    bool has_density_heat_flux() const override { return true; }

    Coefficients eval(double n, double T) const override {
        check_state(n, T, "Closure::eval");
        const double nu = volume_fraction(n);
        const double q = packing_term(nu);
        const double g0v = physics::g0_of_q(q);
        const double G = nu * g0v;
        const double nuGp = G + nu * nu_dg0_dnu_of_q(q); // nu G'(nu) = n dG/dn
        const double dnG = G + nuGp;                     // d(nG)/dn
        const double x = g0_exponent * g0v * q;          // nu d ln g0 / d nu
        const double sT = std::sqrt(T);

        const ValueSlope e = cooling_->pressure_restitution(T);
        const garzo_dufty::Reduced r = garzo_dufty::reduced(e.v, nu, g0v, x);

        Coefficients c;
        // p = n T p*, p* = 1 + 2 (1 + e) G.
        const double one_plus_e = 1.0 + e.v;
        c.p = n * T * (1.0 + 2.0 * one_plus_e * G);
        c.dp_dn = T * (1.0 + 2.0 * one_plus_e * dnG);
        c.dp_dT = n * (1.0 + 2.0 * one_plus_e * G) + 2.0 * n * T * G * e.dv;

        const double eta0 = 5.0 / (16.0 * sqrt_pi) * sT;     // (5/16) sqrt(T/pi)
        const double kappa0 = 75.0 / (64.0 * sqrt_pi) * sT;  // (15/4) eta0
        c.eta = eta0 * r.eta;
        c.lambda = eta0 * r.lambda;
        c.kappa = kappa0 * r.kappa;
        c.mu = kappa0 * T / n * r.mu;

        if (!cooling_->has_rotation()) {
            const ValueSlope L = cooling_->loss(T);
            const double pre = 12.0 / sqrt_pi;
            const double T32 = T * sT;
            const double s = 1.0 + 3.0 / 32.0 * r.c;
            const double ds_dT = 3.0 / 32.0 * garzo_dufty::sonine_c_dalpha(e.v) * e.dv;
            c.gamma = pre * L.v * n * G * T32 * s;
            c.dgamma_dn = pre * L.v * T32 * dnG * s;
            c.dgamma_dT = pre * n * G * ((1.5 * L.v * sT + L.dv * T32) * s + L.v * T32 * ds_dT);
        }
        return c;
    }

    // The same equation of state as "enskog" (p = n T [1 + 2 (1 + e) G]), so the same adiabatic c^2
    // (TransportClosure::sound_speed2).
};

} // namespace

double g0(double nu) {
    check_volume_fraction(nu, "g0");
    if (nu >= nu_max) return std::numeric_limits<double>::infinity();
    return physics::g0(nu);
}

double dg0_dnu(double nu) {
    check_volume_fraction(nu, "dg0_dnu");
    if (nu >= nu_max || nu == 0.0) return std::numeric_limits<double>::infinity();
    const double q = packing_term(nu);
    const double g = physics::g0_of_q(q);
    return g0_exponent * g * g * q / nu;
}

ClosureChoice closure_choice(const Scene& scene) {
    const ContinuumSettings& c = scene.continuum;
    return {c.closure, c.restitution, c.friction, scene.grain_grain, scene.grain_wall};
}

std::unique_ptr<Closure> make_closure(const ClosureChoice& choice) {
    TransportSet set = closure_sets().at(choice.closure)();
    if (set.model == TransportModel::garzo_dufty)
        return std::make_unique<GarzoDuftyClosure>(std::move(set), make_cooling_model(choice));
    return std::make_unique<JenkinsRichmanClosure>(std::move(set), make_cooling_model(choice));
}

std::vector<std::string> closure_set_names() { return closure_sets().names(); }

} // namespace continuum
} // namespace granshock
