// The MD engine's core, deterministic tier: the calendar, the generator, conservation laws in
// closed systems, checking mode, bad input and stall detection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "md/engine.hpp"
#include "md/event_queue.hpp"
#include "md/initial_state.hpp"
#include "md/rng.hpp"

using namespace granshock;
using namespace granshock::md;

namespace {

// A closed box: sidewalls in x and y, the plate at rest (A = 0) as the floor, gravity on.
EngineConfig closed_box(int n, double L, CollisionParams gg, CollisionParams gw) {
    EngineConfig c;
    c.grains = n;
    c.lx = c.ly = L;
    c.wall_x = c.wall_y = true;
    c.amplitude = 0.0;
    c.omega = 1.0;
    c.grain_grain = gg;
    c.grain_wall = gw;
    c.grid_height = 30;
    return c;
}

template <bool F>
InitialState hot_layer(const EngineConfig& c, std::uint64_t seed, double speed) {
    Rng rng(seed);
    InitialState s = random_layer(c, rng);
    for (auto& v : s.v) v *= speed / 0.1;
    if (F) {
        s.w.resize(s.r.size());
        for (auto& w : s.w) w = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    }
    return s;
}

} // namespace

// Both calendars against a brute-force minimum, with ties, infinities, and times that move both
// ways (a re-prediction can be earlier or later than the old event, never before the last pop).
template <class Q>
void queue_against_brute_force() {
    Q q;
    const int n = 257;
    q.init(n);
    std::vector<double> t(n, std::numeric_limits<double>::infinity());
    Rng rng(7);
    double now = 0;
    for (int step = 0; step < 40000; ++step) {
        const int i = (step % 3 == 0) ? q.top() : static_cast<int>(rng.next() % n);
        double v = now + std::floor(rng.uniform() * 50.0) * 0.01;
        if (rng.uniform() < 0.05) v = std::numeric_limits<double>::infinity();
        t[static_cast<std::size_t>(i)] = v;
        q.update(i, v);
        int best = 0;
        for (int k = 1; k < n; ++k)
            if (t[static_cast<std::size_t>(k)] < t[static_cast<std::size_t>(best)]) best = k;
        ASSERT_EQ(q.top_time(), t[static_cast<std::size_t>(best)]);
        if (std::isfinite(t[static_cast<std::size_t>(best)])) {
            ASSERT_EQ(q.top(), best);
        }
        ASSERT_EQ(q.time_of(i), v);
        if (step % 3 == 0 && std::isfinite(q.top_time())) now = q.top_time(); // the clock follows pops
        if (step % 5000 == 4999) { // rebase, as the engine does once a cycle
            q.shift(now);
            for (auto& x : t) x -= now;
            now = 0;
        }
    }
}

TEST(MdEngineQueue, HeapAgreesWithBruteForce) { queue_against_brute_force<HeapQueue>(); }
TEST(MdEngineQueue, BucketQueueAgreesWithBruteForce) { queue_against_brute_force<BucketQueue>(); }

// The window is sized from look-aheads spread over [0, 100); then every grain is re-predicted within
// 0.1 of now and keeps being so (a layer striking the plate: the event rate rises a thousandfold), so
// the current bucket fills up and the calendar narrows its buckets. The order must stay exact through
// every narrowing, and each narrowing must bring the current bucket back to a few dozen events.
TEST(MdEngineQueue, BucketQueueNarrowsItsBucketsWhenTheEventRateRises) {
    BucketQueue q;
    const int n = 2000;
    q.init(n);
    std::vector<double> t(n);
    Rng rng(11);
    auto set = [&](int i, double v) {
        t[static_cast<std::size_t>(i)] = v;
        q.update(i, v);
    };
    for (int i = 0; i < n; ++i) set(i, 100.0 * rng.uniform());
    double now = q.top_time(); // builds the window
    std::size_t widest = 0;
    for (int i = 0; i < n; ++i) {
        set(i, now + 0.1 * rng.uniform());
        widest = std::max(widest, q.current_bucket_size());
    }
    const int steps = 100000;
    long long narrowed = 0;
    for (int step = 0; step < steps; ++step) {
        const int i = q.top();
        ASSERT_GE(q.top_time(), now);
        now = q.top_time();
        set(i, step % 100 == 0 ? now + 100.0 * rng.uniform() : now + 0.1 * rng.uniform());
        widest = std::max(widest, q.current_bucket_size());
        if (q.narrowings() > narrowed) { // just narrowed: the current bucket holds a few events
            narrowed = q.narrowings();
            EXPECT_LE(q.current_bucket_size(), 64u) << "step " << step;
        }
        if (step % 97 == 0) { // a brute-force check now and then
            int best = 0;
            for (int k = 1; k < n; ++k)
                if (t[static_cast<std::size_t>(k)] < t[static_cast<std::size_t>(best)]) best = k;
            ASSERT_EQ(q.top(), best) << "step " << step;
            ASSERT_EQ(q.top_time(), t[static_cast<std::size_t>(best)]);
        }
    }
    EXPECT_GT(widest, 64u); // the strike did overfill the current bucket
    EXPECT_GE(q.narrowings(), 1);
    EXPECT_LE(q.narrowings(), (steps + 2 * n) / (8 * n) + 1); // at most one per 8 n pushes onto the heap (each is O(n))
}

