// The engine's event loop: the cell grid and its bookkeeping, prediction, the plate and the walls, the
// collision events and the calendar. Its other roles have files of their own: engine_checks.cpp (energy,
// momentum, the overlap and order checks), engine_reorder.cpp (renumbering along the cells) and
// engine_state.cpp (saving and loading the state). The hot path stays in this one translation unit, so
// that the compiler can inline across it (the plate, the walls and the cell updates are called from the
// event loop once per event).
#include "md/engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <numeric>
#include <string>
#include <type_traits>

#include "md/bytes.hpp"
#include "md/collision.hpp"
#include "md/engine_detail.hpp"
#include "md/periodic.hpp"
#include "md/roots.hpp"

namespace granshock::md {

namespace {

// A neighbour cell index j on an axis of n cells of a box of length L: inside, or wrapped across a
// periodic boundary (shift is then the image displacement, -L or +L); false off a non-periodic axis.
inline bool wrap_cell(int& j, int n, bool periodic, double L, double& shift) {
    shift = 0;
    if (j >= 0 && j < n) return true;
    if (!periodic) return false;
    shift = j < 0 ? -L : L;
    j = j < 0 ? j + n : j - n;
    return true;
}

using detail::inf;
// Cells are a hair wider than one diameter so that a contact can never straddle two cells' gap
// by round-off in a particle's bookkept cell.
constexpr double min_cell = 1.0 + 1e-6;

using detail::fmt_double;

const char* type_name(EventType t) {
    switch (t) {
    case EventType::none: return "none";
    case EventType::pair: return "pair";
    case EventType::plate: return "plate";
    case EventType::wall_xlo: case EventType::wall_xhi: case EventType::wall_ylo: case EventType::wall_yhi: return "sidewall";
    default: return "cell crossing";
    }
}

// Cells along one side: as many as fit with width >= min_cell; a periodic side needs >= 3 distinct ones
// (guaranteed by EngineConfig::validate, lx >= 3; a side of exactly 3 gets cells of exactly 1).
int cells_along(double L, bool periodic) {
    int n = static_cast<int>(std::floor(L / min_cell));
    if (periodic && n < 3) n = 3;
    return std::max(n, 1);
}

// How far past a face a particle goes before it changes cell. Two spheres in contact are 1 apart, so
// while the cells are wider than that by twice the margin, a sphere still booked in its old cell can
// only touch spheres of the 27 neighbouring cells. Cells are already wider than 1 wherever the side
// is not a multiple of min_cell (20 / 19 = 1.053 in the default scenes, 1.044 in the cube of 4,000),
// and the margin makes that slack useful: a grain rattling in its cage across a face no longer
// changes cell at every pass. 0.45 leaves 10 % of the slack as a guard far above round-off.
// (Measured, 3 rounds alternated: cell crossings -4 % on the frictionless scene; rates +2.1 % cube,
// +1.4 % frictionless, +0.8 % frictional. Wider cells to get more margin cost more candidates than
// they saved: the cube fell 4 %.)
double cell_margin(double width) { return 0.45 * std::max(0.0, width - 1.0); }

// Time for a linear coordinate x (speed v) to reach `wall` when moving towards it: never negative,
// so a particle found a hair past its boundary by round-off leaves at once instead of never.
inline double exit_time(double x, double v, double wall) {
    const double t = (wall - x) / v;
    return t > 0 ? t : 0.0;
}

} // namespace

template <bool F>
Engine<F>::Engine(const EngineConfig& cfg) : cfg_(cfg) {
    cfg_.validate();
    // The pair screen reads the records as r.x, r.y, r.z, t, v.x, v.y, v.z, next, 8 doubles apart.
    static_assert(sizeof(Particle) == 8 * sizeof(double) && offsetof(Particle, r) == 0 &&
                  offsetof(Particle, t) == 3 * sizeof(double) && offsetof(Particle, v) == 4 * sizeof(double) &&
                  offsetof(Particle, next) == 7 * sizeof(double));
    n_ = cfg_.grains;
    g_ = cfg_.periodic_z ? 0.0 : cfg_.gravity;
    per_x_ = !cfg_.wall_x;
    per_y_ = !cfg_.wall_y;
    per_z_ = cfg_.periodic_z;
    nx_ = cells_along(cfg_.lx, per_x_);
    ny_ = cells_along(cfg_.ly, per_y_);
    cx_ = cfg_.lx / nx_;
    cy_ = cfg_.ly / ny_;
    if (per_z_) {
        nz_ = cells_along(cfg_.lz, true);
        cz_ = cfg_.lz / nz_;
    } else {
        cz_ = min_cell;
        nz_ = std::max(2, static_cast<int>(std::ceil(cfg_.grid_height / cz_)));
    }
    hx_ = cell_margin(cx_);
    hy_ = cell_margin(cy_);
    hz_ = cell_margin(cz_);
    const long long ncell = static_cast<long long>(nx_) * ny_ * nz_;
    if (ncell > 400000000LL) throw std::invalid_argument("md engine: the cell grid would need " + std::to_string(ncell) + " cells");
    head_.assign(static_cast<std::size_t>(ncell), -1);
    {
        int k = 0;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                row_off_[k++] = (dz * ny_ + dy) * nx_;
    }
    part_.resize(static_cast<std::size_t>(n_));
    cell_.assign(static_cast<std::size_t>(n_), 0);
    count_.assign(static_cast<std::size_t>(n_), 0);
    ev_.assign(static_cast<std::size_t>(n_), Event{-1, 0, EventType::none, false});
    next_.assign(static_cast<std::size_t>(n_), -1);
    prev_.assign(static_cast<std::size_t>(n_), -1);
    if constexpr (F) spin_.assign(static_cast<std::size_t>(n_), Vec3{});
    if (cfg_.tc > 0) t_last_.assign(static_cast<std::size_t>(n_), -inf);
    clear_schedule();
    grow_scratch(0); // the screen's scratch always has room for the padding
}

template <bool F>
double Engine<F>::plate_z(double t) const {
    return cfg_.amplitude * (1.0 - std::cos(cfg_.omega * t));
}
template <bool F>
double Engine<F>::plate_v(double t) const {
    return cfg_.amplitude * cfg_.omega * std::sin(cfg_.omega * t);
}

template <bool F>
int Engine<F>::cell_of(const Vec3& r) const {
    auto idx = [](double x, double c, int n) {
        int k = static_cast<int>(std::floor(x / c));
        return std::clamp(k, 0, n - 1);
    };
    const int ix = idx(r.x, cx_, nx_), iy = idx(r.y, cy_, ny_), iz = idx(r.z, cz_, nz_);
    return (iz * ny_ + iy) * nx_ + ix;
}

template <bool F>
void Engine<F>::cell_insert(int i, int c) {
    cell_[static_cast<std::size_t>(i)] = c;
    const int h = head_[static_cast<std::size_t>(c)];
    next_[static_cast<std::size_t>(i)] = h;
    prev_[static_cast<std::size_t>(i)] = -1;
    if (h >= 0) prev_[static_cast<std::size_t>(h)] = i;
    head_[static_cast<std::size_t>(c)] = i;
}

// The calendar's times and the records' copies (`next`) agree at every point: both empty here, both set
// by predict(), both shifted by rebase().
template <bool F>
void Engine<F>::clear_schedule() {
    queue_.init(n_);
    for (auto& p : part_) p.next = inf;
}

template <bool F>
void Engine<F>::grow_scratch(std::size_t used) {
    const std::size_t n = std::max(2 * cand_j_.size(), used + 64) + pad;
    cand_j_.resize(n);
    cand_s_.resize(n);
    surv_j_.resize(n);
    surv_s_.resize(n);
}

template <bool F>
void Engine<F>::cell_remove(int i) {
    const int c = cell_[static_cast<std::size_t>(i)];
    const int nx = next_[static_cast<std::size_t>(i)], pv = prev_[static_cast<std::size_t>(i)];
    if (pv >= 0) next_[static_cast<std::size_t>(pv)] = nx;
    else head_[static_cast<std::size_t>(c)] = nx;
    if (nx >= 0) prev_[static_cast<std::size_t>(nx)] = pv;
}

template <bool F>
void Engine<F>::fail(const std::string& what) const {
    throw std::runtime_error("md engine: " + what + " (simulated time " + fmt_double(now_) +
                             (cfg_.plate ? ", plate phase " + fmt_double(std::fmod(now_, cfg_.period()) / cfg_.period()) : std::string()) +
                             ", after " + std::to_string(ctr_.events) + " events)");
}

template <bool F>
void Engine<F>::set_state(const std::vector<Vec3>& r, const std::vector<Vec3>& v, const std::vector<Vec3>& w, double t0) {
    auto bad = [](const std::string& m) { throw std::invalid_argument("md engine: set_state: " + m); };
    if (static_cast<int>(r.size()) != n_ || static_cast<int>(v.size()) != n_)
        bad("expected " + std::to_string(n_) + " positions and velocities");
    if (!w.empty() && static_cast<int>(w.size()) != n_) bad("expected " + std::to_string(n_) + " spins");
    std::fill(head_.begin(), head_.end(), -1);
    now_ = t0;
    const double zp = cfg_.plate ? plate_z(t0) : 0.0;
    for (int i = 0; i < n_; ++i) {
        Particle& p = part_[static_cast<std::size_t>(i)];
        p.r = r[static_cast<std::size_t>(i)];
        p.v = v[static_cast<std::size_t>(i)];
        p.t = t0;
        count_[static_cast<std::size_t>(i)] = 0;
        const Vec3& x = p.r;
        if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z) || !std::isfinite(p.v.x) ||
            !std::isfinite(p.v.y) || !std::isfinite(p.v.z))
            bad("particle " + std::to_string(i) + " has a non-finite position or velocity");
        auto inside = [&](double c, double L, bool periodic) {
            return periodic ? (c >= 0 && c < L) : (c >= 0.5 && c <= L - 0.5);
        };
        if (!inside(x.x, cfg_.lx, per_x_) || !inside(x.y, cfg_.ly, per_y_))
            bad("particle " + std::to_string(i) + " lies outside the box");
        if (per_z_ && !(x.z >= 0 && x.z < cfg_.lz)) bad("particle " + std::to_string(i) + " lies outside the cube");
        if (cfg_.plate && x.z - 0.5 < zp - cfg_.max_overlap)
            bad("particle " + std::to_string(i) + " overlaps the plate");
        if constexpr (F) spin_[static_cast<std::size_t>(i)] = w.empty() ? Vec3{} : w[static_cast<std::size_t>(i)];
        cell_insert(i, cell_of(p.r));
        ev_[static_cast<std::size_t>(i)] = Event{-1, 0, EventType::none, false};
    }
    if (cfg_.tc > 0) std::fill(t_last_.begin(), t_last_.end(), -inf);
    const double d = deepest_overlap_now(t0);
    if (d > cfg_.max_overlap) bad("spheres overlap by " + fmt_double(d));
    clear_schedule();
    for (int i = 0; i < n_; ++i) predict(i);
}

