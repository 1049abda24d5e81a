// Walton's rule averaged over Maxwellian pairs (docs/physics.md §4): the published e_eff, Theta/T
// and sticking fraction, convergence of the quadrature, the constant-beta closed forms and Lun's
// two-temperature constants (which pin the normalisation), the small-friction limit, an
// independent sampling of the full vector collision rule, and the tables against direct solves.
#include "continuum/closures.hpp"
#include "continuum/friction.hpp"
#include "continuum/restitution.hpp"
#include "physics/walton.hpp"
#include "shock/scene.hpp"
#include "tests/closure_test_scene.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

using namespace granshock;
using namespace granshock::continuum;

namespace {

const double PI = std::acos(-1.0);
const CollisionParams moon{0.9, 0.5, 0.35}; // Moon, Swift & Swinney 2004

Scene scene(const std::string& restitution, const std::string& friction, CollisionParams gg = moon,
            CollisionParams gw = moon) {
    // The closure set is the scene's default ("bougie").
    return test_support::closure_test_scene("friction-test", Scene{}.continuum.closure, restitution, friction, gg, gw);
}

using test_support::expect_rel;

} // namespace

TEST(ContinuumFriction, PublishedValuesConstantRestitution) {
    const WaltonBalance b = walton_pair_balance(moon, constant_restitution(0.9), 1.0);
    std::printf("[walton e=0.9 const] e_eff = %.6f  1-e_eff^2 = %.6f  Theta/T = %.6f  sticking = %.6f\n",
                b.e_eff, b.loss, b.theta_over_T, b.sticking);
    EXPECT_TRUE(b.coupled);
    EXPECT_NEAR(b.e_eff, 0.60, 0.02);
    EXPECT_NEAR(b.theta_over_T, 0.32, 0.02);
    EXPECT_NEAR(b.sticking, 0.77, 0.03);
    // constant e: the rule is scale-free, so nothing depends on T
    for (double T : {1e-6, 0.01, 100.0}) {
        const WaltonBalance c = walton_pair_balance(moon, constant_restitution(0.9), T);
        EXPECT_NEAR(c.loss, b.loss, 1e-12);
        EXPECT_NEAR(c.theta_over_T, b.theta_over_T, 1e-10);
        EXPECT_NEAR(c.sticking, b.sticking, 1e-12);
    }
}

// With the MD's speed-dependent e(g) the values depend on T; they approach the constant-e0 values
// once typical impacts exceed the unit speed where e(g) reaches e0.
TEST(ContinuumFriction, PublishedValuesSpeedDependentRestitution) {
    const WaltonBalance c = walton_pair_balance(moon, constant_restitution(0.9), 1.0);
    for (double T : {1e-4, 0.01, 0.1, 0.25, 1.0, 10.0, 1000.0}) {
        const WaltonBalance b = walton_pair_balance(moon, speed_restitution(0.9), T);
        std::printf("[walton e(g), T=%g] e_eff = %.6f  1-e_eff^2 = %.6f  Theta/T = %.6f  sticking = %.6f\n", T,
                    b.e_eff, b.loss, b.theta_over_T, b.sticking);
        EXPECT_NEAR(b.theta_over_T, 0.32, 0.02);
        EXPECT_NEAR(b.sticking, 0.77, 0.03);
        if (T >= 0.25) {
            EXPECT_NEAR(b.e_eff, 0.60, 0.02);
        }
        if (T <= 0.1) {
            EXPECT_GT(b.e_eff, c.e_eff + 0.02); // softer impacts: e -> 1
        }
    }
    EXPECT_NEAR(walton_pair_balance(moon, speed_restitution(0.9), 1e4).loss, c.loss, 1e-7);
}

