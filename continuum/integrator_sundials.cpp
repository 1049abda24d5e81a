// The SUNDIALS backend: CVODE's variable-order, variable-step BDF on the method-of-lines system, with
// Newton iterations solved by banded LU on a SUNBandMatrix (half bandwidth 3 dof - 1: a cell's
// right-hand side reads two cells either side) and a banded difference-quotient Jacobian grouped by
// cells (dof * 5 right-hand sides per Jacobian), which CVODE reuses over many steps. This was the
// fastest of the SUNDIALS options tried (see docs/benchmarks.md): the system
// is small (a few thousand unknowns), so a direct band solve beats Krylov iterations, and
// NVECTOR_PETSC + SNES would add a parallel layer a 1D problem of this size does not need.
// The vector kernels, band matrix operations and band LU are our compiled ones (sundials_kernels.hpp):
// Debian's libsundials is built without optimisation, and its loops cost more than the physics.
// Inadmissible states (n <= 0, T <= 0, nu >= nu_max) return a recoverable error, which makes CVODE
// retry with a smaller step. A step CVODE gives up on (the constraints, the Newton iteration or the
// error test failing at every step size it tries) is retried once from the last accepted state with the
// history dropped: CVodeReInit restarts at order 1 with a fresh initial step. The high-order predictor
// built from the history is what carries a near-vacuum cell's thermal energy across its bound (seen:
// enskog closure, two-temperature friction, the adapted grid, in the frictional scene's first flight);
// the restarted step does not extrapolate it. A second failure before any accepted step is the error.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_band.h>

#include <fmt/format.h>

#include "continuum/integrator.hpp"
#include "continuum/sundials_kernels.hpp"

