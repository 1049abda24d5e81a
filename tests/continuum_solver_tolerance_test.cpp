// Loose tolerances keep mass exact. At rtol >= 1e-3 the Newton iterates of near-vacuum cells cross
// n = 0; CVODE's constraint handling used to move them back onto the bound after the mass projection
// had run, and the run stopped on a relative mass drift of 1e-7 .. 3e-6 (400 cells, rtol 1e-3, in the
// first cycle). n > 0 is now enforced by the projection itself (integrator_sundials.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/integrator.hpp"
#include "continuum/limiters.hpp"
#include "continuum/solver.hpp"
#include "continuum_test_setup.hpp"
#include "shock/scene.hpp"

namespace {

using namespace granshock;

TEST(ContinuumTolerance, LooseToleranceKeepsMassExact) {
    for (const char* rtol : {"1e-3", "1e-2"}) {
        const double rt = std::stod(rtol);
        const Scene s = load_scene("shock-frictionless",
                                   {{"continuum.integrator", "sundials"}, {"continuum.cells", "400"},
                                    {"continuum.rtol", rtol}, {"continuum.atol", std::to_string(rt * 1e-2)},
                                    {"sampling.transient_cycles", "1"}, {"sampling.cycles", "1"},
                                    {"sampling.phases", "10"}});
        Profile p;
        ASSERT_NO_THROW(p = continuum::solve(s, RunControl{})) << "rtol " << rtol;
        EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-13) << "rtol " << rtol;
        EXPECT_GT(p.stats.at("min_density"), 0.0);
        EXPECT_GT(p.stats.at("min_temperature"), 0.0);
    }
}

TEST(ContinuumTolerance, MaxOrderCapsTheBdfOrder) {
    // Order 1 (backward Euler) needs more steps than the default cap of 5 for the same tolerance,
    // and the stored description says which cap was used.
    auto steps = [](const char* order) {
        const Scene s = load_scene("shock-frictionless", {{"continuum.cells", "100"}, {"continuum.rtol", "1e-3"},
                                                          {"continuum.atol", "1e-5"}, {"continuum.max_order", order},
                                                          {"sampling.transient_cycles", "1"}, {"sampling.cycles", "1"},
                                                          {"sampling.phases", "4"}});
        const Profile p = continuum::solve(s, RunControl{});
        EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-13);
        return p.stats.at("solver_steps");
    };
    EXPECT_GT(steps("1"), 1.5 * steps("5"));
}

TEST(ContinuumTolerance, ColdBedNearJammingKeepsItsJacobian) {
    // In the frictional scene's first cycle the cold bed is pressed onto the plate until the wall cell
    // is within a relative 1.4e-8 of nu_max, below the Jacobian's relative increment sqrt(eps) = 1.5e-8:
    // an upward difference quotient was inadmissible, every Jacobian failed, and CVODE stopped at its
    // minimum step (t = 2.5065, 300 stretched cells). The increment now points down there.
    const Scene s = load_scene("shock-frictional", {{"continuum.cells", "300"}, {"continuum.rtol", "1e-3"},
                                                    {"continuum.atol", "1e-5"}, {"sampling.transient_cycles", "1"},
                                                    {"sampling.cycles", "1"}, {"sampling.phases", "4"}});
    Profile p;
    ASSERT_NO_THROW(p = continuum::solve(s, RunControl{}));
    EXPECT_LT(p.stats.at("max_volume_fraction"), 0.65);
    EXPECT_GT(p.stats.at("max_volume_fraction"), 0.6499); // the bed did get that close
    EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-13);
}

TEST(ContinuumTolerance, BedWithinRoundOffOfJammingKeepsEveryBackendsJacobian) {
    // A cold bed whose densest cell is a relative 1e-9 below nu_max, far closer than either implicit
    // backend's difference increment (CVODE: sqrt(eps) |n|; PETSc: sqrt(eps) sqrt(1 + |U|_2), 1.5e-8
    // relative at least). Perturbed upwards that density is inadmissible and the Jacobian fails; each
    // backend perturbs it downwards instead, so both take their steps.
    const Scene scene = load_scene("shock-frictionless", {});
    const std::unique_ptr<continuum::Closure> closure = continuum::make_closure(scene);
    const continuum::SchemeSetup s = continuum::test_support::scheme_setup_for_test(40, 40.0);
    const continuum::Semidiscretization sd(*closure, s);
    const double n_jam = continuum::nu_max / continuum::volume_fraction(1.0);
    continuum::IntegratorSetup is;
    is.U0.assign(static_cast<std::size_t>(sd.size()), 0.0);
    for (int i = 0; i < s.cells; ++i) {
        const double n = i < 8 ? n_jam * (1.0 - 1e-9 * (1 + i)) : s.n_floor, T = 1e-4;
        is.U0[i * 3] = n;
        is.U0[i * 3 + 2] = 1.5 * n * T;
    }
    is.rtol = 1e-5;
    is.atol = 1e-8;
    ASSERT_LT(continuum::volume_fraction(is.U0[0]), continuum::nu_max);
    ASSERT_GT(continuum::volume_fraction(is.U0[0] * (1.0 + 1.5e-8)), continuum::nu_max) << "the test's premise";
    for (const char* backend : {"sundials", "petsc"}) {
        auto integ = continuum::make_integrator(backend, sd, is);
        const double m0 = sd.mass(is.U0.data());
        std::vector<double> U;
        for (int k = 0; k < 20; ++k) {
            ASSERT_NO_THROW(integ->step()) << backend << ", step " << k;
            integ->interpolate(integ->time(), U);
            EXPECT_LT(continuum::volume_fraction(U[0]), continuum::nu_max) << backend;
            EXPECT_NEAR(sd.mass(U.data()), m0, 1e-13 * m0) << backend;
        }
        EXPECT_GE(integ->stats().jac_evals, 1) << backend;
    }
}

