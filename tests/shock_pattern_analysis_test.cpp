// The pattern analysis (docs/physics.md, "Patterns"): the transform against the direct sum, Parseval, a
// single cosine's amplitude and wavelength to round-off, and the classification and period of synthetic
// envelopes with noise at several orientations and wavelengths commensurate with the box.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "shock/fourier.hpp"
#include "shock/pattern_analysis.hpp"

namespace granshock {
namespace {

constexpr double pi = std::numbers::pi;

struct Wave {
    int m, n;                // signed wavenumber indices: k = 2 pi (m / lx, n / ly)
    double amplitude, phase;
};

// One envelope: mean height 5, the waves, and Gaussian noise of rms `noise` per column.
std::vector<double> layer(int nx, int ny, double lx, double ly, const std::vector<Wave>& waves, double noise,
                          std::mt19937_64& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<double> h(static_cast<std::size_t>(nx * ny));
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) {
            const double x = (i + 0.5) * lx / nx, y = (j + 0.5) * ly / ny;
            double v = 5.0;
            for (const auto& w : waves) v += w.amplitude * std::cos(2 * pi * (w.m * x / lx + w.n * y / ly) + w.phase);
            h[static_cast<std::size_t>(i * ny + j)] = v + (noise > 0 ? noise * g(rng) : 0.0);
        }
    return h;
}

// `cycles` envelopes of the same waves, each cycle's amplitudes multiplied by sign(c) (f/2: (-1)^c).
EnvelopeSeries series(int nx, int ny, double lx, double ly, const std::vector<Wave>& waves, double noise, int cycles,
                      std::uint64_t seed, double (*sign)(int) = [](int) { return 1.0; }) {
    std::mt19937_64 rng(seed);
    EnvelopeSeries s;
    s.nx = nx;
    s.ny = ny;
    s.lx = lx;
    s.ly = ly;
    s.cycles = cycles;
    for (int c = 0; c < cycles; ++c) {
        std::vector<Wave> wc = waves;
        for (auto& w : wc) w.amplitude *= sign(c);
        const auto h = layer(nx, ny, lx, ly, wc, noise, rng);
        s.h.insert(s.h.end(), h.begin(), h.end());
    }
    return s;
}

TEST(Fourier, MatchesTheDirectSumForAnyLength) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t n : {1u, 2u, 3u, 7u, 12u, 30u, 64u, 97u, 200u}) {
        std::vector<std::complex<double>> x(2 * n), X(n);
        for (auto& v : x) v = {u(rng), u(rng)};
        const Dft f(n);
        f.forward(x.data(), 2, X.data()); // every second value: the stride is honoured
        for (std::size_t k = 0; k < n; ++k) {
            std::complex<double> ref = 0;
            for (std::size_t j = 0; j < n; ++j) ref += x[2 * j] * std::polar(1.0, -2 * pi * static_cast<double>((j * k) % n) / n);
            EXPECT_NEAR(std::abs(X[k] - ref), 0.0, 1e-12 * static_cast<double>(n)) << "n = " << n << ", k = " << k;
        }
    }
    EXPECT_THROW(Dft(0), std::invalid_argument);
}

TEST(Fourier, ParsevalTheSpectrumSumsToTheVariance) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 3);
    for (auto [nx, ny] : {std::pair{24, 18}, std::pair{50, 1}, std::pair{1, 7}, std::pair{35, 35}}) {
        std::vector<double> h(static_cast<std::size_t>(nx * ny));
        double mean = 0, var = 0;
        for (auto& v : h) mean += (v = u(rng));
        mean /= h.size();
        for (double v : h) var += (v - mean) * (v - mean);
        var /= h.size();
        const Dft fx(nx), fy(ny);
        std::vector<std::complex<double>> work;
        PowerSpectrum sp;
        power_spectrum(h.data(), fx, fy, 10.0, 20.0, work, sp);
        double sum = 0;
        for (double p : sp.power) sum += p;
        EXPECT_NEAR(sum, var, 1e-13 * var) << nx << " x " << ny;
        EXPECT_EQ(sp.at(0, 0), 0.0);
        // A real field's spectrum is symmetric: P(k) = P(-k).
        for (int m = 0; m < nx; ++m)
            for (int n = 0; n < ny; ++n) EXPECT_NEAR(sp.at(m, n), sp.at((nx - m) % nx, (ny - n) % ny), 1e-15);
    }
}

