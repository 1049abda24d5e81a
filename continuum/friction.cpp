// Walton's rule averaged over Maxwellian pairs, and the continuum's friction models
// (docs/physics.md §4). The reduction of the averages to one quadrature is explained in friction.hpp.
#include "continuum/friction.hpp"

#include "continuum/closures.hpp"
#include "continuum/named_registry.hpp"
#include "continuum/quadrature.hpp"
#include "continuum/table.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace granshock {
namespace continuum {

namespace {

constexpr double K = physics::K_inertia;
constexpr double sqrt_pi = 1.77245385090551602730;

// P(2, u) = 1 - (1 + u) e^-u, without the cancellation at small u.
double p2(double u) {
    if (u < 0.05) {
        // sum_{k>=2} (-1)^k (k-1) u^k / k!
        double term = u * u / 2.0, sum = term;
        for (int k = 3; k < 12; ++k) {
            term *= -u / k;
            sum += term * (k - 1);
        }
        return sum;
    }
    return -std::expm1(-u) - u * std::exp(-u);
}

// Gamma(3/2, u) = sqrt(u) e^-u + (sqrt(pi)/2) erfc(sqrt(u)).
double upper_gamma_32(double u) {
    const double su = std::sqrt(u);
    return su * std::exp(-u) + 0.5 * sqrt_pi * std::erfc(su);
}

void check_params(const CollisionParams& p, const char* who) {
    if (!(p.e0 >= 0 && p.e0 <= 1) || !(p.mu >= 0) || !std::isfinite(p.mu) ||
        !(p.beta0 >= -1 && p.beta0 <= 1)) {
        std::ostringstream os;
        os << who << ": collision parameters need e0 in [0, 1], finite mu >= 0 and beta0 in [-1, 1], got e0 = "
           << p.e0 << ", mu = " << p.mu << ", beta0 = " << p.beta0;
        throw std::invalid_argument(os.str());
    }
}

// Root of a continuous f on [a, b] with f(a) > 0 > f(b), by the Illinois variant of false position
// (superlinear, and never leaves the bracket).
template <class F>
double illinois_root(F&& f, double a, double b, double fa, double fb, double tol) {
    int side = 0;
    for (int it = 0; it < 200; ++it) {
        const double c = (a * fb - b * fa) / (fb - fa);
        const double fc = f(c);
        if (fc == 0) return c;
        if ((fc > 0) == (fa > 0)) {
            a = c;
            fa = fc;
            if (side == -1) fb *= 0.5;
            side = -1;
        } else {
            b = c;
            fb = fc;
            if (side == +1) fa *= 0.5;
            side = +1;
        }
        if (std::abs(b - a) < tol * (1.0 + std::abs(c))) return 0.5 * (a + b);
    }
    return 0.5 * (a + b);
}

} // namespace

NormalRestitution constant_restitution(double e) {
    return {[e](double) { return e; }, 0.0};
}

NormalRestitution speed_restitution(double e0) {
    return {[e0](double g) { return physics::restitution_of_speed(e0, g); }, 1.0};
}

NormalRestitution law_restitution(const RestitutionLaw& law, double T) {
    return {[&law, T](double g) { return law.collision_e(g, T); }, law.speed_kink()};
}

WaltonAverages walton_pair_average(const CollisionParams& p, const NormalRestitution& e, double T,
                                   double theta_over_T, const WaltonQuadrature& q) {
    check_params(p, "walton_pair_average");
    if (!(T > 0) || !std::isfinite(T) || !(theta_over_T >= 0) || !std::isfinite(theta_over_T)) {
        std::ostringstream os;
        os << "walton_pair_average: needs T > 0 and Theta/T >= 0, got T = " << T
           << ", Theta/T = " << theta_over_T;
        throw std::invalid_argument(os.str());
    }
    const GaussRule& rule = gauss_legendre(q.order);
    const double sT = std::sqrt(T);
    std::vector<double> kinks;
    if (e.kink > 0) kinks.push_back(e.kink / (2.0 * sT));
    const std::vector<double> edges = graded_panels(q.t_max, q.levels, kinks);

    const bool smooth = p.frictionless();
    const double kr = theta_over_T / K;
    const double fa = 1.0 / (1.0 + kr), fb = kr / (1.0 + kr); // a/(a+b), b/(a+b)
    const double S2 = T * (1.0 + kr), S = std::sqrt(S2);      // |v_s|^2 = 4 S^2 u
    const double eta0 = physics::pair_tangential_factor(p.beta0);
    const double stick_tr = 4.0 * S2 * (-eta0 * fa + eta0 * eta0);
    const double stick_rot = 4.0 * S2 * (-eta0 * fb + eta0 * eta0 / K);

    double tr = 0, rot = 0, stick = 0;
    for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
        const double h = 0.5 * (edges[k + 1] - edges[k]), m = 0.5 * (edges[k + 1] + edges[k]);
        for (std::size_t i = 0; i < rule.x.size(); ++i) {
            const double t = m + h * rule.x[i];
            const double w = h * rule.w[i] * 2.0 * t * std::exp(-t * t); // y = t^2 is Exp(1)
            const double g = 2.0 * sT * t;                               // normal relative speed
            const double ee = e.e(g);
            const double normal = -(1.0 - ee * ee) * g * g / 4.0;
            if (smooth) {
                tr += w * normal;
                continue;
            }
            // Sticking for |v_s| <= v*, i.e. u <= u*; sliding above with eta_t |v_s| = m1.
            const double vstar = physics::sticking_slip(p.mu, ee, p.beta0, g);
            const double ustar = vstar * vstar / (4.0 * S2);
            const double E = std::exp(-ustar), I1 = p2(ustar), J = upper_gamma_32(ustar);
            const double m1 = 0.5 * p.mu * (1.0 + ee) * g;
            tr += w * (normal + stick_tr * I1 - fa * m1 * 2.0 * S * J + m1 * m1 * E);
            rot += w * (stick_rot * I1 - fb * m1 * 2.0 * S * J + m1 * m1 / K * E);
            stick += w * (1.0 - E);
        }
    }
    return {tr / T, rot / T, stick};
}

