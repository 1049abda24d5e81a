#pragma once
// The exact event-driven engine for hard spheres (diameter 1, mass 1) under gravity on a sinusoidal
// plate in a horizontally periodic box (optional sidewalls), or in a fully periodic cube without
// gravity. Physics of one collision lives in md/collision.hpp, event-time roots in md/roots.hpp; this
// class owns the state, the cell grid, the calendar and the round-off rules (docs/md-method.md, "Round-off").
//
// Design, in the order the event loop meets it:
// - Lazy streaming: a particle's position, velocity and own time t_i are touched only by its own
//   events; everyone else evaluates r_i(t) = r_i + v_i (t - t_i) - g (t - t_i)^2 / 2 z-hat on demand.
// - Cell grid with cells of at least one diameter: a pair can touch only from neighbouring cells,
//   and leaving a cell is itself an event (linear in x, y; a quadratic in z under gravity). A particle
//   changes cell only a margin past the face, 0.45 of the cell's excess width over 1: a pair still
//   cannot touch across a cell, and a grain rattling across a face does not change cell each pass.
// - One scheduled event per particle (the earliest of its candidates). A pair event stores the
//   partner's collision counter at prediction time; if the partner has collided since, the event is
//   stale and only the popped particle is re-predicted.
// - Leave a pair to the partner whose event comes first: a prediction of i skips a candidate j whose
//   own scheduled event E_j is earlier than their contact time t_ij. That is safe because every event,
//   whatever its kind (a collision, a crossing, a stale pair), ends in a full prediction of its
//   particle, and a particle's scheduled time changes only through such a prediction; so j is
//   re-predicted at E_j < t_ij, with i among its candidates, and the invariant "for each pair of
//   neighbours, min(E_i, E_j) <= t_ij" holds after every prediction. (E_j = t_ij up to round-off is
//   the zero-delay case: the pair then collides at once when j is re-predicted.) Without it, i would
//   schedule a collision that j's earlier event mostly invalidates: measured, the rule gives 60 % fewer
//   stale events, 6 % fewer predictions and 40 % fewer exact roots. The candidate screen applies it to
//   the entry time's lower bound (md/pair_screen.hpp, with j's time from its record), the survivors'
//   loop to the exact root.
// - Round-off: an overlapping, approaching pair or plate contact collides at once (zero delay, counted);
//   an overlapping receding one gets no event; particles are never moved to "fix" overlaps; event
//   times never go backwards (checked on every event); the deepest overlap met at a collision is
//   tracked and the run stops past EngineConfig::max_overlap.
// - Friction is a compile-time choice: Engine<false> stores no spin and does no spin work.
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "md/collision.hpp"
#include "md/energy_balance.hpp"
#include "md/engine_config.hpp"
#include "md/event_queue.hpp"
#include "md/pair_screen.hpp"
#include "md/vec3.hpp"

namespace granshock::md {

// Neumaier's compensated sum: energy bookkeeping must close to round-off over millions of terms.
struct CompensatedSum {
    double sum = 0, c = 0;
    void add(double x) {
        const double t = sum + x;
        if (std::abs(sum) >= std::abs(x)) c += (sum - t) + x;
        else c += (x - t) + sum;
        sum = t;
    }
    double value() const { return sum + c; }
};

enum class EventType : std::uint8_t {
    none, pair, plate, wall_xlo, wall_xhi, wall_ylo, wall_yhi,
    cross_xlo, cross_xhi, cross_ylo, cross_yhi, cross_zlo, cross_zhi
};

// The run's counters. Energy terms are cumulative since the start (compensated sums).
struct Counters {
    long long events = 0;             // every popped event, stale ones included
    long long pair_collisions = 0;    // grain-grain
    long long plate_collisions = 0;   // grain-plate
    long long wall_collisions = 0;    // grain-sidewall
    long long cell_crossings = 0;
    long long stale_events = 0;       // pair events invalidated by a partner's collision
    long long zero_delay_events = 0;  // collisions predicted at zero delay (overlapping and approaching)
    long long not_approaching = 0;    // scheduled contacts found receding at their time (round-off): skipped
    long long soft_plate_contacts = 0;// plate contacts with |v_n| below EngineConfig::soft_contact_speed
    long long tc_firings = 0;         // collisions made elastic by the TC rule
    long long sticking_gg = 0, sticking_gw = 0; // collisions on the rolling (beta0) branch
    double deepest_overlap = 0;       // deepest overlap met at a collision (sigma)
    double widest_gap = 0;            // widest gap met at a collision (sigma): must be round-off
    CompensatedSum plate_work;        // work done by the plate on the grains: sum of J_z V_plate
    CompensatedSum plate_impulse;     // total normal impulse the plate delivered
    CompensatedSum dissipated_gg;     // energy lost in grain-grain collisions
    CompensatedSum dissipated_gw;     // energy lost at the plate and the sidewalls
};

class ByteWriter;
class ByteReader;
// Bit-exact (de)serialization of the counters, for restart files and replica merging.
void save_counters(ByteWriter& w, const Counters& k);
Counters load_counters(ByteReader& r);

template <bool Friction>
class Engine {
public:
    static constexpr bool has_spin = Friction;
    explicit Engine(const EngineConfig& cfg);

