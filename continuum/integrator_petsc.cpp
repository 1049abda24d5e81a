// The PETSc backend: TS with adaptive BDF2 (TSBDF) on a 1D DMDA (dof 3 or 4, stencil width 2, ghosted
// boundaries that the scheme fills with mirror states). Newton (SNES) with a Jacobian by coloured finite
// differences (5 dof colours: one right-hand side per colour, see fd_jacobian), solved by a
// direct LU factorisation (MUMPS), which works unchanged on one rank or many and gives the same answer
// to round-off - so `mpiexec -n 2` reproduces the serial run. The right-hand side of a rank's cells is
// the same arithmetic as in serial (fv_scheme.hpp); only reductions (norms) change order.
// Options: the TS has the prefix "continuum_", so e.g. -continuum_ts_bdf_order 3 or
// -continuum_ts_adapt_monitor reach it from the command line.
// An inadmissible state makes the right-hand side NaN on its rank; the global norm is NaN on every
// rank, the Newton solve fails collectively and TS retries with a smaller step.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <petscdmda.h>
#include <petscts.h>

#include <fmt/format.h>

#include "continuum/integrator.hpp"
#include "continuum/petsc_session.hpp"

namespace granshock::continuum {

namespace {

void pcheck(PetscErrorCode ierr, const char* what) {
    if (!ierr) return;
    const char* text = nullptr;
    PetscErrorMessage(ierr, &text, nullptr);
    throw std::runtime_error(fmt::format("PETSc: {} failed (error {}: {})", what, static_cast<int>(ierr), text ? text : "?"));
}

class PetscTsBdf final : public TimeIntegrator {
public:
    PetscTsBdf(const Semidiscretization& sd, const IntegratorSetup& s) : sd_(sd) {
        ensure_petsc();
        if (static_cast<int>(s.U0.size()) != sd.size())
            throw std::invalid_argument("petsc integrator: initial state has the wrong size");
        try {
            build(s);
        } catch (...) {
            release();
            throw;
        }
    }
    ~PetscTsBdf() override { release(); }

    std::string description() const override {
        PetscMPIInt size = 1;
        MPI_Comm_size(PETSC_COMM_WORLD, &size);
        return fmt::format("petsc: TS BDF2 (adaptive) in (n, n w, 3/2 n T), SNES Newton, Jacobian by coloured differences ({} colours), "
                           "LU (MUMPS), {} rank{}", colors_, size, size > 1 ? "s" : "");
    }

    void step() override {
        pcheck(TSStep(ts_), "TSStep");
        TSConvergedReason reason;
        pcheck(TSGetConvergedReason(ts_, &reason), "TSGetConvergedReason");
        if (reason < 0)
            throw std::runtime_error(fmt::format("PETSc TS diverged ({})", TSConvergedReasons[reason]));
        PetscReal t, tp;
        pcheck(TSGetTime(ts_, &t), "TSGetTime");
        pcheck(TSGetPrevTime(ts_, &tp), "TSGetPrevTime");
        t_ = t;
        t_prev_ = tp;
    }

    double time() const override { return t_; }
    double previous_time() const override { return t_prev_; }

    void interpolate(double t, std::vector<double>& U) const override {
        const double tt = std::clamp(t, t_prev_, t_);
        if (tt >= t_) {
            Vec X;
            pcheck(TSGetSolution(ts_, &X), "TSGetSolution");
            pcheck(VecCopy(X, Xi_), "VecCopy");
        } else {
            pcheck(TSInterpolate(ts_, tt, Xi_), "TSInterpolate");
        }
        gather(Xi_, U);
    }