// The earliest event of particle i, which has been streamed to now. Candidates: leaving its cell
// (or a sidewall in an edge cell), the plate, and every sphere in the 27 neighbouring cells. Cheap
// candidates come first so that the pair loop and the plate root finder can reject against `best`.
template <bool F>
void Engine<F>::predict(int i) {
    const Particle& p = part_[static_cast<std::size_t>(i)];
    Event& e = ev_[static_cast<std::size_t>(i)];
    const int c = cell_[static_cast<std::size_t>(i)];
    const CellIndex at{c % nx_, (c / nx_) % ny_, c / (nx_ * ny_)};
    Candidate best{inf, EventType::none, -1, 0};
    earliest_cell_exit(p, at, best);
    NeighbourImages im;
    const std::size_t nc = gather_neighbours(p, c, at, im);
    earliest_pair(i, p, nc, im, best);
    if (cfg_.plate) earliest_plate(p, e, best);
    schedule(i, e, best);
}

// Leaving the cell: a face in x and y (or the sidewall at x = 0.5 / lx - 0.5 from an edge cell), and in
// z a face of the cube, or under gravity a parabola (the top layer is open upwards, the bottom layer has
// the plate below it).
template <bool F>
inline void Engine<F>::earliest_cell_exit(const Particle& p, const CellIndex& at, Candidate& best) const {
    auto take = [&](double t, EventType ty) {
        if (t < best.t) {
            best.t = t;
            best.type = ty;
        }
    };
    if (p.v.x > 0) {
        if (!per_x_ && at.x == nx_ - 1) take(exit_time(p.r.x, p.v.x, cfg_.lx - 0.5), EventType::wall_xhi);
        else take(exit_time(p.r.x, p.v.x, (at.x + 1) * cx_ + hx_), EventType::cross_xhi);
    } else if (p.v.x < 0) {
        if (!per_x_ && at.x == 0) take(exit_time(p.r.x, p.v.x, 0.5), EventType::wall_xlo);
        else take(exit_time(p.r.x, p.v.x, at.x * cx_ - hx_), EventType::cross_xlo);
    }
    if (p.v.y > 0) {
        if (!per_y_ && at.y == ny_ - 1) take(exit_time(p.r.y, p.v.y, cfg_.ly - 0.5), EventType::wall_yhi);
        else take(exit_time(p.r.y, p.v.y, (at.y + 1) * cy_ + hy_), EventType::cross_yhi);
    } else if (p.v.y < 0) {
        if (!per_y_ && at.y == 0) take(exit_time(p.r.y, p.v.y, 0.5), EventType::wall_ylo);
        else take(exit_time(p.r.y, p.v.y, at.y * cy_ - hy_), EventType::cross_ylo);
    }
    if (per_z_) {
        if (p.v.z > 0) take(exit_time(p.r.z, p.v.z, (at.z + 1) * cz_ + hz_), EventType::cross_zhi);
        else if (p.v.z < 0) take(exit_time(p.r.z, p.v.z, at.z * cz_ - hz_), EventType::cross_zlo);
    } else {
        // A grain that reaches the upper face first needs no time for the lower one: it must pass its
        // apex and fall back through its own height to get there, which takes more than twice as long
        // (far beyond round-off), so that time could never be taken.
        double up = inf;
        if (at.z < nz_ - 1 && p.v.z > 0) {
            const double level = (at.z + 1) * cz_ + hz_;
            up = p.r.z >= level ? 0.0 : fall_time(p.r.z, p.v.z, g_, level, true);
            take(up, EventType::cross_zhi);
        }
        if (at.z > 0 && !(up < inf)) {
            const double level = at.z * cz_ - hz_;
            take((p.r.z <= level && p.v.z <= 0) ? 0.0 : fall_time(p.r.z, p.v.z, g_, level, false), EventType::cross_zlo);
        }
    }
}

