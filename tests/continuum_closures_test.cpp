// Constitutive closures of the continuum (docs/physics.md §3): every coefficient against its
// closed form written out independently here, derivatives against centred finite differences, the
// sound speed against a numerical isentrope, the restitution laws, the Maxwell table against direct
// quadrature, and the registries.
#include "continuum/closures.hpp"
#include "continuum/friction.hpp"
#include "continuum/quadrature.hpp"
#include "continuum/restitution.hpp"
#include "physics/walton.hpp"
#include "shock/scene.hpp"
#include "tests/closure_test_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

using namespace granshock;
using namespace granshock::continuum;

namespace {

const double PI = std::acos(-1.0);
const double SQPI = std::sqrt(PI);
const double nus[] = {0.01, 0.1, 0.3, 0.5, 0.6};
const double Ts[] = {1e-3, 0.05, 0.7, 2.5};

double n_of(double nu) { return 6.0 * nu / PI; }
double g0_ref(double nu) { return 1.0 / (1.0 - std::pow(nu / 0.65, 4.0 * 0.65 / 3.0)); }
// G'(nu) = g0 + nu g0', with g0' from differentiating g0_ref by hand
double Gprime_ref(double nu) {
    const double a = 4.0 * 0.65 / 3.0, q = std::pow(nu / 0.65, a), g = 1.0 / (1.0 - q);
    return g + nu * a * g * g * q / nu;
}
double e_of_T(double e0, double T) { return std::max(e0, 1.0 - (1.0 - e0) * std::pow(T, 0.375)); }

Scene scene(const std::string& closure, const std::string& restitution, const std::string& friction,
            CollisionParams gg = {0.9, 0.0, -1.0}, CollisionParams gw = {0.8, 0.0, -1.0}) {
    return test_support::closure_test_scene("closure-test", closure, restitution, friction, gg, gw);
}

using test_support::expect_rel;

} // namespace

TEST(ContinuumClosures, G0MatchesClosedFormAndDiverges) {
    EXPECT_DOUBLE_EQ(g0(0.0), 1.0);
    for (double nu : nus) expect_rel(g0(nu), g0_ref(nu), 1e-14, "g0");
    double prev = 1.0;
    for (int k = 1; k <= 12; ++k) {
        const double d = std::pow(10.0, -k), nu = nu_max * (1.0 - d);
        const double g = g0(nu);
        EXPECT_GT(g, prev);
        // g0 ~ 1/(a (1 - nu/nu_max)) near jamming, a = 4 nu_max/3 (plus rounding of nu, ~1e-16/d)
        expect_rel(g * (4.0 * nu_max / 3.0) * d, 1.0, 0.1 * d + 1e-15 / d, "g0 pole");
        prev = g;
    }
    EXPECT_TRUE(std::isinf(g0(nu_max)));
    EXPECT_TRUE(std::isinf(g0(0.7)));
    EXPECT_TRUE(std::isinf(dg0_dnu(nu_max)));
    EXPECT_THROW(g0(-0.1), std::domain_error);
    EXPECT_THROW(g0(std::numeric_limits<double>::quiet_NaN()), std::domain_error);
}

TEST(ContinuumClosures, G0DerivativeMatchesFiniteDifference) {
    for (double nu : nus) {
        const double h = 1e-6 * nu;
        const double fd = (g0(nu + h) - g0(nu - h)) / (2 * h);
        expect_rel(dg0_dnu(nu), fd, 1e-7, "dg0/dnu at nu=" + std::to_string(nu));
    }
}

TEST(ContinuumClosures, RestitutionOfTemperatureLaw) {
    const double e0 = 0.9;
    EXPECT_DOUBLE_EQ(restitution_of_temperature(e0, 1e-300).v, 1.0 - 0.1 * std::pow(1e-300, 0.375));
    EXPECT_DOUBLE_EQ(restitution_of_temperature(e0, 1.0).v, e0);
    EXPECT_DOUBLE_EQ(restitution_of_temperature(e0, 7.0).v, e0);
    EXPECT_DOUBLE_EQ(restitution_of_temperature(e0, 7.0).dv, 0.0);
    for (double T : {1e-6, 0.01, 0.3, 0.9}) {
        const ValueSlope e = restitution_of_temperature(e0, T);
        EXPECT_NEAR(e.v, 1.0 - 0.1 * std::pow(T, 0.375), 1e-15);
        EXPECT_GT(e.v, e0);
        const double h = 1e-6 * T;
        const double fd = (restitution_of_temperature(e0, T + h).v - restitution_of_temperature(e0, T - h).v) / (2 * h);
        expect_rel(e.dv, fd, 1e-7, "de/dT");
    }
    // the MD's speed law it mimics
    EXPECT_DOUBLE_EQ(physics::restitution_of_speed(e0, 0.0), 1.0);
    EXPECT_DOUBLE_EQ(physics::restitution_of_speed(e0, 0.5), 1.0 - 0.1 * std::pow(0.5, 0.75));
    EXPECT_DOUBLE_EQ(physics::restitution_of_speed(e0, 3.0), e0);
}

