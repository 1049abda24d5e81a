#pragma once
// Standard errors from correlated blocks of cycles: the jackknife over blocks, repeated on ever longer
// blocks (the blocking analysis of Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)).
//
// Why: the jackknife over B blocks is right only if the blocks are independent. A layer with slow
// fluctuations (the frictional default scene: its centre of mass in flight is correlated over tens of
// cycles) makes neighbouring blocks alike, and the spread of short blocks then understates the error
// of the mean (measured: by about 2 on that scene with blocks of 20 cycles). Merging adjacent blocks in
// pairs, again and again, lengthens the blocks; once they are longer than the correlation time the
// error stops growing (the plateau), and that value is the honest one.
//
// Level l merges 2^l adjacent stored blocks into one group (the last group may hold fewer); a level is
// used while it has at least `min_groups` groups, because the jackknife over g groups is itself
// uncertain by about 1/sqrt(2 (g - 1)). Single values are too noisy to read a plateau from, so the
// ratios of the errors at a level to those at level 0 are pooled over neighbouring values (ErrorPool).
// When the ratio still grows at the longest usable blocks, the plateau was not reached and the errors
// are still too small; plateau() says so, and the run reports it.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace granshock::md {

class Blocking {
public:
    static constexpr int default_min_groups = 8;
    // Replicas: with the blocks of K >= 2 independent replicas in a row (replica_blocks[r] blocks each),
    // one more level groups the blocks by replica. It is the only level that sees fluctuations slower
    // than a whole run (a state a run settles into and keeps), and it enters the scale from
    // min_replicas replicas on (with fewer, the spread of 2 or 3 values is reported but too noisy to use).
    static constexpr int min_replicas = 4;
    explicit Blocking(int blocks, const std::vector<int>& replica_blocks = {}, int min_groups = default_min_groups);

    int blocks() const { return blocks_; }
    int levels() const { return static_cast<int>(first_.size()); }
    // The index of the replica level, or -1 if there is none.
    int replica_level() const { return replica_level_; }
    // The levels of merged blocks (the replica level, which comes last, left out).
    int merged_levels() const { return replica_level_ >= 0 ? replica_level_ : levels(); }
    int groups(int level) const { return static_cast<int>(first_[static_cast<std::size_t>(level)].size()) - 1; }
    // Group g of `level` covers stored blocks [begin(level, g), begin(level, g + 1)).
    int begin(int level, int g) const {
        return first_[static_cast<std::size_t>(level)][static_cast<std::size_t>(g)];
    }

    // The value of an estimator from all blocks and its jackknife error at every level (err has
    // levels() entries). `blocks[b]` are block b's sums (a type with += and -=), `cycles[b]` its cycles;
    // est(sums, cycles, x) sets x and returns whether the estimate exists (a ratio needs a count).
    // The leave-one-out sums are the total minus the group; the total is summed in block order, so the
    // value does not depend on the levels. No data at all gives 0 with errors 0.
    template <class Sums, class Est>
    double estimate(const Sums* blocks, const int* cycles, Est&& est, double* err) const;

private:
    int blocks_;
    int replica_level_ = -1;
    std::vector<std::vector<int>> first_;
    mutable std::vector<double> loo_; // scratch of estimate()
};

// The errors of one field (every phase and bin of nu, say): each value's jackknife errors at every
// level are kept, and once the field is complete, errors() scales each value's level-0 error by the
// ratio of the honest level to level 0, pooled over the value's neighbourhood (docs/md-method.md,
// "Error bars").
//
// The honest level is the replica level from Blocking::min_replicas replicas on (independent runs: it
// sees every correlation, even a state a run keeps for longer than itself), else the longest level of
// merged blocks. A single value's error at that level has only K - 1 (or 7) degrees of freedom, too
// noisy to use alone; pooled over the whole field, the ratio is precise but wrong where the field is
// unlike its average (the frictional bed's dense bins have ratios of 3-4, its dilute gas 1.0-1.2). So
// the pool is local: the mean of the squared ratios over the values within `half_rows` rows (phases,
// periodic) and `half_cols` columns (z bins) of the value. Squared ratios (variances) are pooled, not
// errors, because a jackknife variance is unbiased where its square root is not; ratios, not sums,
// because a sum is dominated by the values with the largest errors (a dilute bin's T).
struct PoolShape {
    int rows = 1, cols = 1;            // values are added row by row; rows are periodic (phases)
    int half_rows = 0, half_cols = 0;  // the neighbourhood; -1: the whole dimension
};

class ErrorPool {
public:
    ErrorPool(const Blocking& b, const PoolShape& shape);
    // The errors of the next value at every level (Blocking::estimate's err). Values whose level-0 error
    // is zero (no data, or a single group with data) keep zero errors and pool nothing.
    void add(const double* err);
    int levels() const { return levels_; }
    // The level whose ratio scales the errors (see above).
    int honest_level() const { return replicas_ >= Blocking::min_replicas ? replica_ : merged_ - 1; }
    // Every value's final error, in the order added: level-0 error times the local pooled ratio.
    std::vector<double> errors() const;

    // Diagnostics over the whole field. ratio(l): root mean square of err_l / err_0 over the values.
    double ratio(int level) const;
    // The whole field's ratio at the honest level (what a single factor would have been).
    double scale() const { return ratio(honest_level()); }
    // The largest ratio over the levels of merged blocks (at least 1; the replica level left out).
    double within_runs() const;
    // The replica level's ratio, or 0 without one.
    double between_replicas() const { return replica_ >= 0 ? ratio(replica_) : 0.0; }
    // Whether the errors of merged blocks stopped growing: at least 3 such levels, and the last ratio
    // within `tolerance` (relative) of the one before.
    bool plateau(double tolerance = 0.1) const;
    // "64 blocks: 1.00, 32: 1.21, 16: 1.40, 8: 1.45" and ", replicas 4: 1.90" (for the run's stats).
    std::string describe(const Blocking& b) const;

private:
    PoolShape shape_;
    int levels_ = 0, merged_ = 0, replica_ = -1, replicas_ = 0;
    std::vector<double> err_; // [value][level]
};

template <class Sums, class Est>
double Blocking::estimate(const Sums* blocks, const int* cycles, Est&& est, double* err) const {
    const int L = levels();
    std::fill(err, err + L, 0.0);
    Sums total{};
    int C = 0;
    for (int b = 0; b < blocks_; ++b) {
        total += blocks[b];
        C += cycles[b];
    }
    double value = 0;
    if (!est(total, C, value)) return 0.0;
    for (int l = 0; l < L; ++l) {
        const int G = groups(l);
        loo_.clear();
        for (int g = 0; g < G; ++g) {
            Sums left = total;
            int c = C;
            for (int b = begin(l, g); b < begin(l, g + 1); ++b) {
                left -= blocks[b];
                c -= cycles[b];
            }
            double x = 0;
            if (est(left, c, x)) loo_.push_back(x);
        }
        const std::size_t m = loo_.size();
        if (m < 2) continue;
        double mean = 0;
        for (double x : loo_) mean += x;
        mean /= static_cast<double>(m);
        double s = 0;
        for (double x : loo_) s += (x - mean) * (x - mean);
        err[l] = std::sqrt(s * static_cast<double>(m - 1) / static_cast<double>(m));
    }
    return value;
}

} // namespace granshock::md
