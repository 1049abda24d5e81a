// Loose tolerances keep mass exact. At rtol >= 1e-3 the Newton iterates of near-vacuum cells cross
// n = 0; CVODE's constraint handling used to move them back onto the bound after the mass projection
// had run, and the run stopped on a relative mass drift of 1e-7 .. 3e-6 (400 cells, rtol 1e-3, in the
// first cycle). n > 0 is now enforced by the projection itself (integrator_sundials.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "continuum/solver.hpp"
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

} // namespace