// Events at one instant cannot be spread by narrower buckets: 400 events re-scheduled at zero delay
// stay in the heap whatever the width, so the narrowings stay at one per 8 n pushes onto the heap (each
// is an O(n) rebuild), and ties at the instant still go by index.
TEST(MdEngineQueue, BucketQueueNarrowsRarelyWhenEventsCoincide) {
    BucketQueue q;
    const int n = 500, at_once = 400;
    q.init(n);
    for (int i = 0; i < n; ++i) q.update(i, i < at_once ? 1.0 : 2.0 + i);
    const int steps = 50 * n;
    for (int step = 0; step < steps; ++step) {
        const int i = q.top();
        ASSERT_EQ(q.top_time(), 1.0) << "step " << step;
        ASSERT_EQ(i, 0) << "step " << step; // ties go by index: the smallest at the instant comes first
        q.update(i, 1.0);                     // zero delay: the same instant again
    }
    EXPECT_GE(q.narrowings(), 1);
    EXPECT_LE(q.narrowings(), steps / (8 * n) + 1);
}

TEST(MdEngineRng, PortableAndUniform) {
    Rng a(2004), b(2004), c(2005);
    bool differs = false;
    double sum = 0;
    for (int k = 0; k < 100000; ++k) {
        const double x = a.uniform();
        ASSERT_EQ(x, b.uniform());
        ASSERT_GE(x, 0.0);
        ASSERT_LT(x, 1.0);
        differs |= x != c.uniform();
        sum += x;
    }
    EXPECT_TRUE(differs);
    // Mean of 1e5 uniforms: 0.5 +- 0.0009 (1 sigma); 5 sigma tolerance.
    EXPECT_NEAR(sum / 100000, 0.5, 0.0046);
    // xoshiro256** from splitmix64(0): the reference first output of this seeding, fixed forever.
    Rng z(0);
    std::uint64_t sm = 0;
    std::uint64_t s0 = splitmix64(sm), s1 = splitmix64(sm);
    (void)s0;
    const std::uint64_t expect = ((s1 * 5) << 7 | (s1 * 5) >> 57) * 9;
    EXPECT_EQ(z.next(), expect);
}

TEST(MdEngineCube, ElasticEnergyAndMomentumConservedOverAMillionCollisions) {
    const EngineConfig c = EngineConfig::cube(256, 0.30, 11);
    Rng rng(11);
    const InitialState s = cube_lattice(c, rng, 1.0);
    Engine<false> e(c);
    e.set_state(s.r, s.v);
    const double E0 = e.kinetic_energy(0.0);
    const Vec3 P0 = e.momentum(0.0);
    while (e.counters().pair_collisions < 1000000) e.run_events(100000);
    const double t = e.now();
    const double E1 = e.kinetic_energy(t);
    const Vec3 P1 = e.momentum(t);
    EXPECT_LT(std::abs(E1 - E0) / E0, 1e-10);
    EXPECT_LT(norm(P1 - P0), 1e-10);
    EXPECT_NEAR(E0, 1.5 * 256, 1e-9); // the lattice start is scaled to T = 1 exactly
    EXPECT_LE(e.counters().deepest_overlap, 1e-10);
    EXPECT_LT(e.deepest_overlap_now(t), 1e-10);
}

TEST(MdEngineCube, CheckingModeRunsCleanAndCountsEvents) {
    EngineConfig c = EngineConfig::cube(500, 0.45, 3);
    c.check = true;
    Rng rng(3);
    const InitialState s = cube_lattice(c, rng, 1.0);
    Engine<false> e(c);
    e.set_state(s.r, s.v);
    EXPECT_EQ(e.run_events(50000), 50000);
    const Counters& k = e.counters();
    EXPECT_EQ(k.events, 50000);
    EXPECT_EQ(k.events, k.pair_collisions + k.cell_crossings + k.stale_events + k.not_approaching);
    EXPECT_GT(k.pair_collisions, 10000);
    EXPECT_NO_THROW(e.check_all(e.now()));
}

