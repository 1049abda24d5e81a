// The blocking analysis of the MD's error bars: levels, the jackknife on merged blocks, and the pooled
// scale on independent and on correlated (AR(1)) blocks against the closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <vector>

#include "md/blocking.hpp"
#include "md/rng.hpp"
#include "md/sampler.hpp"

using namespace granshock;
using namespace granshock::md;

namespace {

// The mean of a block's sum over its cycles: a linear estimator, like nu.
bool mean_of(double s, int c, double& x) {
    if (c <= 0) return false;
    x = s / c;
    return true;
}

// Standard normal deviates from the engine's own generator (Box-Muller), so the test is the same everywhere.
double normal(Rng& r) {
    const double u = 1.0 - r.uniform(), v = r.uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * 3.14159265358979323846 * v);
}

} // namespace

TEST(MdBlocking, LevelsMergeInPairsWhileEightGroupsRemain) {
    const Blocking b64(64);
    ASSERT_EQ(b64.levels(), 4);
    EXPECT_EQ(b64.groups(0), 64);
    EXPECT_EQ(b64.groups(3), 8);
    EXPECT_EQ(b64.begin(3, 1), 8);
    EXPECT_EQ(b64.begin(3, 8), 64);
    const Blocking b100(100); // 100, 50, 25, 13 (the last group of 4 blocks); 7 groups would be too few
    ASSERT_EQ(b100.levels(), 4);
    EXPECT_EQ(b100.groups(3), 13);
    EXPECT_EQ(b100.begin(3, 12), 96);
    EXPECT_EQ(b100.begin(3, 13), 100);
    EXPECT_EQ(Blocking(10).levels(), 1); // 5 groups of 2 are too few to read anything from
    EXPECT_EQ(Blocking(1).levels(), 1);
    EXPECT_EQ(Blocking(1).groups(0), 1);
    EXPECT_THROW(Blocking(0), std::invalid_argument);
    // Replicas add one level grouped by replica, after the levels of merged blocks.
    const Blocking r4(256, {64, 64, 64, 64});
    ASSERT_EQ(r4.levels(), 7); // 256, 128, 64, 32, 16, 8, replicas
    EXPECT_EQ(r4.replica_level(), 6);
    EXPECT_EQ(r4.groups(6), 4);
    EXPECT_EQ(r4.begin(6, 2), 128);
    EXPECT_EQ(Blocking(64).replica_level(), -1);
    EXPECT_THROW(Blocking(100, {64, 64}), std::invalid_argument);
}

// Replicas that each keep a state of their own (an offset that lasts the whole run, like the frictional
// bed's ordering in the MD): short blocks cannot see it, the replica level does, and from 4 replicas on the
// scale uses it. Offsets of variance 1 and block noise of variance 1, B blocks per replica: level 0 sees a
// block variance of 1 + (K - 1)/K over K B blocks, the replica level a variance of 1 + 1/B over K means,
// so the ratio of the mean variances is (1 + 1/B) B / (2 - 1/K): 5.89^2 for K = 8 at B = 64 (2000
// independent values; 5 %). The pool averages squared ratios value by value, and with 2 replicas (one
// degree of freedom) a value's level-0 error holds the same offsets as its replica error, so the two
// move together and the mean ratio falls below the ratio of means (measured 5.65 against 6.58): 2
// replicas are reported, never used (Blocking::min_replicas).
TEST(MdBlocking, ReplicasThatKeepTheirOwnStateWidenTheErrors) {
    const int B = 64, values = 2000;
    for (int K : {2, 8}) {
        const Blocking bl(K * B, std::vector<int>(static_cast<std::size_t>(K), B));
        ErrorPool pool(bl, PoolShape{values, 1, -1, 0});
        Rng rng(21);
        std::vector<double> x(static_cast<std::size_t>(K * B)), err(static_cast<std::size_t>(bl.levels()));
        std::vector<int> cycles(static_cast<std::size_t>(K * B), 1);
        for (int v = 0; v < values; ++v) {
            for (int r = 0; r < K; ++r) {
                const double offset = normal(rng);
                for (int b = 0; b < B; ++b) x[static_cast<std::size_t>(r * B + b)] = offset + normal(rng);
            }
            bl.estimate(x.data(), cycles.data(), mean_of, err.data());
            pool.add(err.data());
        }
        const double want = std::sqrt((1.0 + 1.0 / B) * B / (2.0 - 1.0 / K));
        if (K == 8) EXPECT_NEAR(pool.between_replicas(), want, 0.05 * want) << pool.describe(bl);
        else EXPECT_GT(pool.between_replicas(), 0.8 * want) << pool.describe(bl);
        // Measured: 128 blocks 1.00, 64: 1.13, 32: 1.34, 16: 1.69, 8: 2.29, replicas 2: 6.58. With 8 replicas
        // the coarsest merged level is the replica grouping itself and agrees.
        if (K == 2) EXPECT_GT(pool.between_replicas(), 2.0 * pool.within_runs());
        else EXPECT_DOUBLE_EQ(pool.within_runs(), pool.between_replicas());
        if (K >= Blocking::min_replicas) EXPECT_EQ(pool.scale(), pool.between_replicas());
        else EXPECT_EQ(pool.scale(), pool.ratio(bl.merged_levels() - 1));
        EXPECT_NE(pool.describe(bl).find(fmt::format("replicas {}: ", K)), std::string::npos) << pool.describe(bl);
    }
}

