#pragma once
// LU with partial pivoting of a band matrix in SUNDIALS' band storage, and the solves with its factors:
// the same operations in the same order as SUNDIALS' own band LU (bitwise the same factors and
// solutions; tests/continuum_sundials_kernels_test.cpp), arranged to run faster.
//
// Why it is written out: the Newton solves of the implicit integrators are 13-14 % of a benchmark
// run, and SUNDIALS' loops (Debian builds them unoptimised) cost more. Two things make this faster
// than a plain transcription of the algorithm:
// - The reach of every row is tracked through the row swaps and the fill. With partial pivoting the
//   upper factor may fill to mu + ml diagonals, but the continuum scheme's systems swap a few rows a
//   short distance (a quarter of the columns, mostly by 1-5 rows), so U stays close to mu wide (8.9 on
//   average against the 16 reserved, frictional scene). The back substitution reads only the rows
//   each column can reach.
// - The substitutions carry the band of the unknowns they are updating in registers. Done through
//   memory, each column reads the entries the previous column has just written, shifted by one, in
//   vectors that straddle the previous vector stores; the processor cannot forward such stores and
//   stalls on every column (measured on a frictional system, n = 450, bands 8: 12.6 us per solve
//   plainly, 7.8 us with the register windows; same bits). The windows are compiled for the
//   scheme's two band shapes (3 or 4 unknowns per cell: bands 8 and 11); any other shape takes the
//   plain loops, which read the same reach.
#include <vector>

#include <sundials/sundials_types.h>

namespace granshock::continuum {

class BandLu {
public:
    // Factors in place. Column j of cols holds rows j - smu .. j + ml at cols[j][i - j + smu], with
    // smu >= mu + ml (room for the fill); the multipliers overwrite the entries below the diagonal.
    // Returns 0, or k + 1 for a zero pivot at step k (the factors are then unusable). compiled = false
    // takes the plain loops for every shape (the same bits; for the tests and the kernel benchmark).
    sunindextype factor(double* const* cols, sunindextype n, sunindextype mu, sunindextype ml, sunindextype smu,
                        bool compiled = true);
    // Solves A x = b in place (b becomes x) with the factors of the last factor() of the same storage.
    void solve(const double* const* cols, double* b) const;
    // Of the last factor(): the share of the steps that swapped rows, and the mean number of diagonals of
    // U above the diagonal that the solves read (mu without swaps, up to mu + ml).
    double swap_share() const;
    double mean_upper_width() const;

private:
    template <int ML>
    bool step(double* const* cols, sunindextype k);
    void solve_plain(const double* const* cols, double* b) const;
    template <int ML, int MU>
    void solve_window(const double* const* cols, double* b) const;

    sunindextype n_ = 0, mu_ = 0, ml_ = 0, smu_ = 0;
    bool compiled_ = true;
    std::vector<sunindextype> pivot_; // row swapped with row k at step k
    std::vector<sunindextype> reach_; // the last column row i of U can have a non-zero in
    std::vector<sunindextype> top_;   // the first row column k of U can have a non-zero in
};

} // namespace granshock::continuum