    // Install positions, velocities (and spins with friction) at time `t0`; throws std::invalid_argument
    // if spheres overlap, a sphere is below the plate or outside a wall, or a value is not finite.
    void set_state(const std::vector<Vec3>& r, const std::vector<Vec3>& v, const std::vector<Vec3>& w = {},
                   double t0 = 0.0);

    // Process every event with time < t_end, then set the clock to t_end. With max_events >= 0 the
    // call stops with std::runtime_error (a stall) if it would need more events than that.
    void run_until(double t_end, long long max_events = -1);
    // Process exactly n events (or fewer if nothing is left). Returns how many were processed.
    long long run_events(long long n);

    double now() const { return now_; }
    int size() const { return n_; }
    const EngineConfig& config() const { return cfg_; }
    const Counters& counters() const { return ctr_; }

    // Subtract dt from every time (particles, calendar, clock). In plate mode dt must be a whole
    // number of periods so the plate phase is unchanged; the caller guarantees it.
    void rebase(double dt);

    // The complete dynamic state (particles, spins, own times, collision counters, per-particle
    // event flags, TC times, clock, counters), bit-exact. The calendar is not stored: load_state
    // rebuilds it by predicting every particle afresh, which is deterministic from the state. A run
    // that is resumed at a point where the uninterrupted run also re-predicts everything (the cycle
    // boundary, where the driver calls reorder()) therefore follows the same path bitwise.
    // load_state throws std::runtime_error if the data is for another engine size or is truncated, or
    // if the state it holds is not one a run can be in (validate_loaded): a value not finite, a sphere
    // outside the box or its bookkept cell, through a sidewall or the plate, or overlapping another.
    void save_state(ByteWriter& w) const;
    void load_state(ByteReader& r);

    // Plate impulses are added to bins[floor(F * phase)] while `bins` is set (nullptr = off).
    void set_impulse_sink(std::vector<double>* bins) { impulse_bins_ = bins; }

    // The state at time t >= now() of particle i, evaluated without touching the stored state.
    struct State {
        Vec3 r, v, w;
    };
    State state_at(int i, double t) const {
        const Particle& p = part_[static_cast<std::size_t>(i)];
        const double dt = t - p.t;
        State s;
        s.r = p.r + p.v * dt;
        s.r.z -= 0.5 * g_ * dt * dt;
        s.v = p.v;
        s.v.z -= g_ * dt;
        if constexpr (Friction) s.w = spin_[static_cast<std::size_t>(i)];
        return s;
    }
    template <class F>
    void for_each_at(double t, F&& f) const {
        for (int i = 0; i < n_; ++i) f(i, state_at(i, t));
    }

    // Total energy at time t: translational + rotational kinetic + potential (g z), with the size of
    // the terms it is summed from (md/energy_balance.hpp).
    EnergyReading energy(double t) const;
    double total_energy(double t) const { return energy(t).total; }
    double kinetic_energy(double t) const;
    double rotational_energy(double t) const;
    Vec3 momentum(double t) const;
    // Verify every pair of neighbours and every plate/wall contact at time t (>= now); throws
    // std::runtime_error naming the particles when an overlap deeper than max_overlap is found.
    void check_all(double t) const;
    // The deepest pair overlap present at time t (0 if none), by the same sweep.
    double deepest_overlap_now(double t) const;

    // Memory of the engine per particle (the calendar and cell grid included). allocated: what it holds
    // (the benchmark's figure); else what its state uses, which a resumed run reports as an uninterrupted
    // one does (the profile's bytes_per_particle).
    double bytes_per_particle(bool allocated = false) const;
    // Renumber particles along the cell order (z-order of cells), for memory locality; predictions
    // are recomputed. Does not change the physics (up to the tie-break of exactly simultaneous events).
    void reorder();

private:
    // Hot data of one particle, one 64-byte cache line. `next` is what a neighbour's prediction needs
    // besides the motion (the rule "leave a pair to the partner whose event comes first"): kept here,
    // it comes with the record the screen and the exact root load anyway, where the calendar's copy
    // was a cache miss per candidate in a large system. The cell and the collision counter, which only
    // the particle's own events and a partner check read, have arrays of their own.
    struct alignas(64) Particle {
        Vec3 r;              // position at time t
        double t;            // this particle's own time
        Vec3 v;              // velocity at time t
        double next;         // the time of its scheduled event (the calendar's, +inf if none)
    };
    struct Event {
        int partner;               // pair partner, else -1
        std::uint32_t partner_count;
        EventType type;
        bool after_plate;          // the particle's last event was a plate contact at its current time
    };