TEST(ContinuumFriction, QuadratureConverges) {
    for (const NormalRestitution& e : {constant_restitution(0.9), speed_restitution(0.9)}) {
        for (double T : {0.01, 0.1, 1.0}) {
            WaltonQuadrature ref;
            ref.order = 48;
            ref.levels = 24;
            const WaltonAverages A = walton_pair_average(moon, e, T, 0.3, ref);
            double prev = 1.0;
            for (int order : {2, 4, 6, 8}) {
                WaltonQuadrature q;
                q.order = order;
                const WaltonAverages a = walton_pair_average(moon, e, T, 0.3, q);
                const double err = std::abs(a.tr - A.tr) + std::abs(a.rot - A.rot) + std::abs(a.sticking - A.sticking);
                std::printf("[quadrature T=%g kink=%g] order %2d: error %.3e\n", T, e.kink, order, err);
                EXPECT_LT(err, prev);
                prev = err;
            }
            const WaltonAverages d = walton_pair_average(moon, e, T, 0.3); // default order 12
            EXPECT_NEAR(d.tr, A.tr, 1e-12);
            EXPECT_NEAR(d.rot, A.rot, 1e-12);
            EXPECT_NEAR(d.sticking, A.sticking, 1e-12);
        }
    }
}

// mu so large that every collision sticks: beta = beta0 always, and the averaging must give the
// closed forms exactly.
TEST(ContinuumFriction, ConstantBetaClosedForm) {
    for (double beta : {-0.9, -0.5, 0.0, 0.35, 0.9, 1.0})
        for (double e : {0.5, 0.9, 1.0}) {
            const CollisionParams p{e, 1e9, beta};
            const WaltonBalance b = walton_pair_balance(p, constant_restitution(e), 0.7);
            const std::string at = "beta=" + std::to_string(beta) + " e=" + std::to_string(e);
            EXPECT_NEAR(b.sticking, 1.0, 1e-12) << at;
            EXPECT_NEAR(b.loss, constant_beta_loss(e, beta), 1e-11 * constant_beta_loss(e, beta) + 1e-15) << at;
            expect_rel(b.theta_over_T, constant_beta_theta_over_T(beta), 1e-10, "Theta/T " + at);
            // the wall (full mass) has the same closed form
            const WaltonBalance w = walton_wall_balance(p, constant_restitution(e), 0.7);
            EXPECT_NEAR(w.loss, constant_beta_loss(e, beta), 1e-11 * constant_beta_loss(e, beta) + 1e-15) << "wall " << at;
        }
    // beta = 1 (perfectly rough): equipartition and no tangential loss
    EXPECT_NEAR(constant_beta_theta_over_T(1.0), 1.0, 1e-15);
    EXPECT_NEAR(constant_beta_loss(0.9, 1.0), 1 - 0.81, 1e-15);
}

// Lun's constants: with constant beta the per-collision averages are -4(A - B r) and 4(B - C r),
// i.e. R <dE_tr> = -(48/sqrt(pi)) n G sqrt(T) (A T - B Theta) with R = (12/sqrt(pi)) n G sqrt(T).
TEST(ContinuumFriction, TwoTemperatureConstantsPinTheNormalisation) {
    for (double beta : {-0.5, 0.35, 0.8})
        for (double r : {0.0, 0.1, 0.5, 2.0, 30.0}) {
            const CollisionParams p{0.9, 1e9, beta};
            const TwoTemperatureConstants k = two_temperature_constants(0.9, beta);
            const WaltonAverages a = walton_pair_average(p, constant_restitution(0.9), 1.3, r);
            const std::string at = "beta=" + std::to_string(beta) + " r=" + std::to_string(r);
            EXPECT_NEAR(a.tr, -4 * (k.A - k.B * r), 1e-11 * (1 + r)) << at;
            EXPECT_NEAR(a.rot, 4 * (k.B - k.C * r), 1e-11 * (1 + r)) << at;
        }
    // and through the closure's exchange(), tables included
    const CollisionParams p{0.9, 1e9, 0.35};
    const auto c = make_closure(scene("constant", "two-temperature", p, p));
    const TwoTemperatureConstants k = two_temperature_constants(0.9, 0.35);
    for (double nu : {0.05, 0.4})
        for (double T : {0.02, 1.5})
            for (double th : {0.0, 0.3, 4.0}) {
                const double n = 6 * nu / PI, G = nu * g0(nu), Theta = th * T;
                const Exchange x = c->exchange(n, T, Theta);
                const double pre = 48 / std::sqrt(PI) * n * G * std::sqrt(T);
                EXPECT_NEAR(x.dET, -pre * (k.A * T - k.B * Theta), 1e-7 * pre * T * (1 + th));
                EXPECT_NEAR(x.dETheta, pre * (k.B * T - k.C * Theta), 1e-7 * pre * T * (1 + th));
            }
}