namespace granshock::continuum {

namespace {

// CVODE's name of a return flag. CVodeGetReturnFlagName returns a string it allocated with malloc, which
// the caller frees (the sanitizer build found the failure messages leaking it).
std::string flag_name(int flag) {
    char* s = CVodeGetReturnFlagName(flag);
    std::string name = s ? s : "unknown flag";
    std::free(s);
    return name;
}

class CvodeBdf final : public TimeIntegrator {
public:
    CvodeBdf(const Semidiscretization& sd, const IntegratorSetup& s) : sd_(sd) {
        const sunindextype N = sd.size();
        if (static_cast<sunindextype>(s.U0.size()) != N)
            throw std::invalid_argument("sundials integrator: initial state has the wrong size");
        if (SUNContext_Create(nullptr, &ctx_)) throw std::runtime_error("SUNContext_Create failed");
        y_ = N_VNew_Serial(N, ctx_);
        if (!y_) throw std::runtime_error("CVODE: allocation failed");
        // Compiled vector kernels (sundials_kernels.hpp); CVODE clones y_, so all its vectors get them.
        install_fast_serial_ops(y_);
        out_ = N_VClone(y_);
        sd.to_internal(s.U0.data(), N_VGetArrayPointer(y_), sd.cells());
        mass0_ = sd.mass(s.U0.data());
        rtol_ = s.rtol;
        atol_ = s.atol;
        mem_ = CVodeCreate(CV_BDF, ctx_);
        if (!y_ || !out_ || !mem_) { release(); throw std::runtime_error("CVODE: allocation failed"); }
        CVodeSetErrHandlerFn(mem_, &CvodeBdf::error_handler, this);
        check(CVodeInit(mem_, &CvodeBdf::rhs, s.t0, y_), "CVodeInit");
        check(CVodeSetUserData(mem_, this), "CVodeSetUserData");
        atolv_ = N_VClone(y_);
        {
            double* a = N_VGetArrayPointer(atolv_);
            const int d = sd.dof();
            const double v = s.velocity_scale;
            for (int i = 0; i < sd.cells(); ++i) {
                a[i * d + 0] = s.atol;
                a[i * d + 1] = s.atol * v;
                a[i * d + 2] = s.atol * v * v;
                if (d == 4) a[i * d + 3] = s.atol * v * v;
            }
        }
        check(CVodeSVtolerances(mem_, s.rtol, atolv_), "CVodeSVtolerances");
        const sunindextype bw = sd.half_bandwidth();
        A_ = SUNBandMatrix(N, bw, bw, ctx_);
        if (!A_) { release(); throw std::runtime_error("CVODE: band matrix allocation failed"); }
        install_fast_band_ops(A_);
        LS_ = make_band_lu_solver(y_, A_, ctx_);
        check(CVodeSetLinearSolver(mem_, LS_, A_), "CVodeSetLinearSolver");
        check(CVodeSetJacFn(mem_, &CvodeBdf::jacobian), "CVodeSetJacFn");
        fy_.resize(static_cast<std::size_t>(N));
        ytmp_.resize(static_cast<std::size_t>(N));
        ftmp_.resize(static_cast<std::size_t>(N));
        // BDF orders above 2 are not A-stable; the shock's weakly damped acoustic modes sit near the
        // imaginary axis, where CVODE's stability-limit detection lowers the order when needed.
        check(CVodeSetStabLimDet(mem_, SUNTRUE), "CVodeSetStabLimDet");
        // A lower cap (continuum.max_order) trades step size for robustness: at order 2 the frictionless
        // scene's time error at rtol 1e-3 falls (E_nu 1.02 -> 0.88 % on 120 stretched cells, fewer
        // Jacobians); the frictional one gets slightly worse (docs/benchmarks.md).
        if (s.max_order < 1 || s.max_order > 5)
            throw std::invalid_argument(fmt::format("sundials integrator: max_order = {} must be 1 to 5", s.max_order));
        check(CVodeSetMaxOrd(mem_, s.max_order), "CVodeSetMaxOrd");
        max_order_ = s.max_order;
        // The thermal energy (3/2) n T > 0 (and (3/2) n Theta >= 0) as component bounds: CVODE
        // shortens a step whose result would violate them. n > 0 is NOT given to CVODE as a
        // constraint: CVODE accepts a step with a small violation after moving the offending
        // components onto the bound (acor -= v in cvCheckConstraints), a correction applied after the
        // projection has seen the state, so the moved density would change the total mass (measured:
        // relative drifts of 4e-8 .. 3e-6 at rtol >= 1e-3, where the vacuum cells' n crosses zero in
        // the Newton iterates). The projection below rejects n <= 0 instead (a recoverable failure:
        // CVODE retries with a shorter step), so the accepted state keeps n > 0 and its exact mass.
        constraints_ = N_VClone(y_);
        double* c = N_VGetArrayPointer(constraints_);
        const int d = sd.dof();
        for (int i = 0; i < sd.cells(); ++i) {
            c[i * d + 0] = 0.0;
            c[i * d + 1] = 0.0;
            c[i * d + 2] = 2.0;
            if (d == 4) c[i * d + 3] = 1.0;
        }
        check(CVodeSetConstraints(mem_, constraints_), "CVodeSetConstraints");
        // After each step: reject (recoverably) a state with n <= 0 or nu >= nu_max, and restore the total mass
        // that the inexact Newton solve with a difference-quotient Jacobian leaves off by ~1e-12.
        check(CVodeSetProjFn(mem_, &CvodeBdf::project), "CVodeSetProjFn");
        check(CVodeSetProjErrEst(mem_, SUNFALSE), "CVodeSetProjErrEst");
        check(CVodeSetMaxNumProjFails(mem_, 50), "CVodeSetMaxNumProjFails");
        if (s.dt_max > 0.0) check(CVodeSetMaxStep(mem_, s.dt_max), "CVodeSetMaxStep");
        if (s.dt_min > 0.0) check(CVodeSetMinStep(mem_, s.dt_min), "CVodeSetMinStep");
        check(CVodeSetMaxNumSteps(mem_, 100000), "CVodeSetMaxNumSteps");
        check(CVodeSetMaxErrTestFails(mem_, 20), "CVodeSetMaxErrTestFails");
        check(CVodeSetMaxConvFails(mem_, 50), "CVodeSetMaxConvFails");
        t_ = t_prev_ = s.t0;
        t_final_hint_ = s.t0 + 1e30;
    }

    ~CvodeBdf() override { release(); }

