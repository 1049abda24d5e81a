#pragma once
// The continuum engine's run API: a scene in, the shared Profile out (engine = "continuum").
//
// Method (see fv_scheme.hpp and integrator.hpp): the 1D Jenkins-Richman equations in the plate frame
// (wall fixed at z' = 0, g_eff(t) = -g [1 + Gamma cos(omega t)], impermeable lid at
// continuum.lid_height), finite volumes with limited reconstruction and the HLL flux, integrated by the
// backend continuum.integrator from a settled slab holding exactly N/(lx ly) per area. The run
// integrates sampling.transient_cycles cycles, then averages sampling.cycles cycles at the phases
// k/sampling.phases; profiles are reported on the lab-frame z bins of the MD.
//
// Every run stores solver statistics in Profile::stats (solver_steps, solver_rejected_steps,
// solver_rhs_evals, solver_jac_evals, solver_nonlinear_iters, solver_linear_iters, wall_seconds,
// wall_seconds_per_cycle, mass_relative_drift, min_density, min_temperature, max_volume_fraction, ...)
// and the backend in stats_text["integrator"].
//
// Errors: bad settings throw std::invalid_argument naming the key; a failure the solver cannot
// recover from throws std::runtime_error naming the run stage, cycle and phase, and the cell and its
// state. A run never returns a profile with NaN, n <= 0, T <= 0 or nu >= nu_max anywhere.
#include <functional>
#include <vector>

#include "continuum/fv_scheme.hpp"
#include "shock/profile.hpp"
#include "shock/run_control.hpp"
#include "shock/scene.hpp"

namespace granshock::continuum {

// Optional observer of every accepted step (tests: mass at every step, admissibility throughout).
// Receives the time, the full conserved state (cell-major) and the scheme it lives on: an adapted grid
// (continuum.grid = "adapted") moves its faces during the transient, so widths come from sd.
using StepObserver = std::function<void(double t, const std::vector<double>& U, const Semidiscretization& sd)>;

// Safety limits of a run (not physics; the scene does not set them).
struct SolveLimits {
    long max_steps_per_cycle = 5'000'000; // beyond this the run is stalled: throw instead of crawling
};

Profile solve(const Scene& scene, const RunControl& control, const StepObserver& observer,
              const SolveLimits& limits = {});

} // namespace granshock::continuum

namespace granshock::continuum {
inline Profile solve(const Scene& scene, const RunControl& control) { return solve(scene, control, StepObserver{}); }
} // namespace granshock::continuum
