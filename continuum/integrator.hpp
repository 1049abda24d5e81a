#pragma once
// Time integrators of the method-of-lines system, registered by name ([continuum] integrator):
//   "sundials"  CVODE, variable-order BDF, Newton with a banded direct solver (SUNBandMatrix and our
//               compiled band LU) and a banded difference-quotient Jacobian; serial N_Vector.
//   "petsc"     PETSc TS, adaptive BDF2 on a DMDA (parallel with mpiexec), Newton with a Jacobian by
//               coloured finite differences over the DMDA's stencil and a direct LU (MUMPS) solve.
//   "explicit"  Shu-Osher SSP-RK3 (or forward Euler, explicit_scheme) at the CFL limit, the reference the
//               fast backends are measured against.
// The driver advances one step at a time and samples by interpolation inside the last step, so the
// output times never constrain the step size.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "continuum/fv_scheme.hpp"

namespace granshock::continuum {

struct SolverStats {
    long steps = 0, rejected_steps = 0, rhs_evals = 0, jac_evals = 0, nonlinear_iters = 0, linear_iters = 0;
    long restarts = 0; // sundials: restarts from the last accepted state after a failed step
    // Sums the counts of several integrators (an adapted grid restarts one per grid).
    SolverStats& operator+=(const SolverStats& o) {
        steps += o.steps;
        rejected_steps += o.rejected_steps;
        rhs_evals += o.rhs_evals;
        jac_evals += o.jac_evals;
        nonlinear_iters += o.nonlinear_iters;
        linear_iters += o.linear_iters;
        restarts += o.restarts;
        return *this;
    }
};

struct IntegratorSetup {
    double t0 = 0;
    std::vector<double> U0;    // initial conserved state, cell-major, size() entries
    double rtol = 1e-5, atol = 1e-8;
    // Absolute tolerances per unknown are atol times a unit scale: 1 for n, v for n w and v^2 for the
    // energies, with v^2 = g H the layer's velocity scale squared (so atol keeps one meaning for every
    // component instead of mixing densities and energies). Set by solve(); 1 if left alone.
    double velocity_scale = 1.0;
    double cfl = 0.4;          // explicit only
    int max_order = 5;         // sundials only: highest BDF order
    std::string explicit_scheme = "ssprk3"; // explicit only: "ssprk3" or "euler" (one stage)
    double dt_max = 0;         // largest step (0 = unlimited)
    double dt_min = 0;         // a step below this is an unrecoverable failure
};

class TimeIntegrator {
public:
    virtual ~TimeIntegrator() = default;
    // Backend description for Profile::stats_text["integrator"], e.g. "sundials: CVODE BDF, band LU".
    virtual std::string description() const = 0;
    // Takes one accepted step (internal rejections included). Throws std::runtime_error when the
    // integrator cannot continue; the message says why, without phase or cell (the driver adds those).
    virtual void step() = 0;
    virtual double time() const = 0;
    virtual double previous_time() const = 0;
    // State at t in [previous_time(), time()], the whole grid on every rank.
    virtual void interpolate(double t, std::vector<double>& U) const = 0;
    virtual SolverStats stats() const = 0;
};

// The difference increment of a density unknown n for the implicit backends' Jacobians: +h, or -h
// where n + h would reach the jamming density. A cold bed pressed onto the plate gets within a relative
// 1e-8 of nu_max (the frictional scene's first cycle), below either backend's increment; perturbed
// upwards the state is inadmissible and the whole Jacobian fails.
inline double density_increment(double n, double h) { return volume_fraction(n + h) < nu_max ? h : -h; }

using IntegratorFactory =
    std::function<std::unique_ptr<TimeIntegrator>(const Semidiscretization&, const IntegratorSetup&)>;

// Throws std::invalid_argument naming the known integrators.
std::unique_ptr<TimeIntegrator> make_integrator(const std::string& name, const Semidiscretization& sd,
                                                const IntegratorSetup& setup);
void register_integrator(const std::string& name, IntegratorFactory factory);
std::vector<std::string> integrator_names();

// The built-in backends (integrator_*.cpp).
std::unique_ptr<TimeIntegrator> make_explicit_integrator(const Semidiscretization&, const IntegratorSetup&);
std::unique_ptr<TimeIntegrator> make_sundials_integrator(const Semidiscretization&, const IntegratorSetup&);
std::unique_ptr<TimeIntegrator> make_petsc_integrator(const Semidiscretization&, const IntegratorSetup&);

} // namespace granshock::continuum
