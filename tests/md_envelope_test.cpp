// The envelope (docs/physics.md, "Patterns"): the surface rule on constructed volume-fraction profiles,
// the envelope of constructed layers to round-off, the record's checkpoint round trip, and in the MD: one
// record per averaged cycle, plausible heights, and the dynamics untouched by the extra stop.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "md/envelope.hpp"
#include "md/simulation.hpp"
#include "shock/errors.hpp"
#include "shock/scene.hpp"

namespace granshock::md {
namespace {

// Stands in for the engine: record() only needs for_each_at.
struct Layer {
    struct State { Vec3 r; };
    std::vector<Vec3> r;
    template <class F>
    void for_each_at(double, F&& f) const {
        for (std::size_t i = 0; i < r.size(); ++i) f(static_cast<int>(i), State{r[i]});
    }
};

EnvelopeGrid grid(int nx, int ny, double lx, double ly) {
    EnvelopeGrid g;
    g.nx = nx;
    g.ny = ny;
    g.lx = lx;
    g.ly = ly;
    g.nodes = 161; // z up to 40
    return g;
}

// A simple cubic stack of k(ix) grains on every lattice site (ix + 1/2, iy + 1/2) of an lx x ly box.
Layer stacks(int lx, int ly, const std::vector<int>& k) {
    Layer L;
    for (int i = 0; i < lx; ++i)
        for (int j = 0; j < ly; ++j)
            for (int n = 0; n < k[static_cast<std::size_t>(i)]; ++n) L.r.push_back({i + 0.5, j + 0.5, 0.5 + n});
    return L;
}

// Inside a simple cubic stack the unit tents add up to one, so nu = pi/6; above the top centre z_t it falls
// linearly to 0 at z_t + 1, and crosses 0.2 at z_t + 1 - 0.2 (6 / pi): h = k + 1/2 - 1.2 / pi.
double stack_height(int k) { return k + 0.5 - 1.2 / std::numbers::pi; }

TEST(Envelope, SurfaceRuleOnConstructedProfiles) {
    const double dz = 0.25;
    const std::vector<double> a = {0.6, 0.6, 0.6, 0.4, 0.1, 0.0, 0.0};
    EXPECT_NEAR(EnvelopeRecorder::surface(a.data(), 7, dz, 0.2), 0.75 + 0.25 * (0.2 / 0.3), 1e-15);
    // A dense stretch above a gap (a detached cloud, saltating grains) is not the layer.
    const std::vector<double> b = {0.6, 0.5, 0.05, 0.0, 0.5, 0.5, 0.0};
    EXPECT_NEAR(EnvelopeRecorder::surface(b.data(), 7, dz, 0.2), 0.25 + 0.25 * (0.3 / 0.45), 1e-15);
    // The layer's lowest dense stretch may start above the plate (a region still in flight).
    const std::vector<double> c = {0.0, 0.1, 0.5, 0.5, 0.0};
    EXPECT_NEAR(EnvelopeRecorder::surface(c.data(), 5, dz, 0.2), 0.75 + 0.25 * (0.3 / 0.5), 1e-15);
    const std::vector<double> none = {0.0, 0.1, 0.19, 0.0};
    EXPECT_EQ(EnvelopeRecorder::surface(none.data(), 4, dz, 0.2), 0.0);
    const std::vector<double> full = {0.5, 0.5, 0.5};
    EXPECT_EQ(EnvelopeRecorder::surface(full.data(), 3, dz, 0.2), 0.5);
}

TEST(Envelope, ConstructedStacksGiveTheirHeightsToRoundOff) {
    // 2D: a 24 x 24 box (columns of 1 sigma both ways), heights varying along x with wavelength 8.
    std::vector<int> k(24);
    for (int i = 0; i < 24; ++i) k[static_cast<std::size_t>(i)] = 6 + static_cast<int>(std::lround(2 * std::cos(2 * std::numbers::pi * i / 8)));
    Layer L = stacks(24, 24, k);
    EnvelopeRecorder rec(grid(24, 24, 24, 24), static_cast<int>(L.r.size()), 3, 2);
    EXPECT_FALSE(rec.records(2));
    EXPECT_TRUE(rec.records(3));
    rec.record(3, L, 0.0);
    // A saltating grain high above one column changes nothing.
    L.r.push_back({4.5, 7.5, 30.0});
    EnvelopeRecorder rec2(grid(24, 24, 24, 24), static_cast<int>(L.r.size()), 0, 1);
    rec2.record(0, L, 0.0);
    for (const auto* r : {&rec, &rec2}) {
        const EnvelopeSeries s = r->series();
        ASSERT_EQ(s.cycles, 1);
        for (int i = 0; i < 24; ++i)
            for (int j = 0; j < 24; ++j) EXPECT_NEAR(s.h[static_cast<std::size_t>(i * 24 + j)], stack_height(k[static_cast<std::size_t>(i)]), 1e-6);
        const PatternAnalysis a = analyse_pattern(s);
        EXPECT_EQ(a.kind, PatternKind::stripes);
        EXPECT_NEAR(a.wavelength, 8.0, 1e-12);
    }
    EXPECT_EQ(rec.empty_columns(), 0);
    EXPECT_THROW(rec.record(5, L, 0.0), std::logic_error); // out of order
}

TEST(Envelope, QuasiTwoDimensionalBoxesHaveOneColumnAcross) {
    Scene s = load_scene("pattern-quasi2d-frictional");
    const EnvelopeGrid g = envelope_grid(s);
    EXPECT_EQ(g.nx, 200);
    EXPECT_EQ(g.ny, 1);
    EXPECT_GE(g.nodes * g.dz, s.sampling.z_max);
    EXPECT_EQ(envelope_grid(load_scene("pattern-square-frictional")).ny, 100);
    // A 40 x 10 strip of stacks: one column across y, the same heights.
    std::vector<int> k(40);
    for (int i = 0; i < 40; ++i) k[static_cast<std::size_t>(i)] = i < 20 ? 5 : 7;
    const Layer L = stacks(40, 10, k);
    EnvelopeRecorder rec(grid(40, 1, 40, 10), static_cast<int>(L.r.size()), 0, 1);
    rec.record(0, L, 0.0);
    const EnvelopeSeries e = rec.series();
    for (int i = 0; i < 40; ++i) {
        // At the step the cloud-in-cell weights mix the two heights in the columns beside it (one each side).
        if (i == 0 || i == 19 || i == 20 || i == 39) continue;
        EXPECT_NEAR(e.h[static_cast<std::size_t>(i)], stack_height(k[static_cast<std::size_t>(i)]), 1e-6) << i;
    }
}

TEST(Envelope, TheRecordSurvivesACheckpointAndAForeignOneIsRefused) {
    const Layer L = stacks(8, 8, std::vector<int>(8, 4));
    EnvelopeRecorder a(grid(8, 8, 8, 8), static_cast<int>(L.r.size()), 0, 3);
    a.record(0, L, 0.0);
    a.record(1, L, 0.0);
    ByteWriter w;
    a.save(w);
    EnvelopeRecorder b(grid(8, 8, 8, 8), static_cast<int>(L.r.size()), 0, 3);
    ByteReader r(w.bytes());
    b.load(r);
    EXPECT_EQ(b.recorded(), 2);
    EXPECT_EQ(b.series().h, a.series().h);
    b.record(2, L, 0.0); // continues where it stopped
    EnvelopeRecorder small(grid(4, 4, 8, 8), static_cast<int>(L.r.size()), 0, 3);
    ByteReader r2(w.bytes());
    EXPECT_THROW(small.load(r2), std::runtime_error);
}

// A small quasi-2D layer: 600 grains in 60 x 5.
Scene small_scene() {
    return load_scene("pattern-quasi2d-frictional", {{"grains.count", "600"}, {"box.lx", "60"}, {"box.ly", "5"},
                                                     {"sampling.transient_cycles", "2"}, {"sampling.cycles", "3"}});
}

TEST(Envelope, TheMdRecordsEveryAveragedCycleWithoutChangingTheRun) {
    const Scene s = small_scene();
    EnvelopeRecorder rec(envelope_grid(s), s.grains, s.sampling.transient_cycles, s.sampling.cycles);
    const Profile with = simulate_with_envelope(s, {}, rec);
    const Profile without = simulate(s, {});
    ASSERT_EQ(rec.recorded(), 3);
    // The extra stop reads the state and changes nothing: the same profile, bit for bit.
    EXPECT_EQ(with.nu.v, without.nu.v);
    EXPECT_EQ(with.T.v, without.T.v);
    EXPECT_EQ(with.stats.at("events"), without.stats.at("events"));
    // Heights: a layer of depth H = 2 sigma on a plate at its mean position A sits between A and A + H + a few.
    const double A = s.drive.amplitude, H = s.depth();
    double mean = 0;
    const EnvelopeSeries e = rec.series();
    for (double h : e.h) {
        EXPECT_GT(h, 0.0);
        EXPECT_LT(h, s.sampling.z_max);
        mean += h / static_cast<double>(e.h.size());
    }
    EXPECT_GT(mean, A + 0.5 * H);
    EXPECT_LT(mean, A + H + 6.0);
    EXPECT_LT(rec.work_bytes_per_particle(), 40.0);
}

} // namespace
} // namespace granshock::md