TEST(MdEngineCube, ParticlesChangeCellPastAMarginAndNoContactIsMissed) {
    // 500 spheres at nu = 0.45: L = 8.35, 8 cells of 1.044 per side, so a sphere changes cell 0.0196
    // past a face (md/engine.cpp, cell_margin). Contacts must still be found from the 27 neighbouring
    // cells: an all-pairs sweep now and then finds no overlap, and every position stays within the
    // margin of the box, while some spheres are seen inside the margin beyond a periodic face.
    EngineConfig c = EngineConfig::cube(500, 0.45, 5);
    c.check = true; // every event: no overlap with the neighbours, each sphere within its cell and margin
    Rng rng(5);
    const InitialState s = cube_lattice(c, rng, 1.0);
    Engine<false> e(c);
    e.set_state(s.r, s.v);
    const double L = c.lx, w = L / 8, h = 0.45 * (w - 1);
    ASSERT_GT(h, 0.019);
    int in_margin = 0;
    double deepest = 0;
    for (int round = 0; round < 40; ++round) {
        EXPECT_EQ(e.run_events(5000), 5000);
        const double t = e.now();
        std::vector<Vec3> r(500);
        for (int i = 0; i < 500; ++i) {
            const Vec3 ri = e.state_at(i, t).r;
            r[static_cast<std::size_t>(i)] = ri;
            for (double x : {ri.x, ri.y, ri.z}) {
                EXPECT_GE(x, -h - 1e-12);
                EXPECT_LE(x, L + h + 1e-12);
                in_margin += x < 0 || x >= L;
            }
        }
        for (int i = 0; i < 500; ++i)
            for (int j = i + 1; j < 500; ++j) {
                Vec3 d = r[static_cast<std::size_t>(i)] - r[static_cast<std::size_t>(j)];
                d.x -= L * std::round(d.x / L);
                d.y -= L * std::round(d.y / L);
                d.z -= L * std::round(d.z / L);
                deepest = std::max(deepest, 1.0 - norm(d));
            }
    }
    EXPECT_LT(deepest, 1e-10);
    EXPECT_GT(in_margin, 20); // the margin is used, not just allowed
    EXPECT_GT(e.counters().cell_crossings, 10000);
}

TEST(MdEngineBox, ElasticSmoothGrainsUnderGravityConserveEnergy) {
    const CollisionParams elastic{1.0, 0.0, -1.0};
    const EngineConfig c = closed_box(200, 6.0, elastic, elastic);
    const InitialState s = hot_layer<false>(c, 5, 2.0);
    Engine<false> e(c);
    e.set_state(s.r, s.v);
    const double E0 = e.total_energy(0.0);
    const Vec3 P0 = e.momentum(0.0);
    e.run_events(300000);
    const double t = e.now();
    EXPECT_GT(e.counters().plate_collisions, 1000);
    EXPECT_GT(e.counters().wall_collisions, 1000);
    EXPECT_GT(e.counters().pair_collisions, 100000);
    EXPECT_LT(std::abs(e.total_energy(t) - E0) / E0, 1e-10);
    // Gravity and the floor change p_z; the walls change p_x, p_y; nothing is conserved but energy.
    (void)P0;
    EXPECT_LT(e.deepest_overlap_now(t), 1e-9);
}

TEST(MdEngineBox, PerfectlyRoughElasticGrainsConserveEnergyWithSpin) {
    // beta = 1 for every contact (mu huge, beta0 = 1): tangential motion reverses without loss, so
    // translational + rotational + potential energy is conserved while spin is exchanged.
    const CollisionParams rough{1.0, 1e9, 1.0};
    const EngineConfig c = closed_box(150, 6.0, rough, rough);
    const InitialState s = hot_layer<true>(c, 9, 2.0);
    Engine<true> e(c);
    e.set_state(s.r, s.v, s.w);
    const double E0 = e.total_energy(0.0);
    const double R0 = e.rotational_energy(0.0);
    e.run_events(200000);
    const double t = e.now();
    EXPECT_LT(std::abs(e.total_energy(t) - E0) / E0, 1e-10);
    EXPECT_NE(e.rotational_energy(t), R0); // spin really was exchanged
    EXPECT_GT(e.counters().sticking_gg, 0);
}

