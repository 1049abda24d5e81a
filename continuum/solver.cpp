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

namespace {

// The run's settings that the scene's validation cannot know the engine needs.
void check_settings(const Scene& scene) {
    const ContinuumSettings& cs = scene.continuum;
    if (scene.sampling.phases < 1 || scene.sampling.cycles < 1 || scene.sampling.fine_phases < 1 ||
        scene.sampling.transient_cycles < 0 || !(scene.sampling.bin_width > 0))
        throw std::invalid_argument("continuum: sampling needs phases >= 1, cycles >= 1, fine_phases >= 1, "
                                    "transient_cycles >= 0 and bin_width > 0");
    if (!(scene.drive.frequency > 0) || !std::isfinite(scene.drive.frequency))
        throw std::invalid_argument(fmt::format("continuum: drive frequency {} must be positive", scene.drive.frequency));
    if (!(cs.rtol > 0 && cs.rtol < 1) || !(cs.atol > 0))
        throw std::invalid_argument(fmt::format("continuum: rtol = {} must be in (0, 1) and atol = {} positive", cs.rtol, cs.atol));
}

// One run: the scheme on its grid, the integrator and the sampler, cycle after cycle. The grid may move
// during the transient (continuum.grid = "adapted"): scheme, integrator and sampler are then rebuilt on the
// new grid, so they are held by pointer.
class ShockRun {
public:
    ShockRun(const Scene& scene, const RunControl& control, const StepObserver& observer, const SolveLimits& limits)
        : scene_(scene), cs_(scene.continuum), control_(control), observer_(observer), limits_(limits),
          wall_start_(std::chrono::steady_clock::now()), cpu_start_(std::clock()), closure_(make_closure(scene)),
          setup_(scheme_setup(scene)), sdp_(std::make_unique<Semidiscretization>(*closure_, setup_)),
          adaptive_(cs_.grid == "adapted"), period_(scene.drive.period()), monitor_(setup_.length),
          total_cycles_(scene.sampling.transient_cycles + scene.sampling.cycles) {
        is_.t0 = 0.0;
        is_.U0 = settled_slab(*sdp_, SlabSpec{scene.depth()});
        is_.rtol = cs_.rtol;
        is_.atol = cs_.atol;
        is_.cfl = cs_.cfl;
        is_.max_order = cs_.max_order;
        is_.explicit_scheme = cs_.explicit_scheme;
        is_.velocity_scale = std::sqrt(scene.depth()); // sqrt(g H), g = 1
        // A step never spans more than 1/50 of a cycle: the drive changes sign within a quarter cycle,
        // and the impact must not be stepped over by a smooth free-flight stretch.
        is_.dt_max = period_ / 50.0;
        is_.dt_min = period_ * 1e-13;
        mass0_ = sdp_->mass(is_.U0.data());
        integ_ = make_integrator(cs_.integrator, *sdp_, is_);
        sampler_ = std::make_unique<ProfileSampler>(scene, *sdp_);
        U_ = is_.U0;
    }

    int total_cycles() const { return total_cycles_; }

    // One cycle: step to its end, sampling the phases and the plate stress at their instants (or, before
    // an adaptation, the grid monitor), then adapt the grid if this cycle ends one of the transient's.
    void run_cycle(int cycle) {
        cycle_ = cycle;
        steps_this_cycle_ = 0;
        const bool sampling = cycle >= scene_.sampling.transient_cycles;
        const bool adapt = adaptive_ && adapts_after_cycle(cycle + 1, scene_.sampling.transient_cycles);
        const std::vector<SampleEvent> ev = sampling ? cycle_events(scene_, cycle)
                                            : adapt  ? monitor_events(scene_, cycle)
                                                     : std::vector<SampleEvent>{};
        const double t_end = (cycle + 1) * period_;
        std::size_t next = 0;
        for (;;) {
            for (; next < ev.size() && ev[next].t <= integ_->time(); ++next) sample(ev[next]);
            if (next == ev.size() && integ_->time() >= t_end) break;
            take_step();
        }
        if (sampling) sampler_->end_cycle();
        if (adapt) adapt_grid(t_end);
        control_.report(static_cast<double>(cycle + 1) / total_cycles_);
    }

