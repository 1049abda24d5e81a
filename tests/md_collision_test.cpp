// The collision rules (md/collision.hpp) judged by the identities of docs/physics.md §2, not by
// their formulas: over many random states (fixed seed) and both branches of Walton's beta, for pairs
// and for walls, the normal relative velocity becomes -e times itself, the contact slip -beta times
// itself, momentum (linear; angular about the contact point, sphere by sphere) is conserved, and the
// kinetic energy lost equals the closed form and the outcome's dE. Tolerances are 1e-12 relative to
// the state's own scale (velocities, or kinetic energy for energies).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "md/collision.hpp"

namespace granshock::md {
namespace {

constexpr double K = K_inertia;
constexpr double I = K * 0.25; // m = 1, sigma = 1
constexpr double tol = 1e-12;

double ke(const Vec3& v, const Vec3& w) { return 0.5 * norm2(v) + 0.5 * I * norm2(w); }

struct Rng {
    std::mt19937_64 gen;
    explicit Rng(unsigned long long seed) : gen(seed) {}
    double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen); }
    Vec3 vec(double s) { return {uniform(-s, s), uniform(-s, s), uniform(-s, s)}; }
    Vec3 unit() {
        for (;;) {
            const Vec3 v = vec(1);
            const double n = norm(v);
            if (n > 0.1 && n < 1) return v * (1 / n);
        }
    }
};

// Slip of a pair at its contact, from the definition of docs/physics.md §2.
Vec3 pair_slip(const Vec3& vi, const Vec3& wi, const Vec3& vj, const Vec3& wj, const Vec3& n) {
    const Vec3 g = vi - vj;
    return (g - dot(g, n) * n) + 0.5 * cross(n, wi + wj);
}
// Slip of a grain against a wall at its contact point (-n/2 from the centre), in the wall's frame.
Vec3 wall_slip(const Vec3& v, const Vec3& w, const Vec3& n, const Vec3& V) {
    const Vec3 u = v - V;
    return (u - dot(u, n) * n) + 0.5 * cross(n, w);
}

void expect_vec_near(const Vec3& a, const Vec3& b, double abs_tol, const char* what) {
    EXPECT_NEAR(a.x, b.x, abs_tol) << what;
    EXPECT_NEAR(a.y, b.y, abs_tol) << what;
    EXPECT_NEAR(a.z, b.z, abs_tol) << what;
}

TEST(MdCollision, RestitutionLaw) {
    for (double e0 : {0.0, 0.5, 0.9, 0.97, 1.0}) {
        EXPECT_EQ(restitution_of_speed(e0, 0.0), 1.0);
        EXPECT_EQ(restitution_of_speed(e0, 1.0), e0);     // the branches meet at |v_n| = sqrt(g sigma) = 1
        EXPECT_EQ(restitution_of_speed(e0, 7.5), e0);     // large impact speeds: e0
        EXPECT_EQ(restitution_of_speed(e0, -7.5), e0);    // the sign of v_n does not matter
        EXPECT_NEAR(restitution_of_speed(e0, 1.0 - 1e-13), e0, 1e-12); // continuous at the switch
        EXPECT_NEAR(restitution_of_speed(e0, 1.0 + 1e-13), e0, 1e-12);
        double prev = 2;
        for (int k = 0; k <= 4000; ++k) {
            const double v = 2.0 * k / 4000.0;
            const double e = restitution_of_speed(e0, v);
            const double ref = std::max(e0, 1.0 - (1.0 - e0) * std::pow(v, 0.75));
            EXPECT_NEAR(e, ref, 1e-15) << "e0 = " << e0 << ", v = " << v;
            EXPECT_LE(e, prev + 1e-16) << "e(v) must not increase with the impact speed";
            EXPECT_GE(e, e0);
            EXPECT_LE(e, 1.0);
            prev = e;
        }
    }
    EXPECT_NEAR(restitution_of_speed(0.9, 0.0625), 1.0 - 0.1 * 0.125, 1e-15); // 0.0625^(3/4) = 1/8
}

