#include "continuum/fv_scheme.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace granshock::continuum {

namespace {

// Harmonic mean of two non-negative coefficients: the face value of a diffusion coefficient between
// cells of very different conductance (dense layer next to the floor) is limited by the smaller one.
inline double harmonic(double a, double b) {
    const double s = a + b;
    return s > 0.0 ? 2.0 * a * b / s : 0.0;
}

// Conserved vector and physical flux of a primitive state.
inline void conserved(const Primitive& q, int dof, double* U) {
    U[0] = q.n;
    U[1] = q.n * q.w;
    U[2] = q.n * (0.5 * q.w * q.w + 1.5 * q.T);
    if (dof == 4) U[3] = 1.5 * q.n * q.Theta;
}

} // namespace

Semidiscretization::Semidiscretization(const Closure& closure, SchemeSetup s)
    : closure_(closure), M_(s.cells), dof_(closure.has_rotation() ? 4 : 3), L_(s.length), n_floor_(s.n_floor),
      inelastic_(s.inelastic_wall), limiter_(s.limiter), gravity_(std::move(s.gravity)) {
    if (M_ < 4) throw std::invalid_argument(fmt::format("continuum.cells = {}: need at least 4 cells", M_));
    if (!(L_ > 0.0) || !std::isfinite(L_))
        throw std::invalid_argument(fmt::format("continuum: domain length {} must be positive and finite", L_));
    if (!(n_floor_ > 0.0)) throw std::invalid_argument(fmt::format("continuum: density floor {} must be positive", n_floor_));
    if (!limiter_) throw std::invalid_argument("continuum: no slope limiter given");
    if (!gravity_) throw std::invalid_argument("continuum: no gravity function given");
    if (s.faces.empty()) {
        // Uniform: every width is exactly L / M, so all width ratios below are exactly 1 and the
        // arithmetic is that of a uniform scheme.
        const double dz = L_ / M_;
        zf_.resize(static_cast<std::size_t>(M_) + 1);
        for (int i = 0; i <= M_; ++i) zf_[i] = i * dz;
        zf_[M_] = L_;
        h_.assign(M_, dz);
        uniform_ = true;
    } else {
        if (static_cast<int>(s.faces.size()) != M_ + 1)
            throw std::invalid_argument(fmt::format("continuum: {} face positions given for {} cells (need cells + 1)",
                                                    s.faces.size(), M_));
        if (s.faces.front() != 0.0 || !(std::abs(s.faces.back() - L_) <= 1e-12 * L_))
            throw std::invalid_argument(fmt::format("continuum: the faces must run from 0 to the length {} (given {} .. {})",
                                                    L_, s.faces.front(), s.faces.back()));
        zf_ = s.faces;
        zf_[M_] = L_;
        h_.resize(M_);
        for (int i = 0; i < M_; ++i) {
            h_[i] = zf_[i + 1] - zf_[i];
            if (!(h_[i] > 0.0) || !std::isfinite(h_[i]))
                throw std::invalid_argument(fmt::format("continuum: cell {} has width {}; faces must increase strictly", i, h_[i]));
        }
        uniform_ = std::all_of(h_.begin(), h_.end(), [&](double h) { return h == h_[0]; });
    }
    h_min_ = *std::min_element(h_.begin(), h_.end());
    h_max_ = *std::max_element(h_.begin(), h_.end());
    inv_h_.resize(M_);
    for (int i = 0; i < M_; ++i) inv_h_[i] = 1.0 / h_[i];
    inv_dc_.resize(static_cast<std::size_t>(M_) + 1);
    for (int f = 0; f <= M_; ++f) inv_dc_[f] = 1.0 / (0.5 * (width_any(f - 1) + width_any(f)));
    sl_.resize(static_cast<std::size_t>(M_) + 4);
    sr_.resize(static_cast<std::size_t>(M_) + 4);
    for (int g = -2; g < M_ + 2; ++g) {
        const double h = width_any(g);
        sl_[g + 2] = 2.0 * h / (width_any(g - 1) + h);
        sr_[g + 2] = 2.0 * h / (h + width_any(g + 1));
    }
    // The faces need p and c^2 of the same state. For the Jenkins-Richman equation of state c^2 is
    // (dp/dn)_T + (dp/dT)_n 2p/(3 n^2) (physics.md section 3), computable from one eval(); use that
    // only if the closure's own sound_speed2 agrees with it, and ask the closure otherwise.
    sound_speed_identity_ = true;
    for (double nu : {1e-6, 0.05, 0.3, 0.55, 0.63})
        for (double T : {1e-4, 0.1, 3.0}) {
            const double n = nu * 6.0 / 3.141592653589793;
            const Coefficients c = closure_.eval(n, T);
            const double c2 = c.dp_dn + c.dp_dT * 2.0 * c.p / (3.0 * n * n);
            const double ref = closure_.sound_speed2(n, T);
            if (!(std::abs(c2 - ref) <= 1e-12 * std::abs(ref))) sound_speed_identity_ = false;
        }
}

