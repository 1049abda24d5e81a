// The solution-adapted grid (grid_adaptation.hpp): when it moves, the faces it builds from a monitor,
// the monitor itself, the conservative remap, and a run that adapts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/grid.hpp"
#include "continuum/grid_adaptation.hpp"
#include "continuum/limiters.hpp"
#include "continuum/solver.hpp"
#include "continuum_test_setup.hpp"
#include "shock/scene.hpp"

namespace {

using namespace granshock;
using namespace granshock::continuum;

TEST(GridAdaptation, AdaptsAfterPowersOfTwoUpToHalfTheTransient) {
    auto when = [](int transient) {
        std::vector<int> c;
        for (int k = 0; k <= transient + 2; ++k)
            if (adapts_after_cycle(k, transient)) c.push_back(k);
        return c;
    };
    EXPECT_EQ(when(16), (std::vector<int>{1, 2, 4, 8}));
    EXPECT_EQ(when(15), (std::vector<int>{1, 2, 4}));
    EXPECT_EQ(when(2), (std::vector<int>{1}));
    EXPECT_EQ(when(1), (std::vector<int>{}));
    EXPECT_EQ(when(0), (std::vector<int>{}));
}

std::vector<double> widths(const std::vector<double>& f) {
    std::vector<double> h;
    for (std::size_t i = 0; i + 1 < f.size(); ++i) h.push_back(f[i + 1] - f[i]);
    return h;
}

TEST(GridAdaptation, AFlatMonitorGivesTheUniformGrid) {
    const double L = 80.0;
    const std::vector<double> z{0.0, 20.0, L}, M{0.0, 0.0, 0.0};
    const std::vector<double> f = adapted_faces(z, M, 64, L);
    ASSERT_EQ(f.size(), 65u);
    for (int i = 0; i <= 64; ++i) EXPECT_NEAR(f[i], L * i / 64, 1e-12 * L) << i;
}

TEST(GridAdaptation, CellsGatherWhereTheMonitorPeaksAndStaySmooth) {
    const double L = 80.0;
    std::vector<double> z, M;
    for (int k = 0; k <= 1000; ++k) {
        z.push_back(L * k / 1000);
        M.push_back(std::exp(-0.5 * std::pow((z.back() - 10.0) / 1.5, 2))); // a front at z' = 10
    }
    const std::vector<double> f = adapted_faces(z, M, 100, L);
    ASSERT_EQ(f.size(), 101u);
    EXPECT_EQ(f.front(), 0.0);
    EXPECT_EQ(f.back(), L);
    const std::vector<double> h = widths(f);
    double near = 1e300, far = 0.0;
    for (int i = 0; i < 100; ++i) {
        ASSERT_GT(h[i], 0.0);
        const double c = 0.5 * (f[i] + f[i + 1]);
        if (std::abs(c - 10.0) < 1.0) near = std::min(near, h[i]);
        if (c > 40.0) far = std::max(far, h[i]);
        if (i > 0) {
            EXPECT_LE(std::max(h[i] / h[i - 1], h[i - 1] / h[i]), adapt_max_ratio * (1 + 1e-12)) << i;
        }
    }
    // Monitor 1.1 at the front against 0.1 far away: up to 11x finer there, less where smoothing binds.
    EXPECT_LT(near * 5.0, far);
}

TEST(GridAdaptation, WhereTheRatioLimitDoesNotBindTheCellsEquidistributeTheMonitor) {
    // M = 1 + z' / L: m = M / max M + adapt_floor = b + z' / 2L with b = 1/2 + adapt_floor varies by less
    // than 2x, so no neighbour ratio reaches the limit, and face i is where the monitor's integral
    // C(z) = b z + z^2 / 4L reaches i / cells of C(L).
    const double L = 80.0;
    std::vector<double> z, M;
    for (int k = 0; k <= 2000; ++k) {
        z.push_back(L * k / 2000);
        M.push_back(1.0 + z.back() / L);
    }
    const int cells = 50;
    const std::vector<double> f = adapted_faces(z, M, cells, L);
    const double b = 0.5 + adapt_floor, CL = b * L + L / 4;
    for (int i = 0; i <= cells; ++i) {
        const double c = CL * i / cells; // solve x^2 / 4L + b x = c
        const double x = 2 * L * (-b + std::sqrt(b * b + c / L));
        // The inverse interpolates the sampled C linearly: off by <= dz^2 C'' / 8 / m ~ 2e-6 at dz = 0.04.
        EXPECT_NEAR(f[i], x, 1e-5) << i;
    }
}

TEST(GridAdaptation, BadMonitorsAreRejected) {
    const std::vector<double> z{0.0, 40.0, 80.0};
    EXPECT_THROW(adapted_faces(z, {0.0, -1.0, 0.0}, 10, 80.0), std::invalid_argument);
    EXPECT_THROW(adapted_faces(z, {0.0, std::nan(""), 0.0}, 10, 80.0), std::invalid_argument);
    EXPECT_THROW(adapted_faces(z, {0.0, 1.0}, 10, 80.0), std::invalid_argument);
    EXPECT_THROW(adapted_faces(z, {0.0, 1.0, 0.0}, 10, 90.0), std::invalid_argument); // does not reach the lid
    EXPECT_THROW(adapted_faces({0.0, 50.0, 40.0, 80.0}, {0.0, 1.0, 1.0, 0.0}, 10, 80.0), std::invalid_argument);
    EXPECT_THROW(adapted_faces(z, {0.0, 1.0, 0.0}, 3, 80.0), std::invalid_argument);
}

// The scheme of a scene's closure on the given faces.
struct Scheme : test_support::SchemeOnScene {
    Scheme(const char* scene, std::vector<double> faces, double L)
        : SchemeOnScene(load_scene(scene), test_support::scheme_setup_for_test(static_cast<int>(faces.size()) - 1, L, -1.0,
                                                                               "vanleer", faces)) {}
};

// The stretched grid the remap tests start from: 90 cells over 80 sigma, fine up to 30.
std::vector<double> remap_test_faces() {
    GridSpec g;
    g.cells = 90;
    g.length = 80.0;
    g.fine_height = 30.0;
    g.stretch = 4.0;
    return stretched_faces(g);
}

// A layer with random cell states: dense at the bottom, floor gas at the top, random velocities.
std::vector<double> random_state(const Semidiscretization& sd, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int d = sd.dof();
    std::vector<double> U(static_cast<std::size_t>(sd.size()));
    for (int i = 0; i < sd.cells(); ++i) {
        const double zc = sd.centre(i);
        const double nu = zc < 30 ? 0.05 + 0.55 * u(rng) : 1e-6 * (1.0 + u(rng));
        const double n = nu * 6.0 / std::numbers::pi, w = 4.0 * (u(rng) - 0.5), T = 1e-3 + u(rng);
        U[i * d] = n;
        U[i * d + 1] = n * w;
        U[i * d + 2] = 0.5 * n * w * w + 1.5 * n * T;
        if (d == 4) U[i * d + 3] = 1.5 * n * 0.3 * T;
    }
    return U;
}

TEST(GridAdaptation, TheRemapConservesEverythingAndKeepsTheStateAdmissible) {
    const double L = 80.0;
    for (const char* scene : {"shock-frictionless", "shock-frictional"}) {
        const Scheme from(scene, remap_test_faces(), L);
        const Semidiscretization& a = *from.sd;
        const std::vector<double> U = random_state(a, 7);
        std::vector<double> z, M;
        for (int k = 0; k <= 400; ++k) {
            z.push_back(L * k / 400);
            M.push_back(std::exp(-0.5 * std::pow((z.back() - 12.0) / 3.0, 2)));
        }
        const std::vector<double> faces = adapted_faces(z, M, 77, L); // another cell count on purpose
        const Scheme to(scene, faces, L);
        const Semidiscretization& b = *to.sd;
        const std::vector<double> V = remap_conservative(a, U.data(), faces);
        ASSERT_EQ(static_cast<int>(V.size()), b.size());
        const int d = a.dof();
        for (int c = 0; c < d; ++c) {
            double sa = 0.0, sb = 0.0, scale = 0.0;
            for (int i = 0; i < a.cells(); ++i) {
                sa += a.width(i) * U[i * d + c];
                scale += a.width(i) * std::abs(U[i * d + c]);
            }
            for (int i = 0; i < b.cells(); ++i) sb += b.width(i) * V[i * d + c];
            EXPECT_NEAR(sb, sa, 1e-14 * scale) << scene << ", component " << c;
        }
        EXPECT_TRUE(b.check(0.0, V.data())) << scene << ": " << b.describe(b.last_bad_state());
        // Onto its own faces the remap is the identity.
        std::vector<double> own;
        for (int i = 0; i <= a.cells(); ++i) own.push_back(a.face(i));
        const std::vector<double> W = remap_conservative(a, U.data(), own);
        for (std::size_t k = 0; k < U.size(); ++k) EXPECT_NEAR(W[k], U[k], 1e-15 * (1.0 + std::abs(U[k]))) << k;
    }
}

// The state the grid remaps is CVODE's interpolant at the cycle's end, whose mass is not projected:
// restore_mass puts it back exactly, leaving velocities and temperatures as they were.
TEST(GridAdaptation, TheRemappedStateGetsItsExactMassBack) {
    for (const char* scene : {"shock-frictionless", "shock-frictional"}) {
        const Scheme s(scene, remap_test_faces(), 80.0);
        const Semidiscretization& sd = *s.sd;
        const std::vector<double> U0 = random_state(sd, 3);
        const double mass = sd.mass(U0.data());
        std::vector<double> U = U0;
        for (int i = 0; i < sd.cells(); ++i) U[static_cast<std::size_t>(i) * sd.dof()] *= 1.0 + 5e-9 * std::sin(i); // an interpolant's error
        ASSERT_GT(std::abs(sd.mass(U.data()) - mass), 1e-11 * mass);
        const std::vector<double> before = U;
        restore_mass(sd, U, mass);
        EXPECT_NEAR(sd.mass(U.data()), mass, 2e-15 * mass) << scene;
        for (int i = 0; i < sd.cells(); ++i) {
            const Primitive a = sd.primitive(before.data(), i), b = sd.primitive(U.data(), i);
            EXPECT_NEAR(b.w, a.w, 1e-15 * (1.0 + std::abs(a.w))) << scene << " cell " << i;
            // T = (E - m w / 2) / (3/2 n): round-off relative to the kinetic energy too.
            EXPECT_NEAR(b.T, a.T, 1e-14 * (a.T + a.w * a.w)) << scene << " cell " << i;
            EXPECT_NEAR(b.Theta, a.Theta, 1e-14 * (1.0 + a.Theta)) << scene << " cell " << i;
        }
        // Not an interpolation error: refused, not scaled away.
        std::vector<double> far = U0;
        for (int i = 0; i < sd.cells(); ++i) far[static_cast<std::size_t>(i) * sd.dof()] *= 1.01;
        EXPECT_THROW(restore_mass(sd, far, mass), std::invalid_argument);
        EXPECT_THROW(restore_mass(sd, U, -1.0), std::invalid_argument);
        std::vector<double> short_state(U.begin(), U.end() - 1);
        EXPECT_THROW(restore_mass(sd, short_state, mass), std::invalid_argument);
    }
}

TEST(GridAdaptation, TheMonitorIsTheDensityGradient) {
    // A linear profile nu = 0.01 z' on a uniform grid: |d nu / dz'| = 0.01 at every interior face.
    const double L = 50.0;
    std::vector<double> faces;
    for (int i = 0; i <= 50; ++i) faces.push_back(L * i / 50);
    const Scheme s("shock-frictionless", faces, L);
    const Semidiscretization& sd = *s.sd;
    std::vector<double> U(static_cast<std::size_t>(sd.size()), 0.0);
    for (int i = 0; i < sd.cells(); ++i) {
        const double n = 0.01 * sd.centre(i) * 6.0 / std::numbers::pi;
        U[i * 3] = n;
        U[i * 3 + 2] = 1.5 * n;
    }
    GridMonitor m(L);
    m.add(sd, U.data());
    for (double v : m.value()) EXPECT_NEAR(v, 0.01, 1e-12);
    // It keeps the largest value over instants.
    for (int i = 0; i < sd.cells(); ++i) U[i * 3] *= 0.5;
    m.add(sd, U.data());
    for (double v : m.value()) EXPECT_NEAR(v, 0.01, 1e-12);
    m.clear();
    m.add(sd, U.data());
    for (double v : m.value()) EXPECT_NEAR(v, 0.005, 1e-12);
}

TEST(GridAdaptation, ARunAdaptsItsGridAndKeepsItsMass) {
    const Scene s = load_scene("shock-frictional", {{"continuum.grid", "adapted"}, {"continuum.cells", "100"},
                                                    {"continuum.rtol", "1e-3"}, {"continuum.atol", "1e-5"},
                                                    {"sampling.transient_cycles", "2"}, {"sampling.cycles", "1"},
                                                    {"sampling.phases", "4"}});
    // The observer sees each state with the scheme it lives on: the mass from that grid's widths is the
    // layer's at every step, across the adaptation.
    double worst = 0.0, first_face = -1.0;
    int grids = 0;
    Profile p;
    ASSERT_NO_THROW(p = continuum::solve(s, RunControl{}, [&](double, const std::vector<double>& U, const Semidiscretization& sd) {
        if (sd.face(1) != first_face) {
            first_face = sd.face(1);
            ++grids;
        }
        worst = std::max(worst, std::abs(sd.mass(U.data()) - s.depth()) / s.depth());
    }));
    EXPECT_EQ(grids, 2);
    EXPECT_LT(worst, 1e-13);
    EXPECT_EQ(p.stats.at("grid_adaptations"), 1.0);
    EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-13);
    EXPECT_GT(p.stats.at("min_temperature"), 0.0);
    // The final grid is not the stretched one it started from: its finest cell is finer.
    const Scene st = load_scene("shock-frictional", {{"continuum.grid", "stretched"}, {"continuum.cells", "100"}, {"continuum.rtol", "1e-3"},
                                                     {"continuum.atol", "1e-5"}, {"sampling.transient_cycles", "1"},
                                                     {"sampling.cycles", "1"}, {"sampling.phases", "4"}});
    const Profile q = continuum::solve(st, RunControl{});
    EXPECT_LT(p.stats.at("dz"), 0.8 * q.stats.at("dz"));
}