// The spheres of the 27 neighbouring cells into cand_j_ (and their periodic image into cand_s_ when
// some neighbour is an image), followed by `pad` copies of nothing the screen keeps; returns how many.
// A periodic side has at least 3 cells, so a cell's 27 neighbours wrap at most one way per axis: image
// bx + 2 by + 4 bz (b = 1 where that axis wraps), at most 8 images, whose shifted r_i are filled once
// instead of once per occupied neighbour cell. Only image 0 is used when no neighbour is a periodic
// image.
template <bool F>
inline std::size_t Engine<F>::gather_neighbours(const Particle& p, int c, const CellIndex& at, NeighbourImages& im) {
    // The neighbours of the 27 cells are gathered level by level through their lists: the 27 list
    // walks are independent, so their memory loads overlap instead of waiting one on another
    // (pointer chasing through a large system's lists is latency-bound otherwise).
    int walk[27];
    int walk_s[27];
    int nw = 0;
    double* shift = im.shift;
    shift[0] = p.r.x;
    shift[1] = p.r.y;
    shift[2] = p.r.z;
    const int ix = at.x, iy = at.y, iz = at.z;
    if (ix >= 1 && ix <= nx_ - 2 && iy >= 1 && iy <= ny_ - 2 && iz >= 1 && iz <= nz_ - 2) {
        // An interior cell (the common case): all 27 neighbours exist, none is a periodic image, and
        // their indices are fixed offsets from c. Same order as the general loop below (dz, dy, dx),
        // so the candidates - and the tie-break among exactly equal times - are unchanged. Every
        // candidate uses the one image 0.
        // Row by row: a row's three cells are consecutive, so only the 9 row offsets are looked up. (Tried
        // and not kept: each row as one masked vector load with its occupied heads packed out by a shuffle
        // (AVX2) or a compress (AVX-512): fewer instructions, but no faster (AVX2) or slower (AVX-512), as
        // each row's store waits for the previous rows' counts.)
        im.one_image = true;
        const int* hd = head_.data() + c;
        for (int r = 0; r < 9; ++r) {
            const int* h = hd + row_off_[r] - 1;
            for (int d = 0; d < 3; ++d) {
                const int x = h[d];
                walk[nw] = x;
                nw += x >= 0;
            }
        }
    } else {
        // A cell on the grid's edge: per axis, the neighbour layers that exist, each with its image
        // bit, then the same (dz, dy, dx) order as above. When no layer is a periodic image (a grain
        // near the plate, say), every candidate uses the one image 0 as in the interior.
        int lx[3], ly[3], lz[3];
        int bx[3], by[3], bz[3];
        double wx = 0, wy = 0, wz = 0; // each axis's one nonzero shift, if it wraps
        int mx = 0, my = 0, mz = 0;
        for (int d = -1; d <= 1; ++d) {
            double s;
            int j = ix + d;
            if (wrap_cell(j, nx_, per_x_, cfg_.lx, s)) { lx[mx] = j; bx[mx] = s != 0; wx = s != 0 ? s : wx; ++mx; }
            j = iy + d;
            if (wrap_cell(j, ny_, per_y_, cfg_.ly, s)) { ly[my] = j; by[my] = 2 * (s != 0); wy = s != 0 ? s : wy; ++my; }
            j = iz + d;
            if (wrap_cell(j, nz_, per_z_, cfg_.lz, s)) { lz[mz] = j; bz[mz] = 4 * (s != 0); wz = s != 0 ? s : wz; ++mz; }
        }
        im.one_image = wx == 0 && wy == 0 && wz == 0;
        if (!im.one_image)
            for (int m = 1; m < max_images; ++m) {
                shift[3 * m + 0] = p.r.x - ((m & 1) ? wx : 0.0);
                shift[3 * m + 1] = p.r.y - ((m & 2) ? wy : 0.0);
                shift[3 * m + 2] = p.r.z - ((m & 4) ? wz : 0.0);
            }
        for (int a = 0; a < mz; ++a)
            for (int b = 0; b < my; ++b) {
                const int row = (lz[a] * ny_ + ly[b]) * nx_;
                const int sab = bz[a] + by[b];
                for (int k = 0; k < mx; ++k) {
                    const int h = head_[static_cast<std::size_t>(row + lx[k])];
                    walk[nw] = h;
                    walk_s[nw] = sab + bx[k];
                    nw += h >= 0;
                }
            }
    }
    // The walk. With one image (an interior cell, or an edge cell with no periodic neighbour) every
    // candidate's image is 0, and neither the walk nor the screen's input carries it: the image stores
    // were a fifth of the walk's instructions. cand_s_ then holds stale values, which the screen may
    // copy to surv_s_ but nothing reads (the survivors use image 0).
    std::size_t nc = 0;
    auto gather = [&](auto with_images) {
        const int* nxt = next_.data();
        while (nw > 0) {
            if (cand_j_.size() < nc + 27 + pad) grow_scratch(nc);
            int* oj = cand_j_.data() + nc;
            int* os = cand_s_.data() + nc;
            int m = 0;
            for (int k = 0; k < nw; ++k) {
                const int j = walk[k];
                oj[k] = j;
                if constexpr (decltype(with_images)::value) os[k] = walk_s[k];
                __builtin_prefetch(&part_[static_cast<std::size_t>(j)]); // needed by the screen
                const int nx = nxt[j];
                walk[m] = nx;
                if constexpr (decltype(with_images)::value) walk_s[m] = walk_s[k];
                m += nx >= 0;
            }
            nc += static_cast<std::size_t>(nw);
            nw = m;
        }
    };
    if (im.one_image) gather(std::false_type{});
    else gather(std::true_type{});
    return nc;
}

