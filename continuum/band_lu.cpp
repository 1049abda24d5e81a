#include "continuum/band_lu.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace granshock::continuum {

sunindextype BandLu::factor(double* const* cols, sunindextype n, sunindextype mu, sunindextype ml, sunindextype smu,
                            bool compiled) {
    compiled_ = compiled;
    n_ = n;
    mu_ = mu;
    ml_ = ml;
    smu_ = smu;
    const auto un = static_cast<std::size_t>(n);
    pivot_.resize(un);
    reach_.resize(un);
    top_.resize(un);
    // Row i of the active matrix is zero right of reach_[i]: mu right of the diagonal at first; a swap
    // exchanges two rows' reaches; eliminating with pivot row k extends the rows below it to its reach.
    // (Every reach stays within k + mu + ml = smu of step k, inside the storage.)
    for (sunindextype i = 0; i < n; ++i) reach_[static_cast<std::size_t>(i)] = std::min(n - 1, i + mu);
    // Steps whose column has all ml entries below the diagonal take the step compiled for the scheme's
    // bands (the same operations; the last ml steps and other bands take the general one).
    const sunindextype full = compiled ? n - ml : 0;
    for (sunindextype k = 0; k < n; ++k) {
        bool ok;
        if (k < full && ml == 8) ok = step<8>(cols, k);
        else if (k < full && ml == 11) ok = step<11>(cols, k);
        else ok = step<0>(cols, k);
        if (!ok) return k + 1;
    }
    // Column k of U: the rows above the diagonal whose reach includes k (the first of them; some rows
    // between it and the diagonal may still be zero there, which the solves read harmlessly).
    for (sunindextype k = 0; k < n; ++k) {
        sunindextype t = std::max<sunindextype>(0, k - smu);
        while (t < k && reach_[static_cast<std::size_t>(t)] < k) ++t;
        top_[static_cast<std::size_t>(k)] = t;
    }
    return 0;
}

// Step k of the elimination: pivot, swap, multipliers, update of the columns the pivot row reaches.
// ML > 0: the column has exactly ML entries below the diagonal (compiled for that length); ML = 0: any.
// False for a zero pivot.
template <int ML>
bool BandLu::step(double* const* cols, sunindextype k) {
    const sunindextype smu = smu_;
    double* ck = cols[k] + smu; // ck[i - k] = a(i, k)
    const int below = ML > 0 ? ML : static_cast<int>(std::min(n_ - 1, k + ml_) - k);
    sunindextype l = k;
    double big = std::abs(ck[0]);
    for (int i = 1; i <= below; ++i) {
        const double a = std::abs(ck[i]);
        if (a > big) {
            big = a;
            l = k + i;
        }
    }
    pivot_[static_cast<std::size_t>(k)] = l;
    if (big == 0.0) return false;
    sunindextype& rk = reach_[static_cast<std::size_t>(k)];
    if (l != k) {
        sunindextype& rl = reach_[static_cast<std::size_t>(l)];
        const sunindextype jlast = std::max(rk, rl); // both rows are zero beyond
        for (sunindextype j = k; j <= jlast; ++j) {
            double* cj = cols[j] + smu;
            std::swap(cj[k - j], cj[l - j]);
        }
        std::swap(rk, rl);
    }
    const double inv_pivot = 1.0 / ck[0];
    for (int i = 1; i <= below; ++i) ck[i] *= inv_pivot;
    const sunindextype jlast = rk;
    // The multipliers in registers for the compiled lengths (the stores below could alias ck).
    double mult[ML > 0 ? ML + 1 : 1];
    const double* m = ck;
    if constexpr (ML > 0) {
        for (int i = 1; i <= ML; ++i) mult[i] = ck[i];
        m = mult;
    }
    for (sunindextype j = k + 1; j <= jlast; ++j) {
        double* cj = cols[j] + smu + (k - j); // cj[i] = a(k + i, j)
        const double akj = cj[0];
        if (akj == 0.0) continue;
        for (int i = 1; i <= below; ++i) cj[i] -= m[i] * akj;
    }
    for (int i = 1; i <= below; ++i) {
        sunindextype& ri = reach_[static_cast<std::size_t>(k + i)];
        ri = std::max(ri, jlast);
    }
    return true;
}

double BandLu::swap_share() const {
    sunindextype s = 0;
    for (sunindextype k = 0; k < n_; ++k) s += pivot_[static_cast<std::size_t>(k)] != k;
    return n_ > 0 ? static_cast<double>(s) / static_cast<double>(n_) : 0.0;
}

double BandLu::mean_upper_width() const {
    double w = 0.0;
    for (sunindextype k = 0; k < n_; ++k) w += static_cast<double>(k - top_[static_cast<std::size_t>(k)]);
    return n_ > 0 ? w / static_cast<double>(n_) : 0.0;
}

