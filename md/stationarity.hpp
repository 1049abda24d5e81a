#pragma once
// Is the averaged part of an MD run stationary? A verdict from the per-cycle series (md/series.hpp),
// written to /stats as `stationary` (1/0) with `stationarity_evidence` (docs/md-method.md,
// "Stationarity"). Two tests on each of z_cm at phase 0 and the grain-grain collision rate, both on the
// replicas' mean per averaged cycle:
// - MSER (White, Simulation 69, 323 (1997)): the truncation d* in [0, n/2] that minimises the squared
//   standard error of the mean of what is left, sum_{i>=d} (x_i - mean_d)^2 / (n - d)^2. A transient
//   still in the averaged cycles makes MSER cut it off; stationary data keep d* near 0.
// - A trend test: the least-squares slope of the means of 8 consecutive blocks of cycles against the
//   blocks' centre times, in units of its standard error (t with 6 degrees of freedom).
#include <cstddef>
#include <string>
#include <vector>

#include "shock/profile.hpp"

namespace granshock::md {

// MSER's truncation point of x (0 for fewer than 2 values).
std::size_t mser_truncation(const std::vector<double>& x);

// The trend statistic t = slope / SE(slope) of the means of `blocks` consecutive blocks of x (cycle c in
// block floor(c * blocks / n)) against the blocks' mean cycle index. +-infinity when the block means lie
// exactly on a sloped line, 0 when they are all equal. Needs n >= blocks >= 3 (std::invalid_argument).
double trend_t(const std::vector<double>& x, int blocks);

// The criteria (docs/md-method.md): at least min_cycles averaged cycles; MSER's d* at most n/4; |t| at
// most the two-sided 1 % point of Student's t with blocks - 2 = 6 degrees of freedom.
inline constexpr int trend_blocks = 8;
inline constexpr int min_cycles = 16;
inline constexpr double trend_t_limit = 3.707;
inline constexpr double mser_fraction_limit = 0.25;

// Adds stationary, stationarity_* and stationarity_evidence to out's stats from out's series
// (grains: the number of grains per replica, for the collision rate). A profile without series is
// left alone.
void add_stationarity(Profile& out, int grains);

} // namespace granshock::md
