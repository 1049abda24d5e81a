// The band LU's compiled kernels (continuum/band_lu.hpp: the unrolled elimination steps and the
// register windows of the solves for bands 8 and 11) against its plain loops: the same factors bit for
// bit, the same solutions, on systems that swap rows and so fill U beyond its band. (Both are checked
// against SUNDIALS' own band LU in continuum_sundials_kernels_test.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "continuum/band_lu.hpp"

namespace granshock::continuum {
namespace {

// A band matrix in SUNDIALS' layout: column j holds rows j - smu .. j + ml at col(j)[i - j + smu].
struct Band {
    sunindextype n, mu, ml, smu, ld;
    std::vector<double> data;
    std::vector<double*> cols;
    Band(sunindextype n_, sunindextype mu_, sunindextype ml_) : n(n_), mu(mu_), ml(ml_), smu(mu_ + ml_), ld(smu + ml + 1) {
        data.assign(static_cast<std::size_t>(n * ld), 0.0);
        for (sunindextype j = 0; j < n; ++j) cols.push_back(data.data() + j * ld);
    }
    Band(const Band& o) : Band(o.n, o.mu, o.ml) { data = o.data; }
    double& at(sunindextype i, sunindextype j) { return cols[static_cast<std::size_t>(j)][i - j + smu]; }
};

Band random_band(sunindextype n, sunindextype mu, sunindextype ml, double diag, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Band A(n, mu, ml);
    for (sunindextype j = 0; j < n; ++j)
        for (sunindextype i = std::max<sunindextype>(0, j - mu); i <= std::min(n - 1, j + ml); ++i)
            A.at(i, j) = i == j ? diag * u(rng) : u(rng);
    return A;
}

TEST(BandLu, CompiledKernelsGiveThePlainLoopsBits) {
    std::mt19937_64 rng(5);
    struct Shape { sunindextype n, band; };
    for (const Shape sh : {Shape{450, 8}, Shape{19, 8}, Shape{18, 8}, Shape{9, 8}, Shape{300, 11}, Shape{25, 11}, Shape{24, 11}})
        for (double diag : {0.05, 0.5, 5.0}) {
            SCOPED_TRACE(::testing::Message() << "n " << sh.n << " band " << sh.band << " diag " << diag);
            const Band A = random_band(sh.n, sh.band, sh.band, diag, rng);
            Band Ac = A, Ap = A;
            BandLu compiled, plain;
            ASSERT_EQ(compiled.factor(Ac.cols.data(), A.n, A.mu, A.ml, A.smu, true), 0);
            ASSERT_EQ(plain.factor(Ap.cols.data(), A.n, A.mu, A.ml, A.smu, false), 0);
            EXPECT_EQ(std::memcmp(Ac.data.data(), Ap.data.data(), sizeof(double) * Ac.data.size()), 0);
            std::vector<double> xc(static_cast<std::size_t>(A.n)), r(xc.size(), 0.0);
            for (std::size_t i = 0; i < xc.size(); ++i) xc[i] = std::cos(1.3 * static_cast<double>(i)) - 0.2;
            const std::vector<double> b = xc;
            std::vector<double> xp = xc;
            compiled.solve(Ac.cols.data(), xc.data());
            plain.solve(Ap.cols.data(), xp.data());
            for (std::size_t i = 0; i < xc.size(); ++i) ASSERT_EQ(xc[i], xp[i]) << "at " << i;
            // And it solves the system: the residual of the original matrix.
            Band A0 = A;
            double res = 0.0, bn = 0.0;
            for (sunindextype i = 0; i < A.n; ++i) {
                double s = 0.0;
                for (sunindextype j = std::max<sunindextype>(0, i - A.ml); j <= std::min(A.n - 1, i + A.mu); ++j)
                    s += A0.at(i, j) * xc[static_cast<std::size_t>(j)];
                res = std::max(res, std::abs(s - b[static_cast<std::size_t>(i)]));
                bn = std::max(bn, std::abs(b[static_cast<std::size_t>(i)]));
            }
            EXPECT_LT(res / bn, 1e-10);
        }
}

TEST(BandLu, ZeroPivotIsReportedWithItsStep) {
    for (bool compiled : {true, false}) {
        Band A(40, 8, 8);
        for (sunindextype j = 0; j < A.n; ++j) A.at(j, j) = 1.0;
        // Column 20 is zero on and below the diagonal: step 20 finds no pivot.
        for (sunindextype j = 0; j < A.n; ++j) A.at(20, j) = 0.0;
        for (sunindextype i = 21; i <= 28; ++i) A.at(i, 20) = 0.0;
        BandLu lu;
        EXPECT_EQ(lu.factor(A.cols.data(), A.n, A.mu, A.ml, A.smu, compiled), 21) << "compiled " << compiled;
    }
}

} // namespace
} // namespace granshock::continuum