TEST(ContinuumClosures, BougieMatchesClosedForms) {
    const auto c = make_closure(scene("bougie", "temperature", "none"));
    EXPECT_EQ(c->name(), "bougie/temperature/none");
    EXPECT_FALSE(c->has_rotation());
    for (double nu : nus)
        for (double T : Ts) {
            const double n = n_of(nu), G = nu * g0_ref(nu), sT = std::sqrt(T);
            const Coefficients k = c->eval(n, T);
            const std::string at = " at nu=" + std::to_string(nu) + " T=" + std::to_string(T);
            expect_rel(k.p, n * T * (1 + 4 * G), 1e-13, "p" + at);
            expect_rel(k.eta, SQPI / 6 * n * sT * (1 + 0.8 * (1 + 12 / PI) * G), 1e-13, "eta" + at);
            expect_rel(k.lambda, 8 / (3 * SQPI) * n * sT * G, 1e-13, "lambda" + at);
            expect_rel(k.kappa, 15 * SQPI / 16 * n * sT * (1 + 1.2 * (1 + 32 / (9 * PI)) * G), 1e-13, "kappa" + at);
            const double e = e_of_T(0.9, T);
            expect_rel(k.gamma, 12 / SQPI * (1 - e * e) * n * G * T * sT, 1e-13, "gamma" + at);
            expect_rel(k.eta_b(), k.lambda + 4.0 / 3.0 * k.eta, 1e-15, "eta_b" + at);
            const double c2 = T * (1 + 4 * G + 4 * nu * Gprime_ref(nu) + 2.0 / 3.0 * std::pow(1 + 4 * G, 2));
            expect_rel(c->sound_speed2(n, T), c2, 1e-12, "c^2" + at);
        }
}

TEST(ContinuumClosures, EnskogMatchesClosedForms) {
    for (const char* law : {"temperature", "constant"}) {
        const auto c = make_closure(scene("enskog", law, "none"));
        for (double nu : nus)
            for (double T : Ts) {
                const double n = n_of(nu), G = nu * g0_ref(nu), sT = std::sqrt(T);
                const double e = std::string(law) == "constant" ? 0.9 : e_of_T(0.9, T);
                const Coefficients k = c->eval(n, T);
                const std::string at = std::string(law) + " at nu=" + std::to_string(nu) + " T=" + std::to_string(T);
                expect_rel(k.p, n * T * (1 + 2 * (1 + e) * G), 1e-13, "p " + at);
                expect_rel(k.eta, SQPI / 6 * n * sT * (1 + 0.8 * (1 + 12 / PI) * G) + 5 * SQPI / 96 * n * sT / G,
                           1e-13, "eta_E " + at);
                expect_rel(k.kappa,
                           15 * SQPI / 16 * n * sT * (1 + 1.2 * (1 + 32 / (9 * PI)) * G) + 25 * SQPI / 128 * n * sT / G,
                           1e-13, "kappa_E " + at);
                expect_rel(k.lambda, 8 / (3 * SQPI) * n * sT * G, 1e-13, "lambda " + at);
                expect_rel(k.gamma, 12 / SQPI * (1 - e * e) * n * G * T * sT, 1e-13, "gamma " + at);
                if (std::string(law) == "constant") {
                    const double b = 2 * (1 + e);
                    const double c2 = T * (1 + b * G + b * nu * Gprime_ref(nu) + 2.0 / 3.0 * std::pow(1 + b * G, 2));
                    expect_rel(c->sound_speed2(n, T), c2, 1e-12, "c^2 " + at);
                }
            }
    }
}