// Identities of a pair collision, given the states before and after and the outcome.
// Coulomb's law for the impulse J (per unit mass) of a collision along n: |J_t| <= mu |J_n| on the
// rolling branch (where beta = beta0), equality on the sliding branch, and no tangential impulse when the
// tangential restitution is -1 (smooth spheres). abs_tol: the equalities' tolerance.
void expect_coulomb(const Vec3& J, const Vec3& n, const CollisionOutcome& o, const CollisionParams& p, double abs_tol) {
    const double Jn = std::fabs(dot(J, n));
    const double Jt = norm(J - dot(J, n) * n);
    if (o.beta > -1) {
        if (o.sticking) {
            EXPECT_EQ(o.beta, p.beta0);
            EXPECT_LE(Jt, p.mu * Jn * (1 + 1e-12) + 1e-15);
        } else {
            EXPECT_NEAR(Jt, p.mu * Jn, abs_tol);
        }
    } else {
        EXPECT_NEAR(Jt, 0, abs_tol);
    }
}

void check_pair(const Vec3& vi0, const Vec3& wi0, const Vec3& vj0, const Vec3& wj0, const Vec3& vi,
                const Vec3& wi, const Vec3& vj, const Vec3& wj, const Vec3& n, const CollisionParams& p,
                const CollisionOutcome& o) {
    const Vec3 g0 = vi0 - vj0, g = vi - vj;
    const double gn0 = dot(g0, n);
    const double vscale = norm(g0) + 0.5 * (norm(wi0) + norm(wj0)) + norm(vi0) + norm(vj0);
    ASSERT_LT(gn0, 0);
    EXPECT_EQ(o.vn, gn0);
    EXPECT_EQ(o.e, restitution_of_speed(p.e0, gn0));
    // Normal relative velocity -> -e times itself.
    EXPECT_NEAR(dot(g, n), -o.e * gn0, tol * vscale);
    // Slip -> -beta times itself.
    const Vec3 s0 = pair_slip(vi0, wi0, vj0, wj0, n), s = pair_slip(vi, wi, vj, wj, n);
    expect_vec_near(s, -o.beta * s0, tol * vscale, "slip -> -beta slip");
    // Linear momentum.
    expect_vec_near(vi + vj, vi0 + vj0, tol * vscale, "linear momentum");
    // Angular momentum of each sphere about the contact point c: r_i - c = n/2, r_j - c = -n/2.
    expect_vec_near(I * wi + 0.5 * cross(n, vi), I * wi0 + 0.5 * cross(n, vi0), tol * vscale, "L_i about contact");
    expect_vec_near(I * wj - 0.5 * cross(n, vj), I * wj0 - 0.5 * cross(n, vj0), tol * vscale, "L_j about contact");
    // Energy: direct difference, closed form of docs/physics.md §2, and the outcome's dE.
    const double E0 = ke(vi0, wi0) + ke(vj0, wj0);
    const double dE_direct = E0 - (ke(vi, wi) + ke(vj, wj));
    const double dE_closed = 0.25 * (1 - o.e * o.e) * gn0 * gn0 +
                             0.25 * K / (1 + K) * (1 - o.beta * o.beta) * norm2(s0);
    const double escale = E0 + vscale * vscale;
    EXPECT_NEAR(dE_direct, dE_closed, tol * escale);
    EXPECT_NEAR(o.dE, dE_closed, tol * escale);
    EXPECT_GE(o.dE, 0);
    EXPECT_GE(o.beta, -1);
    EXPECT_LE(o.beta, p.beta0);
    EXPECT_DOUBLE_EQ(o.work, 0);
    // Coulomb, for the velocity change of particle i (unit mass).
    expect_coulomb(vi - vi0, n, o, p, tol * vscale);
}

TEST(MdCollision, SmoothPairIdentities) {
    Rng rng(12345);
    const Vec3 zero{};
    for (int k = 0; k < 20000; ++k) {
        const CollisionParams p{rng.uniform(0, 1), 0.0, -1.0};
        Vec3 n = rng.unit();
        Vec3 vi = rng.vec(k % 2 ? 0.4 : 3), vj = rng.vec(k % 2 ? 0.4 : 3);
        if (dot(vi - vj, n) >= 0) n = -n;
        if (dot(vi - vj, n) >= 0) continue;
        const Vec3 vi0 = vi, vj0 = vj;
        const CollisionOutcome o = collide_smooth(vi, vj, n, p);
        EXPECT_EQ(o.beta, -1);
        EXPECT_FALSE(o.sticking);
        check_pair(vi0, zero, vj0, zero, vi, zero, vj, zero, n, p, o);
        // The tangential relative velocity of smooth spheres is untouched.
        const Vec3 g0 = vi0 - vj0, g = vi - vj;
        expect_vec_near(g - dot(g, n) * n, g0 - dot(g0, n) * n, tol * norm(g0), "smooth g_t");
    }
}

