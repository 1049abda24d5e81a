// Saving and loading the engine's state (the checkpoint's engine part, md/checkpoint.hpp), with the
// check that a loaded state is one the engine could have reached.
#include "md/engine.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "md/bytes.hpp"
#include "md/engine_detail.hpp"

namespace granshock::md {

using detail::fmt_double;
using detail::inf;

void save_counters(ByteWriter& w, const Counters& k) {
    for (long long x : {k.events, k.pair_collisions, k.plate_collisions, k.wall_collisions, k.cell_crossings,
                        k.stale_events, k.zero_delay_events, k.not_approaching, k.soft_plate_contacts, k.tc_firings,
                        k.sticking_gg, k.sticking_gw})
        w.put(x);
    w.put(k.deepest_overlap);
    w.put(k.widest_gap);
    for (const CompensatedSum* c : {&k.plate_work, &k.plate_impulse, &k.dissipated_gg, &k.dissipated_gw}) {
        w.put(c->sum);
        w.put(c->c);
    }
}

Counters load_counters(ByteReader& r) {
    Counters k;
    for (long long* x : {&k.events, &k.pair_collisions, &k.plate_collisions, &k.wall_collisions, &k.cell_crossings,
                         &k.stale_events, &k.zero_delay_events, &k.not_approaching, &k.soft_plate_contacts,
                         &k.tc_firings, &k.sticking_gg, &k.sticking_gw}) {
        r.get(*x, "counters");
        // Counts are sums of events: never negative, and far below 2^53 (they are summed over replicas
        // and read as doubles); a saved value outside that is a damaged file, not a count.
        if (*x < 0 || *x > (1LL << 53))
            throw std::runtime_error("saved counters: a count of " + std::to_string(*x) + " is not a number of events");
    }
    r.get(k.deepest_overlap, "counters");
    r.get(k.widest_gap, "counters");
    for (CompensatedSum* c : {&k.plate_work, &k.plate_impulse, &k.dissipated_gg, &k.dissipated_gw}) {
        r.get(c->sum, "counters");
        r.get(c->c, "counters");
    }
    for (double x : {k.deepest_overlap, k.widest_gap, k.plate_work.sum, k.plate_work.c, k.plate_impulse.sum,
                     k.plate_impulse.c, k.dissipated_gg.sum, k.dissipated_gg.c, k.dissipated_gw.sum, k.dissipated_gw.c})
        if (!std::isfinite(x)) throw std::runtime_error("saved counters: a non-finite energy, impulse or overlap");
    return k;
}

template <bool F>
void Engine<F>::save_state(ByteWriter& w) const {
    w.put(static_cast<std::int32_t>(n_));
    w.put(static_cast<std::uint8_t>(F));
    w.put(static_cast<std::uint8_t>(cfg_.tc > 0));
    w.put(now_);
    w.put(same_time_run_);
    // Field by field: the padding of the cache-line struct must not reach the file.
    for (int i = 0; i < n_; ++i) {
        const Particle& p = part_[static_cast<std::size_t>(i)];
        const Event& e = ev_[static_cast<std::size_t>(i)];
        w.put(p.r.x); w.put(p.r.y); w.put(p.r.z); w.put(p.t);
        w.put(p.v.x); w.put(p.v.y); w.put(p.v.z);
        w.put(static_cast<std::int32_t>(cell_[static_cast<std::size_t>(i)]));
        w.put(count_[static_cast<std::size_t>(i)]);
        w.put(static_cast<std::int32_t>(e.partner));
        w.put(e.partner_count);
        w.put(static_cast<std::uint8_t>(e.type));
        w.put(static_cast<std::uint8_t>(e.after_plate));
        if constexpr (F) {
            const Vec3& s = spin_[static_cast<std::size_t>(i)];
            w.put(s.x); w.put(s.y); w.put(s.z);
        }
        if (cfg_.tc > 0) w.put(t_last_[static_cast<std::size_t>(i)]);
    }
    save_counters(w, ctr_);
}

// A loaded state must be one a run can be in, or it fails later and far from its cause (a sidewall
// overlap, a particle outside its cell, a stall after a million events, a non-finite plate time). The
// criteria are those the run itself keeps: every value finite; each particle's own time at or before
// the clock; at the clock, each particle within its bookkept cell up to the cell margin (so a periodic
// coordinate lies in [0, L) up to that margin: a particle changes cell, and wraps, only the margin past
// a face), inside the sidewalls and above the plate, and no pair of neighbours overlapping, within
// md.max_overlap (the checks of check_particle and deepest_overlap_now). O(N): the pair sweep walks the
// cell grid, after every particle's cell is known to match its position.
template <bool F>
void Engine<F>::validate_loaded() const {
    auto bad = [](int i, const std::string& m) {
        throw std::runtime_error("md engine: saved state: " + (i >= 0 ? "particle " + std::to_string(i) + " " : std::string()) + m);
    };
    auto finite3 = [&](int i, const char* what, const Vec3& a) {
        const char* axis[3] = {"x", "y", "z"};
        const double c[3] = {a.x, a.y, a.z};
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(c[k])) bad(i, std::string("has a non-finite ") + what + " (" + axis[k] + " = " + fmt_double(c[k]) + ")");
    };
    if (!std::isfinite(now_)) bad(-1, "the clock is not finite (" + fmt_double(now_) + ")");
    const double zp = cfg_.plate ? plate_z(now_) : 0.0;
    const double tol = 1e-9; // as check_particle's cell test
    for (int i = 0; i < n_; ++i) {
        const Particle& p = part_[static_cast<std::size_t>(i)];
        finite3(i, "position", p.r);
        finite3(i, "velocity", p.v);
        if constexpr (F) finite3(i, "spin", spin_[static_cast<std::size_t>(i)]);
        if (!std::isfinite(p.t)) bad(i, "has a non-finite own time (" + fmt_double(p.t) + ")");
        if (p.t > now_) bad(i, "has its own time " + fmt_double(p.t) + " after the clock " + fmt_double(now_));
        if (cfg_.tc > 0) {
            const double tl = t_last_[static_cast<std::size_t>(i)];
            if (std::isnan(tl) || tl > now_)
                bad(i, "has its last collision time " + fmt_double(tl) + " after the clock " + fmt_double(now_));
        }
        const State s = state_at(i, now_);
        finite3(i, "position at the clock time", s.r);
        finite3(i, "velocity at the clock time", s.v);
        const int c = cell_[static_cast<std::size_t>(i)];
        const int ix = c % nx_, iy = (c / nx_) % ny_, iz = c / (nx_ * ny_);
        // One axis: through a sidewall, outside the box, or outside its bookkept cell k (width cs, margin h).
        // The value at the clock, and the saved one when the particle's own time is earlier.
        auto value = [&](const char* name, double x, double saved) {
            return std::string("at ") + name + " = " + fmt_double(x) +
                   (p.t != now_ ? std::string(" at the clock (saved ") + name + " = " + fmt_double(saved) + " at its own time " +
                                      fmt_double(p.t) + ")"
                                : std::string());
        };
        auto axis = [&](const char* name, double x, double saved, double L, bool wall, double cs, double h, int k, int n,
                        bool open_top) {
            const std::string at = value(name, x, saved);
            if (wall && (x < 0.5 - cfg_.max_overlap || x > L - 0.5 + cfg_.max_overlap))
                bad(i, at + " overlaps a sidewall (the centres' range is [0.5, " + fmt_double(L - 0.5) + "])");
            if (!wall && !open_top && !(x >= -h - tol && x <= L + h + tol))
                bad(i, at + " lies outside the periodic box [0, " + fmt_double(L) + ")");
            if (!(x >= k * cs - h - tol && (open_top && k == n - 1 ? true : x <= (k + 1) * cs + h + tol)))
                bad(i, at + " lies outside its cell (" + name + " index " + std::to_string(k) + " of " + std::to_string(n) +
                           ", [" + fmt_double(k * cs) + ", " + fmt_double((k + 1) * cs) + "] with a margin of " + fmt_double(h) + ")");
        };
        if (cfg_.plate && zp + 0.5 - s.r.z > cfg_.max_overlap)
            bad(i, value("z", s.r.z, p.r.z) + " overlaps the plate (at height " + fmt_double(zp) + ") by " +
                       fmt_double(zp + 0.5 - s.r.z) + " (limit md.max_overlap = " + fmt_double(cfg_.max_overlap) + ")");
        axis("x", s.r.x, p.r.x, cfg_.lx, !per_x_, cx_, hx_, ix, nx_, false);
        axis("y", s.r.y, p.r.y, cfg_.ly, !per_y_, cy_, hy_, iy, ny_, false);
        axis("z", s.r.z, p.r.z, per_z_ ? cfg_.lz : inf, false, cz_, hz_, iz, nz_, !per_z_);
    }
    for (int i = 0; i < n_; ++i)
        visit_neighbours(i, now_, state_at(i, now_).r, [&](int j, const Vec3& dr) {
            const double ov = 1.0 - norm(dr);
            if (j > i && ov > cfg_.max_overlap)
                bad(-1, "spheres " + std::to_string(i) + " and " + std::to_string(j) + " overlap by " + fmt_double(ov) +
                            " (limit md.max_overlap = " + fmt_double(cfg_.max_overlap) + ")");
        });
}