// The kinetic Enskog terms are what separates the sets in the vacuum: eta/n stays bounded for bougie.
TEST(ContinuumClosures, KineticTermsOnlyInEnskog) {
    const auto b = make_closure(scene("bougie", "temperature", "none"));
    const auto e = make_closure(scene("enskog", "temperature", "none"));
    const double n = n_of(1e-7), T = 1.0;
    EXPECT_LT(b->eval(n, T).eta / n, 1.0);
    EXPECT_GT(e->eval(n, T).eta / n, 1e5);
    // dilute limit of the kinetic part: eta_0 = (5/16) sqrt(T/pi) / g0
    expect_rel(e->eval(n, T).eta - b->eval(n, T).eta, 5.0 / 16.0 * std::sqrt(T / PI) / g0_ref(1e-7), 1e-12, "eta_0");
}

// c^2 = (dp/drho)_s: follow the isentrope dT/dn = 2p/(3n^2) numerically (RK4) through n and
// difference p along it; this checks the derivation, not just the formula.
TEST(ContinuumClosures, SoundSpeedIsIsentropicDerivative) {
    for (const char* set : {"bougie", "enskog"})
        for (const char* law : {"constant", "temperature", "maxwell"}) {
            const auto c = make_closure(scene(set, law, "none"));
            for (double nu : {0.05, 0.3, 0.55})
                for (double T : {0.01, 0.4}) {
                    const double n = n_of(nu), h = 1e-5 * n;
                    auto dTdn = [&](double nn, double TT) { return 2.0 * c->eval(nn, TT).p / (3.0 * nn * nn); };
                    auto step = [&](double nn, double TT, double dn) {
                        const double k1 = dTdn(nn, TT), k2 = dTdn(nn + dn / 2, TT + dn / 2 * k1);
                        const double k3 = dTdn(nn + dn / 2, TT + dn / 2 * k2), k4 = dTdn(nn + dn, TT + dn * k3);
                        return TT + dn / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
                    };
                    const double Tp = step(n, T, h), Tm = step(n, T, -h);
                    const double fd = (c->eval(n + h, Tp).p - c->eval(n - h, Tm).p) / (2 * h);
                    expect_rel(c->sound_speed2(n, T), fd, 1e-7,
                               std::string(set) + "/" + law + " nu=" + std::to_string(nu) + " T=" + std::to_string(T));
                }
        }
}

TEST(ContinuumClosures, SoundSpeedDiluteLimit) {
    for (const char* set : {"bougie", "enskog"}) {
        const auto c = make_closure(scene(set, "temperature", "none"));
        for (double T : {0.01, 1.0, 9.0}) {
            double prev = 1.0;
            for (double nu : {1e-2, 1e-4, 1e-6, 1e-8}) {
                const double dev = std::abs(c->sound_speed2(n_of(nu), T) / (5.0 * T / 3.0) - 1.0);
                EXPECT_LT(dev, 20.0 * nu);
                EXPECT_LT(dev, prev);
                prev = dev;
            }
        }
    }
}

// Every analytic derivative against a centred difference, for every closure combination.
TEST(ContinuumClosures, DerivativesMatchFiniteDifferences) {
    const CollisionParams rough{0.9, 0.5, 0.35};
    for (const auto& set : closure_set_names())
        for (const auto& law : restitution_names())
            for (const char* fr : {"none", "effective-restitution"}) {
                const auto c = make_closure(scene(set, law, fr, rough, rough));
                for (double nu : nus)
                    for (double T : {2e-3, 0.05, 0.37, 2.5}) { // away from the kink of e(T) at T = 1
                        const double n = n_of(nu);
                        const Coefficients k = c->eval(n, T);
                        const double hn = 1e-6 * n, hT = 1e-6 * T;
                        const Coefficients np = c->eval(n + hn, T), nm = c->eval(n - hn, T);
                        const Coefficients tp = c->eval(n, T + hT), tm = c->eval(n, T - hT);
                        const std::string at = set + "/" + law + "/" + fr + " nu=" + std::to_string(nu) +
                                               " T=" + std::to_string(T);
                        expect_rel(k.dp_dn, (np.p - nm.p) / (2 * hn), 1e-6, "dp/dn " + at);
                        expect_rel(k.dp_dT, (tp.p - tm.p) / (2 * hT), 1e-6, "dp/dT " + at);
                        expect_rel(k.dgamma_dn, (np.gamma - nm.gamma) / (2 * hn), 1e-6, "dgamma/dn " + at);
                        expect_rel(k.dgamma_dT, (tp.gamma - tm.gamma) / (2 * hT), 1e-6, "dgamma/dT " + at);
                    }
            }
}