WaltonBalance walton_pair_balance(const CollisionParams& p, const NormalRestitution& e, double T,
                                  const WaltonQuadrature& q) {
    WaltonBalance b;
    if (p.frictionless()) {
        b.loss = -walton_pair_average(p, e, T, 0.0, q).tr;
        b.e_eff = std::sqrt(std::max(0.0, 1.0 - b.loss));
        return b;
    }
    // <dE_rot> > 0 at Theta = 0 (translation spins the grains up) and < 0 for Theta >> T: bracket
    // the zero by expanding upwards, then close in on it.
    const auto f = [&](double r) { return walton_pair_average(p, e, T, r, q).rot; };
    double lo = 0, flo = f(0.0), hi = 1.0, fhi = f(hi);
    if (!(flo > 0)) {
        hi = 0;
    } else {
        while (fhi > 0) {
            if (hi > 1e12) throw std::runtime_error("walton_pair_balance: no rotational balance found");
            lo = hi;
            flo = fhi;
            hi *= 4.0;
            fhi = f(hi);
        }
        hi = illinois_root(f, lo, hi, flo, fhi, 1e-14);
    }
    const WaltonAverages a = walton_pair_average(p, e, T, hi, q);
    b.coupled = true;
    b.theta_over_T = hi;
    b.loss = -(a.tr + a.rot); // a.rot is zero to the root tolerance
    b.e_eff = std::sqrt(std::max(0.0, 1.0 - b.loss)); // 0 if the loss exceeds 1 (only loss is used)
    b.sticking = a.sticking;
    return b;
}

WaltonBalance walton_wall_balance(const CollisionParams& p, const NormalRestitution& e, double T,
                                  const WaltonQuadrature& q) {
    return walton_pair_balance(p, e, 0.5 * T, q);
}

// With rotation in local balance (B T = C Theta): Theta/T = B/C = K eta_t/(K - eta_t), and
// 1 - e_eff^2 = 4(A - B Theta/T) = (1 - e^2) + 4 eta_t [K - (1+K) eta_t]/(K - eta_t)
//             = (1 - e^2) + 2K(1 - beta^2)/(1 + 2K - beta).
double constant_beta_loss(double e, double beta) {
    return (1.0 - e * e) + 2.0 * K * (1.0 - beta * beta) / (1.0 + 2.0 * K - beta);
}

double constant_beta_theta_over_T(double beta) {
    const double eta = physics::pair_tangential_factor(beta);
    return K * eta / (K - eta);
}

