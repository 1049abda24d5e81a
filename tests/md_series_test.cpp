// The per-cycle series (md/series.hpp): the phase-0 snapshot on hand-made states (exact values), the
// bit-exact save/load and merge of the series, and on a tiny scene the series' consistency with the
// run's counters and averaged profile (collision counts sum to the run's totals exactly; z_cm, energies
// and the plate impulse of the averaged cycles average to the profile's values to round-off).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "md/bytes.hpp"
#include "md/engine_config.hpp"
#include "md/series.hpp"
#include "md/simulation.hpp"
#include "shock/scene.hpp"

using namespace granshock;
using namespace granshock::md;

namespace {

constexpr double pi = 3.14159265358979323846;

// Volume of a unit-diameter sphere below the height u above its centre (|u| <= 1/2), by hand.
double cap_below(double u) { return pi * (0.25 * (u + 0.5) - (u * u * u + 0.125) / 3.0); }

} // namespace

TEST(MdSeriesSnapshot, MeansPerGrainAtPhaseZero) {
    PhaseZeroSnapshot snap(0.0, 4.0);
    snap.add({0.5, 0.5, 0.5}, {1, 0, 0}, {0, 0, 2});
    snap.add({1.5, 0.5, 2.5}, {0, 2, 2}, {0, 0, 0});
    CycleReading r;
    snap.read(r);
    EXPECT_EQ(r.z_cm, 1.5);
    EXPECT_EQ(r.kinetic_energy, (0.5 * 1 + 0.5 * 8) / 2);
    EXPECT_EQ(r.rotational_energy, 0.5 * 0.1 * 4 / 2);
}

TEST(MdSeriesSnapshot, SlabFractionSlicesSpheresOverTheQuarterGrid) {
    // A full layer touching the plate fills the lowest slab [0, 1] with whole spheres: 4 spheres in an
    // area of 4 give pi / 6; a second, sparser layer above does not change the maximum.
    PhaseZeroSnapshot layer(0.0, 4.0);
    for (double x : {0.5, 1.5})
        for (double y : {0.5, 1.5}) layer.add({x, y, 0.5}, {}, {});
    layer.add({0.5, 0.5, 2.0}, {}, {});
    CycleReading a;
    layer.read(a);
    EXPECT_NEAR(a.slab_fraction_max, pi / 6, 1e-15);

    // One sphere spanning [0.1, 1.1] (area 1): no slab on the grid holds it whole. Slab [0, 1] holds all
    // but its top cap (the volume below u = 0.4), slab [0.25, 1.25] all but its bottom cap (u < -0.35).
    PhaseZeroSnapshot one(0.0, 1.0);
    one.add({0, 0, 0.6}, {}, {});
    CycleReading b;
    one.read(b);
    const double expect = std::max(cap_below(0.4), pi / 6 - cap_below(-0.35));
    EXPECT_NEAR(b.slab_fraction_max, expect, 1e-15);
    EXPECT_NEAR(expect, pi * 0.162, 1e-15);

    // The grid starts at the plate's height: the same sphere on a plate raised to 0.1 rests on the plate
    // and fills the plate's lowest slab.
    PhaseZeroSnapshot raised(0.1, 1.0);
    raised.add({0, 0, 0.6}, {}, {});
    CycleReading c;
    raised.read(c);
    EXPECT_NEAR(c.slab_fraction_max, pi / 6, 1e-15);
}

TEST(MdSeries, SaveLoadIsBitExactAndFillStacksReplicas) {
    Series a;
    for (int c = 0; c < 3; ++c) {
        CycleReading r;
        r.collisions_gg = 100 + c;
        r.z_cm = 1.0 / 3.0 + c;
        r.slab_fraction_max = 0.1 * c;
        a.add(r);
    }
    ByteWriter w;
    a.save(w);
    const std::string bytes = w.take();
    Series b;
    ByteReader rd(bytes);
    b.load(rd);
    EXPECT_EQ(rd.left(), 0u);
    ASSERT_EQ(b.cycles(), 3u);
    EXPECT_EQ(b.rows()[1].z_cm, a.rows()[1].z_cm);
    ByteWriter w2;
    b.save(w2);
    EXPECT_EQ(w2.bytes(), bytes);

    Series truncated;
    ByteReader short_rd(bytes.data(), bytes.size() - 1);
    EXPECT_THROW(truncated.load(short_rd), std::runtime_error);

    Profile p;
    Series::fill({&a, &b}, 1, p);
    EXPECT_EQ(p.series_first_averaged_cycle, 1);
    ASSERT_EQ(p.series.size(), Series::quantities().size());
    const CycleSeries& gg = p.series.at("collisions_gg");
    EXPECT_EQ(gg.v.P, 2u);
    EXPECT_EQ(gg.v.Z, 3u);
    EXPECT_EQ(gg.v(1, 2), 102);
    EXPECT_EQ(gg.units, "1");
    EXPECT_FALSE(gg.long_name.empty());

    Series shorter;
    shorter.add(CycleReading{});
    EXPECT_THROW(Series::fill({&a, &shorter}, 1, p), std::invalid_argument);
}