TEST(MdBlocking, JackknifeOfAMeanIsTheSpreadOfGroupMeans) {
    Rng rng(3);
    const int B = 16;
    std::vector<double> sums(B);
    std::vector<int> cycles(B, 5);
    for (double& s : sums) s = 5.0 * (2.0 + normal(rng));
    const Blocking bl(B, {}, 4); // 16, 8, 4 groups
    std::vector<double> err(static_cast<std::size_t>(bl.levels()));
    const double v = bl.estimate(sums.data(), cycles.data(), mean_of, err.data());
    double total = 0;
    for (double s : sums) total += s;
    EXPECT_DOUBLE_EQ(v, total / (5.0 * B));
    for (int l = 0; l < bl.levels(); ++l) {
        const int G = bl.groups(l), m = B / G;
        double mean = 0, ss = 0;
        std::vector<double> gm(static_cast<std::size_t>(G), 0.0);
        for (int g = 0; g < G; ++g) {
            for (int b = g * m; b < (g + 1) * m; ++b) gm[static_cast<std::size_t>(g)] += sums[static_cast<std::size_t>(b)];
            gm[static_cast<std::size_t>(g)] /= 5.0 * m;
            mean += gm[static_cast<std::size_t>(g)] / G;
        }
        for (double x : gm) ss += (x - mean) * (x - mean);
        EXPECT_NEAR(err[static_cast<std::size_t>(l)], std::sqrt(ss / (G - 1) / G), 1e-13) << "level " << l;
    }
}

TEST(MdBlocking, NoDataGivesZeroAndASingleGroupNoError) {
    const Blocking bl(8, {}, 2);
    std::vector<double> sums(8, 0.0);
    std::vector<int> none(8, 0);
    std::vector<double> err(static_cast<std::size_t>(bl.levels()), -1.0);
    EXPECT_EQ(bl.estimate(sums.data(), none.data(), mean_of, err.data()), 0.0);
    for (double e : err) EXPECT_EQ(e, 0.0);
    std::vector<int> one(8, 0);
    one[3] = 2;
    sums[3] = 1.0;
    // Only block 3 has cycles: no leave-one-out estimate exists without it, one group has data.
    EXPECT_EQ(bl.estimate(sums.data(), one.data(), mean_of, err.data()), 0.5);
    for (double e : err) EXPECT_EQ(e, 0.0);
}