TEST(MdEngineBox, InelasticEnergyBalanceCloses) {
    // Frictional, inelastic grains on a vibrating plate with sidewalls: E(t) - E(0) must equal the
    // plate's work minus all dissipation to round-off.
    const CollisionParams gg{0.8, 0.5, 0.35}, gw{0.7, 0.3, 0.0};
    EngineConfig c = closed_box(300, 8.0, gg, gw);
    c.amplitude = 0.5;
    c.omega = 2.0 * 3.14159265358979323846 * 0.4;
    c.check = true;
    Rng rng(21);
    const InitialState s = random_layer(c, rng);
    Engine<true> e(c);
    e.set_state(s.r, s.v);
    const double E0 = e.total_energy(0.0);
    e.run_until(4 * c.period());
    const double t = e.now();
    const Counters& k = e.counters();
    const double work = k.plate_work.value(), diss = k.dissipated_gg.value() + k.dissipated_gw.value();
    EXPECT_GT(k.plate_collisions, 1000);
    EXPECT_GT(diss, 0.0);
    EXPECT_LT(std::abs(e.total_energy(t) - E0 - (work - diss)) / (std::abs(work) + diss), 1e-9);
}

TEST(MdEngineInput, BadStatesAreRejectedWithAMessage) {
    const EngineConfig c = EngineConfig::cube(2, 0.01, 1);
    Engine<false> e(c);
    try {
        e.set_state({{1, 1, 1}, {1.5, 1, 1}}, {{0, 0, 0}, {0, 0, 0}});
        FAIL() << "overlap accepted";
    } catch (const std::invalid_argument& err) {
        EXPECT_NE(std::string(err.what()).find("overlap"), std::string::npos);
    }
    EXPECT_THROW(e.set_state({{1, 1, 1}}, {{0, 0, 0}}), std::invalid_argument);
    EXPECT_THROW(e.set_state({{1, 1, 1}, {3, 3, std::nan("")}}, {{0, 0, 0}, {0, 0, 0}}), std::invalid_argument);
    EXPECT_THROW(EngineConfig::cube(10, 0.9, 1), std::invalid_argument);
    EngineConfig tiny = closed_box(1, 5, {}, {});
    tiny.wall_x = false;
    tiny.lx = 2.0;
    EXPECT_THROW(Engine<false>{tiny}, std::invalid_argument);
}

TEST(MdEngineStall, TooManyEventsStopWithAClearMessage) {
    const EngineConfig c = EngineConfig::cube(256, 0.3, 2);
    Rng rng(2);
    const InitialState s = cube_lattice(c, rng);
    Engine<false> e(c);
    e.set_state(s.r, s.v);
    try {
        e.run_until(1e9, 1000);
        FAIL() << "no stall reported";
    } catch (const std::runtime_error& err) {
        const std::string m = err.what();
        EXPECT_NE(m.find("stalled"), std::string::npos) << m;
        EXPECT_NE(m.find("sphere"), std::string::npos) << m;
        EXPECT_NE(m.find("simulated time"), std::string::npos) << m;
    }
}

TEST(MdEngineStall, TheBudgetAllowsWhatTheTcRuleCosts) {
    // Without TC the budget is the fixed per-grain-cycle guard; with TC it is at least two dissipative
    // collisions' worth per tc over the period (a resting bed at Gamma = 1.2 needs about period / tc).
    EngineConfig c;
    c.omega = 2 * 3.14159265358979323846 / 10.0; // period 10
    c.stall_events_per_grain_cycle = 20000;
    c.tc = 0;
    EXPECT_EQ(c.events_budget_per_grain_cycle(), 20000.0);
    c.tc = 1e-4;
    EXPECT_NEAR(c.events_budget_per_grain_cycle(), 2.0 * 10.0 / 1e-4, 1e-6);
    c.tc = 1e-2; // a coarse tc never lowers the guard below the fixed budget
    EXPECT_EQ(c.events_budget_per_grain_cycle(), 20000.0);
}

TEST(MdEngineReorder, RenumberingKeepsTheStateAndThePhysics) {
    const EngineConfig c = EngineConfig::cube(500, 0.4, 4);
    Rng rng(4);
    const InitialState s = cube_lattice(c, rng);
    Engine<false> e(c);
    e.set_state(s.r, s.v);
    e.run_events(20000);
    const double t = e.now();
    const double E = e.kinetic_energy(t);
    const Vec3 P = e.momentum(t);
    e.reorder();
    EXPECT_NEAR(e.kinetic_energy(t), E, 1e-12 * E);
    EXPECT_LT(norm(e.momentum(t) - P), 1e-11);
    e.run_events(20000);
    EXPECT_NEAR(e.kinetic_energy(e.now()), E, 1e-11 * E);
    EXPECT_LT(e.deepest_overlap_now(e.now()), 1e-10);
}