TEST(GridAdaptation, TheTwoTemperatureMainJobRunPassesItsFirstImpactOnTheAdaptedGrid) {
    // The main job's two-temperature run (400 cells, default tolerances) stopped in its second cycle on the
    // adapted grid: a Newton iterate's rotational energy of -5e-12 in a falling near-vacuum cell failed
    // every right-hand side (CV_REPTD_RHSFUNC_ERR at t = 13.455). Such an iterate now reads Theta = 0.
    const Scene s = load_scene("shock-frictional", {{"continuum.friction", "two-temperature"},
                                                    {"sampling.transient_cycles", "2"}, {"sampling.cycles", "1"},
                                                    {"sampling.phases", "4"}});
    Profile p;
    ASSERT_NO_THROW(p = continuum::solve(s, RunControl{}));
    EXPECT_EQ(p.stats.at("grid_adaptations"), 1.0);
    EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-13);
    EXPECT_GT(p.stats.at("min_temperature"), 0.0);
}

TEST(GridAdaptation, WithoutTwoTransientCyclesTheRunKeepsItsStartingGrid) {
    // Adapting needs a cycle to measure and a cycle after it to settle; with fewer transient cycles the
    // run stays on the stretched grid it starts from, and says so in its stats.
    for (const char* transient : {"0", "1"}) {
        const Scene s = load_scene("shock-frictionless", {{"continuum.grid", "adapted"}, {"continuum.cells", "100"},
                                                          {"sampling.transient_cycles", transient}, {"sampling.cycles", "1"},
                                                          {"sampling.phases", "4"}});
        const Profile p = continuum::solve(s, RunControl{});
        EXPECT_EQ(p.stats.at("grid_adaptations"), 0.0) << transient;
        const Scene st = load_scene("shock-frictionless", {{"continuum.grid", "stretched"}, {"continuum.cells", "100"},
                                                           {"sampling.transient_cycles", transient}, {"sampling.cycles", "1"},
                                                           {"sampling.phases", "4"}});
        const Profile q = continuum::solve(st, RunControl{});
        EXPECT_EQ(p.nu.v, q.nu.v) << transient; // the same run, bitwise
    }
}

} // namespace