    std::string description() const override {
        return fmt::format("sundials: CVODE BDF (orders 1-{}, stability-limit detection) in (n, n w, 3/2 n T) with "
                           "positivity constraints and mass projection, Newton with banded LU "
                           "(compiled band LU, half bandwidth {}), banded difference-quotient Jacobian",
                           max_order_, sd_.half_bandwidth());
    }

    void step() override {
        realtype tret = t_;
        last_error_.clear();
        int flag = CVode(mem_, t_final_hint_, y_, &tret, CV_ONE_STEP);
        if (flag == CV_CONSTR_FAIL || flag == CV_CONV_FAILURE || flag == CV_ERR_FAILURE) {
            // On failure CVODE leaves y_ at the last accepted state, at t_.
            earlier_ += counts();
            ++earlier_.restarts;
            check(CVodeReInit(mem_, t_, y_), "CVodeReInit");
            last_error_.clear();
            flag = CVode(mem_, t_final_hint_, y_, &tret, CV_ONE_STEP);
        }
        if (flag < 0)
            throw std::runtime_error(fmt::format("CVODE failed ({}): {}", flag_name(flag),
                                                 last_error_.empty() ? "no message" : last_error_));
        t_prev_ = t_;
        t_ = tret;
        stepped_ = true;
    }

    double time() const override { return t_; }
    double previous_time() const override { return t_prev_; }

    void interpolate(double t, std::vector<double>& U) const override {
        U.resize(static_cast<std::size_t>(sd_.size()));
        if (!stepped_) { // before the first step CVODE has no history; the state is the initial one
            sd_.to_conserved(N_VGetArrayPointer(y_), U.data(), sd_.cells());
            return;
        }
        const double tt = std::clamp(t, t_prev_, t_);
        const int flag = CVodeGetDky(mem_, tt, 0, out_);
        if (flag < 0) throw std::runtime_error(fmt::format("CVodeGetDky failed ({})", flag_name(flag)));
        sd_.to_conserved(N_VGetArrayPointer(out_), U.data(), sd_.cells());
    }

    SolverStats stats() const override {
        SolverStats s = earlier_;
        s += counts();
        s.rhs_evals += jac_rhs_evals_; // our Jacobian's evaluations, counted over every restart
        return s;
    }

private:
    // CVODE's counts since its last (re)initialisation (our Jacobian's right-hand sides left out).
    SolverStats counts() const {
        long nst = 0, netf = 0, nsf = 0, nfe = 0, nfeLS = 0, nje = 0, nni = 0, nli = 0;
        CVodeGetNumSteps(mem_, &nst);
        CVodeGetNumErrTestFails(mem_, &netf);
        CVodeGetNumStepSolveFails(mem_, &nsf);
        CVodeGetNumRhsEvals(mem_, &nfe);
        CVodeGetNumLinRhsEvals(mem_, &nfeLS);
        CVodeGetNumJacEvals(mem_, &nje);
        CVodeGetNumNonlinSolvIters(mem_, &nni);
        CVodeGetNumLinIters(mem_, &nli);
        SolverStats s;
        s.steps = nst;
        s.rejected_steps = netf + nsf;
        s.rhs_evals = nfe + nfeLS;
        s.jac_evals = nje;
        s.nonlinear_iters = nni;
        s.linear_iters = nli > 0 ? nli : nni; // a direct solve is one linear solve per Newton iteration
        return s;
    }

