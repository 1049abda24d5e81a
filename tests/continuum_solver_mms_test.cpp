// Manufactured solutions: the semidiscretisation's order of accuracy in space and the explicit
// integrator's order in time. The exact solution is smooth and satisfies the wall conditions (n, T
// even and w odd about both walls); the source that makes it exact is added cell-averaged: the time
// derivative and the physical sources by 5-point Gauss quadrature, the flux divergence exactly as a
// difference of the exact fluxes at the faces.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <tuple>
#include <vector>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/grid.hpp"
#include "continuum/integrator.hpp"
#include "continuum/limiters.hpp"
#include "shock/scene.hpp"

namespace {

using namespace granshock;
using namespace granshock::continuum;

constexpr double kL = 10.0, kPi = std::numbers::pi, kK = 2.0 * kPi / kL, kG = -1.0;

struct Exact {
    double n, nt, w, wt, wz, T, Tt, Tz;
};

Exact exact(double z, double t) {
    const double c = std::cos(kK * z), s = std::sin(kK * z);
    Exact e;
    e.n = 0.6 + 0.25 * c * (1.0 + 0.3 * std::sin(2 * t));
    e.nt = 0.25 * c * 0.6 * std::cos(2 * t);
    e.w = 0.5 * s * std::cos(3 * t);
    e.wt = -1.5 * s * std::sin(3 * t);
    e.wz = 0.5 * kK * c * std::cos(3 * t);
    e.T = 1.0 + 0.4 * c * std::cos(t);
    e.Tt = -0.4 * c * std::sin(t);
    e.Tz = -0.4 * kK * s * std::cos(t);
    return e;
}

// Conserved vector and its time derivative at a point.
void conserved(const Exact& e, double* U, double* Ut) {
    U[0] = e.n;
    U[1] = e.n * e.w;
    U[2] = e.n * (0.5 * e.w * e.w + 1.5 * e.T);
    Ut[0] = e.nt;
    Ut[1] = e.nt * e.w + e.n * e.wt;
    Ut[2] = e.nt * (0.5 * e.w * e.w + 1.5 * e.T) + e.n * (e.w * e.wt + 1.5 * e.Tt);
}

// Exact total flux (inviscid + viscous + heat) at a point.
void flux(const Closure& cl, double z, double t, double* F) {
    const Exact e = exact(z, t);
    const Coefficients c = cl.eval(e.n, e.T);
    const double P = c.p - c.eta_b() * e.wz;
    const double E = e.n * (0.5 * e.w * e.w + 1.5 * e.T);
    F[0] = e.n * e.w;
    F[1] = e.n * e.w * e.w + P;
    F[2] = (E + P) * e.w - c.kappa * e.Tz;
}

const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665, 0.2369268850561891};

struct Problem {
    Scene scene;
    std::unique_ptr<Closure> closure;
    std::unique_ptr<Semidiscretization> sd;
};

// faces: empty for the uniform grid, else the cells + 1 face positions on [0, kL].
Problem make_problem(int cells, const std::string& limiter, const std::vector<double>& faces = {}) {
    Problem p;
    p.scene = load_scene("shock-frictionless", {{"continuum.restitution", "constant"}});
    p.closure = make_closure(p.scene);
    SchemeSetup s;
    s.cells = cells;
    s.length = kL;
    s.faces = faces;
    s.n_floor = 1e-12;
    s.limiter = find_limiter(limiter);
    s.gravity = [](double) { return kG; };
    p.sd = std::make_unique<Semidiscretization>(*p.closure, s);
    const Semidiscretization* sd = p.sd.get();
    const Closure* cl = p.closure.get();
    const double nf = s.n_floor;
    p.sd->set_extra_source([sd, cl, nf](double t, int i, double* out) {
        const double dz = sd->width(i), z0 = sd->face(i);
        double Fl[3], Fr[3];
        flux(*cl, z0, t, Fl);
        flux(*cl, z0 + dz, t, Fr);
        double avg[3] = {0, 0, 0};
        for (int g = 0; g < 5; ++g) {
            const double z = z0 + 0.5 * dz * (1.0 + gx[g]);
            const Exact e = exact(z, t);
            double U[3], Ut[3];
            conserved(e, U, Ut);
            const double moving = e.n - nf;
            const double sphys[3] = {0.0, moving * kG, moving * e.w * kG - cl->eval(e.n, e.T).gamma};
            for (int c = 0; c < 3; ++c) avg[c] += 0.5 * gw[g] * (Ut[c] - sphys[c]);
        }
        for (int c = 0; c < 3; ++c) out[c] += avg[c] + (Fr[c] - Fl[c]) / dz;
    });
    return p;
}

