// The compiled SUNDIALS kernels (continuum/sundials_kernels.hpp) against the library's own operations:
// every vector operation on the same data, the band matrix operations, and the band LU against the
// library's band solver and the residual of the original system (with pivoting forced).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

#include "continuum/sundials_kernels.hpp"

namespace {

using namespace granshock::continuum;

struct Ctx {
    SUNContext c = nullptr;
    Ctx() { SUNContext_Create(nullptr, &c); }
    ~Ctx() { SUNContext_Free(&c); }
};

// A pair of vectors with the same contents: one with the library's ops, one with ours.
struct Pair {
    N_Vector lib, fast;
    Pair(SUNContext c, sunindextype n) : lib(N_VNew_Serial(n, c)), fast(N_VNew_Serial(n, c)) { install_fast_serial_ops(fast); }
    ~Pair() {
        N_VDestroy(lib);
        N_VDestroy(fast);
    }
    void set(const std::vector<double>& v) {
        std::copy(v.begin(), v.end(), N_VGetArrayPointer(lib));
        std::copy(v.begin(), v.end(), N_VGetArrayPointer(fast));
    }
    void expect_equal(const char* what) const {
        const double* a = N_VGetArrayPointer(lib);
        const double* b = N_VGetArrayPointer(fast);
        for (sunindextype i = 0; i < N_VGetLength(lib); ++i) EXPECT_EQ(a[i], b[i]) << what << " at " << i;
    }
};

std::vector<double> random_values(std::mt19937_64& rng, int n, bool with_zeros) {
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    std::vector<double> v(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = (with_zeros && i % 7 == 3) ? 0.0 : u(rng);
    return v;
}

TEST(ContinuumSundialsKernels, VectorOpsMatchTheLibrary) {
    Ctx ctx;
    std::mt19937_64 rng(7);
    const int n = 53;
    Pair x(ctx.c, n), y(ctx.c, n), z(ctx.c, n), w(ctx.c, n), c(ctx.c, n);
    auto reset = [&]() {
        x.set(random_values(rng, n, true));
        y.set(random_values(rng, n, true));
        std::vector<double> wv = random_values(rng, n, false);
        for (double& v : wv) v = std::abs(v) + 0.1;
        w.set(wv);
    };
    reset();
    N_VLinearSum(0.3, x.lib, -1.7, y.lib, z.lib);
    N_VLinearSum(0.3, x.fast, -1.7, y.fast, z.fast);
    z.expect_equal("linear sum");
    N_VConst(2.5, z.lib);
    N_VConst(2.5, z.fast);
    z.expect_equal("const");
    N_VProd(x.lib, y.lib, z.lib);
    N_VProd(x.fast, y.fast, z.fast);
    z.expect_equal("prod");
    N_VDiv(x.lib, w.lib, z.lib);
    N_VDiv(x.fast, w.fast, z.fast);
    z.expect_equal("div");
    N_VScale(-3.25, x.lib, z.lib);
    N_VScale(-3.25, x.fast, z.fast);
    z.expect_equal("scale");
    N_VAbs(x.lib, z.lib);
    N_VAbs(x.fast, z.fast);
    z.expect_equal("abs");
    N_VInv(w.lib, z.lib);
    N_VInv(w.fast, z.fast);
    z.expect_equal("inv");
    N_VAddConst(x.lib, 0.75, z.lib);
    N_VAddConst(x.fast, 0.75, z.fast);
    z.expect_equal("add const");
    N_VCompare(0.9, x.lib, z.lib);
    N_VCompare(0.9, x.fast, z.fast);
    z.expect_equal("compare");
    EXPECT_EQ(N_VMaxNorm(x.lib), N_VMaxNorm(x.fast));
    EXPECT_EQ(N_VWrmsNorm(x.lib, w.lib), N_VWrmsNorm(x.fast, w.fast));
    EXPECT_EQ(N_VWSqrSumLocal(x.lib, w.lib), N_VWSqrSumLocal(x.fast, w.fast));
    EXPECT_EQ(N_VWrmsNormMask(x.lib, w.lib, y.lib), N_VWrmsNormMask(x.fast, w.fast, y.fast));
    EXPECT_EQ(N_VMinQuotient(x.lib, y.lib), N_VMinQuotient(x.fast, y.fast));
    N_VConst(0.0, z.lib);
    N_VConst(0.0, z.fast);
    EXPECT_EQ(N_VMinQuotient(x.lib, z.lib), N_VMinQuotient(x.fast, z.fast)); // no nonzero denominator

    // Constraint masks: every code against values below, at and above zero.
    std::vector<double> codes, vals;
    for (double code : {-2.0, -1.0, 0.0, 1.0, 2.0})
        for (double v : {-1.0, 0.0, 1.0}) {
            codes.push_back(code);
            vals.push_back(v);
        }
    Pair cc(ctx.c, static_cast<sunindextype>(codes.size())), vv(ctx.c, static_cast<sunindextype>(codes.size())),
        mm(ctx.c, static_cast<sunindextype>(codes.size()));
    cc.set(codes);
    vv.set(vals);
    EXPECT_EQ(N_VConstrMask(cc.lib, vv.lib, mm.lib), N_VConstrMask(cc.fast, vv.fast, mm.fast));
    mm.expect_equal("constraint mask");
    std::vector<double> ok(codes.size(), 1.0);
    for (std::size_t i = 0; i < codes.size(); ++i) ok[i] = codes[i] != 0.0 ? codes[i] : -1.0; // every bound met
    vv.set(ok);
    EXPECT_TRUE(N_VConstrMask(cc.fast, vv.fast, mm.fast));

    // Fused operations, also with the result aliasing the first input (as CVODE calls them).
    N_VEnableFusedOps_Serial(x.lib, SUNTRUE);
    reset();
    double coef[3] = {1.0, -0.5, 0.25};
    N_Vector Xl[3] = {z.lib, x.lib, y.lib}, Xf[3] = {z.fast, x.fast, y.fast};
    z.set(random_values(rng, n, false));
    N_VLinearCombination(3, coef, Xl, z.lib);
    N_VLinearCombination(3, coef, Xf, z.fast);
    for (sunindextype i = 0; i < n; ++i)
        EXPECT_NEAR(N_VGetArrayPointer(z.lib)[i], N_VGetArrayPointer(z.fast)[i], 1e-15 * 4) << "linear combination " << i;
    N_Vector Yl[2] = {x.lib, y.lib}, Yf[2] = {x.fast, y.fast}, Zl[2] = {z.lib, c.lib}, Zf[2] = {z.fast, c.fast};
    double a[2] = {0.5, -2.0};
    N_VScaleAddMulti(2, a, w.lib, Yl, Zl);
    N_VScaleAddMulti(2, a, w.fast, Yf, Zf);
    z.expect_equal("scale add multi 0");
    c.expect_equal("scale add multi 1");

    // Clones (all of CVODE's work vectors) inherit the compiled operations.
    N_Vector k = N_VClone(x.fast);
    EXPECT_EQ(k->ops->nvlinearsum, x.fast->ops->nvlinearsum);
    EXPECT_NE(k->ops->nvlinearsum, x.lib->ops->nvlinearsum);
    N_VDestroy(k);
    EXPECT_THROW(install_fast_serial_ops(nullptr), std::invalid_argument);
}

// A random band matrix with a weak diagonal, so that partial pivoting must swap rows.
void fill_band(SUNMatrix A, std::mt19937_64& rng, double diag_scale) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const sunindextype n = SM_COLUMNS_B(A), mu = SM_UBAND_B(A), ml = SM_LBAND_B(A);
    SUNMatZero(A);
    for (sunindextype j = 0; j < n; ++j)
        for (sunindextype i = std::max<sunindextype>(0, j - mu); i <= std::min(n - 1, j + ml); ++i)
            SM_ELEMENT_B(A, i, j) = i == j ? diag_scale * u(rng) : u(rng);
}

TEST(ContinuumSundialsKernels, BandLuAgreesWithTheLibraryAndSolvesTheSystem) {
    Ctx ctx;
    std::mt19937_64 rng(11);
    // Bands 8 and 11 are the scheme's systems (3 and 4 unknowns per cell), solved with register
    // windows (band_lu.hpp): long ones, and the shortest that take the windows (19 and 25) and the
    // longest that do not (18 and 24). No lower band, no upper band, 1 x 1 and 2 x 2 are the edge cases
    // of the loops' bounds. Small diagonals force row swaps, and with them fill beyond mu.
    struct Shape { sunindextype n, mu, ml; };
    for (const Shape sh : {Shape{61, 4, 5}, Shape{48, 8, 8}, Shape{450, 8, 8}, Shape{19, 8, 8}, Shape{18, 8, 8},
                           Shape{120, 11, 11}, Shape{25, 11, 11}, Shape{24, 11, 11}, Shape{1, 0, 0}, Shape{9, 0, 3},
                           Shape{9, 3, 0}, Shape{2, 1, 1}})
    for (double diag : {1e-3, 1.0, 10.0}) {
        const sunindextype n = sh.n, mu = sh.mu, ml = sh.ml;
        // A triangular band with a small diagonal is too ill-conditioned for a residual test.
        if ((mu == 0 || ml == 0) && diag < 1.0) continue;
        SCOPED_TRACE(::testing::Message() << "n " << n << " mu " << mu << " ml " << ml);
        SUNMatrix A0 = SUNBandMatrix(n, mu, ml, ctx.c);
        fill_band(A0, rng, diag);
        SUNMatrix Al = SUNMatClone(A0), Af = SUNMatClone(A0);
        install_fast_band_ops(Af);
        SUNMatCopy(A0, Al);
        SUNMatCopy(A0, Af);
        N_Vector b = N_VNew_Serial(n, ctx.c), xl = N_VClone(b), xf = N_VClone(b), r = N_VClone(b);
        for (sunindextype i = 0; i < n; ++i) N_VGetArrayPointer(b)[i] = std::sin(0.7 * static_cast<double>(i)) + 0.1;
        SUNLinearSolver Ll = SUNLinSol_Band(b, Al, ctx.c), Lf = make_band_lu_solver(b, Af, ctx.c);
        ASSERT_EQ(SUNLinSolInitialize(Lf), 0);
        ASSERT_EQ(SUNLinSolSetup(Ll, Al), 0);
        ASSERT_EQ(SUNLinSolSetup(Lf, Af), 0);
        ASSERT_EQ(SUNLinSolSolve(Ll, Al, xl, b, 0.0), 0);
        ASSERT_EQ(SUNLinSolSolve(Lf, Af, xf, b, 0.0), 0);
        SUNMatMatvec(A0, xf, r);
        double res = 0, bn = 0, dx = 0, xn = 0;
        for (sunindextype i = 0; i < n; ++i) {
            res = std::max(res, std::abs(N_VGetArrayPointer(r)[i] - N_VGetArrayPointer(b)[i]));
            bn = std::max(bn, std::abs(N_VGetArrayPointer(b)[i]));
            dx = std::max(dx, std::abs(N_VGetArrayPointer(xl)[i] - N_VGetArrayPointer(xf)[i]));
            xn = std::max(xn, std::abs(N_VGetArrayPointer(xl)[i]));
        }
        EXPECT_LT(res / bn, 1e-11) << "diag scale " << diag;
        // The same operations in the same order as the library's band LU: bitwise the same solution.
        EXPECT_EQ(dx, 0.0) << "diag scale " << diag << ", relative " << dx / xn;
        // In place (x aliasing b), as CVODE calls it.
        N_VScale(1.0, b, r);
        ASSERT_EQ(SUNLinSolSolve(Lf, Af, r, r, 0.0), 0);
        for (sunindextype i = 0; i < n; ++i) EXPECT_EQ(N_VGetArrayPointer(r)[i], N_VGetArrayPointer(xf)[i]);
        SUNLinSolFree(Ll);
        SUNLinSolFree(Lf);
        for (N_Vector v : {b, xl, xf, r}) N_VDestroy(v);
        for (SUNMatrix M : {A0, Al, Af}) SUNMatDestroy(M);
    }
}

TEST(ContinuumSundialsKernels, SingularMatrixIsARecoverableSetupFailure) {
    Ctx ctx;
    std::mt19937_64 rng(3);
    const sunindextype n = 20;
    SUNMatrix A = SUNBandMatrix(n, 2, 2, ctx.c);
    install_fast_band_ops(A);
    fill_band(A, rng, 1.0);
    for (sunindextype i = 0; i < n; ++i)
        if (std::abs(i - 9) <= 2) SM_ELEMENT_B(A, i, 9) = 0.0; // column 9 is zero
    N_Vector b = N_VNew_Serial(n, ctx.c);
    SUNLinearSolver L = make_band_lu_solver(b, A, ctx.c);
    EXPECT_GT(SUNLinSolSetup(L, A), 0);
    EXPECT_GT(SUNLinSolLastFlag(L), 0);
    SUNLinSolFree(L);
    N_VDestroy(b);
    SUNMatDestroy(A);
    SUNMatrix D = SUNBandMatrixStorage(n, 2, 2, 2, ctx.c); // no room for fill-in
    N_Vector b2 = N_VNew_Serial(n, ctx.c);
    EXPECT_THROW(make_band_lu_solver(b2, D, ctx.c), std::invalid_argument);
    EXPECT_THROW(install_fast_band_ops(D), std::invalid_argument);
    N_VDestroy(b2);
    SUNMatDestroy(D);
}

TEST(ContinuumSundialsKernels, BandMatrixOpsMatchTheLibrary) {
    Ctx ctx;
    std::mt19937_64 rng(5);
    const sunindextype n = 30, mu = 3, ml = 2;
    SUNMatrix A = SUNBandMatrix(n, mu, ml, ctx.c);
    fill_band(A, rng, 1.0);
    SUNMatrix L = SUNMatClone(A), F = SUNMatClone(A);
    install_fast_band_ops(F);
    SUNMatCopy(A, L);
    SUNMatCopy(A, F);
    SUNMatrix Fc = SUNMatClone(F); // a clone of a fast matrix is fast too
    EXPECT_EQ(Fc->ops->copy, F->ops->copy);
    EXPECT_EQ(SUNMatCopy(F, Fc), 0);
    SUNMatScaleAddI(-0.37, L);
    SUNMatScaleAddI(-0.37, Fc);
    for (sunindextype j = 0; j < n; ++j)
        for (sunindextype i = std::max<sunindextype>(0, j - mu); i <= std::min(n - 1, j + ml); ++i)
            EXPECT_EQ(SM_ELEMENT_B(L, i, j), SM_ELEMENT_B(Fc, i, j)) << i << "," << j;
    SUNMatZero(Fc);
    for (sunindextype k = 0; k < SM_LDATA_B(Fc); ++k) EXPECT_EQ(SM_DATA_B(Fc)[k], 0.0);
    for (SUNMatrix M : {A, L, F, Fc}) SUNMatDestroy(M);
}

} // namespace