void BandLu::solve(const double* const* cols, double* b) const {
    // The windows need the band inside the matrix at both ends.
    if (compiled_ && ml_ == 8 && mu_ == 8 && n_ > 2 * 8 + 2) return solve_window<8, 8>(cols, b);
    if (compiled_ && ml_ == 11 && mu_ == 11 && n_ > 2 * 11 + 2) return solve_window<11, 11>(cols, b);
    solve_plain(cols, b);
}

void BandLu::solve_plain(const double* const* cols, double* b) const {
    const sunindextype n = n_, ml = ml_, smu = smu_;
    // L y = P b, applying each step's swap and elimination in the order of the factorisation.
    for (sunindextype k = 0; k < n - 1; ++k) {
        const sunindextype l = pivot_[static_cast<std::size_t>(k)];
        if (l != k) std::swap(b[k], b[l]);
        const double bk = b[k];
        if (bk == 0.0) continue;
        const double* ck = cols[k] + smu;
        const sunindextype last = std::min(n - 1, k + ml);
        for (sunindextype i = k + 1; i <= last; ++i) b[i] -= ck[i - k] * bk;
    }
    // U x = y, each column over the rows it can reach.
    for (sunindextype k = n - 1; k >= 0; --k) {
        const double* ck = cols[k] + smu;
        b[k] /= ck[0];
        const double bk = b[k];
        for (sunindextype i = top_[static_cast<std::size_t>(k)]; i < k; ++i) b[i] -= ck[i - k] * bk;
    }
}

// The plain solve with the next ML unknowns (forward) and the MU above the diagonal (backward) held in
// registers: every unknown gets the same updates in the same order, so the result is solve_plain's bit
// for bit (up to the sign of a zero: the backward window also updates the rows of its width that a
// column cannot reach, by exact zeros). A swap (a fifth of the columns) spills the window, swaps in memory and reloads it;
// fill above the backward window (the rows of U beyond mu) is updated in memory before the row enters
// the window.
template <int ML, int MU>
void BandLu::solve_window(const double* const* cols, double* b) const {
    const sunindextype n = n_, smu = smu_;
    sunindextype k = 0;
    {
        double w[ML]; // w[i] = b[k + 1 + i]
        for (int i = 0; i < ML; ++i) w[i] = b[1 + i];
        double x = b[0]; // b[k]
        for (const sunindextype kin = n - 1 - ML; k < kin; ++k) {
            const sunindextype l = pivot_[static_cast<std::size_t>(k)];
            if (l != k) {
                b[k] = x;
                for (int i = 0; i < ML; ++i) b[k + 1 + i] = w[i];
                std::swap(b[k], b[l]);
                x = b[k];
                for (int i = 0; i < ML; ++i) w[i] = b[k + 1 + i];
            }
            b[k] = x;
            if (x != 0.0) {
                const double* ck = cols[k] + smu + 1;
                for (int i = 0; i < ML; ++i) w[i] -= ck[i] * x;
            }
            x = w[0];
            for (int i = 0; i < ML - 1; ++i) w[i] = w[i + 1];
            w[ML - 1] = b[k + 1 + ML];
        }
        b[k] = x;
        for (int i = 0; i < ML; ++i) b[k + 1 + i] = w[i];
    }
    for (; k < n - 1; ++k) { // the last ML columns, shorter than the band
        const sunindextype l = pivot_[static_cast<std::size_t>(k)];
        if (l != k) std::swap(b[k], b[l]);
        const double bk = b[k];
        if (bk == 0.0) continue;
        const double* ck = cols[k] + smu;
        for (sunindextype i = k + 1; i < n; ++i) b[i] -= ck[i - k] * bk;
    }
    k = n - 1;
    {
        double u[MU]; // u[i] = b[k - 1 - i]
        for (int i = 0; i < MU; ++i) u[i] = b[k - 1 - i];
        double y = b[k];
        for (; k > MU; --k) {
            const double* ck = cols[k] + smu; // ck[i - k] = u(i, k)
            y /= ck[0];
            b[k] = y;
            for (int i = 0; i < MU; ++i) u[i] -= ck[-1 - i] * y;
            for (sunindextype i = top_[static_cast<std::size_t>(k)]; i < k - MU; ++i) b[i] -= ck[i - k] * y;
            y = u[0];
            for (int i = 0; i < MU - 1; ++i) u[i] = u[i + 1];
            u[MU - 1] = b[k - 1 - MU];
        }
        b[k] = y;
        for (int i = 0; i < MU; ++i) b[k - 1 - i] = u[i];
    }
    for (; k >= 0; --k) { // the first MU + 1 columns
        const double* ck = cols[k] + smu;
        b[k] /= ck[0];
        const double bk = b[k];
        for (sunindextype i = top_[static_cast<std::size_t>(k)]; i < k; ++i) b[i] -= ck[i - k] * bk;
    }
}

} // namespace granshock::continuum