    // The averaged profile, checked finite, with the run's statistics.
    Profile profile() {
        Profile p;
        p.engine = "continuum";
        p.scene = effective_toml(scene_);
        p.scene_source = scene_.source;
        p.granshock_version = GRANSHOCK_VERSION;
        sampler_->fill(p);
        for (const Field2* f : {&p.nu, &p.T, &p.w, &p.Theta})
            for (double v : f->v)
                if (!std::isfinite(v)) fail("a sampled profile value is not finite");
        for (double v : p.plate_pressure)
            if (!std::isfinite(v)) fail("a plate-pressure value is not finite");
        add_statistics(p);
        return p;
    }

private:
    std::string stage() const { return cycle_ < scene_.sampling.transient_cycles ? "transient" : "sampling"; }
    std::string where(double t) const {
        const double ft = t / period_ - std::floor(t / period_);
        return fmt::format("the {} (cycle {}, ft = {:.4f}, t = {:.6g})", stage(), cycle_, ft, t);
    }
    std::string worst_cell(const std::vector<double>& V) const {
        int worst = 0;
        double best = -1;
        for (int i = 0; i < sdp_->cells(); ++i) {
            const double nu = volume_fraction(V[static_cast<std::size_t>(i) * sdp_->dof()]);
            if (nu > best) { best = nu; worst = i; }
        }
        return "densest " + sdp_->describe_cell(V.data(), worst);
    }
    [[noreturn]] void fail(const std::string& why) const {
        const std::string cell = sdp_->last_bad_state().found ? "last inadmissible state: " + sdp_->describe(sdp_->last_bad_state())
                                                              : worst_cell(U_);
        throw std::runtime_error(fmt::format("continuum solver ({}) failed in {}: {}; {}", cs_.integrator,
                                             where(integ_->time()), why, cell));
    }

    // One accepted step, checked: admissible, mass exact, within the step budget.
    void take_step() {
        try {
            integ_->step();
        } catch (const std::runtime_error& e) {
            fail(e.what());
        }
        if (++steps_this_cycle_ > limits_.max_steps_per_cycle)
            fail(fmt::format("more than {} steps in one cycle (step size {:.3g})", limits_.max_steps_per_cycle,
                             integ_->time() - integ_->previous_time()));
        std::swap(U_, U_prev_);
        integ_->interpolate(integ_->time(), U_);
        if (!sdp_->check(integ_->time(), U_.data()))
            fail("an accepted step left an inadmissible state: " + sdp_->describe(sdp_->last_bad_state()));
        for (int i = 0; i < sdp_->cells(); ++i) {
            const Primitive q = sdp_->primitive(U_.data(), i);
            min_n_ = std::min(min_n_, q.n);
            min_T_ = std::min(min_T_, q.T);
            max_nu_ = std::max(max_nu_, volume_fraction(q.n));
        }
        const double drift = std::abs(sdp_->mass(U_.data()) - mass0_) / mass0_;
        max_drift_ = std::max(max_drift_, drift);
        // Mass moves only between cells and no flux crosses wall or lid, so any drift beyond round-off
        // is a defect, never a result.
        if (drift > 1e-9) fail(fmt::format("total mass drifted by a relative {:.3g}", drift));
        if (observer_) observer_(integ_->time(), U_, *sdp_);
    }