// Pairs. Relative motion is a straight line (both fall alike), so pair_time is a quadratic. The screen
// (md/pair_screen.hpp) keeps the candidates that could beat the best time known before the pairs; the
// arrays are padded with i itself, which it never keeps.
template <bool F>
inline void Engine<F>::earliest_pair(int i, const Particle& p, std::size_t nc, const NeighbourImages& im,
                                     Candidate& best) {
    const double now = now_;
    const double g = g_;
    // A local copy: im's address goes to the screen, an opaque call, after which a member would be reloaded.
    const bool one_image = im.one_image;
    for (std::size_t k = nc; k < nc + pad; ++k) {
        cand_j_[k] = i;
        cand_s_[k] = 0;
    }
    ScreenInput sin;
    sin.rec = &part_[0].r.x;
    sin.cand = cand_j_.data();
    sin.image = cand_s_.data();
    sin.n = nc;
    sin.ref = im.shift;
    sin.one_image = one_image;
    sin.vx = p.v.x;
    sin.vy = p.v.y;
    sin.vz = p.v.z;
    sin.now = now;
    sin.g = g;
    sin.best0 = best.t;
    sin.self = i;
    const std::size_t ns = nc > 0 ? screen_(sin, surv_j_.data(), surv_s_.data()) : 0;
    // Survivors in candidate order, the exact root for those whose lower bound can still win.
    for (std::size_t k = 0; k < ns; ++k) {
        const int j = surv_j_[k];
        const Particle& q = part_[static_cast<std::size_t>(j)];
        const double dt = now - q.t;
        const double* ri = one_image ? im.shift : im.shift + 3 * surv_s_[k];
        const Vec3 dr{ri[0] - (q.r.x + q.v.x * dt), ri[1] - (q.r.y + q.v.y * dt),
                      ri[2] - (q.r.z + (q.v.z - 0.5 * g * dt) * dt)};
        const Vec3 dv{p.v.x - q.v.x, p.v.y - q.v.y, p.v.z - (q.v.z - g * dt)};
        // Skip the exact root when even its lower bound (|dr|^2 - 1) / (2 |b|) cannot beat the best
        // time found so far (the screen could only test the best time known before the pairs).
        // The margins make the skip safe against rounding: pair_time's c (unit_gap) is within a
        // few 1e-15 of the naive r2m1, and its root c / (sqrt(D) - b) >= c / (-2 b) to a few ulp,
        // so a skipped pair's computed time is above `best` and could not have been taken.
        const double b = dot(dr, dv);
        const double r2m1 = norm2(dr) - 1.0;
        if (r2m1 - 1e-14 >= -2.0 * b * best.t * (1.0 + 1e-9)) continue;
        // A pair that j's own next event precedes is left to j (see the header: "Leave a pair to the
        // partner whose event comes first"): the screen has already dropped those whose lower bound
        // comes after j's event; here the exact root decides.
        const double tj = q.next - now;
        const double t = pair_time(dr, dv);
        if (t < best.t && !(tj < t)) {
            best.t = t;
            best.type = EventType::pair;
            best.partner = j;
            best.partner_count = count_[static_cast<std::size_t>(j)];
        }
    }
}

