#pragma once
// One binary collision of inelastic, frictional hard spheres (Walton's model as used by Bizon et al.
// 1998 and Moon, Swift & Swinney 2004; docs/physics.md §2). Reduced units: sigma = m = g = 1, so a
// sphere's moment of inertia is I = K (sigma/2)^2 = K/4.
//
// Derivation (done once here; the tests check the identities, not these formulas). Let a = sigma/2 and
// nhat point from j to i. The contact point sits at r_i - a nhat = r_j + a nhat, and the velocity of
// the material of sphere i there is v_i + w_i x (-a nhat) = v_i + a nhat x w_i (of sphere j:
// v_j - a nhat x w_j). Their difference is g + a nhat x (w_i + w_j); its tangential part is the slip
//     v_s = g_t + (sigma/2) nhat x (w_i + w_j).
// An impulse J on i (-J on j) at the contact changes v_i by J, v_j by -J, and both spins by the same
// torque impulse (-a nhat) x J / I = -(a/I) nhat x J. The normal relative velocity then changes by 2 J_n
// and the slip by 2 J_t + 2 (a^2/I) J_t = 2 (1 + 1/K) J_t. Demanding g_n -> -e g_n and v_s -> -beta v_s:
//     J = -(1+e)/2 g_n - K(1+beta)/(2(K+1)) v_s,    dw_i = dw_j = (1+beta)/(sigma(K+1)) nhat x v_s.
// Coulomb's bound |J_t| <= mu |J_n| reads (1+beta) <= mu (1+e)(1+1/K) |g.nhat| / |v_s|, whence
//     beta = min[beta0, -1 + mu (1+e)(1+1/K) |g.nhat| / |v_s|].
// Against an infinitely massive wall (contact point at -a nhat from the centre, relative velocity
// u = v - V_wall) the same steps give a slip u_t + a nhat x w that changes by (1 + 1/K) J_t and a normal
// velocity that changes by J_n: the grain's full mass replaces the pair's reduced mass m/2 in BOTH the
// normal and the tangential impulse, so the Coulomb ratio, hence the beta formula and its factor
// (1 + 1/K), is the same as for a pair:
//     J = -(1+e) u_n - K(1+beta)/(K+1) v_s,    dw = 2(1+beta)/(sigma(K+1)) nhat x v_s.
// Energy lost: pair (1/4)(1-e^2) g_n^2 + (1/4) K/(1+K) (1-beta^2) |v_s|^2; wall the same with 1/2 in
// place of 1/4 (measured in the wall's frame). These agree with docs/physics.md §2 term by term.
//
// Everything here is on the engine's hot path, so it is inline. A contact that is not approaching
// (normal relative velocity >= 0, or NaN) exchanges no impulse: the velocities are left untouched and
// the outcome reports e = 1, beta = -1, dE = 0 (the engine skips such contacts before calling anyway).
#include <cmath>

#include "md/vec3.hpp"
#include "physics/collision_params.hpp"
#include "physics/walton.hpp"