// The Maxwellian averages of the MD's speed law: exact incomplete-gamma forms against direct
// Gauss-Legendre quadrature in g, and the law's table against both, including off-node points and
// the exact small/large-T behaviour outside the table.
TEST(ContinuumClosures, MaxwellAveragesAgainstDirectQuadrature) {
    auto direct = [](double e0, double T, int k, bool loss) {
        // integral over g in [0, 1] and [1, g_max] with weight g^k exp(-g^2/4T)
        const GaussRule& r = gauss_legendre(64);
        const double gmax = 2.0 * std::sqrt(T) * 7.0;
        double num = 0, den = 0;
        auto acc = [&](double a, double b) {
            if (b <= a) return;
            const std::vector<double> e = graded_panels(b - a, a == 0 ? 30 : 4);
            for (std::size_t i = 0; i + 1 < e.size(); ++i) {
                num += integrate([&](double g) {
                    const double ee = physics::restitution_of_speed(e0, a + g);
                    return (loss ? 1 - ee * ee : ee) * std::pow(a + g, k) * std::exp(-(a + g) * (a + g) / (4 * T));
                }, e[i], e[i + 1], r);
                den += integrate([&](double g) { return std::pow(a + g, k) * std::exp(-(a + g) * (a + g) / (4 * T)); },
                                 e[i], e[i + 1], r);
            }
        };
        acc(0.0, std::min(1.0, gmax));
        acc(1.0, gmax);
        return num / den;
    };
    for (double e0 : {0.5, 0.9}) {
        const auto law = make_restitution_law("maxwell", e0);
        for (double T : {1e-4, 3.3e-3, 0.05, 0.25, 0.61, 4.0, 77.0}) {
            const std::string at = "e0=" + std::to_string(e0) + " T=" + std::to_string(T);
            expect_rel(maxwell_loss_exact(e0, T).v, direct(e0, T, 3, true), 1e-11, "exact loss " + at);
            expect_rel(maxwell_pressure_e_exact(e0, T).v, direct(e0, T, 2, false), 1e-12, "exact e_p " + at);
            expect_rel(law->loss(T).v, maxwell_loss_exact(e0, T).v, 1e-7, "table loss " + at);
            expect_rel(law->pressure_e(T).v, maxwell_pressure_e_exact(e0, T).v, 1e-7, "table e_p " + at);
            // exact slopes against centred differences (absolute part: rounding of the difference)
            const double h = 1e-5 * T;
            const double fd_l = (maxwell_loss_exact(e0, T + h).v - maxwell_loss_exact(e0, T - h).v) / (2 * h);
            const double fd_p = (maxwell_pressure_e_exact(e0, T + h).v - maxwell_pressure_e_exact(e0, T - h).v) / (2 * h);
            EXPECT_NEAR(maxwell_loss_exact(e0, T).dv, fd_l, 1e-7 * std::abs(fd_l) + 1e-15 / h) << "d loss " << at;
            EXPECT_NEAR(maxwell_pressure_e_exact(e0, T).dv, fd_p, 1e-7 * std::abs(fd_p) + 1e-15 / h) << "d e_p " << at;
            // the table's slope, relative to the scale L/T of the slope
            EXPECT_NEAR(law->loss(T).dv, fd_l, 1e-5 * law->loss(T).v / T) << "table d loss " << at;
            expect_rel(law->wall_loss(T), maxwell_loss_exact(e0, T / 2).v, 1e-7, "wall " + at);
        }
        // small T: pure power law 2a (4T)^(3/8) Gamma(19/8) - a^2 (4T)^(3/4) Gamma(11/4)
        const double a = 1 - e0;
        for (double T : {1e-12, 1e-9}) {
            const double small = 2 * a * std::pow(4 * T, 0.375) * std::tgamma(2.375) - a * a * std::pow(4 * T, 0.75) * std::tgamma(2.75);
            expect_rel(law->loss(T).v, small, 1e-12, "small-T limit");
        }
        // large T: 1 - e0^2 up to O(1/T^2)
        EXPECT_NEAR(law->loss(1e7).v, 1 - e0 * e0, 1e-13);
        EXPECT_NEAR(law->pressure_e(1e7).v, e0, 1e-6);
    }
}