TEST(PatternAnalysis, ASingleCosinesAmplitudeAndWavelengthToRoundOff) {
    // 2D, an oblique wave in a rectangular box; 1D; and a wave at the Nyquist index's neighbour.
    struct Case { int nx, ny; double lx, ly; Wave w; double lambda; };
    const Case cases[] = {
        {48, 40, 48.0, 40.0, {3, -2, 0.7, 0.4}, 1.0 / std::hypot(3 / 48.0, 2 / 40.0)},
        {200, 1, 200.0, 10.0, {17, 0, 1.3, -1.1}, 200.0 / 17},
        {30, 30, 15.0, 15.0, {0, 14, 0.25, 2.0}, 15.0 / 14},
    };
    for (const auto& c : cases) {
        const auto a = analyse_pattern(series(c.nx, c.ny, c.lx, c.ly, {c.w}, 0.0, 3, 1));
        EXPECT_NEAR(a.amplitude, c.w.amplitude, 1e-12);
        EXPECT_NEAR(a.wavelength, c.lambda, 1e-12 * c.lambda);
        EXPECT_NEAR(a.variance, c.w.amplitude * c.w.amplitude / 2, 1e-12);
        EXPECT_NEAR(a.peak_fraction, 1.0, 1e-12);
        ASSERT_EQ(a.peaks.size(), 1u);
        EXPECT_EQ(a.kind, PatternKind::stripes);
        EXPECT_EQ(a.period, 1);
        EXPECT_NEAR(a.correlation[1], 1.0, 1e-12);
    }
}

TEST(PatternAnalysis, FlatBelowTheAmplitudeThresholdEvenWhenRough) {
    EXPECT_EQ(analyse_pattern(series(32, 32, 32, 32, {}, 0.0, 2, 1)).kind, PatternKind::flat);
    // Just under and just over the threshold, noise-free.
    EXPECT_EQ(analyse_pattern(series(32, 32, 32, 32, {{4, 0, 0.19, 0}}, 0.0, 2, 1)).kind, PatternKind::flat);
    EXPECT_EQ(analyse_pattern(series(32, 32, 32, 32, {{4, 0, 0.21, 0}}, 0.0, 2, 1)).kind, PatternKind::stripes);
    // Rough but patternless: white noise of rms 0.4 spreads its power over every mode.
    const auto a = analyse_pattern(series(64, 64, 64, 64, {}, 0.4, 4, 3));
    EXPECT_EQ(a.kind, PatternKind::flat);
    EXPECT_LT(a.amplitude, 0.2);
    EXPECT_EQ(a.period, 0);
    const auto b = analyse_pattern(series(200, 1, 200, 10, {}, 0.4, 4, 3));
    EXPECT_EQ(b.kind, PatternKind::flat);
}