TwoTemperatureConstants two_temperature_constants(double e, double beta) {
    TwoTemperatureConstants c;
    c.eta_t = physics::pair_tangential_factor(beta);
    c.A = (1.0 - e * e) / 4.0 + c.eta_t * (1.0 - c.eta_t);
    c.B = c.eta_t * c.eta_t / K;
    c.C = c.eta_t / K * (1.0 - c.eta_t / K);
    return c;
}

// ----------------------------------------------------------------------------------------------
// Cooling models.

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Tabulation range in T. The laws reach e -> 1 below and e0 above; outside the grid the balance
// is solved directly (exact, slower), so the range only needs to cover what a run visits.
constexpr double lnT_lo = -23.025850929940457; // ln 1e-10
constexpr double lnT_hi = 11.512925464970229;  // ln 1e5
constexpr double balance_nodes_per_decade = 12;
constexpr double rate_nodes_per_decade = 10;

int nodes_for(double a, double b, double per_decade) {
    return std::max(5, static_cast<int>(std::ceil((b - a) / std::log(10.0) * per_decade)) + 1);
}

// 1 - e_eff^2(T) of Walton's rule in rotational balance, for a pair or for a sphere on the plate:
// a constant when the law is T-independent, else a log-T table up to where the law stops
// depending on T (T = 1 for Bougie's e(T)), the constant beyond, and a direct solve outside.
class BalanceLoss {
public:
    BalanceLoss(const CollisionParams& p, const RestitutionLaw& law, bool wall)
        : p_(p), law_(law), wall_(wall) {
        if (p.frictionless()) return; // the law's own Maxwellian loss, exact
        const double Tc = law.constant_above();
        if (Tc == 0.0) {
            constant_ = direct(1.0);
            Tc_ = 0.0;
            return;
        }
        Tc_ = Tc;
        const double hi = std::min(lnT_hi, std::log(Tc));
        const int n = nodes_for(lnT_lo, hi, balance_nodes_per_decade);
        table_ = Table1D(lnT_lo, hi, n, [this](double x) { return direct(std::exp(x)); });
        if (std::isfinite(Tc)) constant_ = direct(Tc);
    }

    ValueSlope operator()(double T) const {
        if (p_.frictionless())
            return wall_ ? ValueSlope{law_.wall_loss(T), 0.0} : law_.loss(T);
        if (T >= Tc_) return {constant_, 0.0};
        const double x = std::log(T);
        if (table_.contains(x)) {
            double d;
            const double v = table_(x, &d);
            return {v, d / T};
        }
        // outside the grid: direct solve, slope by a centred difference in ln T
        const double hT = 1e-4;
        const double up = direct(T * std::exp(hT)), dn = direct(T * std::exp(-hT));
        return {direct(T), (up - dn) / (2.0 * hT * T)};
    }

    double direct(double T) const {
        const NormalRestitution e = law_restitution(law_, T);
        return (wall_ ? walton_wall_balance(p_, e, T) : walton_pair_balance(p_, e, T)).loss;
    }

private:
    CollisionParams p_;
    const RestitutionLaw& law_;
    bool wall_;
    double Tc_ = std::numeric_limits<double>::infinity();
    double constant_ = 0;
    Table1D table_;
};

class NoFriction : public CoolingModel {
public:
    NoFriction(std::unique_ptr<RestitutionLaw> gg, std::unique_ptr<RestitutionLaw> gw)
        : gg_(std::move(gg)), gw_(std::move(gw)) {}
    std::string restitution_name() const override { return gg_->name(); }
    std::string friction_name() const override { return "none"; }
    ValueSlope loss(double T) const override { return gg_->loss(T); }
    ValueSlope pressure_restitution(double T) const override { return gg_->pressure_e(T); }
    double wall_loss(double T) const override { return gw_->wall_loss(T); }

protected:
    std::unique_ptr<RestitutionLaw> gg_, gw_;
};