double Semidiscretization::width_any(int g) const {
    // Ghost cells mirror the real cells across wall and lid (cell -1 - k mirrors k, M + k mirrors M - 1 - k).
    while (g < 0 || g >= M_) g = g < 0 ? -1 - g : 2 * M_ - 1 - g;
    return h_[static_cast<std::size_t>(g)];
}

void Semidiscretization::to_internal(const double* U, double* V, int ncells) const {
    for (int i = 0; i < ncells; ++i) {
        const double* u = U + static_cast<std::size_t>(i) * dof_;
        double* v = V + static_cast<std::size_t>(i) * dof_;
        v[0] = u[0];
        v[1] = u[1];
        v[2] = u[2] - 0.5 * u[1] * u[1] / state_density(u[0]);
        if (dof_ == 4) v[3] = u[3];
    }
}

void Semidiscretization::to_conserved(const double* V, double* U, int ncells) const {
    for (int i = 0; i < ncells; ++i) {
        const double* v = V + static_cast<std::size_t>(i) * dof_;
        double* u = U + static_cast<std::size_t>(i) * dof_;
        u[0] = v[0];
        u[1] = v[1];
        u[2] = v[2] + 0.5 * v[1] * v[1] / state_density(v[0]);
        if (dof_ == 4) u[3] = v[3];
    }
}

bool Semidiscretization::rhs_internal_ghosted(double t, const double* Vg, int i0, int i1, double* dVdt) const {
    const int nloc = i1 - i0 + 4;
    ug_.resize(static_cast<std::size_t>(nloc) * dof_);
    // Ghost slots beyond wall and lid are overwritten by rhs_ghosted; convert only real cells.
    const int j0 = std::max(0, -(i0 - 2)), j1 = std::min(nloc, M_ - (i0 - 2));
    to_conserved(Vg + static_cast<std::size_t>(j0) * dof_, ug_.data() + static_cast<std::size_t>(j0) * dof_, j1 - j0);
    for (int j = 0; j < nloc; ++j) {
        if (j >= j0 && j < j1) continue;
        for (int c = 0; c < dof_; ++c) ug_[static_cast<std::size_t>(j) * dof_ + c] = 1.0; // placeholder, mirrored below
    }
    if (!rhs_ghosted(t, ug_.data(), i0, i1, dVdt, true)) return false;
    for (int i = i0; i < i1; ++i) {
        const double* v = Vg + static_cast<std::size_t>(i - i0 + 2) * dof_;
        double* o = dVdt + static_cast<std::size_t>(i - i0) * dof_;
        const double w = v[1] / state_density(v[0]);
        o[2] += -w * o[1] + 0.5 * w * w * o[0];
    }
    return true;
}

bool Semidiscretization::rhs_internal_cache(double t, const double* V, double* dVdt) const {
    cache_mode_ = 1;
    const bool ok = rhs_internal(t, V, dVdt);
    cache_mode_ = 0;
    cache_valid_ = ok;
    return ok;
}

bool Semidiscretization::rhs_internal_reuse(double t, const double* V, double* dVdt, const unsigned char* changed) const {
    if (!cache_valid_) throw std::logic_error("rhs_internal_reuse: no cached state (call rhs_internal_cache first)");
    cache_mode_ = 2;
    changed_ = changed;
    bool ok = false;
    try {
        ok = rhs_internal(t, V, dVdt);
    } catch (...) {
        cache_mode_ = 0;
        throw;
    }
    cache_mode_ = 0;
    return ok;
}

