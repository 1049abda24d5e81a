// Below the density floor a cell is vacuum at the floor density (fv_scheme.hpp, "Below the floor"): the
// implicit integrators' right-hand side is defined for every density, also n <= 0, continuous at
// n = n_floor and independent of the cell's own density below it, while accepted states and the
// explicit integrators' right-hand side still need n > 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/limiters.hpp"
#include "continuum_test_setup.hpp"
#include "shock/scene.hpp"

namespace {

using namespace granshock;
using namespace granshock::continuum;

constexpr int kCells = 40, kVacuum = 30;

struct Fixture : test_support::SchemeOnScene {
    std::vector<double> V; // internal unknowns (n, n w, 3/2 n T [, 3/2 n Theta])

    explicit Fixture(const char* scene_name, const std::vector<std::pair<std::string, std::string>>& o = {})
        : SchemeOnScene(load_scene(scene_name, o), test_support::scheme_setup_for_test(kCells, 40.0)) {
        const double n_floor = sd->n_floor();
        const int d = sd->dof();
        V.assign(static_cast<std::size_t>(sd->size()), 0.0);
        // A dense, hot layer in the lower 24 cells expanding upwards into near-vacuum at 1.5 n_floor,
        // so the vacuum cell under test has inflow from below.
        for (int i = 0; i < kCells; ++i) {
            const double n = i < 24 ? 0.6 : 1.5 * n_floor, w = 0.4, T = i < 24 ? 1.0 : 3.0;
            V[i * d] = n;
            V[i * d + 1] = n * w;
            V[i * d + 2] = 1.5 * n * T;
            if (d == 4) V[i * d + 3] = 0.5 * n * T;
        }
    }
    std::vector<double> rhs_with_density(double n, bool* ok = nullptr) const {
        std::vector<double> W = V, f(W.size(), 0.0);
        W[static_cast<std::size_t>(kVacuum) * sd->dof()] = n;
        const bool good = sd->rhs_internal(0.0, W.data(), f.data());
        if (ok) *ok = good;
        return f;
    }
};

class BelowFloor : public ::testing::TestWithParam<const char*> {};

TEST_P(BelowFloor, NewtonIteratesBelowZeroDensityHaveAFiniteRightHandSide) {
    const Fixture fx(GetParam());
    for (double n : {0.0, -1e-9, -1e-7, -1e-3}) {
        bool ok = false;
        const std::vector<double> f = fx.rhs_with_density(n, &ok);
        ASSERT_TRUE(ok) << "n = " << n << ": " << fx.sd->describe(fx.sd->last_bad_state());
        for (double v : f) ASSERT_TRUE(std::isfinite(v)) << "n = " << n;
    }
}

TEST_P(BelowFloor, BelowTheFloorTheRightHandSideIgnoresTheCellsOwnDensity) {
    const Fixture fx(GetParam());
    const double nf = fx.sd->n_floor();
    const std::vector<double> ref = fx.rhs_with_density(0.5 * nf);
    for (double n : {0.99 * nf, 1e-3 * nf, 0.0, -1e-7}) EXPECT_EQ(fx.rhs_with_density(n), ref) << "n = " << n;
    // Inflow only: the vacuum cell gains mass from the expanding layer below.
    EXPECT_GT(ref[static_cast<std::size_t>(kVacuum) * fx.sd->dof()], 0.0);
}

TEST_P(BelowFloor, TheRightHandSideIsContinuousAtTheFloor) {
    const Fixture fx(GetParam());
    const double nf = fx.sd->n_floor();
    // Across n_floor by +-1e-8 relative, every component moves by no more than the same step does
    // above the floor (from 1 + 1e-8 to 1 + 3e-8, twice as long): a jump would show as a far larger change.
    const std::vector<double> below = fx.rhs_with_density(nf * (1.0 - 1e-8)), above = fx.rhs_with_density(nf * (1.0 + 1e-8)),
                              further = fx.rhs_with_density(nf * (1.0 + 3e-8));
    double scale = 0.0;
    for (double v : above) scale = std::max(scale, std::abs(v));
    for (std::size_t k = 0; k < above.size(); ++k) {
        const double jump = std::abs(above[k] - below[k]), step = std::abs(further[k] - above[k]);
        EXPECT_LE(jump, step + 1e-13 * scale) << "component " << k;
    }
}

TEST_P(BelowFloor, AcceptedStatesAndTheExplicitRightHandSideStillNeedPositiveDensity) {
    const Fixture fx(GetParam());
    const Semidiscretization& sd = *fx.sd;
    std::vector<double> V = fx.V, U(V.size()), f(V.size());
    V[static_cast<std::size_t>(kVacuum) * sd.dof()] = -1e-9;
    sd.to_conserved(V.data(), U.data(), kCells);
    EXPECT_FALSE(sd.rhs(0.0, U.data(), f.data()));
    EXPECT_EQ(sd.last_bad_state().cell, kVacuum);
    EXPECT_EQ(sd.last_bad_state().what, "n <= 0");
    EXPECT_FALSE(sd.check(0.0, U.data()));
    // The conversions agree with each other below the floor (velocity and kinetic energy per n_floor).
    std::vector<double> back(V.size());
    sd.to_internal(U.data(), back.data(), kCells);
    for (std::size_t k = 0; k < V.size(); ++k) EXPECT_NEAR(back[k], V[k], 1e-15 * (1.0 + std::abs(V[k]))) << k;
}

INSTANTIATE_TEST_SUITE_P(Scenes, BelowFloor, ::testing::Values("shock-frictionless", "shock-frictional"));

TEST(BelowFloorRotation, ANewtonIteratesNegativeRotationalEnergyIsReadAsNone) {
    // Two-temperature friction: the unknown (3/2) n Theta of a near-vacuum cell slightly below zero in a
    // Newton iterate (seen: Theta = -5e-12 at n = 3.8e-6, falling at w = -9.9) gives the right-hand side
    // of Theta = 0, bitwise, while an accepted state with it is still inadmissible.
    Fixture fx("shock-frictional", {{"continuum.friction", "two-temperature"}});
    const Semidiscretization& sd = *fx.sd;
    ASSERT_EQ(sd.dof(), 4);
    const double nf = sd.n_floor();
    std::vector<double>& V = fx.V;
    for (int i = 24; i < kCells; ++i) { // falling, cold near-vacuum above the layer
        const double n = 2.0 * nf, w = -9.9, T = 3.5e-3;
        V[i * 4] = n;
        V[i * 4 + 1] = n * w;
        V[i * 4 + 2] = 1.5 * n * T;
        V[i * 4 + 3] = 0.3 * 1.5 * n * T;
    }
    auto rhs_with_rotation = [&](double R, bool* ok) {
        std::vector<double> W = V, f(W.size(), 0.0);
        W[kVacuum * 4 + 3] = R;
        *ok = sd.rhs_internal(0.0, W.data(), f.data());
        return f;
    };
    bool ok0 = false, ok1 = false;
    const std::vector<double> at_zero = rhs_with_rotation(0.0, &ok0), below = rhs_with_rotation(-1.5 * 2.0 * nf * 5e-12, &ok1);
    ASSERT_TRUE(ok0);
    ASSERT_TRUE(ok1) << sd.describe(sd.last_bad_state());
    EXPECT_EQ(below, at_zero);
    std::vector<double> W = V, U(V.size()), f(V.size());
    W[kVacuum * 4 + 3] = -1e-12;
    sd.to_conserved(W.data(), U.data(), kCells);
    EXPECT_FALSE(sd.check(0.0, U.data()));
    EXPECT_EQ(sd.last_bad_state().what, "Theta < 0");
    EXPECT_FALSE(sd.rhs(0.0, U.data(), f.data()));
}

TEST(BelowFloorRotation, AnAcceptedStatesRotationARoundOffBelowZeroIsNone) {
    // CVODE's constraint Theta >= 0 leaves an accepted state within round-off of the bound, either side;
    // up to theta_roundoff T below zero reads as Theta = 0, further below is inadmissible.
    Fixture fx("shock-frictional", {{"continuum.friction", "two-temperature"}});
    const Semidiscretization& sd = *fx.sd;
    ASSERT_EQ(sd.dof(), 4);
    const double n = 7.7e-5, w = 3.4, T = 0.26;
    auto state_with_theta = [&](double Theta) {
        std::vector<double> W = fx.V, U(W.size());
        W[kVacuum * 4] = n;
        W[kVacuum * 4 + 1] = n * w;
        W[kVacuum * 4 + 2] = 1.5 * n * T;
        W[kVacuum * 4 + 3] = 1.5 * n * Theta;
        sd.to_conserved(W.data(), U.data(), kCells);
        return U;
    };
    const double limit = Semidiscretization::theta_roundoff * T;
    for (double Theta : {-9e-19, -0.5 * limit}) {
        const std::vector<double> U = state_with_theta(Theta);
        EXPECT_TRUE(sd.check(0.0, U.data())) << Theta << ": " << sd.describe(sd.last_bad_state());
        EXPECT_EQ(sd.primitive(U.data(), kVacuum).Theta, 0.0) << Theta;
    }
    const std::vector<double> U = state_with_theta(-2.0 * limit);
    EXPECT_FALSE(sd.check(0.0, U.data()));
    EXPECT_EQ(sd.last_bad_state().what, "Theta < 0");
    EXPECT_LT(sd.primitive(U.data(), kVacuum).Theta, 0.0);
}

} // namespace
