// The engine's shortcuts around the plate and the vertical cell exits change no event: a lone grain
// bouncing on the oscillating plate meets it exactly when the root finder (md/roots.hpp plate_time),
// asked afresh after every contact, says it will. Between contacts the grain crosses many cell
// layers, and every crossing's prediction goes through the plate pre-check from the phase of an
// earlier instant (Engine::plate_out_of_reach) and the skipped lower-face time (a rising grain),
// so a pre-check that skipped a real contact, or a skipped face that came first, would show here as
// a missed or late contact (and, in checking mode, as an overlap or a grain outside its cell).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "md/engine.hpp"
#include "md/roots.hpp"

using namespace granshock;
using namespace granshock::md;

namespace {

EngineConfig lone_grain(double gamma, double e0) {
    EngineConfig c;
    c.grains = 1;
    c.lx = c.ly = 3.0;
    c.amplitude = 1.0;
    c.omega = std::sqrt(gamma / c.amplitude); // Gamma = A omega^2 / g, g = 1
    c.grain_grain = CollisionParams{e0, 0.0, -1.0};
    c.grain_wall = CollisionParams{e0, 0.0, -1.0};
    c.grid_height = 25;
    c.check = true;
    return c;
}

void contacts_follow_the_root_finder(double gamma, double e0, double z0, int contacts) {
    const EngineConfig c = lone_grain(gamma, e0);
    Engine<false> e(c);
    e.set_state({Vec3{1.4, 1.6, z0}}, {Vec3{0.3, -0.2, 0.0}});
    bool after_contact = false;
    long long crossings_between = 0;
    for (int k = 0; k < contacts; ++k) {
        const Engine<false>::State s = e.state_at(0, e.now());
        const double tf = fall_time(s.r.z, s.v.z, 1.0, 0.5, false);
        const double tmax = tf * (1 + 1e-12) + 1e-12;
        const double want = e.now() + plate_time(s.r.z, s.v.z, e.now(), c.amplitude, c.omega, 1.0, tmax, after_contact);
        ASSERT_TRUE(std::isfinite(want)) << "contact " << k;
        const long long plate0 = e.counters().plate_collisions, cross0 = e.counters().cell_crossings;
        while (e.counters().plate_collisions == plate0) {
            ASSERT_EQ(e.run_events(1), 1);
            ASSERT_LE(e.now(), want + 1e-9 * (1 + std::abs(want))) << "contact " << k << " missed";
        }
        EXPECT_NEAR(e.now(), want, 1e-9 * (1 + std::abs(want))) << "contact " << k;
        crossings_between += e.counters().cell_crossings - cross0;
        after_contact = true;
    }
    // The grain flew through many layers, so the shortcuts were exercised.
    EXPECT_GT(crossings_between, 4 * contacts);
}

} // namespace

TEST(MdEnginePlate, LoneGrainMeetsThePlateWhenTheRootFinderSays) {
    contacts_follow_the_root_finder(3.0, 0.9, 6.0, 150);
}

TEST(MdEnginePlate, LoneGrainOnAStrongDriveMeetsThePlateWhenTheRootFinderSays) {
    contacts_follow_the_root_finder(8.0, 0.95, 3.0, 150);
}