namespace {

double sum_over(const CycleSeries& s, std::size_t first) {
    double t = 0;
    for (std::size_t k = 0; k < s.v.P; ++k)
        for (std::size_t c = first; c < s.v.Z; ++c) t += s.v(k, c);
    return t;
}

} // namespace

class MdSeriesRun : public ::testing::TestWithParam<std::string> {};

TEST_P(MdSeriesRun, AgreesWithTheRunsCountersAndAveragedProfile) {
    const Scene s = load_scene(GetParam(), {{"grains.count", "300"}, {"box.lx", "6"}, {"box.ly", "6"},
                                            {"sampling.cycles", "3"}, {"sampling.transient_cycles", "2"},
                                            {"md.blocks", "3"}, {"sampling.phases", "8"}, {"md.seed", "7"}});
    const int K = 2, Ct = 2, C = 3, N = 300;
    const Profile p = simulate_replicas(s, RunControl{}, 0, K);
    ASSERT_EQ(p.series.size(), Series::quantities().size());
    EXPECT_EQ(p.series_first_averaged_cycle, Ct);
    for (const auto& [name, cs] : p.series) {
        EXPECT_EQ(cs.v.P, static_cast<std::size_t>(K)) << name;
        EXPECT_EQ(cs.v.Z, static_cast<std::size_t>(Ct + C)) << name;
    }
    const auto& gg = p.series.at("collisions_gg");
    const auto& gp = p.series.at("collisions_gp");
    const auto& gw = p.series.at("collisions_gw");
    // Counts: every collision of the run is in exactly one cycle of one replica.
    EXPECT_EQ(sum_over(gg, 0) + sum_over(gp, 0) + sum_over(gw, 0), p.stats.at("collisions"));
    const double NC = static_cast<double>(N) * C * K;
    EXPECT_NEAR(2 * sum_over(gg, Ct) / NC, p.stats.at("collisions_per_grain_per_cycle_gg"), 1e-13);
    EXPECT_NEAR(sum_over(gp, Ct) / NC, p.stats.at("collisions_per_grain_per_cycle_gp"), 1e-13);
    EXPECT_GT(sum_over(gg, 0), 0);
    // The replicas differ (independent seeds): their rows are not copies.
    EXPECT_NE(gg.v(0, Ct), gg.v(1, Ct));

    // Phase-0 snapshot of the averaged cycles = the profile's phase-0 values (same grains, same instant).
    const double area = s.lx * s.ly;
    EXPECT_NEAR(sum_over(p.series.at("z_cm"), Ct) / (C * K), p.z_cm[0], 1e-12 * p.z_cm[0]);
    EXPECT_NEAR(sum_over(p.series.at("kinetic_energy"), Ct) / (C * K) * N / area, p.kinetic_energy[0],
                1e-12 * p.kinetic_energy[0]);
    if (!p.rotational_energy.empty())
        EXPECT_NEAR(sum_over(p.series.at("rotational_energy"), Ct) / (C * K) * N / area, p.rotational_energy[0],
                    1e-12 * p.rotational_energy[0]);
    else
        EXPECT_EQ(sum_over(p.series.at("rotational_energy"), 0), 0);

    // The plate's impulse over the averaged cycles = the plate pressure integrated over the cycle.
    const double period = EngineConfig::from_scene(s).period();
    const double F = static_cast<double>(p.plate_pressure.size());
    const double from_pressure = std::accumulate(p.plate_pressure.begin(), p.plate_pressure.end(), 0.0) * (period / F) * area;
    const double from_series = sum_over(p.series.at("plate_impulse"), Ct) * N / (C * K);
    EXPECT_NEAR(from_series, from_pressure, 1e-11 * from_pressure);

    // The order parameter is a volume fraction: positive, below close packing.
    const auto& slab = p.series.at("slab_fraction_max");
    for (double v : slab.v.v) {
        EXPECT_GT(v, 0);
        EXPECT_LT(v, 1.0);
    }
}

INSTANTIATE_TEST_SUITE_P(Paths, MdSeriesRun, ::testing::Values("shock-frictionless", "shock-frictional"));