bool Semidiscretization::rhs_internal(double t, const double* V, double* dVdt) const {
    pad_.resize(static_cast<std::size_t>(M_ + 4) * dof_);
    std::copy(V, V + size(), pad_.begin() + 2 * dof_);
    // pad_ holds V here; rhs_internal_ghosted converts it into its own scratch ug_.
    return rhs_internal_ghosted(t, pad_.data(), 0, M_, dVdt);
}

bool Semidiscretization::to_primitive(const double* u, int cell, double t, Primitive& q, bool iterate) const {
    q.n = state_density(u[0]);
    const bool finite = std::isfinite(u[0]) && std::isfinite(u[1]) && std::isfinite(u[2]) &&
                        (dof_ == 3 || std::isfinite(u[3]));
    const char* what = nullptr;
    if (!finite) what = "non-finite value";
    else if (!iterate && !(u[0] > 0.0)) what = "n <= 0";
    else {
        q.w = u[1] / q.n;
        q.T = (u[2] - 0.5 * u[1] * q.w) / (1.5 * q.n);
        q.Theta = dof_ == 4 ? u[3] / (1.5 * q.n) : 0.0;
        // A Newton iterate's rotational energy slightly below zero (a near-vacuum cell) is read as none,
        // continuously, instead of failing the iterate (see "Below the floor" in the header).
        if (iterate && q.Theta < 0.0) q.Theta = 0.0;
        // An accepted state's rotational energy a round-off below zero is none as well. CVODE meets the
        // constraint Theta >= 0 by moving a violating component onto the bound in its correction, and the
        // step's state (prediction plus correction) then lands within round-off of zero, either side
        // (measured: Theta = -9e-19 at T = 0.26 in a near-vacuum cell, two-temperature, 150 cells, rtol
        // 1e-3, which stopped the run in its first cycle). A Theta below -1e-12 T is no round-off.
        if (!iterate) q.Theta = accepted_theta(q.Theta, q.T);
        if (!(q.T > 0.0)) what = "T <= 0";
        else if (!(volume_fraction(q.n) < nu_max)) what = "nu >= nu_max";
        else if (q.Theta < 0.0) what = "Theta < 0";
    }
    if (!what) return true;
    bad_.found = true;
    bad_.cell = cell;
    bad_.t = t;
    for (int c = 0; c < 4; ++c) bad_.U[c] = c < dof_ ? u[c] : 0.0;
    bad_.what = what;
    return false;
}

Primitive Semidiscretization::primitive(const double* U, int i) const {
    // The cell's own density n (its mass), with velocity and temperatures per state_density.
    const double* u = U + static_cast<std::size_t>(i) * dof_;
    const double ne = state_density(u[0]);
    Primitive q;
    q.n = u[0];
    q.w = u[1] / ne;
    q.T = (u[2] - 0.5 * u[1] * q.w) / (1.5 * ne);
    q.Theta = dof_ == 4 ? accepted_theta(u[3] / (1.5 * ne), q.T) : 0.0;
    return q;
}
// HLL flux with Davis-type wave-speed bounds, written as the sum of a part carried by the left cell and
// a part carried by the right cell, each scaled by its donor's floor factor. For phi = 1 it is the
// plain HLL flux; each part alone is the flux a positivity-preserving scheme would give the donor.
// c bounds the sound speed of both face states (see prepare()).
void Semidiscretization::face_flux(const Primitive& L, const Primitive& R, double pL, double pR, double c,
                                   double phiL, double phiR, double* F) const {
    double UL[4], UR[4], FL[4], FR[4];
    conserved(L, dof_, UL);
    conserved(R, dof_, UR);
    FL[0] = UL[1];
    FL[1] = UL[1] * L.w + pL;
    FL[2] = (UL[2] + pL) * L.w;
    FR[0] = UR[1];
    FR[1] = UR[1] * R.w + pR;
    FR[2] = (UR[2] + pR) * R.w;
    if (dof_ == 4) {
        FL[3] = UL[3] * L.w;
        FR[3] = UR[3] * R.w;
    }
    const double SL = std::min(L.w, R.w) - c, SR = std::max(L.w, R.w) + c;
    if (SL >= 0.0) {
        for (int k = 0; k < dof_; ++k) F[k] = phiL * FL[k];
    } else if (SR <= 0.0) {
        for (int k = 0; k < dof_; ++k) F[k] = phiR * FR[k];
    } else {
        const double inv = 1.0 / (SR - SL);
        const double a = phiL * SR * inv, b = -phiR * SL * inv;
        for (int k = 0; k < dof_; ++k) F[k] = a * (FL[k] - SL * UL[k]) + b * (FR[k] - SR * UR[k]);
    }
}