    // The state at t in [previous_time(), time()] for the sampler and the grid remap: CVODE's interpolant,
    // unless that leaves the admissible set, which it can between two accepted states (seen: Theta = -0.2
    // at T = 328 in a hot near-vacuum cell under the lid, two-temperature, 400 uniform cells, rtol 1e-3).
    // Then the linear blend of the two accepted states, which cannot: n > 0, nu < nu_max, (3/2) n Theta >= 0
    // and E > m^2 / 2n define a convex set of the conserved unknowns, and both states are mass-exact, so the
    // blend is too (counted in the stats). Before a grid's first step, or after a step of zero length, the
    // only state there is is U, and t is its time. False if even that is inadmissible (last_bad_state says
    // why).
    bool state_at(double t, std::vector<double>& out) {
        integ_->interpolate(t, out);
        if (sdp_->check(t, out.data())) return true;
        ++interpolant_blends_;
        const double t0 = integ_->previous_time(), t1 = integ_->time();
        if (U_prev_.size() != U_.size() || !(t1 > t0)) {
            out = U_;
        } else {
            const double a = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
            out.resize(U_.size());
            for (std::size_t k = 0; k < U_.size(); ++k) out[k] = (1.0 - a) * U_prev_[k] + a * U_[k];
        }
        return sdp_->check(t, out.data());
    }

    void sample(const SampleEvent& e) {
        if (e.monitor) {
            integ_->interpolate(e.t, Ue_); // a gradient: admissibility does not matter
            monitor_.add(*sdp_, Ue_.data());
        } else if (e.phase >= 0) {
            if (!state_at(e.t, Ue_))
                fail("the state at a sampling phase is inadmissible: " + sdp_->describe(sdp_->last_bad_state()));
            sampler_->add_phase(e.phase, e.t, Ue_.data());
        } else {
            // The plate stress reads only the wall cells; it is checked to be finite.
            integ_->interpolate(e.t, Ue_);
            const double P = sdp_->wall_stress(Ue_.data());
            if (!std::isfinite(P)) fail("the plate stress is not finite at a sampling instant");
            sampler_->add_pressure(e.fine, e.weight, P);
        }
    }

    // Move the faces to the monitor of this cycle and continue from the remapped state at t_end
    // (grid_adaptation.hpp); the integrator restarts there.
    void adapt_grid(double t_end) {
        const int cycle = cycle_;
        if (!state_at(t_end, Ue_))
            fail(fmt::format("the state at the end of cycle {} is inadmissible: {}", cycle + 1,
                             sdp_->describe(sdp_->last_bad_state())));
        U_ = Ue_;
        try {
            restore_mass(*sdp_, U_, mass0_); // an interpolant's mass is not projected (grid_adaptation.hpp)
        } catch (const std::invalid_argument& e) {
            fail(fmt::format("the state at the end of cycle {} cannot be remapped: {}", cycle + 1, e.what()));
        }
        setup_.faces = adapted_faces(monitor_.z(), monitor_.value(), setup_.cells, setup_.length);
        monitor_.clear();
        auto sd_new = std::make_unique<Semidiscretization>(*closure_, setup_);
        IntegratorSetup is_new = is_;
        is_new.t0 = t_end;
        is_new.U0 = remap_conservative(*sdp_, U_.data(), setup_.faces);
        if (!sd_new->check(t_end, is_new.U0.data()))
            fail("the state remapped onto the adapted grid is inadmissible: " + sd_new->describe(sd_new->last_bad_state()));
        auto integ_new = make_integrator(cs_.integrator, *sd_new, is_new);
        earlier_ += integ_->stats();
        integ_ = std::move(integ_new); // before the scheme it referenced goes
        sdp_ = std::move(sd_new);
        sampler_ = std::make_unique<ProfileSampler>(scene_, *sdp_);
        U_ = is_new.U0;
        U_prev_.clear(); // of the old grid
        ++adaptations_;
    }