// Many values of one field, each a series of B block means. Independent blocks: the pooled ratio stays
// 1 at every level (its noise, pooled over 4000 values with 8 groups at the coarsest level, is about
// 0.27 / sqrt(4000) = 0.4 %; the tolerance is 1.5 %, and 3 % for the scale, the coarsest level's ratio).
// AR(1) blocks with correlation rho: the variance of a
// mean of m consecutive blocks, relative to independent ones, is the statistical inefficiency
//     s(m) = (1 + rho) / (1 - rho) - 2 rho (1 - rho^m) / (m (1 - rho)^2),
// so the jackknife over groups of m blocks falls short of the truth by sqrt(s(B) / s(m)), and the ratio
// of level l to level 0 is sqrt(s(2^l) / s(1)) with s(1) = 1 (up to the finite-B correction of the
// sample variance, which the expected value below includes; the pool removes the bias of the square root).
double expected_ratio(double rho, int B, int m) {
    // E[jackknife variance over G = B/m groups] for AR(1) group means: (gamma_G(0) - mean of gammas) / G.
    auto gamma_of_sums = [&](int lag) { // covariance of sums of m blocks at a lag of `lag` groups
        double c = 0;
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < m; ++j) c += std::pow(rho, std::abs(lag * m + j - i));
        return c;
    };
    const int G = B / m;
    double var_mean = 0; // variance of the mean of the G group sums
    for (int a = 0; a < G; ++a)
        for (int b = 0; b < G; ++b) var_mean += gamma_of_sums(std::abs(a - b));
    var_mean /= static_cast<double>(G) * G;
    const double e_s2 = (gamma_of_sums(0) - var_mean) * G / (G - 1.0); // E of the sample variance
    return std::sqrt(e_s2 / G) / m; // the root of the expected variance of the mean of blocks
}

TEST(MdBlocking, PooledScaleOnIndependentAndCorrelatedBlocks) {
    const int B = 64, values = 4000;
    const Blocking bl(B);
    std::vector<int> cycles(B, 1);
    for (double rho : {0.0, 0.8}) {
        Rng rng(rho > 0 ? 17 : 5);
        ErrorPool pool(bl, PoolShape{values, 1, -1, 0});
        std::vector<double> x(B), err(static_cast<std::size_t>(bl.levels()));
        for (int v = 0; v < values; ++v) {
            double a = normal(rng);
            for (int b = 0; b < B; ++b) {
                x[static_cast<std::size_t>(b)] = a;
                a = rho * a + std::sqrt(1 - rho * rho) * normal(rng);
            }
            bl.estimate(x.data(), cycles.data(), mean_of, err.data());
            pool.add(err.data());
        }
        // Independent blocks: the ratio of mean variances, to 1.5 %. Correlated ones: a value's level-0
        // error then has few effective degrees of freedom (about 14 of 63 at rho = 0.8), and the mean of
        // squared ratios, which weights every value alike, falls a little below the ratio of mean variances
        // (measured 1.8 % and 3.3 % at the two coarsest levels): 5 % below, 1.5 % above.
        for (int l = 1; l < bl.levels(); ++l) {
            const int m = 1 << l;
            const double want = expected_ratio(rho, B, m) / expected_ratio(rho, B, 1);
            EXPECT_LT(pool.ratio(l), 1.015 * want) << "rho " << rho << " level " << l;
            EXPECT_GT(pool.ratio(l), (rho > 0 ? 0.95 : 0.985) * want) << "rho " << rho << " level " << l;
        }
        if (rho == 0.0) {
            EXPECT_LT(pool.scale(), 1.03);
            EXPECT_TRUE(pool.plateau());
        } else {
            // The truth is sqrt(s(inf)) = 3 times the level-0 error; 8 groups of 8 blocks recover 2.2 of it
            // and the growth has not stopped: the plateau is (rightly) not reached.
            EXPECT_GT(pool.scale(), 2.0);
            EXPECT_FALSE(pool.plateau());
        }
    }
}