bool Semidiscretization::rhs_ghosted(double t, double* Ug, int i0, int i1, double* dUdt, bool iterate) const {
    if (i1 - i0 < 2 || i0 < 0 || i1 > M_)
        throw std::logic_error(fmt::format("rhs_ghosted: bad cell range [{}, {})", i0, i1));
    // The closures throw std::domain_error outside their domain. The checks below keep every state
    // they see admissible, so a throw is unexpected; it still only means "this step was too long".
    try {
        return rhs_core(t, Ug, i0, i1, dUdt, iterate);
    } catch (const std::domain_error& e) {
        bad_.found = true;
        bad_.cell = -1;
        bad_.t = t;
        bad_.what = std::string("closure outside its domain: ") + e.what();
        return false;
    }
}

// Limited slopes of slots 1 .. nloc-2 (the wall and lid cells are redone by prepare()); see prepare().
template <SlopeLimiter L>
void Semidiscretization::limit_slopes(int i0, int nloc) const {
    const bool rotation = dof_ == 4; // Theta (primitive 3) is reconstructed only when it exists
    // The registered limiter, inlined when it is one of the built-in rules (L), else called through
    // its pointer (the calls were 2 % of a frictionless run's instructions).
    auto limiter = [this](double dl, double dr) {
        if constexpr (L != nullptr) return L(dl, dr);
        else return limiter_(dl, dr);
    };
    for (int j = 1; j < nloc - 1; ++j) {
        const double* a = &q_[static_cast<std::size_t>(j - 1) * kPrim];
        const double* b = &q_[static_cast<std::size_t>(j) * kPrim];
        const double* c = &q_[static_cast<std::size_t>(j + 1) * kPrim];
        double* s = &slope_[static_cast<std::size_t>(j) * kPrim];
        // Each primitive written out (n, w, T, [Theta,] p) rather than looped over through an index map:
        // the loop and its map were a tenth of prepare()'s own instructions.
        if (uniform_) {
            auto limited = [&](int k) { s[k] = limiter(b[k] - a[k], c[k] - b[k]); };
            limited(0);
            limited(1);
            limited(2);
            if (rotation) limited(3);
            limited(4);
        } else {
            // Differences scaled to this cell's width, limited, then bounded by twice the smaller raw
            // difference so that the face values stay between the neighbours (see the header).
            const int g = i0 - 2 + j;
            const double wl = sl_[static_cast<std::size_t>(g) + 2], wr = sr_[static_cast<std::size_t>(g) + 2];
            auto limited = [&](int k) {
                const double dl = b[k] - a[k], dr = c[k] - b[k];
                const double lim = 2.0 * std::min(std::abs(dl), std::abs(dr));
                s[k] = std::clamp(limiter(wl * dl, wr * dr), -lim, lim);
            };
            limited(0);
            limited(1);
            limited(2);
            if (rotation) limited(3);
            limited(4);
        }
        // Cold, fast gas: bound the velocity slope by the cell's sound speed, |w_face - w| <= c. Outflow
        // through a face whose velocity differs from the cell mean w by u carries kinetic energy n u^2/2
        // relative to the mean; in the thermal-energy balance that loss is not proportional to T, so in a
        // dilute, cold, falling gas a limited (second-order) velocity slope alone drives T through zero
        // (seen with vanleer at z' ~ 23-31 sigma in the frictional scene: CVODE failed in the first cycle on
        // most grids). With the bound, every loss of a cell's thermal energy through its own face states
        // (their thermal energy, their pressure work, this kinetic term) is O(T), so T decays at most
        // exponentially instead of crossing zero. Where T is not small the bound is inactive (the
        // frictionless scene's results are unchanged; on the frictional one it acts only in the cold gas).
        s[1] = std::clamp(s[1], -2.0 * csound_[j], 2.0 * csound_[j]);
    }
}

