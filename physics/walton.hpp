#pragma once
// The scalar parts of Walton's collision rule (docs/physics.md §2), shared by the MD engine, which
// applies the rule to one pair (md/collision.hpp), and the continuum, which averages it over Maxwellian
// pairs (continuum/friction.cpp). Reduced units: sigma = m = g = 1.
//
// Everything here is on the MD engine's hot path, so it is inline.
#include <cmath>

#include "physics/collision_params.hpp"

namespace granshock::physics {

// I = K m (sigma/2)^2: a uniform sphere.
inline constexpr double K_inertia = 0.4;

// The factor (1 + 1/K) of the Coulomb bound on the tangential impulse, in units of the normal one.
inline constexpr double coulomb_factor = 1.0 + 1.0 / K_inertia;

// The velocity-dependent normal restitution e(v_n) = max[e0, 1 - (1 - e0) |v_n|^(3/4)] (g = sigma = 1).
// The two branches meet at |v_n| = 1 for every e0 < 1, so the max is a single comparison, and
// v^(3/4) = sqrt(v sqrt(v)) is two square roots instead of a pow.
inline double restitution_of_speed(double e0, double vn) {
    const double v = std::fabs(vn);
    if (v >= 1.0) return e0;
    return 1.0 - (1.0 - e0) * std::sqrt(v * std::sqrt(v));
}

// The tangential restitution at which the tangential impulse reaches Coulomb's bound mu |J_n|, for a
// contact with normal restitution e, normal speed vn_abs = |g.nhat| and slip speed vs_abs = |v_s| > 0:
//     beta_slide = -1 + mu (1 + e) (1 + 1/K) |g.nhat| / |v_s|
// (pair and wall alike: the wall's full mass replaces the pair's reduced mass in both impulses).
// Walton's beta is min(beta0, beta_slide): sticking when beta0 <= beta_slide.
inline double sliding_beta(double mu, double e, double vn_abs, double vs_abs) {
    return -1.0 + mu * (1.0 + e) * coulomb_factor * vn_abs / vs_abs;
}

// The slip speed below which a contact sticks (beta = beta0): beta_slide(v*) = beta0, i.e.
//     v* = mu (1 + e) (1 + 1/K) |g.nhat| / (1 + beta0).
inline double sticking_slip(double mu, double e, double beta0, double vn_abs) {
    return mu * (1.0 + e) * coulomb_factor * vn_abs / (1.0 + beta0);
}

// The pair's tangential impulse per unit slip, eta_t = K (1 + beta) / (2 (1 + K)): J_t = -eta_t v_s on
// sphere i (the wall's is twice this).
inline double pair_tangential_factor(double beta) {
    return K_inertia * (1.0 + beta) / (2.0 * (K_inertia + 1.0));
}

} // namespace granshock::physics