TEST(ContinuumTolerance, NewtonIteratesBelowZeroDensityDoNotStallCvode) {
    // On this stretched frictional grid (coarse near-vacuum cells of several sigma above z' = 20) the
    // Newton iterates of CVODE crossed n = 0 at t = 6.29 in the first cycle by 1e-9 .. 1e-7. While the
    // right-hand side failed there, CVODE sat at steps of 1e-12: 32,469 steps, 9,003 rejected, for these
    // two cycles (5.3 s). With the continuous extension below the floor (fv_scheme.hpp) it takes 1,479
    // steps, 188 rejected (0.28 s).
    const Scene s = load_scene("shock-frictional", {{"continuum.cells", "120"}, {"continuum.stretch", "16"},
                                                    {"continuum.fine_height", "20"}, {"continuum.rtol", "1e-3"},
                                                    {"continuum.atol", "1e-5"}, {"sampling.transient_cycles", "1"},
                                                    {"sampling.cycles", "1"}, {"sampling.phases", "4"}});
    Profile p;
    ASSERT_NO_THROW(p = continuum::solve(s, RunControl{}));
    EXPECT_LT(p.stats.at("solver_steps"), 4000);
    EXPECT_LT(p.stats.at("solver_rejected_steps"), 600);
    EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-13);
    EXPECT_GT(p.stats.at("min_density"), 0.0);
}

} // namespace

TEST(ContinuumTolerance, TwoTemperatureRunsPastCvodesRoundOffOnTheRotationBound) {
    // CVODE meets Theta >= 0 by moving a violating component onto the bound, and the accepted state then
    // lies within round-off of zero, either side: Theta = -9e-19 at T = 0.26 in a near-vacuum cell. Read as
    // inadmissible, that stopped every two-temperature run tried at rtol 1e-3 and 1e-4 on 100-300 cells in
    // its first or second cycle ("an accepted step left an inadmissible state: Theta < 0"); only the main
    // job's 400 cells at rtol 1e-5 got through. These two stopped in the first cycle.
    for (const auto& [cells, rtol] : {std::pair<const char*, double>{"150", 1e-3}, {"200", 1e-4}}) {
        SCOPED_TRACE(::testing::Message() << cells << " cells, rtol " << rtol);
        const Scene s = load_scene("shock-frictional",
                                   {{"continuum.friction", "two-temperature"}, {"continuum.cells", cells},
                                    {"continuum.rtol", std::to_string(rtol)}, {"continuum.atol", std::to_string(rtol * 1e-2)},
                                    {"sampling.transient_cycles", "1"}, {"sampling.cycles", "1"}, {"sampling.phases", "4"}});
        Profile p;
        ASSERT_NO_THROW(p = continuum::solve(s, RunControl{}));
        ASSERT_FALSE(p.Theta.v.empty());
        EXPECT_GE(*std::min_element(p.Theta.v.begin(), p.Theta.v.end()), 0.0);
        EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-13);
    }
}

TEST(ContinuumTolerance, AnOvershootingInterpolantIsSampledFromTheAcceptedStates) {
    // Between two accepted steps CVODE's interpolant can leave the admissible set: Theta = -0.2 at
    // T = 328 in a hot near-vacuum cell under the lid (two-temperature, 400 uniform cells, rtol 1e-3), and
    // the run stopped in its sampling. Such a phase is now sampled from the linear blend of the two
    // accepted states, which is admissible; this run needs it twice (interpolant_blends).
    const Scene s = load_scene("shock-frictional",
                               {{"continuum.friction", "two-temperature"}, {"continuum.grid", "uniform"},
                                {"continuum.cells", "300"}, {"continuum.rtol", "1e-3"}, {"continuum.atol", "1e-5"},
                                {"sampling.transient_cycles", "2"}, {"sampling.cycles", "1"}, {"sampling.phases", "20"}});
    Profile p;
    ASSERT_NO_THROW(p = continuum::solve(s, RunControl{}));
    EXPECT_GE(p.stats.at("interpolant_blends"), 1.0);
    EXPECT_GE(*std::min_element(p.Theta.v.begin(), p.Theta.v.end()), 0.0);
    EXPECT_GT(p.stats.at("min_temperature"), 0.0);
    EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-13);
}