TEST(MdCollision, RoughPairIdentitiesBothBranches) {
    Rng rng(777);
    int sticking = 0, sliding = 0, noslip = 0;
    for (int k = 0; k < 40000; ++k) {
        CollisionParams p;
        p.e0 = rng.uniform(0.3, 1.0);
        p.mu = (k % 3 == 0) ? 0.5 : rng.uniform(0.01, 1.5);
        p.beta0 = (k % 3 == 0) ? 0.35 : rng.uniform(-0.99, 1.0);
        Vec3 n = rng.unit();
        const double s = (k % 2) ? 0.5 : 3.0; // both restitution branches (|v_n| below and above 1)
        Vec3 vi = rng.vec(s), vj = rng.vec(s), wi = rng.vec(2 * s), wj = rng.vec(2 * s);
        if (dot(vi - vj, n) >= 0) n = -n;
        if (dot(vi - vj, n) >= 0) continue;
        const Vec3 vi0 = vi, vj0 = vj, wi0 = wi, wj0 = wj;
        const CollisionOutcome o = collide_rough(vi, wi, vj, wj, n, p);
        check_pair(vi0, wi0, vj0, wj0, vi, wi, vj, wj, n, p, o);
        if (o.beta == -1) ++noslip;
        else if (o.sticking) ++sticking;
        else ++sliding;
        // Both spheres receive the same spin change.
        expect_vec_near(wi - wi0, wj - wj0, tol * (norm(wi0) + norm(wj0) + 1), "equal spin changes");
        // The branch is the one Walton's rule picks.
        const double vs = norm(pair_slip(vi0, wi0, vj0, wj0, n));
        const double slide = -1 + p.mu * (1 + o.e) * (1 + 1 / K) * std::fabs(dot(vi0 - vj0, n)) / vs;
        EXPECT_NEAR(o.beta, std::min(p.beta0, slide), 1e-13);
    }
    EXPECT_GT(sticking, 5000);
    EXPECT_GT(sliding, 5000);
    EXPECT_EQ(noslip, 0); // random states always slip
}

TEST(MdCollision, RoughWithoutFrictionIsSmoothExactly) {
    Rng rng(4242);
    for (int k = 0; k < 5000; ++k) {
        const double e0 = rng.uniform(0, 1);
        // mu = 0 (any beta0), and beta0 = -1 (any mu): both frictionless.
        for (const CollisionParams& p : {CollisionParams{e0, 0.0, rng.uniform(-1, 1)}, CollisionParams{e0, 0.7, -1.0}}) {
            Vec3 n = rng.unit();
            Vec3 vi = rng.vec(2), vj = rng.vec(2), wi = rng.vec(3), wj = rng.vec(3);
            if (dot(vi - vj, n) >= 0) n = -n;
            Vec3 si = vi, sj = vj;
            const Vec3 wi0 = wi, wj0 = wj;
            const CollisionOutcome r = collide_rough(vi, wi, vj, wj, n, p);
            const CollisionOutcome m = collide_smooth(si, sj, n, p);
            EXPECT_EQ(vi.x, si.x); EXPECT_EQ(vi.y, si.y); EXPECT_EQ(vi.z, si.z);
            EXPECT_EQ(vj.x, sj.x); EXPECT_EQ(vj.y, sj.y); EXPECT_EQ(vj.z, sj.z);
            EXPECT_EQ(wi.x, wi0.x); EXPECT_EQ(wi.y, wi0.y); EXPECT_EQ(wi.z, wi0.z);
            EXPECT_EQ(wj.x, wj0.x); EXPECT_EQ(wj.y, wj0.y); EXPECT_EQ(wj.z, wj0.z);
            EXPECT_EQ(r.e, m.e);
            EXPECT_EQ(r.beta, -1);
            EXPECT_EQ(r.dE, m.dE);
            EXPECT_FALSE(r.sticking);
            // The same for a wall.
            Vec3 v = rng.vec(2), w = rng.vec(3);
            const Vec3 V{0, 0, rng.uniform(-2, 2)}, up{0, 0, 1};
            if (v.z - V.z >= 0) v.z = V.z - std::fabs(v.z - V.z) - 0.1;
            Vec3 sv = v;
            const Vec3 w0 = w;
            const CollisionOutcome rw = collide_wall_rough(v, w, up, V, p);
            const CollisionOutcome mw = collide_wall_smooth(sv, up, V, p);
            EXPECT_EQ(v.x, sv.x); EXPECT_EQ(v.y, sv.y); EXPECT_EQ(v.z, sv.z);
            EXPECT_EQ(w.x, w0.x); EXPECT_EQ(w.y, w0.y); EXPECT_EQ(w.z, w0.z);
            EXPECT_EQ(rw.dE, mw.dE);
            EXPECT_EQ(rw.work, mw.work);
        }
    }
}