// Everything the faces of slots 1 .. nloc-2 need: mirror ghosts, primitives (n, w, T, Theta, p) of all
// slots, their closure coefficients and sound speeds, the floor factors, and limited slopes of slots
// 1 .. nloc-2. Slot j holds cell i0 - 2 + j. One closure evaluation per cell: the faces reconstruct p
// as a fifth primitive (limited like the others, so it stays positive and between its neighbours)
// instead of re-evaluating the equation of state at each face state, and bound the face states' sound
// speed by the largest cell value of the four cells the two face states were reconstructed from
// (c^2 grows with n and T, and the TVD face values lie within those cells' range).
bool Semidiscretization::prepare(double t, double* Ug, int i0, int nloc, bool iterate) const {
    const int d = dof_;
    for (int j = 0; j < nloc; ++j) {
        const int g = i0 - 2 + j;
        if (g >= 0 && g < M_) continue;
        const int src = g < 0 ? -1 - g : 2 * M_ - 1 - g;
        const double* s = Ug + static_cast<std::size_t>(src - (i0 - 2)) * d;
        double* o = Ug + static_cast<std::size_t>(j) * d;
        o[0] = s[0];
        o[1] = -s[1];
        o[2] = s[2];
        if (d == 4) o[3] = s[3];
    }
    q_.resize(static_cast<std::size_t>(nloc) * kPrim);
    // Every slot's slopes are written below, except Theta's without rotation (kept 0) and the two
    // outermost slots, which no face reads; zeroing the whole array each call cost ~4 % of a run.
    if (slope_.size() < static_cast<std::size_t>(nloc) * kPrim) slope_.assign(static_cast<std::size_t>(nloc) * kPrim, 0.0);
    etab_.resize(nloc);
    kappa_.resize(nloc);
    phi_.resize(nloc);
    csound_.resize(nloc);
    gamma_.resize(nloc);
    Primitive q;
    double dt_lim = std::numeric_limits<double>::infinity();
    // Jacobian support: reuse (mode 2) the per-cell data of the cached state for the cells whose
    // unknowns are unchanged (mirror ghosts follow their cell); only on the whole serial grid.
    const bool whole = i0 == 0 && nloc == M_ + 4;
    const int mode = whole ? cache_mode_ : 0;
    if (mode == 1) {
        cq_.resize(q_.size());
        cgamma_.resize(nloc);
        cetab_.resize(nloc);
        ckappa_.resize(nloc);
        cphi_.resize(nloc);
        ccs_.resize(nloc);
    }
    for (int j = 0; j < nloc; ++j) {
        const int g = i0 - 2 + j;
        const int cell = g < 0 ? -1 - g : (g >= M_ ? 2 * M_ - 1 - g : g);
        if (mode == 2 && !changed_[cell]) {
            std::copy_n(&cq_[static_cast<std::size_t>(j) * kPrim], kPrim, &q_[static_cast<std::size_t>(j) * kPrim]);
            gamma_[j] = cgamma_[j];
            etab_[j] = cetab_[j];
            kappa_[j] = ckappa_[j];
            phi_[j] = cphi_[j];
            csound_[j] = ccs_[j];
            continue;
        }
        if (!to_primitive(Ug + static_cast<std::size_t>(j) * d, cell, t, q, iterate)) return false;
        const Coefficients c = closure_.eval(q.n, q.T);
        const double c2 = sound_speed_identity_ ? c.dp_dn + c.dp_dT * 2.0 * c.p / (3.0 * q.n * q.n)
                                                : closure_.sound_speed2(q.n, q.T);
        double* qq = &q_[static_cast<std::size_t>(j) * kPrim];
        qq[0] = q.n; qq[1] = q.w; qq[2] = q.T; qq[3] = q.Theta; qq[4] = c.p;
        gamma_[j] = c.gamma;
        etab_[j] = c.eta_b();
        kappa_[j] = c.kappa;
        phi_[j] = phi(q.n);
        csound_[j] = std::sqrt(c2);
        // The explicit step limit of this cell, a by-product for the explicit integrator. The implicit
        // integrators' evaluations (iterate) never read it, and its five divisions share the divider
        // with the closure's and the sound speed's.
        if (!iterate) {
            const double D = std::max(etab_[j] / q.n, c.kappa / (1.5 * q.n));
            const double h = h_[static_cast<std::size_t>(cell)];
            dt_lim = std::min({dt_lim, h / (std::abs(q.w) + csound_[j]), h * h / (2.0 * D)});
            double rate = c.gamma;
            if (d == 4) {
                const Exchange ex = closure_.exchange(q.n, q.T, q.Theta);
                rate = std::abs(ex.dET) + std::abs(ex.dETheta);
            }
            if (rate > 0.0) dt_lim = std::min(dt_lim, 1.5 * q.n * (q.T + q.Theta) / rate);
        }
        if (mode == 1) {
            std::copy_n(qq, kPrim, &cq_[static_cast<std::size_t>(j) * kPrim]);
            cgamma_[j] = c.gamma;
            cetab_[j] = etab_[j];
            ckappa_[j] = kappa_[j];
            cphi_[j] = phi_[j];
            ccs_[j] = csound_[j];
        }
    }
    // (A partial re-evaluation has no complete step limit; it keeps the last one.)
    if (mode != 2 && !iterate) last_dt_limit_ = dt_lim;
    if (limiter_ == &limiter_rules::van_leer) limit_slopes<&limiter_rules::van_leer>(i0, nloc);
    else if (limiter_ == &limiter_rules::minmod) limit_slopes<&limiter_rules::minmod>(i0, nloc);
    else if (limiter_ == &limiter_rules::monotonized_central) limit_slopes<&limiter_rules::monotonized_central>(i0, nloc);
    else limit_slopes<nullptr>(i0, nloc);
    // Wall and lid. The mirror ghosts encode the physical conditions of w (odd, w = 0) and of T and
    // Theta (even, adiabatic), but n and p have a real gradient at the wall under gravity (dp/dz = n g):
    // mirrored, the wall cell would look like an extremum, the limiter would flatten it and the scheme
    // would drop to first order there (a wall pressure off by dz/2 n g). So the first and last cells
    // take the one-sided slope of n and p towards the interior, bounded so the face values stay in
    // [q/2, 3q/2] (positive) and n stays below nu_max; the ghost beside them takes the mirrored slope,
    // so the wall face's left state is exactly the mirror of its right state.
    const double n_max = nu_max * 6.0 / 3.141592653589793;
    for (int j = 1; j < nloc - 1; ++j) {
        const int g = i0 - 2 + j;
        if (g != 0 && g != M_ - 1) continue;
        const int jn = g == 0 ? j + 1 : j - 1; // interior neighbour
        const double* b = &q_[static_cast<std::size_t>(j) * kPrim];
        const double* c = &q_[static_cast<std::size_t>(jn) * kPrim];
        double* sl = &slope_[static_cast<std::size_t>(j) * kPrim];
        const double dir = g == 0 ? 1.0 : -1.0; // slope = (neighbour - cell) / (neighbour offset)
        // The difference to the interior neighbour, scaled to this cell's width.
        const double wn = g == 0 ? sr_[2] : sl_[static_cast<std::size_t>(M_) + 1];
        for (int k : {0, 4}) {
            double sk = dir * (c[k] - b[k]);
            if (!uniform_) sk *= wn;
            double cap = b[k];
            if (k == 0) cap = std::min(cap, n_max - b[0]);
            sk = std::clamp(sk, -cap, cap);
            sl[k] = sk;
        }
    }
    for (int j = 1; j < nloc - 1; ++j) {
        const int g = i0 - 2 + j;
        if (g != -1 && g != M_) continue;
        const int jc = g == -1 ? j + 1 : j - 1; // the mirrored real cell
        const double* sc = &slope_[static_cast<std::size_t>(jc) * kPrim];
        double* sg = &slope_[static_cast<std::size_t>(j) * kPrim];
        sg[0] = -sc[0];
        sg[1] = sc[1];
        sg[2] = -sc[2];
        sg[3] = -sc[3];
        sg[4] = -sc[4];
    }
    return true;
}

