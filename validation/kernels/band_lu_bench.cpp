// Kernel benchmark of the continuum solver's band LU (continuum/band_lu.hpp): the compiled kernels
// against the plain loops, side by side in one run, on random band systems that swap rows in about
// a fifth to a quarter of their columns, as the frictional scene's Newton systems do (21 % on a system
// dumped from a run, U 8.9 diagonals wide on average). Google Benchmark:
//   build/validation/kernels/band_lu_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Counters: swaps (share of the columns) and u_width (mean diagonals of U that the solves read).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "continuum/band_lu.hpp"

namespace {

using granshock::continuum::BandLu;

struct System {
    sunindextype n, band, smu, ld;
    std::vector<double> original, work;
    std::vector<double*> cols;
    System(sunindextype n_, sunindextype band_) : n(n_), band(band_), smu(2 * band_), ld(3 * band_ + 1) {
        std::mt19937_64 rng(17);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        original.assign(static_cast<std::size_t>(n * ld), 0.0);
        // Diagonal of magnitude 2.1-2.3 against off-diagonals within +-1: most columns keep their pivot,
        // some swap.
        for (sunindextype j = 0; j < n; ++j)
            for (sunindextype i = std::max<sunindextype>(0, j - band); i <= std::min(n - 1, j + band); ++i)
                original[static_cast<std::size_t>(j * ld + i - j + smu)] = i == j ? std::copysign(2.2 + 0.1 * u(rng), u(rng)) : u(rng);
        work = original;
        for (sunindextype j = 0; j < n; ++j) cols.push_back(work.data() + j * ld);
    }
    sunindextype factor(BandLu& lu, bool compiled) {
        std::copy(original.begin(), original.end(), work.begin());
        return lu.factor(cols.data(), n, band, band, smu, compiled);
    }
};

// Mean width of U read by the solves, and the share of swapped columns (from the factors).
void count(benchmark::State& state, System& s, bool compiled) {
    BandLu lu;
    s.factor(lu, compiled);
    state.counters["swaps"] = lu.swap_share();
    state.counters["u_width"] = lu.mean_upper_width();
}

void BM_Factor(benchmark::State& state) {
    System s(state.range(0), state.range(1));
    const bool compiled = state.range(2) != 0;
    BandLu lu;
    for (auto _ : state) benchmark::DoNotOptimize(s.factor(lu, compiled));
    count(state, s, compiled);
}

void BM_Solve(benchmark::State& state) {
    System s(state.range(0), state.range(1));
    const bool compiled = state.range(2) != 0;
    BandLu lu;
    s.factor(lu, compiled);
    std::vector<double> b0(static_cast<std::size_t>(s.n)), b(b0.size());
    for (std::size_t i = 0; i < b0.size(); ++i) b0[i] = 1.0 + 0.01 * static_cast<double>(i % 7);
    for (auto _ : state) {
        std::copy(b0.begin(), b0.end(), b.begin());
        lu.solve(s.cols.data(), b.data());
        benchmark::DoNotOptimize(b.data());
    }
    count(state, s, compiled);
}

// n, band, compiled: the frictional scene's 150 cells (3 unknowns, bands 8) and the two-temperature
// model's 4 unknowns on 150 cells (bands 11).
void shapes(benchmark::internal::Benchmark* b) {
    b->ArgNames({"n", "band", "compiled"});
    for (const auto& [n, band] : std::vector<std::pair<int, int>>{{450, 8}, {600, 11}})
        for (int compiled : {0, 1}) b->Args({n, band, compiled});
}

BENCHMARK(BM_Factor)->Apply(shapes);
BENCHMARK(BM_Solve)->Apply(shapes);

} // namespace

BENCHMARK_MAIN();