// mu -> 0: e_eff -> e. All collisions slide, and expanding the balance gives
// 1 - e_eff^2 = (1 - e^2) + (pi/2)(1+e) mu - (9/4)(1+e)^2 mu^2 + O(mu^3), i.e. for e = 1
// 2(1 - e_eff) ~ pi mu - 9 mu^2: Jenkins & Zhang's e_eff ~ e - (pi/2) mu + (9/2) mu^2 is this
// with 1 - e_eff^2 linearised as 2(1 - e_eff); the consistent quadratic term of e_eff is
// (9/2 - pi^2/8) mu^2, so the two differ by (pi^2/8) mu^2.
TEST(ContinuumFriction, SmallFrictionLimit) {
    for (double e : {1.0, 0.9})
        for (double beta0 : {-0.5, 0.35, 1.0}) {
            const std::string at = "e=" + std::to_string(e) + " beta0=" + std::to_string(beta0);
            const double mu = 1e-3;
            const WaltonBalance b = walton_pair_balance({e, mu, beta0}, constant_restitution(e), 1.0);
            const double second = (b.loss - (1 - e * e) - PI / 2 * (1 + e) * mu) / (mu * mu);
            EXPECT_NEAR(second, -9.0 / 4.0 * (1 + e) * (1 + e), 0.05 * (1 + e) * (1 + e)) << at;
            for (double m : {0.05, 0.01, 1e-3, 1e-5}) {
                const WaltonBalance c = walton_pair_balance({e, m, beta0}, constant_restitution(e), 1.0);
                EXPECT_NEAR(c.e_eff, e, 2.0 * m) << at;
                if (e == 1.0) {
                    const double jz = e - PI / 2 * m + 4.5 * m * m;
                    EXPECT_NEAR(c.e_eff, jz, 1.3 * m * m) << at << " mu=" << m;
                }
            }
        }
}

TEST(ContinuumFriction, FrictionlessIsPlainRestitution) {
    for (const CollisionParams& p : {CollisionParams{0.9, 0.0, 0.35}, CollisionParams{0.9, 0.5, -1.0}}) {
        const WaltonBalance b = walton_pair_balance(p, constant_restitution(0.9), 0.5);
        EXPECT_FALSE(b.coupled);
        EXPECT_NEAR(b.loss, 1 - 0.81, 1e-14);
        for (double T : {1e-3, 0.1, 0.25, 3.0}) {
            expect_rel(walton_pair_balance(p, speed_restitution(0.9), T).loss, maxwell_loss_exact(0.9, T).v, 1e-11,
                       "pair T=" + std::to_string(T));
            expect_rel(walton_wall_balance(p, speed_restitution(0.9), T).loss, maxwell_loss_exact(0.9, T / 2).v,
                       1e-11, "wall T=" + std::to_string(T));
        }
    }
}