// Total flux (HLL + viscous + heat) through face f, between slots jl = f - i0 + 1 and jl + 1.
void Semidiscretization::face_total(int f, int i0, double* F) const {
    const int d = dof_;
    const int jl = f - i0 + 1, jr = jl + 1;
    const double* a = &q_[static_cast<std::size_t>(jl) * kPrim];
    const double* b = &q_[static_cast<std::size_t>(jr) * kPrim];
    const double* sa = &slope_[static_cast<std::size_t>(jl) * kPrim];
    const double* sb = &slope_[static_cast<std::size_t>(jr) * kPrim];
    const Primitive L{a[0] + 0.5 * sa[0], a[1] + 0.5 * sa[1], a[2] + 0.5 * sa[2], a[3] + 0.5 * sa[3]};
    const Primitive R{b[0] - 0.5 * sb[0], b[1] - 0.5 * sb[1], b[2] - 0.5 * sb[2], b[3] - 0.5 * sb[3]};
    const double pL = a[4] + 0.5 * sa[4], pR = b[4] - 0.5 * sb[4];
    const double c = std::max({csound_[jl - 1], csound_[jl], csound_[jr], csound_[jr + 1]});
    face_flux(L, R, pL, pR, c, phi_[jl], phi_[jr], F);
    const double inv_dz = inv_dc_[static_cast<std::size_t>(f)];
    const double eb = harmonic(etab_[jl], etab_[jr]), kf = harmonic(kappa_[jl], kappa_[jr]);
    const double dw = (b[1] - a[1]) * inv_dz;
    F[1] -= eb * dw;
    F[2] -= eb * 0.5 * (a[1] + b[1]) * dw + kf * (b[2] - a[2]) * inv_dz;
    // Rotational heat flux: the closure offers no rotational conductivity, so kappa stands in for it.
    if (d == 4) F[3] -= kf * (b[3] - a[3]) * inv_dz;
    if (f == 0 || f == M_) {
        F[0] = 0.0;
        F[2] = (f == 0 && inelastic_) ? -closure_.wall_absorption(b[0], b[2]) : 0.0;
        if (d == 4) F[3] = 0.0;
    }
}