template <bool F>
void Engine<F>::load_state(ByteReader& r) {
    const auto n = r.get<std::int32_t>("engine size");
    const auto f = r.get<std::uint8_t>("engine path");
    const auto tc = r.get<std::uint8_t>("engine TC flag");
    if (n != n_ || f != static_cast<std::uint8_t>(F) || tc != static_cast<std::uint8_t>(cfg_.tc > 0))
        throw std::runtime_error("md engine: saved state is for " + std::to_string(n) + " grains (" +
                                 (f ? "frictional" : "frictionless") + "), this engine has " + std::to_string(n_) +
                                 (F ? " (frictional)" : " (frictionless)"));
    now_ = r.get<double>("clock");
    same_time_run_ = r.get<long long>("clock");
    const int ncell = static_cast<int>(head_.size());
    std::fill(head_.begin(), head_.end(), -1);
    for (int i = 0; i < n_; ++i) {
        Particle& p = part_[static_cast<std::size_t>(i)];
        Event& e = ev_[static_cast<std::size_t>(i)];
        const char* what = "particles";
        r.get(p.r.x, what); r.get(p.r.y, what); r.get(p.r.z, what); r.get(p.t, what);
        r.get(p.v.x, what); r.get(p.v.y, what); r.get(p.v.z, what);
        const int cell = r.get<std::int32_t>(what);
        count_[static_cast<std::size_t>(i)] = r.get<std::uint32_t>(what);
        e.partner = r.get<std::int32_t>(what);
        e.partner_count = r.get<std::uint32_t>(what);
        const auto type = r.get<std::uint8_t>(what);
        e.after_plate = r.get<std::uint8_t>(what) != 0;
        if (cell < 0 || cell >= ncell || e.partner < -1 || e.partner >= n_ ||
            type > static_cast<std::uint8_t>(EventType::cross_zhi))
            throw std::runtime_error("md engine: saved state of particle " + std::to_string(i) + " is invalid");
        e.type = static_cast<EventType>(type);
        if constexpr (F) {
            Vec3& s = spin_[static_cast<std::size_t>(i)];
            r.get(s.x, what); r.get(s.y, what); r.get(s.z, what);
        }
        if (cfg_.tc > 0) r.get(t_last_[static_cast<std::size_t>(i)], what);
        cell_insert(i, cell);
    }
    const Counters saved = load_counters(r);
    validate_loaded();
    clear_schedule();
    for (int i = 0; i < n_; ++i) predict(i);
    // Rebuilding the calendar is not part of the run's history (predict counts zero-delay events).
    ctr_ = saved;
}

// The members defined here, for both paths (the class itself is instantiated in engine.cpp).
template void Engine<false>::save_state(ByteWriter&) const;
template void Engine<false>::validate_loaded() const;
template void Engine<false>::load_state(ByteReader&);
template void Engine<true>::save_state(ByteWriter&) const;
template void Engine<true>::validate_loaded() const;
template void Engine<true>::load_state(ByteReader&);

} // namespace granshock::md