    void add_statistics(Profile& p) const {
        SolverStats st = earlier_;
        st += integ_->stats();
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
        p.stats["solver_steps"] = static_cast<double>(st.steps);
        p.stats["solver_rejected_steps"] = static_cast<double>(st.rejected_steps);
        p.stats["solver_rhs_evals"] = static_cast<double>(st.rhs_evals);
        p.stats["solver_jac_evals"] = static_cast<double>(st.jac_evals);
        p.stats["solver_nonlinear_iters"] = static_cast<double>(st.nonlinear_iters);
        p.stats["solver_linear_iters"] = static_cast<double>(st.linear_iters);
        p.stats["solver_restarts"] = static_cast<double>(st.restarts);
        p.stats["wall_seconds"] = wall;
        p.stats["wall_seconds_per_cycle"] = wall / total_cycles_;
        // CPU time too: the machine is shared, and wall time then measures the neighbours as well.
        const double cpu = static_cast<double>(std::clock() - cpu_start_) / CLOCKS_PER_SEC;
        p.stats["cpu_seconds"] = cpu;
        p.stats["cpu_seconds_per_cycle"] = cpu / total_cycles_;
        p.stats["cycles_total"] = total_cycles_;
        p.stats["cells"] = sdp_->cells();
        p.stats["dz"] = sdp_->min_width(); // the finest cell (the only width on a uniform grid)
        p.stats["dz_max"] = sdp_->max_width();
        if (adaptations_ == 0) { // a stretched (or uniform) grid's fine region; an adapted grid has none
            int fine = 0;
            while (fine < sdp_->cells() && sdp_->width(fine) <= sdp_->min_width() * (1.0 + 1e-9)) ++fine;
            p.stats["fine_cells"] = fine;
            p.stats["fine_height"] = sdp_->face(fine);
        }
        p.stats["lid_height"] = sdp_->length();
        p.stats["grid_adaptations"] = adaptations_;
        p.stats["interpolant_blends"] = static_cast<double>(interpolant_blends_);
        p.stats["mass_per_area"] = mass0_;
        p.stats["mass_relative_drift"] = max_drift_;
        p.stats["min_density"] = min_n_;
        p.stats["min_temperature"] = min_T_;
        p.stats["max_volume_fraction"] = max_nu_;
        p.stats["mpi_ranks"] = petsc_size();
        p.stats_text["integrator"] = integ_->description();
        p.stats_text["closure"] = closure_->name();
        p.stats_text["limiter"] = cs_.limiter;
        p.stats_text["grid"] = cs_.grid;
        p.stats_text["friction"] = cs_.friction;
        p.stats_text["plate_bc"] = cs_.plate_bc;
    }

    const Scene& scene_;
    const ContinuumSettings& cs_;
    const RunControl& control_;
    const StepObserver& observer_;
    const SolveLimits& limits_;
    const std::chrono::steady_clock::time_point wall_start_;
    const std::clock_t cpu_start_;
    const std::unique_ptr<Closure> closure_;
    SchemeSetup setup_;
    std::unique_ptr<Semidiscretization> sdp_;
    const bool adaptive_;
    const double period_;
    IntegratorSetup is_;
    double mass0_ = 0;
    std::unique_ptr<TimeIntegrator> integ_;
    std::unique_ptr<ProfileSampler> sampler_;
    SolverStats earlier_; // of the integrators of earlier grids
    int adaptations_ = 0;
    GridMonitor monitor_;
    const int total_cycles_;
    long steps_this_cycle_ = 0;
    double min_n_ = std::numeric_limits<double>::infinity(), min_T_ = min_n_, max_nu_ = 0.0, max_drift_ = 0.0;
    // U: the state after the latest accepted step (checked), U_prev: after the one before (same grid).
    std::vector<double> U_, U_prev_, Ue_;
    long interpolant_blends_ = 0;
    int cycle_ = 0;
};

} // namespace

Profile solve(const Scene& scene, const RunControl& control, const StepObserver& observer, const SolveLimits& limits) {
    // PETSc/MPI start-up (once per process, ~0.1-1 s) is not part of a run's cost.
    ensure_petsc();
    check_settings(scene);
    ShockRun run(scene, control, observer, limits);
    for (int cycle = 0; cycle < run.total_cycles(); ++cycle) run.run_cycle(cycle);
    return run.profile();
}

} // namespace granshock::continuum