bool Semidiscretization::rhs_core(double t, double* Ug, int i0, int i1, double* dUdt, bool iterate) const {
    const int d = dof_;
    const int nloc = i1 - i0 + 4; // slots, slot j <-> cell i0 - 2 + j
    if (!prepare(t, Ug, i0, nloc, iterate)) return false;
    flux_.resize(static_cast<std::size_t>(nloc) * 4);
    for (int f = i0; f <= i1; ++f) face_total(f, i0, &flux_[static_cast<std::size_t>(f - i0) * 4]);
    // Divergence and sources.
    const double g = gravity_(t);
    for (int i = i0; i < i1; ++i) {
        const int j = i - i0 + 2;
        const double* Fl = &flux_[static_cast<std::size_t>(i - i0) * 4];
        const double* Fr = Fl + 4;
        double* o = dUdt + static_cast<std::size_t>(i - i0) * d;
        const double inv_dz = inv_h_[static_cast<std::size_t>(i)];
        for (int c = 0; c < d; ++c) o[c] = (Fl[c] - Fr[c]) * inv_dz;
        const double* q = &q_[static_cast<std::size_t>(j) * kPrim];
        const double moving = std::max(q[0] - n_floor_, 0.0); // only the excess over the floor feels gravity
        o[1] += moving * g;
        // Work of gravity on the cell's own momentum: gravity changes only kinetic energy, never T, which
        // keeps T > 0 where little mass passes through near-vacuum cells. (The face-flux form
        // g (F_{i-1/2} + F_{i+1/2})/2 would conserve total energy exactly but drives the thermal energy
        // of such cells negative; tried and rejected. Cost: an O(dz) energy error where numerical
        // diffusion moves mass, measured in continuum_solver_static_test.)
        o[2] += moving * q[1] * g;
        if (d == 4) {
            const Exchange ex = closure_.exchange(q[0], q[2], q[3]);
            o[2] += ex.dET;
            o[3] += ex.dETheta;
        } else {
            o[2] -= gamma_[j];
        }
        if (extra_) extra_(t, i, o);
    }
    return true;
}

