// The pair screen (md/pair_screen.hpp): every instruction-set version keeps exactly the candidates of
// the documented scalar rule, in candidate order, and the engine's trajectories are bitwise the same
// whichever version runs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "md/bytes.hpp"
#include "md/engine.hpp"
#include "md/initial_state.hpp"
#include "md/pair_screen.hpp"
#include "md/rng.hpp"
#include "shock/scene.hpp"

using namespace granshock;
using namespace granshock::md;

namespace {

// The instruction sets this CPU can run (sse2 always).
std::vector<ScreenIsa> available() {
    const ScreenIsa was = pair_screen_isa();
    std::vector<ScreenIsa> out;
    for (ScreenIsa isa : {ScreenIsa::sse2, ScreenIsa::avx2, ScreenIsa::avx512})
        if (force_pair_screen_isa(isa)) out.push_back(isa);
    force_pair_screen_isa(was);
    return out;
}

// Restores the CPU's choice when a test ends.
struct IsaGuard {
    ScreenIsa was = pair_screen_isa();
    ~IsaGuard() { force_pair_screen_isa(was); }
};

// The rule of the header, written out independently.
bool reference_keep(const double* q, const double* ri, const ScreenInput& in, int j) {
    const double dt = in.now - q[3];
    const double dx = ri[0] - (q[0] + q[4] * dt), dy = ri[1] - (q[1] + q[5] * dt),
                 dz = ri[2] - (q[2] + (q[6] - 0.5 * in.g * dt) * dt);
    const double ux = in.vx - q[4], uy = in.vy - q[5], uz = in.vz - (q[6] - in.g * dt);
    const double b = dx * ux + dy * uy + dz * uz;
    const double v2 = ux * ux + uy * uy + uz * uz;
    const double r2m1 = dx * dx + dy * dy + dz * dz - 1.0;
    const double next_j = q[7]; // j's own scheduled event: a pair that comes after it is left to j
    return b < 0 && b * b * (1.0 + 1e-10) >= v2 * r2m1 && r2m1 < -2.0 * b * in.best0 &&
           r2m1 - 1e-14 < -2.0 * b * (next_j - in.now) * (1.0 + 1e-9) && j != in.self;
}

double uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }

} // namespace

TEST(MdPairScreen, EveryIsaKeepsExactlyTheReferenceSetInOrder) {
    IsaGuard guard;
    Rng rng(12345);
    const int np = 300;
    std::vector<double> rec(static_cast<std::size_t>(np) * 8);
    int left_to_partner = 0; // candidates only the partner-event test drops
    for (int trial = 0; trial < 400; ++trial) {
        // Records around a sphere at the origin: positions within 3 diameters, some exactly at
        // contact, velocities of either sign, own times before now; a few NaN records.
        for (int j = 0; j < np; ++j) {
            double* q = &rec[static_cast<std::size_t>(j) * 8];
            for (int k = 0; k < 3; ++k) q[k] = uniform(rng, -1.6, 1.6);
            if (j % 17 == 0) { // exactly at contact along x, at time now
                q[0] = 1.0; q[1] = 0; q[2] = 0;
            }
            q[3] = uniform(rng, 0.0, 1.0);
            for (int k = 4; k < 7; ++k) q[k] = uniform(rng, -2.0, 2.0);
            // The scheduled event (now = 1): none (+inf), at now itself, or soon, on the scale of the
            // contact times, so that the partner-event test keeps some candidates and drops others.
            q[7] = j % 5 == 0 ? std::numeric_limits<double>::infinity() : j % 23 == 1 ? 1.0 : 1.0 + uniform(rng, 0.0, 0.4);
            if (j % 97 == 5) q[4] = std::numeric_limits<double>::quiet_NaN();
        }
        ScreenInput in;
        in.rec = rec.data();
        const int n = 1 + static_cast<int>(rng.uniform() * 60);
        std::vector<int> cand(static_cast<std::size_t>(n) + 16), image(static_cast<std::size_t>(n) + 16, 0);
        double ref[3 * max_images];
        for (double& r : ref) r = uniform(rng, -0.3, 0.3);
        in.one_image = trial % 3 == 0;
        in.self = static_cast<int>(rng.uniform() * np);
        for (int k = 0; k < n; ++k) {
            cand[static_cast<std::size_t>(k)] = k % 11 == 3 ? in.self : static_cast<int>(rng.uniform() * np);
            image[static_cast<std::size_t>(k)] = in.one_image ? 0 : static_cast<int>(rng.uniform() * max_images);
        }
        for (int k = n; k < n + 16; ++k) cand[static_cast<std::size_t>(k)] = in.self;
        in.cand = cand.data();
        in.image = image.data();
        in.n = static_cast<std::size_t>(n);
        in.ref = ref;
        in.vx = uniform(rng, -2, 2);
        in.vy = uniform(rng, -2, 2);
        in.vz = uniform(rng, -2, 2);
        in.now = 1.0;
        in.g = trial % 2 ? 1.0 : 0.0;
        in.best0 = trial % 5 == 0 ? std::numeric_limits<double>::infinity() : uniform(rng, 0.0, 0.5);
        std::vector<int> want_j, want_s;
        for (int k = 0; k < n; ++k) {
            const int j = cand[static_cast<std::size_t>(k)], s = image[static_cast<std::size_t>(k)];
            double* q = &rec[static_cast<std::size_t>(j) * 8];
            if (reference_keep(q, ref + 3 * s, in, j)) {
                want_j.push_back(j);
                want_s.push_back(s);
            } else {
                const double next_j = q[7];
                q[7] = std::numeric_limits<double>::infinity();
                left_to_partner += reference_keep(q, ref + 3 * s, in, j);
                q[7] = next_j;
            }
        }
        for (ScreenIsa isa : available()) {
            ASSERT_TRUE(force_pair_screen_isa(isa));
            std::vector<int> oj(static_cast<std::size_t>(n) + 16), os(static_cast<std::size_t>(n) + 16);
            const std::size_t kept = pair_screen()(in, oj.data(), os.data());
            ASSERT_EQ(kept, want_j.size()) << pair_screen_isa_name() << " trial " << trial;
            for (std::size_t k = 0; k < kept; ++k) {
                EXPECT_EQ(oj[k], want_j[k]) << pair_screen_isa_name() << " trial " << trial;
                EXPECT_EQ(os[k], want_s[k]) << pair_screen_isa_name() << " trial " << trial;
            }
        }
    }
    EXPECT_GT(left_to_partner, 50); // the partner-event test is exercised
}

