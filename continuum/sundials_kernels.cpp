#include "continuum/sundials_kernels.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <new>
#include <stdexcept>
#include <vector>

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_band.h>

#include "continuum/band_lu.hpp"

namespace granshock::continuum {

namespace {

// ----- serial N_Vector operations (the formulas of the N_Vector API documentation) -----

// The elementwise kernels are also compiled for AVX2 and picked at load time (GCC's function
// multiversioning): four doubles per instruction instead of two. Each element gets the same IEEE
// operations in the same order ("avx2" does not enable FMA, so nothing is contracted), so the results are
// the SSE2 build's bit for bit. The reductions (norms, minima) are left alone: vectorising a sum would
// reorder it.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GRANSHOCK_ELEMENTWISE __attribute__((target_clones("avx2", "default")))
#else
#define GRANSHOCK_ELEMENTWISE
#endif

inline double* dat(N_Vector v) { return NV_DATA_S(v); }
inline sunindextype len(N_Vector v) { return NV_LENGTH_S(v); }

GRANSHOCK_ELEMENTWISE void linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
    const double* xd = dat(x);
    const double* yd = dat(y);
    double* zd = dat(z);
    const sunindextype n = len(x);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}

void set_const(realtype c, N_Vector z) {
    double* zd = dat(z);
    std::fill(zd, zd + len(z), c);
}

GRANSHOCK_ELEMENTWISE void prod(N_Vector x, N_Vector y, N_Vector z) {
    const double* xd = dat(x);
    const double* yd = dat(y);
    double* zd = dat(z);
    const sunindextype n = len(x);
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

GRANSHOCK_ELEMENTWISE void div(N_Vector x, N_Vector y, N_Vector z) {
    const double* xd = dat(x);
    const double* yd = dat(y);
    double* zd = dat(z);
    const sunindextype n = len(x);
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

GRANSHOCK_ELEMENTWISE void scale(realtype c, N_Vector x, N_Vector z) {
    const double* xd = dat(x);
    double* zd = dat(z);
    const sunindextype n = len(x);
    for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
}

GRANSHOCK_ELEMENTWISE void abs_value(N_Vector x, N_Vector z) {
    const double* xd = dat(x);
    double* zd = dat(z);
    const sunindextype n = len(x);
    for (sunindextype i = 0; i < n; ++i) zd[i] = std::abs(xd[i]);
}

GRANSHOCK_ELEMENTWISE void inv(N_Vector x, N_Vector z) {
    const double* xd = dat(x);
    double* zd = dat(z);
    const sunindextype n = len(x);
    for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

GRANSHOCK_ELEMENTWISE void add_const(N_Vector x, realtype b, N_Vector z) {
    const double* xd = dat(x);
    double* zd = dat(z);
    const sunindextype n = len(x);
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

realtype max_norm(N_Vector x) {
    const double* xd = dat(x);
    const sunindextype n = len(x);
    double m = 0.0;
    for (sunindextype i = 0; i < n; ++i) m = std::max(m, std::abs(xd[i]));
    return m;
}

// Sum of (x_i w_i)^2 in index order (the order of the library's loop).
realtype wsqr_sum(N_Vector x, N_Vector w) {
    const double* xd = dat(x);
    const double* wd = dat(w);
    const sunindextype n = len(x);
    double s = 0.0;
    for (sunindextype i = 0; i < n; ++i) {
        const double p = xd[i] * wd[i];
        s += p * p;
    }
    return s;
}

realtype wrms_norm(N_Vector x, N_Vector w) { return std::sqrt(wsqr_sum(x, w) / static_cast<double>(len(x))); }

realtype wsqr_sum_mask(N_Vector x, N_Vector w, N_Vector id) {
    const double* xd = dat(x);
    const double* wd = dat(w);
    const double* idd = dat(id);
    const sunindextype n = len(x);
    double s = 0.0;
    for (sunindextype i = 0; i < n; ++i)
        if (idd[i] > 0.0) {
            const double p = xd[i] * wd[i];
            s += p * p;
        }
    return s;
}

realtype wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
    return std::sqrt(wsqr_sum_mask(x, w, id) / static_cast<double>(len(x)));
}

GRANSHOCK_ELEMENTWISE void compare(realtype c, N_Vector x, N_Vector z) {
    const double* xd = dat(x);
    double* zd = dat(z);
    const sunindextype n = len(x);
    for (sunindextype i = 0; i < n; ++i) zd[i] = std::abs(xd[i]) >= c ? 1.0 : 0.0;
}

// Constraint codes: 2 (x > 0), 1 (x >= 0), -1 (x <= 0), -2 (x < 0), 0 (none). m_i = 1 where violated.
booleantype constr_mask(N_Vector c, N_Vector x, N_Vector m) {
    const double* cd = dat(c);
    const double* xd = dat(x);
    double* md = dat(m);
    const sunindextype n = len(x);
    bool all = true;
    for (sunindextype i = 0; i < n; ++i) {
        md[i] = 0.0;
        if (cd[i] == 0.0) continue;
        const double p = xd[i] * cd[i];
        const bool bad = (std::abs(cd[i]) > 1.5 && p <= 0.0) || (std::abs(cd[i]) > 0.5 && p < 0.0);
        if (bad) {
            md[i] = 1.0;
            all = false;
        }
    }
    return all ? SUNTRUE : SUNFALSE;
}

realtype min_quotient(N_Vector num, N_Vector denom) {
    const double* nd = dat(num);
    const double* dd = dat(denom);
    const sunindextype n = len(num);
    bool none = true;
    double m = DBL_MAX;
    for (sunindextype i = 0; i < n; ++i) {
        if (dd[i] == 0.0) continue;
        const double q = nd[i] / dd[i];
        m = none ? q : std::min(m, q);
        none = false;
    }
    return m;
}

// z = sum_k c_k X_k, element by element (so z may be any of the X_k).
GRANSHOCK_ELEMENTWISE int linear_combination(int nv, realtype* c, N_Vector* X, N_Vector z) {
    if (nv < 1) return -1;
    double* zd = dat(z);
    const sunindextype n = len(z);
    if (nv == 1) {
        const double* x0 = dat(X[0]);
        for (sunindextype i = 0; i < n; ++i) zd[i] = c[0] * x0[i];
        return 0;
    }
    // Accumulate in the library's order: the first term, then each further vector in turn.
    thread_local std::vector<const double*> ptr;
    ptr.resize(static_cast<std::size_t>(nv));
    for (int k = 0; k < nv; ++k) ptr[static_cast<std::size_t>(k)] = dat(X[k]);
    for (sunindextype i = 0; i < n; ++i) {
        double s = c[0] * ptr[0][i];
        for (int k = 1; k < nv; ++k) s += c[k] * ptr[static_cast<std::size_t>(k)][i];
        zd[i] = s;
    }
    return 0;
}

// Z_k = a_k x + Y_k.
GRANSHOCK_ELEMENTWISE int scale_add_multi(int nv, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
    if (nv < 1) return -1;
    const double* xd = dat(x);
    const sunindextype n = len(x);
    for (int k = 0; k < nv; ++k) {
        const double* yd = dat(Y[k]);
        double* zd = dat(Z[k]);
        const double ak = a[k];
        for (sunindextype i = 0; i < n; ++i) zd[i] = ak * xd[i] + yd[i];
    }
    return 0;
}

// ----- band matrix operations -----

SUNMatrix band_clone(SUNMatrix A);

int band_zero(SUNMatrix A) {
    std::fill(SM_DATA_B(A), SM_DATA_B(A) + SM_LDATA_B(A), 0.0);
    return 0;
}

bool same_layout(SUNMatrix A, SUNMatrix B) {
    return SUNMatGetID(B) == SUNMATRIX_BAND && SM_COLUMNS_B(A) == SM_COLUMNS_B(B) && SM_ROWS_B(A) == SM_ROWS_B(B) &&
           SM_UBAND_B(A) == SM_UBAND_B(B) && SM_LBAND_B(A) == SM_LBAND_B(B) && SM_SUBAND_B(A) == SM_SUBAND_B(B);
}

// B = A. The whole storage is copied: the fill-in diagonals of a matrix that has not been factored
// hold zeros, so this is the band copy plus zeros above it.
int band_copy(SUNMatrix A, SUNMatrix B) {
    if (!same_layout(A, B)) return SUNMAT_ILL_INPUT;
    std::memcpy(SM_DATA_B(B), SM_DATA_B(A), sizeof(double) * static_cast<std::size_t>(SM_LDATA_B(A)));
    return 0;
}

// A = c A + I.
GRANSHOCK_ELEMENTWISE int band_scale_add_identity(realtype c, SUNMatrix A) {
    double* d = SM_DATA_B(A);
    const sunindextype nd = SM_LDATA_B(A);
    for (sunindextype k = 0; k < nd; ++k) d[k] *= c;
    const sunindextype n = SM_COLUMNS_B(A);
    for (sunindextype j = 0; j < n; ++j) SM_COLUMN_B(A, j)[0] += 1.0; // SM_COLUMN_B points at the diagonal
    return 0;
}

SUNMatrix band_clone(SUNMatrix A) {
    SUNMatrix B = SUNBandMatrixStorage(SM_COLUMNS_B(A), SM_UBAND_B(A), SM_LBAND_B(A), SM_SUBAND_B(A), A->sunctx);
    if (B) install_fast_band_ops(B);
    return B;
}

// ----- band LU solver -----

// The factors and the flag of the last setup (band_lu.hpp does the arithmetic).
struct BandLuSolver {
    BandLu lu;
    sunindextype last_flag = 0;
};

BandLuSolver* lu(SUNLinearSolver S) { return static_cast<BandLuSolver*>(S->content); }

SUNLinearSolver_Type lu_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID lu_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int lu_initialize(SUNLinearSolver S) {
    lu(S)->last_flag = 0;
    return 0;
}

int lu_setup(SUNLinearSolver S, SUNMatrix A) {
    if (!A || SUNMatGetID(A) != SUNMATRIX_BAND) return lu(S)->last_flag = SUNLS_ILL_INPUT;
    BandLuSolver* c = lu(S);
    c->last_flag = c->lu.factor(SM_COLS_B(A), SM_COLUMNS_B(A), SM_UBAND_B(A), SM_LBAND_B(A), SM_SUBAND_B(A));
    return c->last_flag > 0 ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
}

int lu_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype) {
    const BandLuSolver* c = lu(S);
    if (c->last_flag != 0) return SUNLS_PACKAGE_FAIL_UNREC;
    if (x != b) N_VScale(1.0, b, x);
    c->lu.solve(SM_COLS_B(A), N_VGetArrayPointer(x));
    return SUNLS_SUCCESS;
}

sunindextype lu_last_flag(SUNLinearSolver S) { return lu(S)->last_flag; }

int lu_free(SUNLinearSolver S) {
    if (!S) return 0;
    delete lu(S);
    S->content = nullptr;
    SUNLinSolFreeEmpty(S);
    return 0;
}

} // namespace

void install_fast_serial_ops(N_Vector v) {
    if (!v || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL)
        throw std::invalid_argument("install_fast_serial_ops: not a serial N_Vector");
    N_Vector_Ops o = v->ops;
    o->nvlinearsum = linear_sum;
    o->nvconst = set_const;
    o->nvprod = prod;
    o->nvdiv = div;
    o->nvscale = scale;
    o->nvabs = abs_value;
    o->nvinv = inv;
    o->nvaddconst = add_const;
    o->nvmaxnorm = max_norm;
    o->nvwrmsnorm = wrms_norm;
    o->nvwrmsnormmask = wrms_norm_mask;
    o->nvcompare = compare;
    o->nvconstrmask = constr_mask;
    o->nvminquotient = min_quotient;
    o->nvwsqrsumlocal = wsqr_sum;
    o->nvwsqrsummasklocal = wsqr_sum_mask;
    o->nvmaxnormlocal = max_norm;
    o->nvconstrmasklocal = constr_mask;
    o->nvminquotientlocal = min_quotient;
    o->nvlinearcombination = linear_combination;
    o->nvscaleaddmulti = scale_add_multi;
}

void install_fast_band_ops(SUNMatrix A) {
    if (!A || SUNMatGetID(A) != SUNMATRIX_BAND) throw std::invalid_argument("install_fast_band_ops: not a band SUNMatrix");
    if (SM_SUBAND_B(A) < SM_UBAND_B(A) + SM_LBAND_B(A))
        throw std::invalid_argument("install_fast_band_ops: storage upper bandwidth below mu + ml (no room for LU fill-in)");
    A->ops->zero = band_zero;
    A->ops->copy = band_copy;
    A->ops->scaleaddi = band_scale_add_identity;
    A->ops->clone = band_clone;
}

SUNLinearSolver make_band_lu_solver(N_Vector y, SUNMatrix A, SUNContext ctx) {
    if (!y || !A || SUNMatGetID(A) != SUNMATRIX_BAND || SM_COLUMNS_B(A) != SM_ROWS_B(A) ||
        N_VGetLength(y) != SM_ROWS_B(A))
        throw std::invalid_argument("make_band_lu_solver: needs a square band matrix matching the vector length");
    if (SM_SUBAND_B(A) < SM_UBAND_B(A) + SM_LBAND_B(A))
        throw std::invalid_argument("make_band_lu_solver: storage upper bandwidth below mu + ml (no room for LU fill-in)");
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
    if (!S) throw std::bad_alloc();
    S->content = new BandLuSolver();
    S->ops->gettype = lu_type;
    S->ops->getid = lu_id;
    S->ops->initialize = lu_initialize;
    S->ops->setup = lu_setup;
    S->ops->solve = lu_solve;
    S->ops->lastflag = lu_last_flag;
    S->ops->free = lu_free;
    return S;
}

} // namespace granshock::continuum