std::vector<double> exact_averages(const Semidiscretization& sd, double t) {
    std::vector<double> U(static_cast<std::size_t>(sd.size()), 0.0);
    for (int i = 0; i < sd.cells(); ++i)
        for (int g = 0; g < 5; ++g) {
            const double z = sd.face(i) + 0.5 * (1.0 + gx[g]) * sd.width(i);
            double u[3], ut[3];
            conserved(exact(z, t), u, ut);
            for (int c = 0; c < 3; ++c) U[static_cast<std::size_t>(i) * 3 + c] += 0.5 * gw[g] * u[c];
        }
    return U;
}

std::vector<double> integrate(const Problem& p, const std::string& integrator, double t_end, double rtol, double cfl,
                              const std::string& explicit_scheme = "ssprk3") {
    IntegratorSetup is;
    is.explicit_scheme = explicit_scheme;
    is.t0 = 0.0;
    is.U0 = exact_averages(*p.sd, 0.0);
    is.rtol = rtol;
    is.atol = rtol * 1e-2;
    is.cfl = cfl;
    auto integ = make_integrator(integrator, *p.sd, is);
    while (integ->time() < t_end) integ->step();
    std::vector<double> U;
    integ->interpolate(t_end, U);
    return U;
}

// L1 error of density and of energy density against the exact cell averages.
std::pair<double, double> l1_errors(const Semidiscretization& sd, const std::vector<double>& U, double t) {
    const std::vector<double> X = exact_averages(sd, t);
    double en = 0, eE = 0;
    for (int i = 0; i < sd.cells(); ++i) {
        en += std::abs(U[i * 3] - X[i * 3]) * sd.width(i);
        eE += std::abs(U[i * 3 + 2] - X[i * 3 + 2]) * sd.width(i);
    }
    return {en, eE};
}

class SpaceOrder : public ::testing::TestWithParam<std::string> {};

TEST_P(SpaceOrder, SecondOrderInL1) {
    const double t_end = 0.5;
    std::vector<std::pair<double, double>> err;
    for (int cells : {25, 50, 100, 200}) {
        const Problem p = make_problem(cells, GetParam());
        const std::vector<double> U = integrate(p, "sundials", t_end, 1e-10, 0.4);
        err.push_back(l1_errors(*p.sd, U, t_end));
    }
    for (std::size_t k = 1; k < err.size(); ++k) {
        const double on = std::log2(err[k - 1].first / err[k].first), oE = std::log2(err[k - 1].second / err[k].second);
        std::printf("limiter %s: refinement %zu: L1(n) %.3e -> %.3e order %.2f; L1(E) order %.2f\n", GetParam().c_str(), k,
                    err[k - 1].first, err[k].first, on, oE);
        // TVD limiters clip at the extrema of the solution, which costs a little below 2 in L1 (most
        // for minmod, measured 1.69-2.04; mc and vanleer 1.81-2.12).
        const double min_order = GetParam() == "minmod" ? 1.6 : 1.75;
        if (k >= 2) {
            EXPECT_GT(on, min_order);
            EXPECT_GT(oE, min_order);
        }
    }
    // Measured at 200 cells: minmod 8.4e-4, mc 2.4e-4, vanleer 3.4e-4.
    EXPECT_LT(err.back().first, GetParam() == "minmod" ? 1e-3 : 4e-4);
}

INSTANTIATE_TEST_SUITE_P(Limiters, SpaceOrder, ::testing::Values("minmod", "mc", "vanleer"));

// The same manufactured solution on stretched grids (grid.hpp): fine cells on [0, 4], then cells growing
// geometrically to the lid at 10, the top cell 6 fine widths wide (neighbour ratio up to 1.2 at 50
// cells). At a fixed stretch every width halves when the cells double: the designed second order must
// show as on the uniform grid.
class StretchedSpaceOrder : public ::testing::TestWithParam<std::string> {};