// The plate, bounded by the best time so far and by the fall to z = 1/2 (where every grain has met the
// plate, z_p >= 0): the root finder never scans an unbounded interval.
template <bool F>
inline void Engine<F>::earliest_plate(const Particle& p, const Event& e, Candidate& best) {
    double tmax = best.t;
    if (!(tmax < inf)) {
        const double tf = fall_time(p.r.z, p.v.z, g_, 0.5, false);
        tmax = std::isfinite(tf) ? tf * (1 + 1e-12) + 1e-12 : inf;
    }
    // (plate_time's own envelope test settles the grains above the plate's reach more cheaply.)
    if (tmax < inf && (p.r.z > 2.0 * cfg_.amplitude + 0.5 || !plate_out_of_reach(p.r.z, p.v.z, tmax))) {
        const double t = plate_time(p.r.z, p.v.z, now_, cfg_.amplitude, cfg_.omega, g_, tmax, e.after_plate);
        if (t < best.t) {
            best.t = t;
            best.type = EventType::plate;
            best.partner = -1;
        }
    }
}

// The earliest event becomes the particle's: its calendar entry and what a partner's check needs.
template <bool F>
inline void Engine<F>::schedule(int i, Event& e, const Candidate& best) {
    const int partner = best.type == EventType::pair ? best.partner : -1;
    if (best.t == 0.0 && (best.type == EventType::pair || best.type == EventType::plate)) ++ctr_.zero_delay_events;
    e.type = best.type;
    e.partner = partner;
    e.partner_count = best.partner_count;
    part_[static_cast<std::size_t>(i)].next = now_ + best.t;
    queue_.update(i, now_ + best.t);
}