bool Semidiscretization::rhs(double t, const double* U, double* dUdt) const {
    pad_.resize(static_cast<std::size_t>(M_ + 4) * dof_);
    std::copy(U, U + size(), pad_.begin() + 2 * dof_);
    return rhs_ghosted(t, pad_.data(), 0, M_, dUdt);
}

bool Semidiscretization::check(double t, const double* U) const {
    Primitive q;
    for (int i = 0; i < M_; ++i)
        if (!to_primitive(U + static_cast<std::size_t>(i) * dof_, i, t, q, false)) return false;
    return true;
}

double Semidiscretization::stable_dt(const double* U) const {
    pad_.resize(static_cast<std::size_t>(M_ + 4) * dof_);
    std::copy(U, U + size(), pad_.begin() + 2 * dof_);
    try {
        if (!prepare(0.0, pad_.data(), 0, M_ + 4)) return 0.0;
    } catch (const std::domain_error&) {
        return 0.0;
    }
    return last_dt_limit_;
}

double Semidiscretization::wall_stress(const double* U) const {
    // Slots for cells -2 .. 2 (ghosts mirror cells 1, 0): the wall face and its reconstruction, by the
    // same code as in rhs().
    double buf[5 * 4];
    std::copy(U, U + 3 * dof_, buf + 2 * dof_);
    try {
        if (!prepare(0.0, buf, 0, 5)) return std::numeric_limits<double>::quiet_NaN();
        double F[4];
        face_total(0, 0, F);
        return F[1];
    } catch (const std::domain_error&) {
        return std::numeric_limits<double>::quiet_NaN();
    }
}

double Semidiscretization::mass(const double* U) const {
    double m = 0.0;
    if (uniform_) {
        for (int i = 0; i < M_; ++i) m += U[static_cast<std::size_t>(i) * dof_];
        return m * h_[0];
    }
    for (int i = 0; i < M_; ++i) m += U[static_cast<std::size_t>(i) * dof_] * h_[static_cast<std::size_t>(i)];
    return m;
}

std::string Semidiscretization::describe_cell(const double* U, int i) const {
    const double* u = U + static_cast<std::size_t>(i) * dof_;
    const Primitive q = primitive(U, i);
    std::string s = fmt::format("cell {} (z' = {:.4g}): n = {:.6g} (nu = {:.6g}), w = {:.6g}, T = {:.6g}", i,
                                centre(i), u[0], volume_fraction(u[0]), q.w, q.T);
    if (dof_ == 4) s += fmt::format(", Theta = {:.6g}", q.Theta);
    return s;
}

std::string Semidiscretization::describe(const BadState& b) const {
    if (!b.found) return "no inadmissible state recorded";
    if (b.cell < 0) return fmt::format("{} (t = {:.6g})", b.what, b.t);
    const double n = b.U[0];
    const double w = n != 0.0 ? b.U[1] / n : std::numeric_limits<double>::quiet_NaN();
    const double T = n != 0.0 ? (b.U[2] - 0.5 * b.U[1] * w) / (1.5 * n) : std::numeric_limits<double>::quiet_NaN();
    std::string s = fmt::format("{} in cell {} (z' = {:.4g}) at t = {:.6g}: n = {:.6g} (nu = {:.6g}), w = {:.6g}, T = {:.6g}",
                                b.what, b.cell, centre(b.cell), b.t, n, volume_fraction(n), w, T);
    if (dof_ == 4) s += fmt::format(", Theta = {:.6g}", n != 0.0 ? b.U[3] / (1.5 * n) : 0.0);
    return s;
}

} // namespace granshock::continuum