    SolverStats stats() const override {
        PetscInt steps = 0, rej = 0, nl = 0, lin = 0;
        TSGetStepNumber(ts_, &steps);
        TSGetStepRejections(ts_, &rej);
        TSGetSNESIterations(ts_, &nl);
        TSGetKSPIterations(ts_, &lin);
        SolverStats st;
        st.steps = steps;
        st.rejected_steps = rej;
        st.rhs_evals = rhs_evals_;
        st.jac_evals = jac_evals_;
        st.nonlinear_iters = nl;
        st.linear_iters = lin;
        return st;
    }

private:
    void build(const IntegratorSetup& s) {
        const PetscInt M = sd_.cells(), d = sd_.dof();
        pcheck(DMDACreate1d(PETSC_COMM_WORLD, DM_BOUNDARY_GHOSTED, M, d, Semidiscretization::stencil_width, nullptr, &da_),
               "DMDACreate1d");
        pcheck(DMSetUp(da_), "DMSetUp");
        PetscInt xs, xm, gxs, gxm;
        pcheck(DMDAGetCorners(da_, &xs, nullptr, nullptr, &xm, nullptr, nullptr), "DMDAGetCorners");
        pcheck(DMDAGetGhostCorners(da_, &gxs, nullptr, nullptr, &gxm, nullptr, nullptr), "DMDAGetGhostCorners");
        if (gxs != xs - 2 || gxm != xm + 4 || xm < 2)
            throw std::runtime_error(fmt::format("petsc integrator: unexpected DMDA layout (cells {}..{}, ghosts {}..{})",
                                                 xs, xs + xm, gxs, gxs + gxm));
        xs_ = xs;
        xm_ = xm;
        // The grid's geometry on the DMDA: its coordinates are the cell centres (uniform or stretched;
        // the scheme itself reads the widths from the Semidiscretization, identical on every rank).
        {
            DM cdm;
            Vec coords;
            pcheck(DMGetCoordinateDM(da_, &cdm), "DMGetCoordinateDM");
            pcheck(DMCreateGlobalVector(cdm, &coords), "DMCreateGlobalVector(coordinates)");
            PetscScalar* c;
            pcheck(VecGetArray(coords, &c), "VecGetArray(coordinates)");
            for (PetscInt i = 0; i < xm; ++i) c[i] = sd_.centre(static_cast<int>(xs + i));
            pcheck(VecRestoreArray(coords, &c), "VecRestoreArray(coordinates)");
            pcheck(DMSetCoordinates(da_, coords), "DMSetCoordinates");
            pcheck(VecDestroy(&coords), "VecDestroy(coordinates)");
        }
        pcheck(DMCreateGlobalVector(da_, &X_), "DMCreateGlobalVector");
        pcheck(VecDuplicate(X_, &Xi_), "VecDuplicate");
        {
            PetscScalar* x;
            pcheck(VecGetArray(X_, &x), "VecGetArray");
            sd_.to_internal(s.U0.data() + xs * d, x, static_cast<int>(xm));
            pcheck(VecRestoreArray(X_, &x), "VecRestoreArray");
        }
        pcheck(VecScatterCreateToAll(X_, &to_all_, &Xall_), "VecScatterCreateToAll");

        // Jacobian structure and colouring from the DMDA stencil.
        pcheck(DMSetMatType(da_, MATAIJ), "DMSetMatType");
        pcheck(DMCreateMatrix(da_, &J_), "DMCreateMatrix");
        pcheck(DMCreateMatrix(da_, &Jrhs_), "DMCreateMatrix");
        colors_ = fd_period * static_cast<int>(d);
        pcheck(VecDuplicate(X_, &F0_), "VecDuplicate");
        pcheck(VecDuplicate(X_, &Fp_), "VecDuplicate");
        pcheck(VecDuplicate(X_, &Up_), "VecDuplicate");
        pcheck(DMCreateLocalVector(da_, &Ul_), "DMCreateLocalVector");

        pcheck(TSCreate(PETSC_COMM_WORLD, &ts_), "TSCreate");
        pcheck(TSSetApplicationContext(ts_, this), "TSSetApplicationContext");
        pcheck(TSSetOptionsPrefix(ts_, "continuum_"), "TSSetOptionsPrefix");
        pcheck(TSSetDM(ts_, da_), "TSSetDM");
        pcheck(TSSetProblemType(ts_, TS_NONLINEAR), "TSSetProblemType");
        pcheck(TSSetType(ts_, TSBDF), "TSSetType");
        pcheck(TSBDFSetOrder(ts_, 2), "TSBDFSetOrder");
        pcheck(TSSetRHSFunction(ts_, nullptr, &PetscTsBdf::rhs_function, this), "TSSetRHSFunction");
        pcheck(TSSetRHSJacobian(ts_, J_, J_, &PetscTsBdf::rhs_jacobian, this), "TSSetRHSJacobian");
        pcheck(TSSetFunctionDomainError(ts_, &PetscTsBdf::domain_check), "TSSetFunctionDomainError");
        pcheck(TSSetTime(ts_, s.t0), "TSSetTime");
        const double dt0 = s.dt_max > 0.0 ? std::min(1e-3, 0.01 * s.dt_max) : 1e-3;
        pcheck(TSSetTimeStep(ts_, dt0), "TSSetTimeStep");
        pcheck(TSSetMaxTime(ts_, 1e300), "TSSetMaxTime");
        pcheck(TSSetMaxSteps(ts_, PETSC_MAX_INT - 1), "TSSetMaxSteps");
        pcheck(TSSetExactFinalTime(ts_, TS_EXACTFINALTIME_INTERPOLATE), "TSSetExactFinalTime");
        pcheck(VecDuplicate(X_, &atolv_), "VecDuplicate");
        {
            PetscScalar* a;
            pcheck(VecGetArray(atolv_, &a), "VecGetArray");
            const double v = s.velocity_scale;
            for (PetscInt i = 0; i < xm; ++i) {
                a[i * d + 0] = s.atol;
                a[i * d + 1] = s.atol * v;
                a[i * d + 2] = s.atol * v * v;
                if (d == 4) a[i * d + 3] = s.atol * v * v;
            }
            pcheck(VecRestoreArray(atolv_, &a), "VecRestoreArray");
        }
        pcheck(TSSetTolerances(ts_, PETSC_DECIDE, atolv_, s.rtol, nullptr), "TSSetTolerances");
        pcheck(TSSetMaxSNESFailures(ts_, -1), "TSSetMaxSNESFailures");
        pcheck(TSSetMaxStepRejections(ts_, 100), "TSSetMaxStepRejections");
        TSAdapt adapt;
        pcheck(TSGetAdapt(ts_, &adapt), "TSGetAdapt");
        pcheck(TSAdaptSetStepLimits(adapt, s.dt_min > 0 ? s.dt_min : 1e-14,
                                    s.dt_max > 0 ? s.dt_max : PETSC_DEFAULT), "TSAdaptSetStepLimits");
        SNES snes;
        pcheck(TSGetSNES(ts_, &snes), "TSGetSNES");
        // Newton to a residual reduction of 1e-8: looser solves (1e-4 tried) are cheaper but leave
        // iterates that depend on the round-off of the parallel LU, and mpiexec -n 2 then differs from
        // serial by ~1e-9 instead of ~1e-12.
        pcheck(SNESSetTolerances(snes, PETSC_DEFAULT, 1e-8, PETSC_DEFAULT, 10, PETSC_DEFAULT), "SNESSetTolerances");
        // Reuse the right-hand side's Jacobian over many steps (like CVODE): the colouring costs 5 dof
        // right-hand sides. Policy: a fresh colouring every 20 steps, after a rejected step, or when
        // the last Newton solve needed more than 5 iterations; otherwise rhs_jacobian() hands TS the
        // cached matrix. The Newton matrix shift I - J (and its LU) is rebuilt from the cached J when
        // the step size has changed by more than 30 % since it was formed (CVODE's rule for its
        // gamma), and kept otherwise (SNES lag -1). Reusing the factorisation whatever the step
        // (the earlier policy) kept a shift that could be far off after the adaptive steps changed,
        // and then the solves took 9-10 iterations and there were 2 rejections per 3 steps.
        pcheck(SNESSetLagJacobianPersists(snes, PETSC_TRUE), "SNESSetLagJacobianPersists");
        pcheck(SNESSetLagPreconditionerPersists(snes, PETSC_TRUE), "SNESSetLagPreconditionerPersists");
        pcheck(SNESSetLagJacobian(snes, -2), "SNESSetLagJacobian");
        pcheck(SNESSetLagPreconditioner(snes, -2), "SNESSetLagPreconditioner");
        pcheck(TSSetPreStage(ts_, &PetscTsBdf::pre_stage), "TSSetPreStage");
        pcheck(TSSetErrorIfStepFails(ts_, PETSC_FALSE), "TSSetErrorIfStepFails");
        snes_ = snes;
        // Full Newton steps: the implicit BDF residual is smooth and the step size control already
        // guards the nonlinearity; backtracking would only add residual evaluations.
        SNESLineSearch ls;
        pcheck(SNESGetLineSearch(snes, &ls), "SNESGetLineSearch");
        pcheck(SNESLineSearchSetType(ls, SNESLINESEARCHBASIC), "SNESLineSearchSetType");
        KSP ksp;
        PC pc;
        pcheck(SNESGetKSP(snes, &ksp), "SNESGetKSP");
        pcheck(KSPSetType(ksp, KSPPREONLY), "KSPSetType");
        pcheck(KSPGetPC(ksp, &pc), "KSPGetPC");
        pcheck(PCSetType(pc, PCLU), "PCSetType");
        pcheck(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS), "PCFactorSetMatSolverType");
        pcheck(TSSetSolution(ts_, X_), "TSSetSolution");
        pcheck(TSSetFromOptions(ts_), "TSSetFromOptions");
        pcheck(TSSetUp(ts_), "TSSetUp");
        t_ = t_prev_ = s.t0;
    }