namespace {

// The complete engine state after a run, bit for bit.
template <bool F>
std::string run_and_save(const EngineConfig& cfg, const InitialState& init, int cycles, long long events) {
    Engine<F> e(cfg);
    e.set_state(init.r, init.v, init.w);
    if (cfg.plate) {
        const double T = cfg.period();
        for (int c = 0; c < cycles; ++c) {
            e.reorder();
            e.run_until(T);
            e.rebase(T);
        }
    } else {
        e.run_events(events);
    }
    ByteWriter w;
    e.save_state(w);
    return w.bytes();
}

} // namespace

TEST(MdPairScreen, TrajectoriesAreBitwiseTheSameWithEveryIsa) {
    IsaGuard guard;
    // A periodic cube (interior and edge cells, periodic images) and a small frictional layer on the
    // plate (the open top and the plate's bottom layer), with checking on.
    EngineConfig cube = EngineConfig::cube(1500, 0.45, 7);
    cube.check = true;
    Rng r1(cube.seed);
    const InitialState c0 = cube_lattice(cube, r1, 1.0);
    const Scene s = load_scene("shock-frictional", {{"grains.count", "300"}, {"box.lx", "8"}, {"box.ly", "8"}});
    EngineConfig layer = EngineConfig::from_scene(s);
    layer.check = true;
    Rng r2(layer.seed);
    const InitialState l0 = random_layer(layer, r2);
    std::string cube_ref, layer_ref;
    for (ScreenIsa isa : available()) {
        ASSERT_TRUE(force_pair_screen_isa(isa));
        const std::string a = run_and_save<false>(cube, c0, 0, 60000);
        const std::string b = run_and_save<true>(layer, l0, 2, 0);
        if (cube_ref.empty()) {
            cube_ref = a;
            layer_ref = b;
            continue;
        }
        EXPECT_TRUE(a == cube_ref) << pair_screen_isa_name() << ": cube trajectory differs from sse2";
        EXPECT_TRUE(b == layer_ref) << pair_screen_isa_name() << ": layer trajectory differs from sse2";
    }
}

TEST(MdPairScreen, ReportsAndForcesIsas) {
    IsaGuard guard;
    EXPECT_TRUE(force_pair_screen_isa(ScreenIsa::sse2));
    EXPECT_EQ(pair_screen_isa(), ScreenIsa::sse2);
    EXPECT_EQ(std::string(pair_screen_isa_name()), "sse2");
    EXPECT_EQ(pair_screen(), &pair_screen_sse2);
}

TEST(MdPairScreen, IsolatedSpheresWithNoCandidatesArePredicted) {
    // A very dilute cube: most spheres have no neighbour in their 27 cells from the first prediction
    // on (the screen then gets no candidates at all).
    EngineConfig cfg = EngineConfig::cube(8, 0.001, 3);
    cfg.check = true;
    Rng rng(cfg.seed);
    const InitialState init = cube_lattice(cfg, rng, 1.0);
    Engine<false> e(cfg);
    e.set_state(init.r, init.v);
    const double k0 = e.kinetic_energy(0.0);
    EXPECT_EQ(e.run_events(2000), 2000);
    EXPECT_GT(e.counters().cell_crossings, 1000);
    EXPECT_NEAR(e.kinetic_energy(e.now()), k0, 1e-12 * k0); // elastic: collisions keep the energy
}
