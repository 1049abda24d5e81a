// Normal restitution laws for the continuum (docs/physics.md §§2–3) and their registry.
#include "continuum/restitution.hpp"

#include "continuum/named_registry.hpp"
#include "continuum/quadrature.hpp"
#include "continuum/table.hpp"
#include "physics/walton.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace granshock {
namespace continuum {

ValueSlope restitution_of_temperature(double e0, double T) {
    if (T >= 1.0) return {e0, 0.0}; // the floor e0 is reached at T = 1 for any e0
    // T^(3/8) as the cube of T^(1/8) = sqrt(sqrt(sqrt(T))): three correctly rounded square roots and
    // two products (within a few ulp of pow) at a fraction of pow()'s cost; this runs once per cell
    // and right-hand side, where it was a fifth of the closure's time.
    const double t8 = std::sqrt(std::sqrt(std::sqrt(T)));
    const double t38 = t8 * t8 * t8;
    return {1.0 - (1.0 - e0) * t38, -(1.0 - e0) * 0.375 * t38 / T};
}

// With x = g^2/(4T) the weight g^k exp(-g^2/4T) dg becomes x^((k-1)/2) e^-x dx, and the law's
// switch to e0 at g = 1 sits at x1 = 1/(4T). Below it e = 1 - a g^(3/4), a = 1 - e0, so every
// average is a sum of incomplete gamma functions. The integrands are continuous at x1, hence the
// moving limit contributes nothing to the T-derivative.
ValueSlope maxwell_loss_exact(double e0, double T) {
    const double a = 1.0 - e0, x1 = 0.25 / T;
    const double c1 = 2.0 * a * std::pow(4.0 * T, 0.375) * std::tgamma(2.375) * gamma_p(2.375, x1);
    const double c2 = a * a * std::pow(4.0 * T, 0.75) * std::tgamma(2.75) * gamma_p(2.75, x1);
    const double v = c1 - c2 + (1.0 - e0 * e0) * gamma_q(2.0, x1);
    return {v, (0.375 * c1 - 0.75 * c2) / T};
}

ValueSlope maxwell_pressure_e_exact(double e0, double T) {
    const double a = 1.0 - e0, x1 = 0.25 / T;
    const double c1 = a * std::pow(4.0 * T, 0.375) * std::tgamma(1.875) / std::tgamma(1.5) *
                      gamma_p(1.875, x1);
    const double v = gamma_p(1.5, x1) - c1 + e0 * gamma_q(1.5, x1);
    return {v, -0.375 * c1 / T};
}

namespace {

class ConstantLaw final : public RestitutionLaw {
public:
    explicit ConstantLaw(double e0) : RestitutionLaw(e0) {}
    std::string name() const override { return "constant"; }
    ValueSlope loss(double) const override { return {1.0 - e0_ * e0_, 0.0}; }
    ValueSlope pressure_e(double) const override { return {e0_, 0.0}; }
    double wall_loss(double) const override { return 1.0 - e0_ * e0_; }
    double collision_e(double, double) const override { return e0_; }
    double constant_above() const override { return 0.0; }
};

// Bougie et al.'s e(T): the MD law with sqrt(T) for the impact speed, applied to every collision
// at that temperature (and, for the plate, with the plate's e0 at the same T).
class TemperatureLaw final : public RestitutionLaw {
public:
    explicit TemperatureLaw(double e0) : RestitutionLaw(e0) {}
    std::string name() const override { return "temperature"; }
    ValueSlope loss(double T) const override {
        const ValueSlope e = restitution_of_temperature(e0_, T);
        return {1.0 - e.v * e.v, -2.0 * e.v * e.dv};
    }
    ValueSlope pressure_e(double T) const override { return restitution_of_temperature(e0_, T); }
    double wall_loss(double T) const override {
        const double e = restitution_of_temperature(e0_, T).v;
        return 1.0 - e * e;
    }
    double collision_e(double, double T) const override { return restitution_of_temperature(e0_, T).v; }
    double constant_above() const override { return 1.0; }
};

// The MD's velocity-dependent law averaged over a Maxwellian of temperature T. Tabulated once on a
// log-T grid (32 nodes per decade over [1e-8, 1e6], cubic Hermite, relative error < 1e-7);
// outside the grid the exact incomplete-gamma forms are evaluated, so the small-T power law and
// the large-T approach to e0 are exact.
class MaxwellLaw final : public RestitutionLaw {
public:
    static constexpr double lnT_lo = -18.420680743952367; // ln 1e-8
    static constexpr double lnT_hi = 13.815510557964274;  // ln 1e6
    static constexpr int nodes = 14 * 32 + 1;

    explicit MaxwellLaw(double e0)
        : RestitutionLaw(e0),
          loss_(lnT_lo, lnT_hi, nodes, [e0](double x) { return maxwell_loss_exact(e0, std::exp(x)).v; }),
          pe_(lnT_lo, lnT_hi, nodes, [e0](double x) { return maxwell_pressure_e_exact(e0, std::exp(x)).v; }) {}
    std::string name() const override { return "maxwell"; }
    ValueSlope loss(double T) const override { return lookup(loss_, T, maxwell_loss_exact); }
    ValueSlope pressure_e(double T) const override { return lookup(pe_, T, maxwell_pressure_e_exact); }
    // A sphere against the plate: normal speed weighted by v^3 exp(-v^2/2T), the pair form at T/2.
    double wall_loss(double T) const override { return loss(0.5 * T).v; }
    double collision_e(double g_n, double) const override { return physics::restitution_of_speed(e0_, g_n); }
    double constant_above() const override { return std::numeric_limits<double>::infinity(); }
    double speed_kink() const override { return 1.0; }

private:
    ValueSlope lookup(const Table1D& t, double T, ValueSlope (*exact)(double, double)) const {
        const double x = std::log(T);
        if (!t.contains(x)) return exact(e0_, T);
        double d;
        const double v = t(x, &d);
        return {v, d / T};
    }
    Table1D loss_, pe_;
};

using LawFactory = std::function<std::unique_ptr<RestitutionLaw>(double)>;

const NamedRegistry<LawFactory>& laws() {
    static const NamedRegistry<LawFactory> r("continuum.restitution", "restitution law", {
        {"constant", [](double e0) { return std::make_unique<ConstantLaw>(e0); }},
        {"temperature", [](double e0) { return std::make_unique<TemperatureLaw>(e0); }},
        {"maxwell", [](double e0) { return std::make_unique<MaxwellLaw>(e0); }},
    });
    return r;
}

} // namespace

std::unique_ptr<RestitutionLaw> make_restitution_law(const std::string& name, double e0) {
    const LawFactory& make = laws().at(name);
    if (!(e0 >= 0.0 && e0 <= 1.0)) {
        std::ostringstream os;
        os << "restitution law \"" << name << "\": e0 = " << e0 << " outside [0, 1]";
        throw std::invalid_argument(os.str());
    }
    return make(e0);
}

std::vector<std::string> restitution_names() { return laws().names(); }

} // namespace continuum
} // namespace granshock