    [[gnu::always_inline]] inline void stream(int i, double t); // defined in engine_detail.hpp
    // predict(i), the hot path, in its steps (each inlined into it; see engine.cpp).
    struct CellIndex {
        int x, y, z;
    };
    struct Candidate {                  // the earliest event found so far
        double t;
        EventType type;
        int partner;
        std::uint32_t partner_count;
    };
    struct NeighbourImages {            // r_i minus the periodic shift of each cell image, x, y, z per image
        double shift[3 * max_images];
        bool one_image;                 // every neighbour cell is image 0
    };
    void predict(int i);
    [[gnu::always_inline]] inline void earliest_cell_exit(const Particle& p, const CellIndex& at, Candidate& best) const;
    [[gnu::always_inline]] inline std::size_t gather_neighbours(const Particle& p, int c, const CellIndex& at,
                                                                NeighbourImages& im);
    [[gnu::always_inline]] inline void earliest_pair(int i, const Particle& p, std::size_t nc, const NeighbourImages& im,
                                                     Candidate& best);
    [[gnu::always_inline]] inline void earliest_plate(const Particle& p, const Event& e, Candidate& best);
    [[gnu::always_inline]] inline void schedule(int i, Event& e, const Candidate& best);
    void process(int i, double t);
    void do_pair(int i, int j);
    void do_plate(int i);
    void do_wall(int i, EventType type);
    void do_cross(int i, EventType type);
    void check_particle(int i) const;
    void validate_loaded() const; // load_state's check of the state it read, before any prediction
    template <class Visit>
    void visit_neighbours(int i, double t, const Vec3& ri, Visit&& visit) const;
    [[noreturn]] void fail(const std::string& what) const;
    int cell_of(const Vec3& r) const;
    void cell_insert(int i, int c);
    void clear_schedule(); // an empty calendar and every particle's `next` at +inf, before predicting all
    void cell_remove(int i);
    void grow_scratch(std::size_t used); // room for `used` candidates and more, plus the padding
    double plate_z(double t) const;
    double plate_v(double t) const;
    bool plate_out_of_reach(double z0, double vz0, double tmax);
    CollisionParams contact_params(const CollisionParams& base, int i, int j);
    CollisionOutcome collide_with_wall(int i, const Vec3& nhat, const Vec3& vwall, const CollisionParams& prm);

    EngineConfig cfg_;
    int n_ = 0;
    double g_ = 0;
    int nx_ = 0, ny_ = 0, nz_ = 0;
    double cx_ = 0, cy_ = 0, cz_ = 0;
    double hx_ = 0, hy_ = 0, hz_ = 0; // cell margins: a particle changes cell this far past a face
    bool per_x_ = true, per_y_ = true, per_z_ = false;
    double now_ = 0;
    long long same_time_run_ = 0;
    int row_off_[9] = {}; // cell-index offsets of the middle cells of an interior cell's 9 neighbour rows (dz, dy order)

    std::vector<Particle> part_;
    std::vector<int> cell_;              // current cell of each particle
    std::vector<std::uint32_t> count_;   // collision counter of each particle
    std::vector<Event> ev_;
    BucketQueue queue_;
    std::vector<Vec3> spin_;       // only with friction
    std::vector<double> t_last_;   // only with the TC rule: time of each particle's last collision
    std::vector<int> head_, next_, prev_;
    std::vector<double>* impulse_bins_ = nullptr;
    // cos and sin of the plate phase at plate_trig_time_ (a cache of plate_out_of_reach).
    double plate_trig_time_ = std::numeric_limits<double>::quiet_NaN(), plate_cos_ = 1, plate_sin_ = 0;
    // Scratch of predict(), kept to avoid reallocation: the candidates (index, cell image) and the
    // screen's survivors; `pad` entries past the last candidate are readable by the SIMD screens.
    static constexpr std::size_t pad = 16;
    std::vector<int> cand_j_, cand_s_, surv_j_, surv_s_;
    ScreenFn screen_ = pair_screen(); // the candidate screen for this CPU (md/pair_screen.hpp)
    Counters ctr_;
};

extern template class Engine<false>;
extern template class Engine<true>;

} // namespace granshock::md