TEST(MdCollision, SmallFrictionApproachesSmooth) {
    // Not only mu = 0 exactly: the rule is continuous as mu -> 0 (the sliding branch, beta -> -1).
    Rng rng(99);
    for (int k = 0; k < 1000; ++k) {
        Vec3 n = rng.unit();
        Vec3 vi = rng.vec(2), vj = rng.vec(2), wi = rng.vec(3), wj = rng.vec(3);
        if (dot(vi - vj, n) >= 0) n = -n;
        Vec3 si = vi, sj = vj;
        collide_rough(vi, wi, vj, wj, n, CollisionParams{0.8, 1e-9, 0.35});
        collide_smooth(si, sj, n, CollisionParams{0.8, 0.0, 0.35});
        EXPECT_NEAR(norm(vi - si), 0, 1e-8);
        EXPECT_NEAR(norm(vj - sj), 0, 1e-8);
    }
}

void check_wall(const Vec3& v0, const Vec3& w0, const Vec3& v, const Vec3& w, const Vec3& n, const Vec3& V,
                const CollisionParams& p, const CollisionOutcome& o) {
    const double un0 = dot(v0 - V, n);
    const double vscale = norm(v0) + norm(V) + 0.5 * norm(w0) + 1e-300;
    ASSERT_LT(un0, 0);
    EXPECT_EQ(o.vn, un0);
    EXPECT_EQ(o.e, restitution_of_speed(p.e0, un0));
    EXPECT_NEAR(dot(v - V, n), -o.e * un0, tol * vscale);
    const Vec3 s0 = wall_slip(v0, w0, n, V), s = wall_slip(v, w, n, V);
    expect_vec_near(s, -o.beta * s0, tol * vscale, "wall slip -> -beta slip");
    // Angular momentum about the contact point (the wall's impulse acts there): r - c = n/2.
    expect_vec_near(I * w + 0.5 * cross(n, v), I * w0 + 0.5 * cross(n, v0), tol * vscale, "L about contact");
    // Energy lost in the wall's frame: closed form (full mass) and the outcome's dE.
    const Vec3 u0 = v0 - V, u = v - V;
    const double E0 = ke(u0, w0);
    const double dE_direct = E0 - ke(u, w);
    const double dE_closed = 0.5 * (1 - o.e * o.e) * un0 * un0 +
                             0.5 * K / (1 + K) * (1 - o.beta * o.beta) * norm2(s0);
    const double escale = E0 + vscale * vscale;
    EXPECT_NEAR(dE_direct, dE_closed, tol * escale);
    EXPECT_NEAR(o.dE, dE_closed, tol * escale);
    EXPECT_GE(o.dE, 0);
    // Lab frame: the grain's kinetic energy changes by the wall's work minus the loss.
    EXPECT_NEAR(ke(v, w) - ke(v0, w0), o.work - o.dE, tol * (ke(v0, w0) + escale));
    EXPECT_NEAR(o.work, dot(V, v - v0), tol * escale);
    // Coulomb with the grain's full mass.
    expect_coulomb(v - v0, n, o, p, tol * vscale);
}