class EffectiveRestitution : public CoolingModel {
public:
    EffectiveRestitution(const ClosureChoice& c, std::unique_ptr<RestitutionLaw> gg,
                         std::unique_ptr<RestitutionLaw> gw)
        : gg_(std::move(gg)), gw_(std::move(gw)) {
        const auto t0 = Clock::now();
        loss_ = std::make_unique<BalanceLoss>(c.grain_grain, *gg_, false);
        wall_ = std::make_unique<BalanceLoss>(c.grain_wall, *gw_, true);
        build_ms_ = ms_since(t0);
    }
    std::string restitution_name() const override { return gg_->name(); }
    std::string friction_name() const override { return "effective-restitution"; }
    ValueSlope loss(double T) const override { return (*loss_)(T); }
    ValueSlope pressure_restitution(double T) const override { return gg_->pressure_e(T); }
    double wall_loss(double T) const override { return (*wall_)(T).v; }

protected:
    std::unique_ptr<RestitutionLaw> gg_, gw_;
    std::unique_ptr<BalanceLoss> loss_, wall_;
};

// Lun-type two-temperature model with Walton's rule: the per-collision averages <dE_tr>/T and
// <dE_rot>/T as functions of ln T and of x = 1 - 1/sqrt(1 + r), r = Theta/T. The map is analytic
// in r at r = 0 and in 1/sqrt(r) at r -> infinity, where <dE_rot>/T grows like sqrt(r); tabulating
// F = <dE>/T / sqrt(1 + r) keeps both ends smooth and bounded. Grid: x in [0, 0.99] (r <= 9999),
// 64 nodes; ln T at 10 nodes per decade; outside, direct quadrature. Relative error < 3e-6.
class TwoTemperature final : public EffectiveRestitution {
public:
    static constexpr double x_max = 0.99;
    static constexpr int x_nodes = 64;

    TwoTemperature(const ClosureChoice& c, std::unique_ptr<RestitutionLaw> gg, std::unique_ptr<RestitutionLaw> gw)
        : EffectiveRestitution(c, std::move(gg), std::move(gw)), p_(c.grain_grain) {
        const auto t0 = Clock::now();
        Tc_ = gg_->constant_above();
        const double hx = x_max / (x_nodes - 1);
        auto fill = [&](double T, std::vector<double>& tr, std::vector<double>& rot) {
            const NormalRestitution e = law_restitution(*gg_, T);
            for (int j = 0; j < x_nodes; ++j) {
                const double x = j == x_nodes - 1 ? x_max : j * hx;
                const double Q = 1.0 / (1.0 - x), r = Q * Q - 1.0;
                const WaltonAverages a = walton_pair_average(p_, e, T, r);
                tr.push_back(a.tr / Q);
                rot.push_back(a.rot / Q);
            }
        };
        if (Tc_ == 0.0) {
            lnT_top_ = 0.0;
            std::vector<double> tr, rot;
            fill(1.0, tr, rot);
            tr1_ = Table1D(0.0, x_max, std::move(tr));
            rot1_ = Table1D(0.0, x_max, std::move(rot));
        } else {
            lnT_top_ = std::min(lnT_hi, std::log(Tc_));
            const int nT = nodes_for(lnT_lo, lnT_top_, rate_nodes_per_decade);
            const double hT = (lnT_top_ - lnT_lo) / (nT - 1);
            std::vector<double> tr, rot;
            for (int i = 0; i < nT; ++i) fill(std::exp(i == nT - 1 ? lnT_top_ : lnT_lo + i * hT), tr, rot);
            tr2_ = Table2D(lnT_lo, lnT_top_, nT, 0.0, x_max, x_nodes, std::move(tr));
            rot2_ = Table2D(lnT_lo, lnT_top_, nT, 0.0, x_max, x_nodes, std::move(rot));
        }
        build_ms_ += ms_since(t0);
    }

    std::string friction_name() const override { return "two-temperature"; }
    bool has_rotation() const override { return true; }