// True if a grain at height z0 with vertical speed vz0 now provably stays clear of the plate for the
// next tmax, so that plate_time could only return +inf; false if unsure. By Taylor's theorem, with
// |z_p''| <= A omega^2, the gap z(tau) - 1/2 - z_p(now + tau) is at least the concave parabola
// h0 + h1 tau - (g + A omega^2) tau^2 / 2 (h0, h1 the gap and its rate now); a concave function
// above a margin at both ends of [0, tmax] is above it in between. The margin (1e-9 of the terms'
// scale) is far above the rounding of these terms and of plate_time's own evaluation of the gap (a
// few 1e-16 of the same scale), so plate_time, which reports contacts only where its gap is zero
// to round-off, would find none: skipping it changes no result. It saves the root finder's
// trigonometry for the grains of the bed that are not about to meet the plate; the plate's phase
// is evaluated once per instant (a pair collision predicts two grains at one time).
//
// Most calls come at a new instant, and the trigonometry would dominate; so the phase of the last
// instant it was evaluated at (t_c) is tried first: |cos(w now) - cos(w t_c)| and |sin(w now) -
// sin(w t_c)| are at most w |now - t_c|, so h0 and h1 from t_c minus A w (w |now - t_c|) and A w^2
// |now - t_c| are lower bounds of the true ones, the test's left sides grow with h0 and h1, and a
// pass with them (against a margin raised by 1e-5 of itself, far above their rounding) is a pass
// of the exact test. Only when that is inconclusive is the phase evaluated at now.
template <bool F>
bool Engine<F>::plate_out_of_reach(double z0, double vz0, double tmax) {
    const double A = cfg_.amplitude, w = cfg_.omega;
    const double M = g_ + A * w * w;
    const double margin = 1e-9 * (1.0 + std::abs(z0) + 2.0 * A + (std::abs(vz0) + A * w) * tmax + M * tmax * tmax);
    if (now_ != plate_trig_time_) {
        const double wd = w * std::abs(now_ - plate_trig_time_); // NaN before the first evaluation: no pass
        const double h0 = z0 - 0.5 - A * (1.0 - plate_cos_) - A * wd;
        const double h1 = vz0 - A * w * plate_sin_ - A * w * wd;
        const double m = margin * (1.0 + 1e-5);
        if (h0 > m && h0 + (h1 - 0.5 * M * tmax) * tmax > m) return true;
        plate_trig_time_ = now_;
        plate_cos_ = std::cos(cfg_.omega * now_);
        plate_sin_ = std::sin(cfg_.omega * now_);
    }
    const double h0 = z0 - 0.5 - A * (1.0 - plate_cos_);
    const double h1 = vz0 - A * w * plate_sin_;
    return h0 > margin && h0 + (h1 - 0.5 * M * tmax) * tmax > margin;
}

// The collision parameters of a contact of i with j (j = -1: the plate or a sidewall): `base`, or under
// the TC rule - either partner collided less than tc ago - an elastic, smooth collision (no dissipation
// at all), counted.
template <bool F>
CollisionParams Engine<F>::contact_params(const CollisionParams& base, int i, int j) {
    if (!(cfg_.tc > 0)) return base;
    const double ti = t_last_[static_cast<std::size_t>(i)];
    const double tj = j >= 0 ? t_last_[static_cast<std::size_t>(j)] : -inf;
    if (!(now_ - ti < cfg_.tc || now_ - tj < cfg_.tc)) return base;
    ++ctr_.tc_firings;
    return CollisionParams{1.0, 0.0, -1.0};
}

// Walton's rule for sphere i against a wall of normal nhat moving at vwall (the plate, a sidewall);
// the frictionless path touches no spin.
template <bool F>
CollisionOutcome Engine<F>::collide_with_wall(int i, const Vec3& nhat, const Vec3& vwall, const CollisionParams& prm) {
    Vec3& v = part_[static_cast<std::size_t>(i)].v;
    if constexpr (F) {
        if (!prm.frictionless()) return collide_wall_rough(v, spin_[static_cast<std::size_t>(i)], nhat, vwall, prm);
    }
    return collide_wall_smooth(v, nhat, vwall, prm);
}

template <bool F>
void Engine<F>::do_pair(int i, int j) {
    stream(i, now_);
    stream(j, now_);
    Particle& a = part_[static_cast<std::size_t>(i)];
    Particle& b = part_[static_cast<std::size_t>(j)];
    Vec3 dr = a.r - b.r;
    // Minimum image: at contact |dr| = 1 and every periodic side is >= 3, so it is unambiguous.
    if (per_x_) dr.x = min_image(dr.x, cfg_.lx);
    if (per_y_) dr.y = min_image(dr.y, cfg_.ly);
    if (per_z_) dr.z = min_image(dr.z, cfg_.lz);
    const double d = norm(dr);
    const double overlap = 1.0 - d;
    if (overlap > ctr_.deepest_overlap) ctr_.deepest_overlap = overlap;
    if (-overlap > ctr_.widest_gap) ctr_.widest_gap = -overlap;
    if (overlap > cfg_.max_overlap)
        fail("spheres " + std::to_string(i) + " and " + std::to_string(j) + " overlap by " + fmt_double(overlap) +
             " at their collision (limit md.max_overlap = " + fmt_double(cfg_.max_overlap) + ")");
    const Vec3 nhat = dr * (1.0 / d);
    if (dot(a.v - b.v, nhat) >= 0) {
        // Found receding at its time (round-off at a grazing contact): nothing happens.
        ++ctr_.not_approaching;
        predict(i);
        return;
    }
    const CollisionParams prm = contact_params(cfg_.grain_grain, i, j);
    CollisionOutcome o;
    if constexpr (F) {
        if (prm.frictionless()) o = collide_smooth(a.v, b.v, nhat, prm);
        else o = collide_rough(a.v, spin_[static_cast<std::size_t>(i)], b.v, spin_[static_cast<std::size_t>(j)], nhat, prm);
    } else {
        o = collide_smooth(a.v, b.v, nhat, prm);
    }
    ++ctr_.pair_collisions;
    if (o.sticking) ++ctr_.sticking_gg;
    ctr_.dissipated_gg.add(o.dE);
    ++count_[static_cast<std::size_t>(i)];
    ++count_[static_cast<std::size_t>(j)];
    if (cfg_.tc > 0) t_last_[static_cast<std::size_t>(i)] = t_last_[static_cast<std::size_t>(j)] = now_;
    if (!std::isfinite(a.v.x + a.v.y + a.v.z + b.v.x + b.v.y + b.v.z))
        fail("non-finite velocity after the collision of spheres " + std::to_string(i) + " and " + std::to_string(j));
    predict(i);
    predict(j);
}