// The sampler applies the pooled scale: a layer whose number of grains in a bin drifts from block to block
// (a slow trend that short blocks cannot see) gets its nu errors scaled up, and the stats say so.
TEST(MdBlocking, SamplerScalesErrorsOfASlowlyDriftingLayer) {
    SamplerGrid g;
    g.phases = 2;
    g.bins = 20;
    g.bin_width = 0.5;
    g.blocks = 64;
    g.area = 4.0;
    g.grains = 500;
    Sampler steady(g), drifting(g);
    Rng rng(9);
    for (int b = 0; b < g.blocks; ++b) {
        for (int k = 0; k < g.phases; ++k)
            for (int i = 0; i < g.grains; ++i) {
                const double z = 2.0 + 1.5 * normal(rng);
                const Vec3 r{0, 0, z}, v{0, 0, normal(rng)}, w{};
                steady.add(b, k, r, v, w);
                // The drifting layer rises by 0.5 over the run: block means correlated over all blocks.
                drifting.add(b, k, Vec3{0, 0, z + 0.5 * b / g.blocks}, v, w);
            }
        steady.end_cycle(b);
        drifting.end_cycle(b);
    }
    Profile ps, pd;
    steady.fill(ps);
    drifting.fill(pd);
    // Measured: steady 1.00, 0.97, 0.98, 0.89 (before the bias correction); drifting nu 1.00, 1.08, 1.28,
    // 1.56 and z_cm 1.00, 1.38, 1.94, 2.79.
    EXPECT_LT(ps.stats.at("md_error_scale_nu"), 1.15);
    EXPECT_GT(pd.stats.at("md_error_scale_nu"), 1.4);
    EXPECT_GT(pd.stats.at("md_error_scale_z_cm"), 2.3);
    EXPECT_EQ(pd.stats.at("md_error_plateau"), 0.0);
    // z_cm pools only 2 values (phases), each uncertain by 1/sqrt(2 (8 - 1)) = 27 % at 8 groups: the
    // steady layer's scale is noise, within 2 sigma (19 % pooled) of 1.
    EXPECT_LT(ps.stats.at("md_error_scale_z_cm"), 1.4);
    EXPECT_NE(pd.stats_text.at("md_error_blocking_nu").find("64 blocks: 1.00"), std::string::npos)
        << pd.stats_text.at("md_error_blocking_nu");
}

// The pool is local: a field whose left half has honest errors equal to its level-0 errors and whose
// right half has three times them keeps each half's own ratio, and only the values whose neighbourhood
// (one row and one column either side, rows periodic) spans both halves mix them. A value without a
// level-0 error keeps zero and pools nothing.
TEST(MdBlocking, ErrorsArePooledOverTheNeighbourhoodOnly) {
    const Blocking bl(64, {16, 16, 16, 16}); // 64, 32, 16, 8 blocks, replicas 4: the honest level is the replicas'
    const int R = 4, C = 6;
    ErrorPool pool(bl, PoolShape{R, C, 1, 1});
    ASSERT_EQ(pool.honest_level(), bl.replica_level());
    std::vector<double> err(static_cast<std::size_t>(bl.levels()));
    for (int r = 0; r < R; ++r)
        for (int c = 0; c < C; ++c) {
            const bool none = r == 2 && c == 5;
            std::fill(err.begin(), err.end(), none ? 0.0 : 0.5 * (1 + r));
            err[static_cast<std::size_t>(bl.replica_level())] = none ? 0.0 : 0.5 * (1 + r) * (c < 3 ? 1.0 : 3.0);
            pool.add(err.data());
        }
    EXPECT_THROW(pool.add(err.data()), std::logic_error);
    const std::vector<double> e = pool.errors();
    ASSERT_EQ(e.size(), static_cast<std::size_t>(R * C));
    for (int r = 0; r < R; ++r) {
        const double e0 = 0.5 * (1 + r);
        auto at = [&](int c) { return e[static_cast<std::size_t>(r * C + c)]; };
        EXPECT_NEAR(at(0), e0, 1e-14);
        EXPECT_NEAR(at(1), e0, 1e-14);
        EXPECT_NEAR(at(2), e0 * std::sqrt(11.0 / 3.0), 1e-14); // (1 + 1 + 9) / 3 in each of 3 rows
        // Column 3 sees columns 2-4; column 4 sees 3-5, all of ratio 3 (the value without an error is left out).
        EXPECT_NEAR(at(3), e0 * std::sqrt((3 * 1 + 6 * 9) / 9.0), 1e-14);
        EXPECT_NEAR(at(4), e0 * 3.0, 1e-14);
        if (r == 2) EXPECT_EQ(at(5), 0.0);
        else EXPECT_NEAR(at(5), e0 * 3.0, 1e-14);
    }
    // The whole field's ratio is the root mean square of the 23 values' ratios.
    EXPECT_NEAR(pool.scale(), std::sqrt((12 * 1.0 + 11 * 9.0) / 23), 1e-14);
    EXPECT_EQ(pool.ratio(0), 1.0);
}