    RotationalRates rates(double T, double Theta) const override {
        const double r = Theta / T;
        const double Q = std::sqrt(1.0 + r), x = 1.0 - 1.0 / Q;
        // T-independent beyond Tc_ (the law is constant there): read the table's top row.
        const bool const_T = T >= Tc_;
        const double lnT = const_T ? lnT_top_ : std::log(T);
        const bool in_T = Tc_ == 0.0 || const_T || (lnT >= lnT_lo && lnT <= lnT_top_);
        if (x > x_max || !in_T) return direct(T, Theta);
        double Ftr, Frot, Ftr_l = 0, Frot_l = 0, Ftr_x, Frot_x;
        if (Tc_ == 0.0) {
            Ftr = tr1_(x, &Ftr_x);
            Frot = rot1_(x, &Frot_x);
        } else {
            Ftr = tr2_(lnT, x, &Ftr_l, &Ftr_x);
            Frot = rot2_(lnT, x, &Frot_l, &Frot_x);
            if (const_T) Ftr_l = Frot_l = 0;
        }
        // <dE> = T Q F(ln T, x(r)), r = Theta/T, dx/dr = 1/(2 Q^3).
        RotationalRates R;
        auto fill = [&](double F, double Fl, double Fx, double& v, double& vT, double& vTh) {
            const double dr = F / (2.0 * Q) + Fx / (2.0 * Q * Q); // d<dE>/dTheta = d(QF)/dr
            v = T * Q * F;
            vTh = dr;
            vT = Q * F + Q * Fl - r * dr;
        };
        fill(Ftr, Ftr_l, Ftr_x, R.tr, R.tr_T, R.tr_Theta);
        fill(Frot, Frot_l, Frot_x, R.rot, R.rot_T, R.rot_Theta);
        return R;
    }

    // Direct quadrature, derivatives by centred differences (only off the tables).
    RotationalRates direct(double T, double Theta) const {
        auto at = [&](double t, double th) {
            const WaltonAverages a = walton_pair_average(p_, law_restitution(*gg_, t), t, th / t);
            return std::pair<double, double>{a.tr * t, a.rot * t};
        };
        const auto c = at(T, Theta);
        const double dT = 1e-5 * T, dTh = 1e-5 * std::max(Theta, T);
        const auto tp = at(T + dT, Theta), tm = at(T - dT, Theta);
        const double thm = std::max(0.0, Theta - dTh), thp = thm + 2.0 * dTh;
        const auto hp = at(T, thp), hm = at(T, thm);
        RotationalRates R;
        R.tr = c.first;
        R.rot = c.second;
        R.tr_T = (tp.first - tm.first) / (2.0 * dT);
        R.rot_T = (tp.second - tm.second) / (2.0 * dT);
        R.tr_Theta = (hp.first - hm.first) / (thp - thm);
        R.rot_Theta = (hp.second - hm.second) / (thp - thm);
        return R;
    }

private:
    CollisionParams p_;
    double Tc_ = 0, lnT_top_ = 0;
    Table1D tr1_, rot1_;
    Table2D tr2_, rot2_;
};

using FrictionFactory = std::function<std::unique_ptr<CoolingModel>(
    const ClosureChoice&, std::unique_ptr<RestitutionLaw>, std::unique_ptr<RestitutionLaw>)>;

const NamedRegistry<FrictionFactory>& friction_models() {
    static const NamedRegistry<FrictionFactory> r("continuum.friction", "friction model", {
        {"none",
         [](const ClosureChoice&, std::unique_ptr<RestitutionLaw> gg, std::unique_ptr<RestitutionLaw> gw)
             -> std::unique_ptr<CoolingModel> { return std::make_unique<NoFriction>(std::move(gg), std::move(gw)); }},
        {"effective-restitution",
         [](const ClosureChoice& s, std::unique_ptr<RestitutionLaw> gg, std::unique_ptr<RestitutionLaw> gw)
             -> std::unique_ptr<CoolingModel> {
             return std::make_unique<EffectiveRestitution>(s, std::move(gg), std::move(gw));
         }},
        {"two-temperature",
         [](const ClosureChoice& s, std::unique_ptr<RestitutionLaw> gg, std::unique_ptr<RestitutionLaw> gw)
             -> std::unique_ptr<CoolingModel> {
             return std::make_unique<TwoTemperature>(s, std::move(gg), std::move(gw));
         }},
    });
    return r;
}

} // namespace

std::unique_ptr<CoolingModel> make_cooling_model(const ClosureChoice& c) {
    const FrictionFactory& make = friction_models().at(c.friction);
    check_params(c.grain_grain, "grain_grain");
    check_params(c.grain_wall, "grain_wall");
    auto gg = make_restitution_law(c.restitution, c.grain_grain.e0);
    auto gw = make_restitution_law(c.restitution, c.grain_wall.e0);
    return make(c, std::move(gg), std::move(gw));
}

std::vector<std::string> friction_model_names() { return friction_models().names(); }

} // namespace continuum
} // namespace granshock