TEST(ContinuumClosures, WallAbsorption) {
    // frictionless wall with its own e0 = 0.8 under each law
    for (const auto& law : restitution_names()) {
        const auto c = make_closure(scene("bougie", law, "none"));
        const auto w = make_restitution_law(law, 0.8);
        for (double nu : nus)
            for (double T : Ts) {
                const double n = n_of(nu);
                const double want = g0_ref(nu) * w->wall_loss(T) * n * T * std::sqrt(T) / std::sqrt(2 * PI);
                expect_rel(c->wall_absorption(n, T), want, 1e-13, "wall " + law);
            }
    }
    const auto c = make_closure(scene("bougie", "temperature", "none"));
    const double e = e_of_T(0.8, 0.05), n = n_of(0.3);
    expect_rel(c->wall_absorption(n, 0.05), g0_ref(0.3) * (1 - e * e) * n * std::pow(0.05, 1.5) / std::sqrt(2 * PI), 1e-13,
               "wall temperature law");
}

TEST(ContinuumClosures, RejectsBadStates) {
    const auto c = make_closure(scene("bougie", "temperature", "none"));
    const double jam = n_of(nu_max);
    EXPECT_THROW(c->eval(jam, 1.0), std::domain_error);
    EXPECT_THROW(c->eval(n_of(0.7), 1.0), std::domain_error);
    EXPECT_THROW(c->sound_speed2(jam, 1.0), std::domain_error);
    EXPECT_THROW(c->wall_absorption(jam, 1.0), std::domain_error);
    EXPECT_THROW(c->eval(0.0, 1.0), std::domain_error);
    EXPECT_THROW(c->eval(1.0, 0.0), std::domain_error);
    EXPECT_THROW(c->eval(1.0, -1.0), std::domain_error);
    EXPECT_THROW(c->eval(std::numeric_limits<double>::quiet_NaN(), 1.0), std::domain_error);
    EXPECT_THROW(c->eval(1.0, std::numeric_limits<double>::infinity()), std::domain_error);
    try {
        c->eval(jam, 1.0);
    } catch (const std::domain_error& e) {
        EXPECT_NE(std::string(e.what()).find("nu_max"), std::string::npos) << e.what();
    }
    // just below jamming everything is finite
    const Coefficients k = c->eval(n_of(nu_max * (1 - 1e-9)), 1.0);
    EXPECT_TRUE(std::isfinite(k.p) && std::isfinite(k.dp_dn) && std::isfinite(k.gamma) && std::isfinite(k.kappa));
}

TEST(ContinuumClosures, RegistryNamesAndErrors) {
    EXPECT_EQ(closure_set_names(), (std::vector<std::string>{"bougie", "enskog", "garzo-dufty"}));
    EXPECT_EQ(restitution_names(), (std::vector<std::string>{"constant", "maxwell", "temperature"}));
    EXPECT_EQ(friction_model_names(), (std::vector<std::string>{"effective-restitution", "none", "two-temperature"}));
    const CollisionParams rough{0.9, 0.5, 0.35};
    for (const auto& set : closure_set_names())
        for (const auto& law : restitution_names())
            for (const auto& fr : friction_model_names()) {
                const auto c = make_closure(scene(set, law, fr, rough, rough));
                EXPECT_EQ(c->name(), set + "/" + law + "/" + fr);
                EXPECT_EQ(c->has_rotation(), fr == "two-temperature");
                const Coefficients k = c->eval(n_of(0.3), 0.2);
                EXPECT_TRUE(std::isfinite(k.p) && k.p > 0);
                EXPECT_TRUE(std::isfinite(c->wall_absorption(n_of(0.3), 0.2)));
            }
    auto expect_msg = [](const Scene& s, const std::string& bad, const std::string& allowed) {
        try {
            make_closure(s);
            ADD_FAILURE() << "accepted " << bad;
        } catch (const std::invalid_argument& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(bad), std::string::npos) << m;
            EXPECT_NE(m.find(allowed), std::string::npos) << m;
        }
    };
    expect_msg(scene("lun", "temperature", "none"), "\"lun\"", "\"bougie\"");
    expect_msg(scene("bougie", "velocity", "none"), "\"velocity\"", "\"maxwell\"");
    expect_msg(scene("bougie", "temperature", "rough"), "\"rough\"", "\"two-temperature\"");
    Scene bad = scene("bougie", "temperature", "none");
    bad.grain_grain.e0 = 1.5;
    EXPECT_THROW(make_closure(bad), std::invalid_argument);
    bad = scene("bougie", "temperature", "none");
    bad.grain_wall.beta0 = 2.0;
    EXPECT_THROW(make_closure(bad), std::invalid_argument);
}