    static int rhs(realtype t, N_Vector y, N_Vector ydot, void* data) {
        auto* self = static_cast<CvodeBdf*>(data);
        try {
            return self->sd_.rhs_internal(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : 1;
        } catch (...) {
            return -1;
        }
    }

    // Banded difference-quotient Jacobian. A cell's right-hand side reads only the cells within
    // Semidiscretization::stencil_width = 2 of it, so perturbing the same component of every fifth cell
    // at once gives independent columns: 5 dof groups (15 right-hand sides for dof 3) instead of the
    // 2 (3 dof - 1) + 1 = 17 of CVODE's generic band DQ, whose per-column increments it otherwise
    // copies: max(sqrt(eps) |y_j|, minInc / ewt_j), minInc = 1000 |h| eps N ||f||_wrms. Written out so
    // that it runs compiled (see sundials_kernels.hpp) and fills the band storage directly.
    static int jacobian(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* data, N_Vector ewt_tmp, N_Vector,
                        N_Vector) {
        auto* self = static_cast<CvodeBdf*>(data);
        const Semidiscretization& sd = self->sd_;
        const sunindextype N = sd.size();
        const int d = sd.dof(), M = sd.cells();
        constexpr int sw = Semidiscretization::stencil_width, period = Semidiscretization::colour_period;
        const double* yd = N_VGetArrayPointer(y);
        const double* f0 = N_VGetArrayPointer(fy);
        if (CVodeGetErrWeights(self->mem_, ewt_tmp) < 0) return -1;
        const double* ewt = N_VGetArrayPointer(ewt_tmp);
        realtype h = 0;
        CVodeGetCurrentStep(self->mem_, &h);
        const double uround = DBL_EPSILON, srur = std::sqrt(uround);
        const double fnorm = N_VWrmsNorm(fy, ewt_tmp);
        const double min_inc = fnorm != 0.0 ? 1000.0 * std::abs(h) * uround * static_cast<double>(N) * fnorm : 1.0;
        double* yt = self->ytmp_.data();
        double* ft = self->ftmp_.data();
        std::copy(yd, yd + N, yt);
        // One evaluation at y that keeps every cell's closure data: each perturbed evaluation below
        // then recomputes the primitives and closures of its perturbed cells only (a fifth of them);
        // the Jacobian is bitwise the same, a run costs 10 % fewer instructions (callgrind, 200 cells).
        // (fy is CVODE's f(t, y); this evaluation reproduces it, and fills the cache.)
        ++self->jac_rhs_evals_;
        try {
            if (!sd.rhs_internal_cache(t, yd, ft)) return 1;
        } catch (...) {
            return -1;
        }
        std::vector<unsigned char>& changed = self->changed_;
        changed.assign(static_cast<std::size_t>(M), 0);
        // The increment of unknown j; a density's points down near jamming (density_increment), or every
        // Jacobian would fail and CVODE would shrink the step to its minimum and stop.
        auto increment = [&](sunindextype j, int k) {
            const double inc = std::max(srur * std::abs(yd[j]), min_inc / ewt[j]);
            return k == 0 ? density_increment(yd[j], inc) : inc;
        };
        for (int c0 = 0; c0 < std::min(period, M); ++c0)
            for (int k = 0; k < d; ++k) {
                for (int cell = c0; cell < M; cell += period) {
                    const sunindextype j = static_cast<sunindextype>(cell) * d + k;
                    yt[j] += increment(j, k);
                    changed[cell] = 1;
                }
                ++self->jac_rhs_evals_;
                bool ok = false;
                try {
                    ok = sd.rhs_internal_reuse(t, yt, ft, changed.data());
                } catch (...) {
                    return -1;
                }
                for (int cell = c0; cell < M; cell += period) changed[cell] = 0;
                if (!ok) return 1; // recoverable: CVODE retries the step shorter
                for (int cell = c0; cell < M; cell += period) {
                    const sunindextype j = static_cast<sunindextype>(cell) * d + k;
                    yt[j] = yd[j];
                    const double inv = 1.0 / increment(j, k);
                    double* col = SM_COLUMN_B(J, j);
                    // Rows of the cells within the stencil (inside the band: |i - j| <= (sw + 1) d - 1).
                    const sunindextype i0 = std::max<sunindextype>(0, static_cast<sunindextype>(cell - sw) * d);
                    const sunindextype i1 = std::min<sunindextype>(N - 1, static_cast<sunindextype>(cell + sw + 1) * d - 1);
                    for (sunindextype i = i0; i <= i1; ++i) col[i - j] = inv * (ft[i] - f0[i]);
                }
            }
        return 0;
    }

    static int project(realtype, N_Vector ycur, N_Vector corr, realtype, N_Vector, void* data) {
        auto* self = static_cast<CvodeBdf*>(data);
        const double* y = N_VGetArrayPointer(ycur);
        double* c = N_VGetArrayPointer(corr);
        const int d = self->sd_.dof(), M = self->sd_.cells();
        double mass = 0.0, rsum = 0.0;
        for (int i = 0; i < M; ++i) {
            const double n = y[i * d];
            // too long a step: retry shorter
            if (!(n > 0.0) || !(volume_fraction(n) < nu_max) || !std::isfinite(n)) return 1;
            mass += n;
            const double r = self->rtol_ * std::abs(n) + self->atol_;
            rsum += r * r;
        }
        // The correction of least weighted norm that restores sum n_i h_i = mass0: c_i proportional to
        // the squared tolerance scale of cell i (times h_i on a non-uniform grid), so vacuum cells are
        // essentially untouched.
        const Semidiscretization& sd = self->sd_;
        if (sd.uniform()) {
            const double delta = self->mass0_ / sd.width(0) - mass;
            for (int i = 0; i < M; ++i) {
                const double r = self->rtol_ * std::abs(y[i * d]) + self->atol_;
                for (int k = 0; k < d; ++k) c[i * d + k] = 0.0;
                c[i * d] = delta * r * r / rsum;
            }
            return 0;
        }
        // min sum (c_i / r_i)^2 subject to sum h_i c_i = delta: c_i = delta h_i r_i^2 / sum h_j^2 r_j^2.
        double hm = 0.0, hr = 0.0;
        for (int i = 0; i < M; ++i) {
            const double r = self->rtol_ * std::abs(y[i * d]) + self->atol_, h = sd.width(i);
            hm += h * y[i * d];
            hr += h * h * r * r;
        }
        const double delta = self->mass0_ - hm;
        for (int i = 0; i < M; ++i) {
            const double r = self->rtol_ * std::abs(y[i * d]) + self->atol_;
            for (int k = 0; k < d; ++k) c[i * d + k] = 0.0;
            c[i * d] = delta * sd.width(i) * r * r / hr;
        }
        return 0;
    }

    static void error_handler(int, const char* module, const char* function, char* msg, void* data) {
        auto* self = static_cast<CvodeBdf*>(data);
        self->last_error_ = fmt::format("{} in {}: {}", function ? function : "?", module ? module : "?", msg ? msg : "");
    }

    void check(int flag, const char* what) {
        if (flag < 0) {
            const std::string m = fmt::format("{} failed ({}): {}", what, flag, last_error_);
            release();
            throw std::runtime_error(m);
        }
    }

    void release() {
        if (mem_) CVodeFree(&mem_);
        if (LS_) SUNLinSolFree(LS_);
        if (A_) SUNMatDestroy(A_);
        if (y_) N_VDestroy(y_);
        if (constraints_) N_VDestroy(constraints_);
        if (atolv_) N_VDestroy(atolv_);
        if (out_) N_VDestroy(out_);
        if (ctx_) SUNContext_Free(&ctx_);
        mem_ = nullptr; constraints_ = nullptr; atolv_ = nullptr; LS_ = nullptr; A_ = nullptr; y_ = nullptr; out_ = nullptr; ctx_ = nullptr;
    }

    const Semidiscretization& sd_;
    SUNContext ctx_ = nullptr;
    N_Vector y_ = nullptr, out_ = nullptr, constraints_ = nullptr, atolv_ = nullptr;
    double mass0_ = 0, rtol_ = 0, atol_ = 0;
    int max_order_ = 5;
    SUNMatrix A_ = nullptr;
    SUNLinearSolver LS_ = nullptr;
    void* mem_ = nullptr;
    double t_ = 0, t_prev_ = 0, t_final_hint_ = 0;
    bool stepped_ = false;
    std::string last_error_;
    std::vector<double> fy_, ytmp_, ftmp_;
    long jac_rhs_evals_ = 0;
    SolverStats earlier_; // the counts of the runs before the restarts
    std::vector<unsigned char> changed_;
};

} // namespace

std::unique_ptr<TimeIntegrator> make_sundials_integrator(const Semidiscretization& sd, const IntegratorSetup& s) {
    return std::make_unique<CvodeBdf>(sd, s);
}

} // namespace granshock::continuum