TEST(PatternAnalysis, StripesAtSeveralOrientationsAndWavelengthsWithNoise) {
    const Wave waves[] = {{8, 0, 1.0, 0.3}, {0, 5, 0.8, 1.0}, {4, 4, 1.0, -2.0}, {6, -3, 0.6, 0.0}, {-2, 9, 1.2, 0.5}};
    int seed = 10;
    for (const auto& w : waves) {
        const auto a = analyse_pattern(series(64, 64, 64, 64, {w}, 0.3, 6, seed++));
        EXPECT_EQ(a.kind, PatternKind::stripes) << w.m << "," << w.n;
        EXPECT_NEAR(a.amplitude, w.amplitude, 0.05) << w.m << "," << w.n;
        EXPECT_NEAR(a.wavelength, 64.0 / std::hypot(w.m, w.n), 1e-12);
    }
    // 1D (quasi-2D layer) with noise, and a non-sinusoidal stripe: its 2k harmonic is not a second wave.
    EXPECT_EQ(analyse_pattern(series(200, 1, 200, 10, {{10, 0, 1.0, 0}}, 0.3, 6, 2)).kind, PatternKind::stripes);
    const auto h = analyse_pattern(series(200, 1, 200, 10, {{10, 0, 1.0, 0}, {20, 0, 0.6, 0.5}}, 0.2, 6, 3));
    EXPECT_EQ(h.kind, PatternKind::stripes);
    EXPECT_EQ(h.harmonics.size(), 1u);
    EXPECT_NEAR(h.wavelength, 20.0, 1e-12);
}

TEST(PatternAnalysis, SquaresTwoPairsAtRightAngles) {
    const std::vector<std::vector<Wave>> cases = {
        {{8, 0, 1.0, 0.0}, {0, 8, 1.0, 0.5}},
        {{6, 3, 0.9, 1.0}, {-3, 6, 1.0, 0.0}},
        {{5, 5, 1.0, 0.2}, {-5, 5, 0.8, 2.0}, {10, 0, 0.5, 0.0}}, // with its k1 + k2 harmonic
    };
    int seed = 20;
    for (const auto& waves : cases) {
        const auto a = analyse_pattern(series(64, 64, 64, 64, waves, 0.3, 6, seed++));
        EXPECT_EQ(a.kind, PatternKind::squares) << waves[0].m << "," << waves[0].n;
        EXPECT_EQ(a.peaks.size(), 2u);
    }
    // Two pairs at 45 degrees are no square lattice.
    EXPECT_EQ(analyse_pattern(series(64, 64, 64, 64, {{8, 0, 1.0, 0}, {6, 6, 1.0, 0}}, 0.3, 4, 5)).kind, PatternKind::disordered);
}

TEST(PatternAnalysis, HexagonsThreePairsAtSixtyDegrees) {
    // Exact hexagons in a box of aspect sqrt(3)/2: k = (8, 0), (4, 6), (-4, 6) in index units.
    const double L = 64, Ly = L * std::sqrt(3.0) / 2;
    const auto a = analyse_pattern(series(64, 56, L, Ly, {{8, 0, 1.0, 0.0}, {4, 6, 1.0, 0.0}, {-4, 6, 1.0, 0.0}}, 0.3, 6, 30));
    EXPECT_EQ(a.kind, PatternKind::hexagons);
    EXPECT_NEAR(a.wavelength, L / 8, 1e-9);
    // Nearly hexagonal in a square box, two orientations (angles 58-61 degrees, |k| within 3 %).
    const auto b = analyse_pattern(series(100, 100, 100, 100, {{10, 0, 1.0, 0.1}, {5, 9, 0.9, 0.0}, {-5, 9, 1.0, 0.7}}, 0.3, 4, 31));
    EXPECT_EQ(b.kind, PatternKind::hexagons);
    const auto c = analyse_pattern(series(100, 100, 100, 100, {{0, 10, 1.0, 0.0}, {9, 5, 1.0, 0.0}, {9, -5, 1.0, 0.0}}, 0.3, 4, 32));
    EXPECT_EQ(c.kind, PatternKind::hexagons);
}

