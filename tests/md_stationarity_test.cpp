// The stationarity verdict (md/stationarity.hpp): MSER and the trend statistic on hand-made series
// (exact values), their false-alarm and detection rates on synthetic noise (tolerances from the binomial
// spread of the counts), and the /stats entries add_stationarity writes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "md/rng.hpp"
#include "md/stationarity.hpp"

using namespace granshock;
using namespace granshock::md;

namespace {

// Standard normal deviates by Box-Muller from the project's generator (deterministic across platforms).
std::vector<double> white_noise(std::uint64_t seed, std::size_t n) {
    Rng rng(seed);
    std::vector<double> x(n);
    for (auto& v : x) {
        const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
        v = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    }
    return x;
}

} // namespace

TEST(MdStationarity, MserCutsAnInitialOutlierAndKeepsAFlatSeries) {
    std::vector<double> x(10, 0.0);
    x[0] = 10;
    EXPECT_EQ(mser_truncation(x), 1u); // d = 1 leaves zero spread
    EXPECT_EQ(mser_truncation(std::vector<double>(10, 3.0)), 0u); // ties keep everything
    EXPECT_EQ(mser_truncation({}), 0u);
    // A layer that sat 2 sigma higher for its first 40 of 100 cycles, on a level far above the noise (as
    // collision counts are): MSER cuts the 40 (past n/4, the verdict's limit).
    std::vector<double> y = white_noise(3, 100);
    for (std::size_t i = 0; i < y.size(); ++i) y[i] += (i < 40 ? 2.0 : 0.0) + 1e6;
    const std::size_t d = mser_truncation(y);
    EXPECT_GT(d, 25u);
    EXPECT_LE(d, 45u);
    // A decaying transient (5 sigma, 1/e in 4 cycles) is cut, within the first quarter.
    std::vector<double> q = white_noise(3, 100);
    for (std::size_t i = 0; i < q.size(); ++i) q[i] += 5.0 * std::exp(-static_cast<double>(i) / 4.0);
    EXPECT_GT(mser_truncation(q), 0u);
    EXPECT_LE(mser_truncation(q), 25u);
}

TEST(MdStationarity, TrendStatisticByHand) {
    // Four blocks of one value: slope 0.9, residuals 0.1, 0.2, -0.7, 0.4, SE = sqrt(0.7 / 2 / 5).
    EXPECT_NEAR(trend_t({0, 1, 1, 3}, 4), 0.9 / std::sqrt(0.07), 1e-12);
    // Blocks of two: the block means are those values again, at the blocks' mean times.
    EXPECT_NEAR(trend_t({0, 0, 1, 1, 1, 1, 3, 3}, 4), 0.9 / std::sqrt(0.07), 1e-12);
    EXPECT_EQ(trend_t({2, 2, 2, 2, 2, 2}, 3), 0.0);
    EXPECT_EQ(trend_t({0, 1, 2, 3, 4, 5}, 3), std::numeric_limits<double>::infinity());
    EXPECT_THROW(trend_t({1, 2}, 3), std::invalid_argument);
}

// Over 400 independent white-noise series of 64 cycles the trend test at its 1 % point flags about 4
// (binomial: P(more than 12) < 1e-4), and a drift of 0.06 sigma per cycle (t ~ 9 on average) is found in
// nearly all; MSER cuts more than a quarter of about 1 % of noise series (a NumPy transcription on 2000
// series: 1.0 %), so again at most 12 of 400.
TEST(MdStationarity, FalseAlarmsAndDetectionOnNoise) {
    int trend_alarms = 0, mser_alarms = 0, detected = 0;
    const int runs = 400;
    for (int r = 0; r < runs; ++r) {
        std::vector<double> x = white_noise(1000 + r, 64);
        trend_alarms += std::abs(trend_t(x, trend_blocks)) > trend_t_limit;
        mser_alarms += static_cast<double>(mser_truncation(x)) > mser_fraction_limit * 64;
        for (std::size_t i = 0; i < x.size(); ++i) x[i] += 0.06 * static_cast<double>(i);
        detected += std::abs(trend_t(x, trend_blocks)) > trend_t_limit;
    }
    EXPECT_LE(trend_alarms, 12);
    EXPECT_GE(detected, runs * 9 / 10);
    EXPECT_LE(mser_alarms, 12);
    RecordProperty("trend_alarms", trend_alarms);
    RecordProperty("mser_alarms", mser_alarms);
    RecordProperty("detected", detected);
}

namespace {

// A profile with series of K replicas over 4 transient and n averaged cycles: z_cm and the collisions
// are noise around a level, plus `drift` per cycle in z_cm.
Profile with_series(std::size_t n, double drift) {
    Profile p;
    const std::size_t K = 2, Ct = 4, C = Ct + n;
    p.series_first_averaged_cycle = static_cast<int>(Ct);
    for (const char* name : {"z_cm", "collisions_gg"}) p.series[name] = CycleSeries{Field2(K, C), "", ""};
    for (std::size_t k = 0; k < K; ++k) {
        const std::vector<double> a = white_noise(7 + k, C), b = white_noise(70 + k, C);
        for (std::size_t c = 0; c < C; ++c) {
            p.series["z_cm"].v(k, c) = 20 + 0.3 * a[c] + drift * static_cast<double>(c) + (c < Ct ? 5.0 : 0.0);
            p.series["collisions_gg"].v(k, c) = 400000 + 3000 * b[c];
        }
    }
    return p;
}

} // namespace

TEST(MdStationarity, StatsSayStationaryWithTheEvidence) {
    Profile flat = with_series(64, 0.0);
    add_stationarity(flat, 1000);
    EXPECT_EQ(flat.stats.at("stationary"), 1);
    const std::string& ev = flat.stats_text.at("stationarity_evidence");
    EXPECT_NE(ev.find("z_cm at phase 0: MSER truncation"), std::string::npos) << ev;
    EXPECT_NE(ev.find("grain-grain collisions per grain"), std::string::npos) << ev;
    EXPECT_NE(ev.find("of 64 averaged cycles"), std::string::npos) << ev; // the transient cycles are not tested
    EXPECT_LE(std::abs(flat.stats.at("stationarity_trend_t_z_cm")), trend_t_limit);
    EXPECT_LE(flat.stats.at("stationarity_mser_collision_rate_gg"), 16);

    Profile rising = with_series(64, 0.05); // 0.05 sigma/cycle of a 0.3 sigma noise, over two replicas
    add_stationarity(rising, 1000);
    EXPECT_EQ(rising.stats.at("stationary"), 0);
    EXPECT_GT(rising.stats.at("stationarity_trend_t_z_cm"), trend_t_limit);
    EXPECT_NE(rising.stats_text.at("stationarity_evidence").find("a trend"), std::string::npos);

    Profile short_run = with_series(10, 0.0);
    add_stationarity(short_run, 1000);
    EXPECT_EQ(short_run.stats.at("stationary"), 0);
    EXPECT_NE(short_run.stats_text.at("stationarity_evidence").find("not tested: 10 averaged cycles"), std::string::npos);

    Profile none;
    add_stationarity(none, 1000);
    EXPECT_EQ(none.stats.count("stationary"), 0u);
}