// Independent check of the whole reduction: sample pairs (and sphere-plate contacts) from the
// Maxwellians with a fixed seed, apply the vector collision rule of docs/physics.md §2 as
// written, weight by |g.n|, and compare with the quadrature within 4 standard errors.
TEST(ContinuumFriction, SampledVectorRuleAgreesWithQuadrature) {
    using V = std::array<double, 3>;
    auto dot = [](const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    auto cross = [](const V& a, const V& b) {
        return V{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    };
    const double K = physics::K_inertia, I = K / 4;
    const double T = 0.3, r = 0.3, Theta = r * T;
    std::mt19937_64 rng(20040301);
    std::normal_distribution<double> N01;
    const int samples = 400000;
    for (bool wall : {false, true}) {
        std::vector<std::array<double, 4>> rows; // weight, dE_tr/T, dE_rot/T, sticking
        rows.reserve(samples);
        for (int k = 0; k < samples; ++k) {
            V vi, vj, wi, wj, n;
            for (int c = 0; c < 3; ++c) {
                vi[c] = std::sqrt(T) * N01(rng);
                vj[c] = std::sqrt(T) * N01(rng);
                wi[c] = std::sqrt(Theta / I) * N01(rng);
                wj[c] = std::sqrt(Theta / I) * N01(rng);
                n[c] = N01(rng);
            }
            const double nn = std::sqrt(dot(n, n));
            for (double& c : n) c /= nn;
            double dEtr, dErot, weight;
            bool stick;
            if (!wall) {
                V g;
                for (int c = 0; c < 3; ++c) g[c] = vi[c] - vj[c];
                const double gn = dot(g, n);
                if (gn >= 0) continue; // n = (r_i - r_j)/|.|: approaching when g.n < 0
                weight = -gn;
                const double e = physics::restitution_of_speed(moon.e0, -gn);
                const V ws{wi[0] + wj[0], wi[1] + wj[1], wi[2] + wj[2]};
                const V nxw = cross(n, ws);
                V vs;
                for (int c = 0; c < 3; ++c) vs[c] = g[c] - gn * n[c] + 0.5 * nxw[c];
                const double avs = std::sqrt(dot(vs, vs));
                const double beta = std::min(moon.beta0, -1 + moon.mu * (1 + e) * (1 + 1 / K) * (-gn) / avs);
                stick = beta == moon.beta0;
                V dv, dw;
                const V nxv = cross(n, vs);
                for (int c = 0; c < 3; ++c) {
                    dv[c] = -(1 + e) / 2 * gn * n[c] - K * (1 + beta) / (2 * (K + 1)) * vs[c];
                    dw[c] = (1 + beta) / (K + 1) * nxv[c];
                }
                dEtr = 0;
                dErot = 0;
                for (int c = 0; c < 3; ++c) {
                    dEtr += 0.5 * (std::pow(vi[c] + dv[c], 2) - vi[c] * vi[c]) + 0.5 * (std::pow(vj[c] - dv[c], 2) - vj[c] * vj[c]);
                    dErot += 0.5 * I * (std::pow(wi[c] + dw[c], 2) - wi[c] * wi[c]) + 0.5 * I * (std::pow(wj[c] + dw[c], 2) - wj[c] * wj[c]);
                }
            } else {
                // plate normal z, at rest; the sphere hits it when v_z < 0
                if (vi[2] >= 0) continue;
                weight = -vi[2];
                const double e = physics::restitution_of_speed(moon.e0, -vi[2]);
                const V z{0, 0, 1};
                const V zxw = cross(z, wi);
                const V vs{vi[0] + 0.5 * zxw[0], vi[1] + 0.5 * zxw[1], 0.0};
                const double avs = std::sqrt(dot(vs, vs));
                const double beta = std::min(moon.beta0, -1 + moon.mu * (1 + e) * (1 + 1 / K) * (-vi[2]) / avs);
                stick = beta == moon.beta0;
                const V zxv = cross(z, vs);
                V dv, dw;
                for (int c = 0; c < 3; ++c) {
                    dv[c] = -K * (1 + beta) / (K + 1) * vs[c];
                    dw[c] = 2 * (1 + beta) / (K + 1) * zxv[c];
                }
                dv[2] = -(1 + e) * vi[2];
                dEtr = 0;
                dErot = 0;
                for (int c = 0; c < 3; ++c) {
                    dEtr += 0.5 * (std::pow(vi[c] + dv[c], 2) - vi[c] * vi[c]);
                    dErot += 0.5 * I * (std::pow(wi[c] + dw[c], 2) - wi[c] * wi[c]);
                }
            }
            rows.push_back({weight, dEtr / T, dErot / T, stick ? 1.0 : 0.0});
        }
        // weighted means (ratio estimators) and their standard errors by the delta method
        double sw = 0;
        for (const auto& w : rows) sw += w[0];
        auto mean = [&](int c) {
            double s = 0;
            for (const auto& w : rows) s += w[0] * w[c];
            return s / sw;
        };
        auto se = [&](int c, double m) {
            double s = 0;
            for (const auto& w : rows) s += std::pow(w[0] * (w[c] - m), 2);
            return std::sqrt(s) / sw;
        };
        const double mtr = mean(1), mrot = mean(2), mst = mean(3);
        const WaltonAverages q = walton_pair_average(moon, speed_restitution(moon.e0), wall ? T / 2 : T, r);
        std::printf("[sampled %s] tr %.5f +- %.5f (quadrature %.5f), rot %.5f +- %.5f (%.5f), sticking %.5f +- %.5f (%.5f)\n",
                    wall ? "wall" : "pair", mtr, se(1, mtr), q.tr, mrot, se(2, mrot), q.rot, mst, se(3, mst), q.sticking);
        EXPECT_NEAR(mtr, q.tr, 4 * se(1, mtr));
        EXPECT_NEAR(mrot, q.rot, 4 * se(2, mrot));
        EXPECT_NEAR(mst, q.sticking, 4 * se(3, mst));
        // the error bars are small enough for the comparison to mean something
        EXPECT_LT(se(1, mtr), 0.01 * std::abs(q.tr));
    }
}

TEST(ContinuumFriction, TablesMatchDirectSolves) {
    for (const char* law : {"temperature", "maxwell", "constant"}) {
        const auto m = make_cooling_model(closure_choice(scene(law, "two-temperature", moon, CollisionParams{0.8, 0.3, 0.1})));
        std::printf("[tables %s] build %.1f ms (effective restitution + two-temperature)\n", law, m->build_ms());
        const auto gg = make_restitution_law(law, 0.9);
        const auto gw = make_restitution_law(law, 0.8);
        for (double T : {1e-12, 3.7e-9, 2.2e-5, 0.0137, 0.061, 0.29, 0.93, 1.7, 55.0, 3e6}) {
            const std::string at = std::string(law) + " T=" + std::to_string(T);
            const NormalRestitution e = law_restitution(*gg, T);
            expect_rel(m->loss(T).v, walton_pair_balance(moon, e, T).loss, 1e-6, "loss " + at);
            expect_rel(m->wall_loss(T), walton_wall_balance({0.8, 0.3, 0.1}, law_restitution(*gw, T), T).loss, 1e-6,
                       "wall " + at);
            for (double r : {0.0, 0.011, 0.3, 1.9, 250.0, 2e4}) {
                const RotationalRates R = m->rates(T, r * T);
                const WaltonAverages a = walton_pair_average(moon, e, T, r);
                const double scale = (std::abs(a.tr) + std::abs(a.rot)) * T;
                EXPECT_NEAR(R.tr, a.tr * T, 2e-6 * scale) << at << " r=" << r;
                EXPECT_NEAR(R.rot, a.rot * T, 2e-6 * scale) << at << " r=" << r;
            }
        }
    }
}

TEST(ContinuumFriction, ExchangeDerivativesAndBalance) {
    for (const char* law : {"maxwell", "temperature"}) {
        const Scene s = scene(law, "two-temperature");
        const auto c = make_closure(s);
        const auto eff = make_closure(scene(law, "effective-restitution"));
        ASSERT_TRUE(c->has_rotation());
        const auto gg = make_restitution_law(law, 0.9);
        for (double nu : {0.02, 0.3, 0.55})
            for (double T : {3e-4, 0.05, 0.4, 3.0})
                for (double th : {0.05, 0.32, 2.0, 40.0}) {
                    const double n = 6 * nu / PI, Theta = th * T;
                    const Exchange x = c->exchange(n, T, Theta);
                    EXPECT_EQ(c->eval(n, T).gamma, 0.0); // all collisional losses are in exchange()
                    const double hn = 1e-6 * n, hT = 1e-6 * T, hTh = 1e-6 * Theta;
                    const Exchange np = c->exchange(n + hn, T, Theta), nm = c->exchange(n - hn, T, Theta);
                    const Exchange tp = c->exchange(n, T + hT, Theta), tm = c->exchange(n, T - hT, Theta);
                    const Exchange hp = c->exchange(n, T, Theta + hTh), hm = c->exchange(n, T, Theta - hTh);
                    const double sc = (std::abs(x.dET) + std::abs(x.dETheta));
                    const std::string at = std::string(law) + " nu=" + std::to_string(nu) + " T=" + std::to_string(T) +
                                           " Theta/T=" + std::to_string(th);
                    EXPECT_NEAR(x.dET_dn, (np.dET - nm.dET) / (2 * hn), 1e-6 * sc / n) << at;
                    EXPECT_NEAR(x.dETheta_dn, (np.dETheta - nm.dETheta) / (2 * hn), 1e-6 * sc / n) << at;
                    EXPECT_NEAR(x.dET_dT, (tp.dET - tm.dET) / (2 * hT), 1e-6 * sc / T) << at;
                    EXPECT_NEAR(x.dETheta_dT, (tp.dETheta - tm.dETheta) / (2 * hT), 1e-6 * sc / T) << at;
                    EXPECT_NEAR(x.dET_dTheta, (hp.dET - hm.dET) / (2 * hTh), 1e-6 * sc / T) << at;
                    EXPECT_NEAR(x.dETheta_dTheta, (hp.dETheta - hm.dETheta) / (2 * hTh), 1e-6 * sc / T) << at;
                }
        // at the balance Theta* the rotational exchange vanishes and the translational loss is the
        // effective-restitution model's gamma
        for (double T : {1e-3, 0.07, 0.6, 4.0}) {
            const double n = 6 * 0.3 / PI;
            const WaltonBalance b = walton_pair_balance(moon, law_restitution(*gg, T), T);
            const Exchange x = c->exchange(n, T, b.theta_over_T * T);
            const double gamma = eff->eval(n, T).gamma;
            EXPECT_NEAR(x.dETheta, 0.0, 3e-6 * gamma) << law << " T=" << T;
            EXPECT_NEAR(x.dET, -gamma, 3e-6 * gamma) << law << " T=" << T;
        }
        EXPECT_THROW(c->exchange(1.0, 1.0, -0.1), std::domain_error);
    }
}

// The effective-restitution closure feeds gamma with the averaged loss; the wall uses its own
// (full-mass) average, which for identical parameters is the pair function at T/2.
TEST(ContinuumFriction, EffectiveRestitutionClosure) {
    const auto c = make_closure(scene("maxwell", "effective-restitution"));
    const auto gg = make_restitution_law("maxwell", 0.9);
    for (double T : {1e-3, 0.2, 5.0}) {
        const double nu = 0.3, n = 6 * nu / PI, G = nu * g0(nu);
        const double L = walton_pair_balance(moon, law_restitution(*gg, T), T).loss;
        expect_rel(c->eval(n, T).gamma, 12 / std::sqrt(PI) * L * n * G * std::pow(T, 1.5), 1e-6, "gamma");
        const double Lw = walton_pair_balance(moon, speed_restitution(0.9), T / 2).loss;
        expect_rel(c->wall_absorption(n, T), g0(nu) * Lw * n * std::pow(T, 1.5) / std::sqrt(2 * PI), 1e-6, "wall");
        // friction leaves the pressure alone
        const auto smooth = make_closure(scene("maxwell", "none"));
        EXPECT_DOUBLE_EQ(c->eval(n, T).p, smooth->eval(n, T).p);
    }
}