namespace granshock::md {

// The sphere's inertia factor and the restitution law e(v_n) are the shared ones (physics/walton.hpp).
using physics::K_inertia;
using physics::restitution_of_speed;

struct CollisionOutcome {
    double e = 1, beta = -1;   // the restitution and tangential restitution used
    bool sticking = false;     // beta took the beta0 (rolling/sticking) branch
    double vn = 0;             // normal relative velocity before (negative = approaching)
    double dE = 0;             // kinetic energy lost (>= 0), translational + rotational, m = 1
    // Added beyond the shared interface: the work the wall did on the grain, V_wall . J (0 for a pair
    // and for a resting wall). The grain's lab-frame kinetic energy changes by work - dE, since dE is
    // the loss measured in the wall's frame.
    double work = 0;
};

namespace detail {

// Walton's beta (see the derivation above): the smaller of the rolling value beta0 and the value at
// which the tangential impulse reaches the Coulomb bound. vn_abs = |normal relative velocity|,
// vs2 = |v_s|^2 > 0. Sets out.beta and out.sticking.
inline void walton_beta(double vn_abs, double vs2, const CollisionParams& p, CollisionOutcome& out) {
    const double sliding = physics::sliding_beta(p.mu, out.e, vn_abs, std::sqrt(vs2));
    if (p.beta0 <= sliding) {
        out.beta = p.beta0;
        out.sticking = true;
    } else {
        out.beta = sliding;
        out.sticking = false;
    }
}

} // namespace detail

// Grain-grain, nhat = (r_i - r_j)/|r_i - r_j| (unit). Smooth: no spin touched (mu = 0 path).
inline CollisionOutcome collide_smooth(Vec3& vi, Vec3& vj, const Vec3& nhat, const CollisionParams& p) {
    CollisionOutcome out;
    const double gn = dot(vi - vj, nhat);
    out.vn = gn;
    if (!(gn < 0)) return out;
    out.e = restitution_of_speed(p.e0, gn);
    const double k = 0.5 * (1.0 + out.e) * gn; // -J_n: each sphere's normal velocity change
    vi -= k * nhat;
    vj += k * nhat;
    out.dE = 0.25 * (1.0 - out.e * out.e) * gn * gn;
    return out;
}

inline CollisionOutcome collide_rough(Vec3& vi, Vec3& wi, Vec3& vj, Vec3& wj, const Vec3& nhat,
                                      const CollisionParams& p) {
    const Vec3 g = vi - vj;
    // The normal part is computed exactly as collide_smooth does, so mu = 0 reproduces it bit for bit.
    CollisionOutcome out = collide_smooth(vi, vj, nhat, p);
    if (!(out.vn < 0)) return out;
    const double gn = out.vn;
    if (p.frictionless()) return out; // beta = -1: no tangential impulse at all
    const Vec3 vs = (g - gn * nhat) + 0.5 * cross(nhat, wi + wj);
    const double vs2 = norm2(vs);
    if (!(vs2 > 0)) return out; // no slip: frictionless by definition (beta = -1)
    detail::walton_beta(-gn, vs2, p, out);
    constexpr double K = K_inertia;
    const double opb = 1.0 + out.beta;
    const double kt = physics::pair_tangential_factor(out.beta); // -J_t / v_s
    vi -= kt * vs;
    vj += kt * vs;
    const Vec3 dw = (opb / (K + 1.0)) * cross(nhat, vs); // sigma = 1
    wi += dw;
    wj += dw;
    out.dE += 0.25 * K / (1.0 + K) * (1.0 - out.beta * out.beta) * vs2;
    return out;
}

// Grain against an infinitely massive flat wall with unit normal nhat pointing from the wall into the
// grain's side and wall velocity Vwall (the plate: nhat = z, Vwall = (0,0,V_p); sidewalls: nhat = +-x or
// +-y, Vwall = 0). The contact point is at -nhat*sigma/2 from the centre.
inline CollisionOutcome collide_wall_smooth(Vec3& v, const Vec3& nhat, const Vec3& Vwall, const CollisionParams& p) {
    CollisionOutcome out;
    const double un = dot(v - Vwall, nhat);
    out.vn = un;
    if (!(un < 0)) return out;
    out.e = restitution_of_speed(p.e0, un);
    const double k = (1.0 + out.e) * un; // -J_n
    v -= k * nhat;
    out.dE = 0.5 * (1.0 - out.e * out.e) * un * un;
    out.work = -k * dot(Vwall, nhat);
    return out;
}

inline CollisionOutcome collide_wall_rough(Vec3& v, Vec3& w, const Vec3& nhat, const Vec3& Vwall,
                                           const CollisionParams& p) {
    const Vec3 u = v - Vwall;
    CollisionOutcome out = collide_wall_smooth(v, nhat, Vwall, p);
    if (!(out.vn < 0)) return out;
    const double un = out.vn;
    if (p.frictionless()) return out;
    const Vec3 vs = (u - un * nhat) + 0.5 * cross(nhat, w);
    const double vs2 = norm2(vs);
    if (!(vs2 > 0)) return out;
    detail::walton_beta(-un, vs2, p, out);
    constexpr double K = K_inertia;
    const double opb = 1.0 + out.beta;
    const double kt = K * opb / (K + 1.0); // -J_t / v_s
    v -= kt * vs;
    w += (2.0 * opb / (K + 1.0)) * cross(nhat, vs); // sigma = 1
    out.dE += 0.5 * K / (1.0 + K) * (1.0 - out.beta * out.beta) * vs2;
    out.work -= kt * dot(Vwall, vs);
    return out;
}

} // namespace granshock::md