TEST_P(StretchedSpaceOrder, SecondOrderInL1) {
    const std::string limiter = GetParam();
    const double t_end = 0.5;
    std::vector<std::pair<double, double>> err;
    std::vector<double> hmax;
    for (int cells : {50, 100, 200, 400}) {
        GridSpec g;
        g.cells = cells;
        g.length = kL;
        g.fine_height = 4.0;
        g.stretch = 6.0;
        const Problem p = make_problem(cells, limiter, stretched_faces(g));
        ASSERT_FALSE(p.sd->uniform());
        EXPECT_GT(p.sd->max_width() / p.sd->min_width(), 5.0); // truly stretched
        hmax.push_back(p.sd->max_width());
        const std::vector<double> U = integrate(p, "sundials", t_end, 1e-10, 0.4);
        err.push_back(l1_errors(*p.sd, U, t_end));
    }
    for (std::size_t k = 1; k < err.size(); ++k) {
        const double on = std::log2(err[k - 1].first / err[k].first), oE = std::log2(err[k - 1].second / err[k].second);
        std::printf("stretched, limiter %s: refinement %zu (h_max %.3f -> %.3f): L1(n) %.3e -> %.3e order %.2f; "
                    "L1(E) order %.2f\n", limiter.c_str(), k, hmax[k - 1], hmax[k], err[k - 1].first, err[k].first, on, oE);
        EXPECT_NEAR(hmax[k - 1] / hmax[k], 2.0, 0.1); // every width halves
        // The order rises towards 2 as the grid resolves the wave (measured, n and E, refinements 1 -> 3:
        // minmod 1.19 / 1.45 -> 1.88 / 1.60, mc 1.78 / 1.71 -> 2.02 / 1.93, vanleer 1.59 / 1.46 -> 2.11 / 1.88);
        // the finest refinement must show it.
        const double min_order = limiter == "minmod" ? 1.5 : 1.8;
        if (k == 3) {
            EXPECT_GT(on, min_order);
            EXPECT_GT(oE, min_order);
        }
    }
    // Measured at 400 cells: minmod 1.1e-3, mc 3.7e-4, vanleer 3.8e-4.
    EXPECT_LT(err.back().first, limiter == "minmod" ? 1.5e-3 : 5e-4);
}

INSTANTIATE_TEST_SUITE_P(Limiters, StretchedSpaceOrder, ::testing::Values("minmod", "mc", "vanleer"));

TEST(TimeOrder, ExplicitSspRk3IsThirdOrder) {
    // Same grid, step sizes cfl * (stable step): the differences to a much finer-step solution shrink
    // by 2^3 per halving of the CFL number.
    const double t_end = 0.2;
    const Problem p = make_problem(40, "vanleer");
    const std::vector<double> ref = integrate(p, "explicit", t_end, 1e-6, 0.025);
    std::vector<double> e;
    for (double cfl : {0.8, 0.4, 0.2}) {
        const std::vector<double> U = integrate(p, "explicit", t_end, 1e-6, cfl);
        double d = 0;
        for (std::size_t k = 0; k < U.size(); ++k) d = std::max(d, std::abs(U[k] - ref[k]));
        e.push_back(d);
    }
    for (std::size_t k = 1; k < e.size(); ++k) {
        const double order = std::log2(e[k - 1] / e[k]);
        std::printf("explicit: max error %.3e -> %.3e, order %.2f\n", e[k - 1], e[k], order);
        EXPECT_GT(order, 2.6);
        EXPECT_LT(order, 3.6);
    }
}

TEST(TimeOrder, ExplicitForwardEulerIsFirstOrder) {
    // The published runs' scheme (explicit_scheme = "euler"): at the same step limits the error against
    // a fine-step SSP-RK3 solution halves with the CFL number; with SSP-RK3 at the same steps it is
    // smaller by orders of magnitude.
    const double t_end = 0.2;
    const Problem p = make_problem(40, "vanleer");
    const std::vector<double> ref = integrate(p, "explicit", t_end, 1e-6, 0.025);
    auto error = [&](double cfl, const char* scheme) {
        const std::vector<double> U = integrate(p, "explicit", t_end, 1e-6, cfl, scheme);
        double d = 0;
        for (std::size_t k = 0; k < U.size(); ++k) d = std::max(d, std::abs(U[k] - ref[k]));
        return d;
    };
    std::vector<double> e;
    for (double cfl : {0.4, 0.2, 0.1}) e.push_back(error(cfl, "euler"));
    for (std::size_t k = 1; k < e.size(); ++k) {
        const double order = std::log2(e[k - 1] / e[k]);
        std::printf("forward Euler: max error %.3e -> %.3e, order %.2f\n", e[k - 1], e[k], order);
        EXPECT_GT(order, 0.8);
        EXPECT_LT(order, 1.3);
    }
    const double e3 = error(0.4, "ssprk3");
    std::printf("at cfl 0.4: forward Euler %.3e, SSP-RK3 %.3e\n", e.front(), e3);
    EXPECT_LT(e3, 0.01 * e.front());
    IntegratorSetup bad;
    bad.U0 = ref;
    bad.explicit_scheme = "rk4";
    EXPECT_THROW(make_integrator("explicit", *p.sd, bad), std::invalid_argument);
}

} // namespace
