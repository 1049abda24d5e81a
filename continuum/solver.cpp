#include "continuum/solver.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/grid_adaptation.hpp"
#include "continuum/initial_state.hpp"
#include "continuum/integrator.hpp"
#include "continuum/limiters.hpp"
#include "continuum/petsc_session.hpp"
#include "continuum/profile_sampler.hpp"
#include "continuum/scheme_setup.hpp"

namespace granshock::continuum {

namespace {

// A sampling instant inside a cycle: a phase profile (k) or a quadrature node of a fine pressure bin.
struct SampleEvent {
    double t;
    int phase = -1;      // >= 0: profile at phase k
    int fine = -1;       // >= 0: node of fine bin b
    double weight = 0;   // quadrature weight of the node within its bin
    bool monitor = false; // an instant of the adapted grid's monitor (grid_adaptation.hpp)
};

std::vector<SampleEvent> cycle_events(const Scene& s, int cycle) {
    const double T = s.drive.period();
    std::vector<SampleEvent> ev;
    const int P = s.sampling.phases, F = s.sampling.fine_phases;
    for (int k = 0; k < P; ++k) ev.push_back({(cycle + static_cast<double>(k) / P) * T, k, -1, 0.0});
    // Three-point Gauss-Legendre per fine bin: the bin average of the plate stress, exact to degree 5.
    const double x[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
    const double w[3] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
    for (int b = 0; b < F; ++b)
        for (int g = 0; g < 3; ++g)
            ev.push_back({(cycle + (b + 0.5 * (1.0 + x[g])) / F) * T, -1, b, w[g]});
    std::sort(ev.begin(), ev.end(), [](const SampleEvent& a, const SampleEvent& b) { return a.t < b.t; });
    return ev;
}

std::vector<SampleEvent> monitor_events(const Scene& s, int cycle) {
    std::vector<SampleEvent> ev;
    for (int k = 0; k < adapt_phases; ++k) {
        SampleEvent e{(cycle + static_cast<double>(k) / adapt_phases) * s.drive.period()};
        e.monitor = true;
        ev.push_back(e);
    }
    return ev;
}

} // namespace

Profile solve(const Scene& scene, const RunControl& control, const StepObserver& observer, const SolveLimits& limits) {
    // PETSc/MPI start-up (once per process, ~0.1-1 s) is not part of a run's cost.
    ensure_petsc();
    const auto wall_start = std::chrono::steady_clock::now();
    const std::clock_t cpu_start = std::clock();
    const ContinuumSettings& cs = scene.continuum;
    if (scene.sampling.phases < 1 || scene.sampling.cycles < 1 || scene.sampling.fine_phases < 1 ||
        scene.sampling.transient_cycles < 0 || !(scene.sampling.bin_width > 0))
        throw std::invalid_argument("continuum: sampling needs phases >= 1, cycles >= 1, fine_phases >= 1, "
                                    "transient_cycles >= 0 and bin_width > 0");
    if (!(scene.drive.frequency > 0) || !std::isfinite(scene.drive.frequency))
        throw std::invalid_argument(fmt::format("continuum: drive frequency {} must be positive", scene.drive.frequency));
    if (!(cs.rtol > 0 && cs.rtol < 1) || !(cs.atol > 0))
        throw std::invalid_argument(fmt::format("continuum: rtol = {} must be in (0, 1) and atol = {} positive", cs.rtol, cs.atol));

    const std::unique_ptr<Closure> closure = make_closure(scene);
    SchemeSetup setup = scheme_setup(scene);
    // The grid may move during the transient (continuum.grid = "adapted"): the scheme, the integrator
    // and the sampler are rebuilt on the new grid, so they are held by pointer.
    std::unique_ptr<Semidiscretization> sdp = std::make_unique<Semidiscretization>(*closure, setup);
    const bool adaptive = cs.grid == "adapted";
    const double period = scene.drive.period();
    IntegratorSetup is;
    is.t0 = 0.0;
    is.U0 = settled_slab(*sdp, SlabSpec{scene.depth()});
    is.rtol = cs.rtol;
    is.atol = cs.atol;
    is.cfl = cs.cfl;
    is.max_order = cs.max_order;
    is.explicit_scheme = cs.explicit_scheme;
    is.velocity_scale = std::sqrt(scene.depth()); // sqrt(g H), g = 1
    // A step never spans more than 1/50 of a cycle: the drive changes sign within a quarter cycle,
    // and the impact must not be stepped over by a smooth free-flight stretch.
    is.dt_max = period / 50.0;
    is.dt_min = period * 1e-13;
    const double mass0 = sdp->mass(is.U0.data());
    std::unique_ptr<TimeIntegrator> integ = make_integrator(cs.integrator, *sdp, is);
    auto sampler = std::make_unique<ProfileSampler>(scene, *sdp);
    SolverStats earlier; // of the integrators of earlier grids
    int adaptations = 0;
    GridMonitor monitor(setup.length);
    const int total_cycles = scene.sampling.transient_cycles + scene.sampling.cycles;
    const long max_steps_per_cycle = limits.max_steps_per_cycle;
    long steps_this_cycle = 0;
    double min_n = std::numeric_limits<double>::infinity(), min_T = min_n, max_nu = 0.0, max_drift = 0.0;
    // U: the state after the latest accepted step (checked), U_prev: after the one before (same grid).
    std::vector<double> U = is.U0, U_prev, Ue;
    long interpolant_blends = 0;
    int cycle = 0;

    auto stage = [&]() { return cycle < scene.sampling.transient_cycles ? "transient" : "sampling"; };
    auto where = [&](double t) {
        const double ft = t / period - std::floor(t / period);
        return fmt::format("the {} (cycle {}, ft = {:.4f}, t = {:.6g})", stage(), cycle, ft, t);
    };
    auto worst_cell = [&](const std::vector<double>& V) {
        int worst = 0;
        double best = -1;
        for (int i = 0; i < sdp->cells(); ++i) {
            const double nu = volume_fraction(V[static_cast<std::size_t>(i) * sdp->dof()]);
            if (nu > best) { best = nu; worst = i; }
        }
        return "densest " + sdp->describe_cell(V.data(), worst);
    };
    auto fail = [&](const std::string& why) {
        const std::string cell = sdp->last_bad_state().found ? "last inadmissible state: " + sdp->describe(sdp->last_bad_state())
                                                            : worst_cell(U);
        throw std::runtime_error(fmt::format("continuum solver ({}) failed in {}: {}; {}", cs.integrator,
                                             where(integ->time()), why, cell));
    };
    auto take_step = [&]() {
        try {
            integ->step();
        } catch (const std::runtime_error& e) {
            fail(e.what());
        }
        if (++steps_this_cycle > max_steps_per_cycle)
            fail(fmt::format("more than {} steps in one cycle (step size {:.3g})", max_steps_per_cycle,
                             integ->time() - integ->previous_time()));
        std::swap(U, U_prev);
        integ->interpolate(integ->time(), U);
        if (!sdp->check(integ->time(), U.data()))
            fail("an accepted step left an inadmissible state: " + sdp->describe(sdp->last_bad_state()));
        for (int i = 0; i < sdp->cells(); ++i) {
            const Primitive q = sdp->primitive(U.data(), i);
            min_n = std::min(min_n, q.n);
            min_T = std::min(min_T, q.T);
            max_nu = std::max(max_nu, volume_fraction(q.n));
        }
        const double drift = std::abs(sdp->mass(U.data()) - mass0) / mass0;
        max_drift = std::max(max_drift, drift);
        // Mass moves only between cells and no flux crosses wall or lid, so any drift beyond round-off
        // is a defect, never a result.
        if (drift > 1e-9) fail(fmt::format("total mass drifted by a relative {:.3g}", drift));
        if (observer) observer(integ->time(), U, *sdp);
    };

    // The state at t in [previous_time(), time()] for the sampler and the grid remap: CVODE's interpolant,
    // unless that leaves the admissible set, which it can between two accepted states (seen: Theta = -0.2
    // at T = 328 in a hot near-vacuum cell under the lid, two-temperature, 400 uniform cells, rtol 1e-3).
    // Then the linear blend of the two accepted states, which cannot: n > 0, nu < nu_max, (3/2) n Theta >= 0
    // and E > m^2 / 2n define a convex set of the conserved unknowns, and both states are mass-exact, so the
    // blend is too (counted in the stats). Before a grid's first step, or after a step of zero length, the
    // only state there is is U, and t is its time. False if even that is inadmissible (last_bad_state says
    // why).
    auto state_at = [&](double t, std::vector<double>& out) {
        integ->interpolate(t, out);
        if (sdp->check(t, out.data())) return true;
        ++interpolant_blends;
        const double t0 = integ->previous_time(), t1 = integ->time();
        if (U_prev.size() != U.size() || !(t1 > t0)) {
            out = U;
        } else {
            const double a = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
            out.resize(U.size());
            for (std::size_t k = 0; k < U.size(); ++k) out[k] = (1.0 - a) * U_prev[k] + a * U[k];
        }
        return sdp->check(t, out.data());
    };

    for (cycle = 0; cycle < total_cycles; ++cycle) {
        steps_this_cycle = 0;
        const bool sampling = cycle >= scene.sampling.transient_cycles;
        const bool adapt = adaptive && adapts_after_cycle(cycle + 1, scene.sampling.transient_cycles);
        const std::vector<SampleEvent> ev = sampling ? cycle_events(scene, cycle)
                                            : adapt  ? monitor_events(scene, cycle)
                                                     : std::vector<SampleEvent>{};
        const double t_end = (cycle + 1) * period;
        std::size_t next = 0;
        for (;;) {
            for (; next < ev.size() && ev[next].t <= integ->time(); ++next) {
                const SampleEvent& e = ev[next];
                if (e.monitor) {
                    integ->interpolate(e.t, Ue); // a gradient: admissibility does not matter
                    monitor.add(*sdp, Ue.data());
                } else if (e.phase >= 0) {
                    if (!state_at(e.t, Ue))
                        fail("the state at a sampling phase is inadmissible: " + sdp->describe(sdp->last_bad_state()));
                    sampler->add_phase(e.phase, e.t, Ue.data());
                } else {
                    // The plate stress reads only the wall cells; it is checked to be finite.
                    integ->interpolate(e.t, Ue);
                    const double P = sdp->wall_stress(Ue.data());
                    if (!std::isfinite(P)) fail("the plate stress is not finite at a sampling instant");
                    sampler->add_pressure(e.fine, e.weight, P);
                }
            }
            if (next == ev.size() && integ->time() >= t_end) break;
            take_step();
        }
        if (sampling) sampler->end_cycle();
        if (adapt) {
            // Move the faces to the monitor of this cycle and continue from the remapped state at t_end
            // (grid_adaptation.hpp); the integrator restarts there.
            if (!state_at(t_end, Ue))
                fail(fmt::format("the state at the end of cycle {} is inadmissible: {}", cycle + 1,
                                 sdp->describe(sdp->last_bad_state())));
            U = Ue;
            try {
                restore_mass(*sdp, U, mass0); // an interpolant's mass is not projected (grid_adaptation.hpp)
            } catch (const std::invalid_argument& e) {
                fail(fmt::format("the state at the end of cycle {} cannot be remapped: {}", cycle + 1, e.what()));
            }
            setup.faces = adapted_faces(monitor.z(), monitor.value(), setup.cells, setup.length);
            monitor.clear();
            auto sd_new = std::make_unique<Semidiscretization>(*closure, setup);
            IntegratorSetup is_new = is;
            is_new.t0 = t_end;
            is_new.U0 = remap_conservative(*sdp, U.data(), setup.faces);
            if (!sd_new->check(t_end, is_new.U0.data()))
                fail("the state remapped onto the adapted grid is inadmissible: " + sd_new->describe(sd_new->last_bad_state()));
            auto integ_new = make_integrator(cs.integrator, *sd_new, is_new);
            earlier += integ->stats();
            integ = std::move(integ_new); // before the scheme it referenced goes
            sdp = std::move(sd_new);
            sampler = std::make_unique<ProfileSampler>(scene, *sdp);
            U = is_new.U0;
            U_prev.clear(); // of the old grid
            ++adaptations;
        }
        control.report(static_cast<double>(cycle + 1) / total_cycles);
    }

    Profile p;
    p.engine = "continuum";
    p.scene = effective_toml(scene);
    p.scene_source = scene.source;
    p.granshock_version = GRANSHOCK_VERSION;
    sampler->fill(p);
    for (const Field2* f : {&p.nu, &p.T, &p.w, &p.Theta})
        for (double v : f->v)
            if (!std::isfinite(v)) fail("a sampled profile value is not finite");
    for (double v : p.plate_pressure)
        if (!std::isfinite(v)) fail("a plate-pressure value is not finite");

    SolverStats st = earlier;
    st += integ->stats();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    p.stats["solver_steps"] = static_cast<double>(st.steps);
    p.stats["solver_rejected_steps"] = static_cast<double>(st.rejected_steps);
    p.stats["solver_rhs_evals"] = static_cast<double>(st.rhs_evals);
    p.stats["solver_jac_evals"] = static_cast<double>(st.jac_evals);
    p.stats["solver_nonlinear_iters"] = static_cast<double>(st.nonlinear_iters);
    p.stats["solver_linear_iters"] = static_cast<double>(st.linear_iters);
    p.stats["wall_seconds"] = wall;
    p.stats["wall_seconds_per_cycle"] = wall / total_cycles;
    // CPU time too: the machine is shared, and wall time then measures the neighbours as well.
    const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    p.stats["cpu_seconds"] = cpu;
    p.stats["cpu_seconds_per_cycle"] = cpu / total_cycles;
    p.stats["cycles_total"] = total_cycles;
    p.stats["cells"] = sdp->cells();
    p.stats["dz"] = sdp->min_width(); // the finest cell (the only width on a uniform grid)
    p.stats["dz_max"] = sdp->max_width();
    if (adaptations == 0) { // a stretched (or uniform) grid's fine region; an adapted grid has none
        int fine = 0;
        while (fine < sdp->cells() && sdp->width(fine) <= sdp->min_width() * (1.0 + 1e-9)) ++fine;
        p.stats["fine_cells"] = fine;
        p.stats["fine_height"] = sdp->face(fine);
    }
    p.stats["lid_height"] = sdp->length();
    p.stats["grid_adaptations"] = adaptations;
    p.stats["interpolant_blends"] = static_cast<double>(interpolant_blends);
    p.stats["mass_per_area"] = mass0;
    p.stats["mass_relative_drift"] = max_drift;
    p.stats["min_density"] = min_n;
    p.stats["min_temperature"] = min_T;
    p.stats["max_volume_fraction"] = max_nu;
    p.stats["mpi_ranks"] = petsc_size();
    p.stats_text["integrator"] = integ->description();
    p.stats_text["closure"] = closure->name();
    p.stats_text["limiter"] = cs.limiter;
    p.stats_text["grid"] = cs.grid;
    p.stats_text["friction"] = cs.friction;
    p.stats_text["plate_bc"] = cs.plate_bc;
    return p;
}

} // namespace granshock::continuum