    void gather(Vec v, std::vector<double>& U) const {
        pcheck(VecScatterBegin(to_all_, v, Xall_, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
        pcheck(VecScatterEnd(to_all_, v, Xall_, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
        const PetscScalar* a;
        pcheck(VecGetArrayRead(Xall_, &a), "VecGetArrayRead");
        U.resize(static_cast<std::size_t>(sd_.size()));
        sd_.to_conserved(a, U.data(), sd_.cells());
        pcheck(VecRestoreArrayRead(Xall_, &a), "VecRestoreArrayRead");
    }

    PetscErrorCode evaluate(PetscReal t, Vec U, Vec F) {
        ++rhs_evals_;
        Vec Ul;
        PetscCall(DMGetLocalVector(da_, &Ul));
        PetscCall(DMGlobalToLocalBegin(da_, U, INSERT_VALUES, Ul));
        PetscCall(DMGlobalToLocalEnd(da_, U, INSERT_VALUES, Ul));
        PetscScalar* ul;
        PetscScalar* f;
        PetscCall(VecGetArray(Ul, &ul));
        PetscCall(VecGetArray(F, &f));
        bool ok = false;
        try {
            ok = sd_.rhs_internal_ghosted(t, ul, static_cast<int>(xs_), static_cast<int>(xs_ + xm_), f);
        } catch (...) {
            ok = false;
        }
        if (!ok) std::fill(f, f + xm_ * sd_.dof(), std::numeric_limits<double>::quiet_NaN());
        PetscCall(VecRestoreArray(F, &f));
        PetscCall(VecRestoreArray(Ul, &ul));
        PetscCall(DMRestoreLocalVector(da_, &Ul));
        return 0;
    }

    static PetscErrorCode rhs_function(TS, PetscReal t, Vec U, Vec F, void* ctx) {
        return static_cast<PetscTsBdf*>(ctx)->evaluate(t, U, F);
    }

    // The right-hand side's Jacobian at U by coloured forward differences, into P. A cell's right-hand
    // side reads only the cells within stencil_width = 2 of it, so the same component of every fifth
    // cell is perturbed at once (fd_period * dof right-hand sides). The increment is that of PETSc's
    // MatFDColoring ("wp": h = sqrt(eps) sqrt(1 + |U|_2), the same for every unknown), with one
    // difference, the reason this is written out: a density within h of the jamming density is
    // perturbed downwards (density_increment). MatFDColoring cannot be told so; its NaN Jacobian made
    // TS reject every step (a bed a relative 1e-9 from nu_max stopped it at its first step).
    PetscErrorCode fd_jacobian(PetscReal t, Vec U, Mat P) {
        const PetscInt d = sd_.dof(), M = sd_.cells();
        PetscCall(evaluate(t, U, F0_));
        PetscReal unorm = 0;
        PetscCall(VecNorm(U, NORM_2, &unorm));
        const double h = std::sqrt(std::numeric_limits<double>::epsilon()) * std::sqrt(1.0 + unorm);
        // The state of the owned cells and their ghosts: the increment of a neighbour's unknown.
        PetscCall(DMGlobalToLocalBegin(da_, U, INSERT_VALUES, Ul_));
        PetscCall(DMGlobalToLocalEnd(da_, U, INSERT_VALUES, Ul_));
        const PetscScalar* ul;
        PetscCall(VecGetArrayRead(Ul_, &ul));
        const PetscInt gxs = xs_ - Semidiscretization::stencil_width;
        auto increment = [&](PetscInt cell, PetscInt k) {
            return k == 0 ? density_increment(ul[(cell - gxs) * d], h) : h;
        };
        // dq_ holds, per owned cell, the d x d block of its rows and the perturbed cell's columns,
        // filled one colour component k at a time and handed to P block-wise (MatSetValues per entry
        // cost as much as the right-hand sides).
        std::vector<double>& dq = dq_;
        dq.resize(static_cast<std::size_t>(xm_ * d * d)); // every entry that is read is written first
        // The first cell at or above `from` of colour c0 (cell % fd_period == c0).
        auto first_of_colour = [](PetscInt c0, PetscInt from) {
            return from + ((c0 - from % fd_period) + fd_period) % fd_period;
        };
        // The perturbed cell of colour c0 within the stencil of owned cell xs_ + i (-1 if none).
        auto column_cell = [&](PetscInt c0, PetscInt i) {
            const PetscInt c = first_of_colour(c0, xs_ + i - Semidiscretization::stencil_width);
            return c >= 0 && c < M ? c : PetscInt{-1};
        };
        for (PetscInt c0 = 0; c0 < fd_period; ++c0) {
            for (PetscInt k = 0; k < d; ++k) {
                PetscCall(VecCopy(U, Up_));
                PetscScalar* up;
                PetscCall(VecGetArray(Up_, &up));
                for (PetscInt cell = first_of_colour(c0, xs_); cell < xs_ + xm_; cell += fd_period)
                    up[(cell - xs_) * d + k] += increment(cell, k);
                PetscCall(VecRestoreArray(Up_, &up));
                PetscCall(evaluate(t, Up_, Fp_));
                const PetscScalar *f0, *fp;
                PetscCall(VecGetArrayRead(F0_, &f0));
                PetscCall(VecGetArrayRead(Fp_, &fp));
                for (PetscInt i = 0; i < xm_; ++i) {
                    const PetscInt c = column_cell(c0, i);
                    if (c < 0) continue;
                    const double inv = 1.0 / increment(c, k);
                    for (PetscInt r = 0; r < d; ++r) dq[(i * d + r) * d + k] = inv * (fp[i * d + r] - f0[i * d + r]);
                }
                PetscCall(VecRestoreArrayRead(Fp_, &fp));
                PetscCall(VecRestoreArrayRead(F0_, &f0));
            }
            // A 1D DMDA numbers the unknowns in natural order on every rank count: block row = cell.
            for (PetscInt i = 0; i < xm_; ++i) {
                const PetscInt c = column_cell(c0, i), row = xs_ + i;
                if (c >= 0) PetscCall(MatSetValuesBlocked(P, 1, &row, 1, &c, dq.data() + i * d * d, INSERT_VALUES));
            }
        }
        PetscCall(VecRestoreArrayRead(Ul_, &ul));
        PetscCall(MatAssemblyBegin(P, MAT_FINAL_ASSEMBLY));
        PetscCall(MatAssemblyEnd(P, MAT_FINAL_ASSEMBLY));
        return 0;
    }

    static PetscErrorCode rhs_jacobian(TS, PetscReal t, Vec U, Mat A, Mat P, void* ctx) {
        auto* self = static_cast<PetscTsBdf*>(ctx);
        if (self->want_fresh_ || !self->have_jrhs_) {
            ++self->jac_evals_;
            PetscCall(self->fd_jacobian(t, U, P));
            PetscCall(MatCopy(P, self->Jrhs_, SAME_NONZERO_PATTERN));
            self->have_jrhs_ = true;
            self->want_fresh_ = false;
        } else {
            PetscCall(MatCopy(self->Jrhs_, P, SAME_NONZERO_PATTERN));
        }
        if (A != P) {
            PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
            PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
        }
        return 0;
    }

    // Before each attempt at a step (retries included): a retry always gets a fresh Jacobian.
    static PetscErrorCode pre_stage(TS ts, PetscReal) {
        void* ctx;
        PetscCall(TSGetApplicationContext(ts, &ctx));
        auto* self = static_cast<PetscTsBdf*>(ctx);
        PetscReal t0;
        PetscInt its = 0;
        PetscCall(TSGetTime(ts, &t0));
        PetscCall(SNESGetIterationNumber(self->snes_, &its));
        const bool retry = self->stage_calls_ > 0 && t0 == self->last_stage_start_;
        const bool fresh = retry || ++self->steps_since_jac_ >= 20 || its > 5 || self->stage_calls_ == 0;
        ++self->stage_calls_;
        self->last_stage_start_ = t0;
        if (fresh) {
            self->steps_since_jac_ = 0;
            self->want_fresh_ = true;
        }
        PetscReal dt = 0;
        PetscCall(TSGetTimeStep(ts, &dt));
        const bool reshift = fresh || !(self->factored_dt_ > 0) || std::abs(dt / self->factored_dt_ - 1.0) > 0.3;
        if (reshift) self->factored_dt_ = dt;
        PetscCall(SNESSetLagJacobian(self->snes_, reshift ? -2 : -1));
        PetscCall(SNESSetLagPreconditioner(self->snes_, reshift ? -2 : -1));
        return 0;
    }

    // Rejects a step whose new state is inadmissible anywhere (collective).
    static PetscErrorCode domain_check(TS ts, PetscReal t, Vec Y, PetscBool* accept) {
        void* ctx;
        PetscCall(TSGetApplicationContext(ts, &ctx));
        auto* self = static_cast<PetscTsBdf*>(ctx);
        const PetscScalar* y;
        PetscCall(VecGetArrayRead(Y, &y));
        int ok = 1;
        const int d = self->sd_.dof();
        for (PetscInt i = 0; i < self->xm_ && ok; ++i) {
            const double* u = y + i * d;
            const double n = u[0];
            ok = std::isfinite(n) && std::isfinite(u[1]) && std::isfinite(u[2]) && n > 0 && u[2] > 0 &&
                 volume_fraction(n) < nu_max && (d == 3 || u[3] >= 0);
        }
        PetscCall(VecRestoreArrayRead(Y, &y));
        int all = 0;
        PetscCallMPI(MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, PETSC_COMM_WORLD));
        *accept = all ? PETSC_TRUE : PETSC_FALSE;
        return 0;
    }

    void release() {
        if (ts_) TSDestroy(&ts_);
        if (Ul_) VecDestroy(&Ul_);
        if (Up_) VecDestroy(&Up_);
        if (Fp_) VecDestroy(&Fp_);
        if (F0_) VecDestroy(&F0_);
        if (J_) MatDestroy(&J_);
        if (Jrhs_) MatDestroy(&Jrhs_);
        if (to_all_) VecScatterDestroy(&to_all_);
        if (Xall_) VecDestroy(&Xall_);
        if (Xi_) VecDestroy(&Xi_);
        if (X_) VecDestroy(&X_);
        if (atolv_) VecDestroy(&atolv_);
        if (da_) DMDestroy(&da_);
    }

    const Semidiscretization& sd_;
    DM da_ = nullptr;
    TS ts_ = nullptr;
    Vec X_ = nullptr, Xi_ = nullptr, Xall_ = nullptr, atolv_ = nullptr;
    VecScatter to_all_ = nullptr;
    Mat J_ = nullptr, Jrhs_ = nullptr; // Newton matrix (TS shifts it) and the cached right-hand side Jacobian
    bool want_fresh_ = true, have_jrhs_ = false;
    double factored_dt_ = 0; // step size the current Newton matrix was formed with
    static constexpr PetscInt fd_period = Semidiscretization::colour_period; // cells between same colours
    Vec F0_ = nullptr, Fp_ = nullptr, Up_ = nullptr, Ul_ = nullptr; // the difference Jacobian's work vectors
    std::vector<double> dq_;
    PetscInt xs_ = 0, xm_ = 0;
    int colors_ = 0;
    double t_ = 0, t_prev_ = 0;
    long rhs_evals_ = 0, jac_evals_ = 0;
    SNES snes_ = nullptr;
    int steps_since_jac_ = 0;
    long stage_calls_ = 0;
    double last_stage_start_ = 0;
};

} // namespace

std::unique_ptr<TimeIntegrator> make_petsc_integrator(const Semidiscretization& sd, const IntegratorSetup& s) {
    return std::make_unique<PetscTsBdf>(sd, s);
}

} // namespace granshock::continuum