TEST(MdCollision, WallIdentitiesBothBranches) {
    Rng rng(2024);
    const Vec3 normals[] = {{0, 0, 1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    int sticking = 0, sliding = 0;
    for (int k = 0; k < 40000; ++k) {
        CollisionParams p;
        p.e0 = rng.uniform(0.3, 1.0);
        p.mu = (k % 3 == 0) ? 0.5 : rng.uniform(0.01, 1.5);
        p.beta0 = (k % 3 == 0) ? 0.35 : rng.uniform(-0.99, 1.0);
        // The plate (z, moving), the sidewalls (at rest), and a general moving wall.
        const int kind = k % 7;
        Vec3 n, V;
        if (kind == 0 || kind == 5) { n = normals[0]; V = {0, 0, rng.uniform(-5, 5)}; }
        else if (kind < 5) { n = normals[kind]; }
        else { n = rng.unit(); V = rng.vec(2); }
        const double s = (k % 2) ? 0.5 : 3.0;
        Vec3 v = rng.vec(s) + V, w = rng.vec(2 * s);
        if (dot(v - V, n) >= 0) v -= 2 * dot(v - V, n) * n;
        if (!(dot(v - V, n) < 0)) continue;
        const Vec3 v0 = v, w0 = w;
        const CollisionOutcome o = rng.uniform(0, 1) < 0.2 ? collide_wall_smooth(v, n, V, p) : collide_wall_rough(v, w, n, V, p);
        check_wall(v0, w0, v, w, n, V, p, o);
        if (o.beta > -1) (o.sticking ? sticking : sliding)++;
        if (o.beta > -1) {
            const double vs = norm(wall_slip(v0, w0, n, V));
            const double slide = -1 + p.mu * (1 + o.e) * (1 + 1 / K) * std::fabs(dot(v0 - V, n)) / vs;
            EXPECT_NEAR(o.beta, std::min(p.beta0, slide), 1e-13);
        }
    }
    EXPECT_GT(sticking, 5000);
    EXPECT_GT(sliding, 5000);
}

TEST(MdCollision, ExactRollingOnRestingPlateKeepsZeroSlip) {
    // A sphere rolling exactly on a resting plate (v_x = (sigma/2) w_y; v_y = -(sigma/2) w_x) has no
    // slip at its contact point, so friction does nothing: the slip stays zero and the spin and
    // tangential velocity are unchanged. With the contact vector's sign wrong (a published 1998 code),
    // the slip would read v_t - (sigma/2) z x w = 2 v_t and friction would brake a rolling ball.
    const CollisionParams p{0.9, 0.5, 0.35};
    const Vec3 up{0, 0, 1}, still{};
    for (double vx : {0.7, -1.3, 0.0}) {
        for (double vy : {0.0, 0.4, -2.0}) {
            Vec3 v{vx, vy, -0.8};
            Vec3 w{-2.0 * vy, 2.0 * vx, 0.0};
            ASSERT_EQ(norm(wall_slip(v, w, up, still)), 0.0);
            const Vec3 w0 = w;
            const CollisionOutcome o = collide_wall_rough(v, w, up, still, p);
            EXPECT_EQ(norm(wall_slip(v, w, up, still)), 0.0);
            EXPECT_EQ(v.x, vx);
            EXPECT_EQ(v.y, vy);
            EXPECT_EQ(w.x, w0.x); EXPECT_EQ(w.y, w0.y); EXPECT_EQ(w.z, w0.z);
            EXPECT_EQ(o.beta, -1);
            EXPECT_NEAR(v.z, 0.8 * o.e, 1e-15);
        }
    }
    // The same on a sidewall (n = +x): rolling along y on it means v_y = (sigma/2) w_z.
    {
        Vec3 v{-1.0, 0.6, 0.0}, w{0, 0, 1.2};
        const Vec3 n{1, 0, 0};
        ASSERT_EQ(norm(wall_slip(v, w, n, still)), 0.0);
        collide_wall_rough(v, w, n, still, p);
        EXPECT_EQ(v.y, 0.6);
        EXPECT_EQ(w.z, 1.2);
    }
    // A sliding sphere (no spin) is braked and spun up in the rolling sense (w_y > 0 for v_x > 0),
    // so the slip falls and its direction is kept (sliding branch: -beta in (0, 1)) or reversed
    // (rolling branch with beta0 > 0).
    {
        Vec3 v{1.0, 0, -0.05}, w{};
        const CollisionOutcome o = collide_wall_rough(v, w, up, still, p);
        EXPECT_FALSE(o.sticking);
        EXPECT_LT(v.x, 1.0);
        EXPECT_GT(w.y, 0.0);
        EXPECT_EQ(w.x, 0.0);
        const double slip = v.x - 0.5 * w.y;
        EXPECT_NEAR(slip, -o.beta * 1.0, 1e-15);
        EXPECT_GT(slip, 0.0); // still sliding forwards, but slower
        EXPECT_LT(slip, 1.0);
    }
    // A pair rolling on each other without slip: no tangential impulse either.
    {
        const Vec3 n{0, 0, 1};
        Vec3 vi{0.3, 0, -0.5}, vj{-0.3, 0, 0.5}, wi{0, 0.6, 0}, wj{0, 0.6, 0};
        // g_t = (0.6, 0, 0); (1/2) n x (w_i + w_j) = (1/2) z x (0, 1.2, 0) = (-0.6, 0, 0).
        ASSERT_EQ(norm(pair_slip(vi, wi, vj, wj, n)), 0.0);
        const CollisionOutcome o = collide_rough(vi, wi, vj, wj, n, p);
        EXPECT_EQ(o.beta, -1);
        EXPECT_EQ(vi.x, 0.3);
        EXPECT_EQ(wi.y, 0.6);
        EXPECT_EQ(wj.y, 0.6);
    }
}

TEST(MdCollision, SlidingBranchLosesCoulombBoundedImpulse) {
    // A sphere striking a resting plate obliquely with no spin, large slip: sliding. The tangential
    // impulse is exactly mu times the normal one, and the energy lost is the closed form.
    const Vec3 up{0, 0, 1}, still{};
    for (double mu : {0.05, 0.1, 0.2}) {
        const CollisionParams p{0.9, mu, 0.35};
        Vec3 v{3.0, 0.0, -2.0}, w{};
        const CollisionOutcome o = collide_wall_rough(v, w, up, still, p);
        ASSERT_FALSE(o.sticking);
        EXPECT_EQ(o.e, 0.9);
        const double Jn = (1 + 0.9) * 2.0;
        EXPECT_NEAR(3.0 - v.x, mu * Jn, 1e-14);
        EXPECT_NEAR(v.z, 1.8, 1e-15);
        // Spin from the torque of the friction impulse: I dw_y = (sigma/2) mu Jn.
        EXPECT_NEAR(w.y, 0.5 * mu * Jn / I, 1e-13);
        const double beta = -1 + mu * 1.9 * 3.5 * 2.0 / 3.0;
        EXPECT_NEAR(o.beta, beta, 1e-15);
        const double dE = 0.5 * (1 - 0.81) * 4.0 + 0.5 * K / (1 + K) * (1 - beta * beta) * 9.0;
        EXPECT_NEAR(o.dE, dE, 1e-13);
    }
    // The same pair case (head-on plus shear): |J_t| = mu |J_n| per sphere.
    {
        const CollisionParams p{0.8, 0.1, 0.35};
        const Vec3 n{1, 0, 0};
        Vec3 vi{-1.5, 2.0, 0}, vj{1.5, -2.0, 0}, wi{}, wj{};
        const CollisionOutcome o = collide_rough(vi, wi, vj, wj, n, p);
        ASSERT_FALSE(o.sticking);
        const double Jn = 0.5 * (1 + 0.8) * 3.0;
        EXPECT_NEAR(2.0 - vi.y, 0.1 * Jn, 1e-14);
        EXPECT_NEAR(vi.x, -1.5 + Jn, 1e-14);
    }
}

TEST(MdCollision, RecedingContactIsANoOp) {
    const CollisionParams p{0.9, 0.5, 0.35};
    const Vec3 n{0, 0, 1};
    Vec3 vi{0.2, 0.1, 0.5}, vj{0, 0, -0.5}, wi{1, 2, 3}, wj{-1, 0, 2};
    const Vec3 vi0 = vi, vj0 = vj, wi0 = wi, wj0 = wj;
    CollisionOutcome o = collide_rough(vi, wi, vj, wj, n, p);
    EXPECT_EQ(o.dE, 0);
    EXPECT_EQ(o.e, 1);
    EXPECT_EQ(o.vn, 1.0);
    EXPECT_EQ(norm(vi - vi0) + norm(vj - vj0) + norm(wi - wi0) + norm(wj - wj0), 0.0);
    Vec3 v{0, 0, 0.3}, w{1, 1, 1};
    o = collide_wall_rough(v, w, n, Vec3{0, 0, 0.3}, p); // moving with the plate: v_n = 0
    EXPECT_EQ(o.dE, 0);
    EXPECT_EQ(v.z, 0.3);
    EXPECT_EQ(w.x, 1.0);
}

} // namespace
} // namespace granshock::md