template <bool F>
void Engine<F>::do_plate(int i) {
    stream(i, now_);
    Particle& a = part_[static_cast<std::size_t>(i)];
    const double zp = plate_z(now_), vp = plate_v(now_);
    const double overlap = zp + 0.5 - a.r.z;
    if (overlap > ctr_.deepest_overlap) ctr_.deepest_overlap = overlap;
    if (-overlap > ctr_.widest_gap) ctr_.widest_gap = -overlap;
    Event& e = ev_[static_cast<std::size_t>(i)];
    const double vn = a.v.z - vp;
    if (overlap > cfg_.max_overlap) {
        // A deep overlap reached through soft contacts is a grain pinned between the plate and the
        // grains above it, hit ever more softly: inelastic collapse at the plate, not a root-finder miss.
        const bool soft = -vn < cfg_.soft_contact_speed;
        fail("sphere " + std::to_string(i) + " overlaps the plate by " + fmt_double(overlap) +
             " at its contact (limit md.max_overlap = " + fmt_double(cfg_.max_overlap) + ")" +
             (soft ? std::string("; the contact is soft (approach speed ") + fmt_double(-vn) +
                         "): inelastic collapse of a grain pinned against the plate" +
                         (cfg_.tc > 0 ? std::string() : std::string(", which the TC safety net (md.tc) prevents"))
                   : std::string()));
    }
    if (vn >= 0) {
        ++ctr_.not_approaching;
        e.after_plate = true;
        predict(i);
        return;
    }
    const CollisionParams prm = contact_params(cfg_.grain_wall, i, -1);
    const double vz0 = a.v.z;
    const CollisionOutcome o = collide_with_wall(i, Vec3{0, 0, 1}, Vec3{0, 0, vp}, prm);
    // The plate's work is its normal impulse times its velocity (it has no tangential motion, so
    // the friction impulse does no work in the lab frame); dE is the loss in the plate's frame.
    const double J = a.v.z - vz0;
    ctr_.plate_work.add(J * vp);
    ctr_.plate_impulse.add(J);
    ctr_.dissipated_gw.add(o.dE);
    ++ctr_.plate_collisions;
    if (o.sticking) ++ctr_.sticking_gw;
    if (-vn < cfg_.soft_contact_speed) ++ctr_.soft_plate_contacts;
    if (impulse_bins_) {
        const double T = cfg_.period();
        double ph = std::fmod(now_, T) / T;
        if (ph < 0) ph += 1.0;
        const std::size_t F_ = impulse_bins_->size();
        std::size_t k = static_cast<std::size_t>(ph * static_cast<double>(F_));
        if (k >= F_) k = F_ - 1;
        (*impulse_bins_)[k] += J;
    }
    ++count_[static_cast<std::size_t>(i)];
    if (cfg_.tc > 0) t_last_[static_cast<std::size_t>(i)] = now_;
    if (!std::isfinite(a.v.x + a.v.y + a.v.z)) fail("non-finite velocity after the plate contact of sphere " + std::to_string(i));
    e.after_plate = true;
    predict(i);
}

template <bool F>
void Engine<F>::do_wall(int i, EventType type) {
    stream(i, now_);
    Particle& a = part_[static_cast<std::size_t>(i)];
    Vec3 nhat{};
    double gap = 0;
    switch (type) {
    case EventType::wall_xlo: nhat = {1, 0, 0}; gap = a.r.x - 0.5; break;
    case EventType::wall_xhi: nhat = {-1, 0, 0}; gap = cfg_.lx - 0.5 - a.r.x; break;
    case EventType::wall_ylo: nhat = {0, 1, 0}; gap = a.r.y - 0.5; break;
    default: nhat = {0, -1, 0}; gap = cfg_.ly - 0.5 - a.r.y; break;
    }
    if (-gap > ctr_.deepest_overlap) ctr_.deepest_overlap = -gap;
    if (gap > ctr_.widest_gap) ctr_.widest_gap = gap;
    if (-gap > cfg_.max_overlap)
        fail("sphere " + std::to_string(i) + " overlaps a sidewall by " + fmt_double(-gap));
    if (dot(a.v, nhat) >= 0) {
        ++ctr_.not_approaching;
        predict(i);
        return;
    }
    const CollisionOutcome o = collide_with_wall(i, nhat, Vec3{}, contact_params(cfg_.grain_wall, i, -1));
    ctr_.dissipated_gw.add(o.dE);
    ++ctr_.wall_collisions;
    if (o.sticking) ++ctr_.sticking_gw;
    ++count_[static_cast<std::size_t>(i)];
    if (cfg_.tc > 0) t_last_[static_cast<std::size_t>(i)] = now_;
    predict(i);
}