TEST(PatternAnalysis, DisorderedWhenPowerIsSpreadOverManyWaves) {
    // Twenty waves of comparable amplitude on a ring |k| ~ 8 at random directions and phases.
    std::mt19937_64 rng(40);
    std::uniform_real_distribution<double> u(0, 2 * pi);
    std::vector<Wave> waves;
    for (int i = 0; i < 20; ++i) {
        const double t = u(rng);
        waves.push_back({static_cast<int>(std::lround(8 * std::cos(t))), static_cast<int>(std::lround(8 * std::sin(t))),
                         0.4 + 0.02 * i, u(rng)});
    }
    const auto a = analyse_pattern(series(64, 64, 64, 64, waves, 0.2, 4, 41));
    EXPECT_EQ(a.kind, PatternKind::disordered);
    EXPECT_GE(a.amplitude, 0.2);
    // 1D: two unrelated waves of similar amplitude.
    EXPECT_EQ(analyse_pattern(series(200, 1, 200, 10, {{7, 0, 1.0, 0}, {17, 0, 0.9, 1.0}}, 0.2, 4, 42)).kind,
              PatternKind::disordered);
    // A stripe drowned in rough noise: the peak carries under a tenth of the variance.
    const auto d = analyse_pattern(series(64, 64, 64, 64, {{8, 0, 0.5, 0}}, 1.5, 4, 43));
    EXPECT_LT(d.peak_fraction, 0.1);
    EXPECT_EQ(d.kind, PatternKind::disordered);
}

TEST(PatternAnalysis, PeriodFromTheCorrelationAcrossCycles) {
    const std::vector<Wave> stripes = {{10, 0, 1.0, 0.0}};
    // f/2: the pattern inverts every cycle; exact correlations without noise.
    const auto f2 = analyse_pattern(series(200, 1, 200, 10, stripes, 0.0, 12, 1, [](int c) { return c % 2 ? -1.0 : 1.0; }));
    EXPECT_EQ(f2.period, 2);
    EXPECT_NEAR(f2.correlation[1], -1.0, 1e-12);
    EXPECT_NEAR(f2.correlation[2], 1.0, 1e-12);
    // f/4: cos(pi c / 2 + pi / 4), the pattern inverts every second cycle and repeats every fourth.
    const auto f4 = analyse_pattern(series(64, 64, 64, 64, {{8, 0, 1.0, 0}, {0, 8, 1.0, 0}}, 0.3, 16, 2,
                                           [](int c) { return std::sqrt(2.0) * std::cos(pi * c / 2 + pi / 4); }));
    EXPECT_EQ(f4.kind, PatternKind::squares);
    EXPECT_EQ(f4.period, 4);
    EXPECT_LT(f4.correlation[2], -0.9);
    // With noise, f/2 still.
    EXPECT_EQ(analyse_pattern(series(100, 100, 100, 100, stripes, 0.3, 8, 3, [](int c) { return c % 2 ? -1.0 : 1.0; })).period, 2);
}

TEST(PatternAnalysis, NoPeriodWhenThePatternDoesNotRepeat) {
    // A stripe whose position is random each cycle.
    std::mt19937_64 rng(50);
    std::uniform_real_distribution<double> u(0, 2 * pi);
    EnvelopeSeries s;
    s.nx = 128;
    s.ny = 1;
    s.lx = 128;
    s.ly = 5;
    s.cycles = 20;
    for (int c = 0; c < s.cycles; ++c) {
        const auto h = layer(128, 1, 128, 5, {{9, 0, 1.0, u(rng)}}, 0.1, rng);
        s.h.insert(s.h.end(), h.begin(), h.end());
    }
    const auto a = analyse_pattern(s);
    EXPECT_EQ(a.kind, PatternKind::stripes);
    EXPECT_EQ(a.period, 0);
}

TEST(PatternAnalysis, RefusesAnInconsistentSeries) {
    EnvelopeSeries s = series(8, 8, 8, 8, {{1, 0, 1, 0}}, 0, 2, 1);
    EnvelopeSeries t = s;
    t.h.pop_back();
    EXPECT_THROW(analyse_pattern(t), std::invalid_argument);
    t = s;
    t.h[3] = NAN;
    EXPECT_THROW(analyse_pattern(t), std::invalid_argument);
    t = s;
    t.lx = 0;
    EXPECT_THROW(analyse_pattern(t), std::invalid_argument);
    t = s;
    t.cycles = 0;
    t.h.clear();
    EXPECT_THROW(analyse_pattern(t), std::invalid_argument);
}

} // namespace
} // namespace granshock