template <bool F>
void Engine<F>::do_cross(int i, EventType type) {
    stream(i, now_);
    Particle& a = part_[static_cast<std::size_t>(i)];
    const int c = cell_[static_cast<std::size_t>(i)];
    int ix = c % nx_, iy = (c / nx_) % ny_, iz = c / (nx_ * ny_);
    // The new cell follows from the face crossed, not from the position (which round-off may place
    // a hair on the old side); leaving through a periodic face wraps the position by one period.
    switch (type) {
    case EventType::cross_xhi: if (++ix == nx_) { ix = 0; a.r.x -= cfg_.lx; } break;
    case EventType::cross_xlo: if (--ix < 0) { ix = nx_ - 1; a.r.x += cfg_.lx; } break;
    case EventType::cross_yhi: if (++iy == ny_) { iy = 0; a.r.y -= cfg_.ly; } break;
    case EventType::cross_ylo: if (--iy < 0) { iy = ny_ - 1; a.r.y += cfg_.ly; } break;
    case EventType::cross_zhi: if (++iz == nz_) { iz = 0; a.r.z -= cfg_.lz; } break;
    default: if (--iz < 0) { iz = nz_ - 1; a.r.z += cfg_.lz; } break;
    }
    cell_remove(i);
    cell_insert(i, (iz * ny_ + iy) * nx_ + ix);
    ++ctr_.cell_crossings;
    predict(i);
}

template <bool F>
void Engine<F>::process(int i, double t) {
    if (t < now_) fail("event time went backwards: particle " + std::to_string(i) + " at " + fmt_double(t));
    if (t == now_) {
        if (++same_time_run_ > cfg_.stall_same_time_events) {
            const Event& e = ev_[static_cast<std::size_t>(i)];
            fail("stalled: " + std::to_string(same_time_run_) + " consecutive events at one instant; the last is a " +
                 type_name(e.type) + " event of sphere " + std::to_string(i) +
                 (e.partner >= 0 ? " with sphere " + std::to_string(e.partner) : std::string()) + " at height " +
                 fmt_double(part_[static_cast<std::size_t>(i)].r.z));
        }
    } else {
        same_time_run_ = 0;
    }
    now_ = t;
    ++ctr_.events;
    const Event e = ev_[static_cast<std::size_t>(i)];
    switch (e.type) {
    case EventType::pair:
        if (count_[static_cast<std::size_t>(e.partner)] != e.partner_count) {
            ++ctr_.stale_events;
            stream(i, now_);
            predict(i);
        } else {
            do_pair(i, e.partner);
            if (cfg_.check) check_particle(e.partner);
        }
        break;
    case EventType::plate: do_plate(i); break;
    case EventType::wall_xlo: case EventType::wall_xhi: case EventType::wall_ylo: case EventType::wall_yhi:
        do_wall(i, e.type);
        break;
    case EventType::none: stream(i, now_); predict(i); break;
    default: do_cross(i, e.type); break;
    }
    if (cfg_.check) {
        check_particle(i);
        if (queue_.top_time() < now_) fail("the calendar holds an event in the past");
    }
}

template <bool F>
void Engine<F>::run_until(double t_end, long long max_events) {
    const long long start = ctr_.events;
    for (;;) {
        const double t = queue_.top_time();
        if (!(t < t_end)) break;
        if (max_events >= 0 && ctr_.events - start >= max_events) {
            const int i = queue_.top();
            const Event& e = ev_[static_cast<std::size_t>(i)];
            fail("stalled: " + std::to_string(max_events) + " events did not reach time " + fmt_double(t_end) +
                 "; the next is a " + type_name(e.type) + " event of sphere " + std::to_string(i) +
                 (e.partner >= 0 ? " with sphere " + std::to_string(e.partner) : std::string()) + " at height " +
                 fmt_double(part_[static_cast<std::size_t>(i)].r.z) +
                 (cfg_.tc > 0 ? std::string() : std::string(" (set md.tc to enable the TC safety net)")));
        }
        process(queue_.top(), t);
    }
    if (t_end > now_) now_ = t_end;
}

template <bool F>
long long Engine<F>::run_events(long long n) {
    long long k = 0;
    for (; k < n; ++k) {
        const double t = queue_.top_time();
        if (!(t < inf)) break;
        process(queue_.top(), t);
    }
    return k;
}

template <bool F>
void Engine<F>::rebase(double dt) {
    for (auto& p : part_) {
        p.t -= dt;
        p.next -= dt; // as the calendar shifts its copy: the same rounding
    }
    for (auto& t : t_last_) t -= dt;
    queue_.shift(dt);
    now_ -= dt;
}

template class Engine<false>;
template class Engine<true>;

} // namespace granshock::md
