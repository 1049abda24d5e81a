// The engine's observables and checks: energies and momentum at any instant, the overlap and
// event-order checks of the checking mode, the memory a particle costs.
#include "md/engine.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "md/engine_detail.hpp"

namespace granshock::md {

using detail::fmt_double;
using detail::inf;

template <bool F>
double Engine<F>::kinetic_energy(double t) const {
    CompensatedSum s;
    for (int i = 0; i < n_; ++i) s.add(0.5 * norm2(state_at(i, t).v));
    return s.value();
}

template <bool F>
double Engine<F>::rotational_energy(double t) const {
    CompensatedSum s;
    if constexpr (F)
        for (const auto& w : spin_) s.add(0.5 * 0.25 * K_inertia * norm2(w));
    return s.value();
}

template <bool F>
EnergyReading Engine<F>::energy(double t) const {
    CompensatedSum total, magnitude;
    for (int i = 0; i < n_; ++i) {
        const State st = state_at(i, t);
        const double translation = 0.5 * norm2(st.v), potential = g_ * st.r.z;
        double rotation = 0;
        if constexpr (F) rotation = 0.5 * 0.25 * K_inertia * norm2(st.w);
        // Each term on its own into the total, as rounded as it can be; the magnitude only sets a scale.
        total.add(translation);
        total.add(potential);
        if constexpr (F) total.add(rotation);
        magnitude.add(translation + rotation + std::abs(potential));
    }
    return {total.value(), magnitude.value()};
}

template <bool F>
Vec3 Engine<F>::momentum(double t) const {
    CompensatedSum x, y, z;
    for (int i = 0; i < n_; ++i) {
        const Vec3 v = state_at(i, t).v;
        x.add(v.x);
        y.add(v.y);
        z.add(v.z);
    }
    return {x.value(), y.value(), z.value()};
}


// Deepest overlap of sphere i at time t with its neighbours and the plate/walls; reports the partner.
template <bool F>
void Engine<F>::check_particle(int i) const {
    const double t = now_;
    const State si = state_at(i, t);
    const int c = cell_[static_cast<std::size_t>(i)];
    const int ix = c % nx_, iy = (c / nx_) % ny_, iz = c / (nx_ * ny_);
    visit_neighbours(i, t, si.r, [&](int j, const Vec3& dr) {
        const double ov = 1.0 - norm(dr);
        if (ov > cfg_.max_overlap)
            fail("check: spheres " + std::to_string(i) + " and " + std::to_string(j) + " overlap by " + fmt_double(ov));
    });
    if (cfg_.plate) {
        const double ov = plate_z(t) + 0.5 - si.r.z;
        if (ov > cfg_.max_overlap) fail("check: sphere " + std::to_string(i) + " overlaps the plate by " + fmt_double(ov));
    }
    if (!per_x_ && (si.r.x < 0.5 - cfg_.max_overlap || si.r.x > cfg_.lx - 0.5 + cfg_.max_overlap))
        fail("check: sphere " + std::to_string(i) + " is through a sidewall");
    if (!per_y_ && (si.r.y < 0.5 - cfg_.max_overlap || si.r.y > cfg_.ly - 0.5 + cfg_.max_overlap))
        fail("check: sphere " + std::to_string(i) + " is through a sidewall");
    // The particle's bookkept cell must match its position up to round-off.
    const double tol = 1e-9;
    auto in_cell = [&](double x, double cs, double h, int k, int n, bool open_top) {
        return x >= k * cs - h - tol && (open_top && k == n - 1 ? true : x <= (k + 1) * cs + h + tol);
    };
    if (!in_cell(si.r.x, cx_, hx_, ix, nx_, false) || !in_cell(si.r.y, cy_, hy_, iy, ny_, false) ||
        !in_cell(si.r.z, cz_, hz_, iz, nz_, !per_z_))
        fail("check: sphere " + std::to_string(i) + " has left its cell without a crossing event");
}

template <bool F>
double Engine<F>::deepest_overlap_now(double t) const {
    double worst = 0;
    for (int i = 0; i < n_; ++i) {
        const State si = state_at(i, t);
        visit_neighbours(i, t, si.r, [&](int j, const Vec3& dr) {
            if (j > i) worst = std::max(worst, 1.0 - norm(dr));
        });
        if (cfg_.plate) worst = std::max(worst, plate_z(t) + 0.5 - si.r.z);
    }
    return worst;
}

template <bool F>
void Engine<F>::check_all(double t) const {
    const double d = deepest_overlap_now(t);
    if (d > cfg_.max_overlap) fail("check: an overlap of " + fmt_double(d) + " at time " + fmt_double(t));
}

template <bool F>
double Engine<F>::bytes_per_particle(bool allocated) const {
    double b = sizeof(Particle) + sizeof(Event) + queue_.bytes_per_particle(allocated) + 2 * sizeof(int) + sizeof(int) +
               sizeof(std::uint32_t); // + the cell lists, cell_ and count_
    if constexpr (F) b += sizeof(Vec3);
    if (cfg_.tc > 0) b += sizeof(double);
    b += static_cast<double>(head_.size() * sizeof(int)) / n_;
    return b;
}

// The members defined here, for both paths (the class itself is instantiated in engine.cpp).
template double Engine<false>::kinetic_energy(double) const;
template double Engine<false>::rotational_energy(double) const;
template EnergyReading Engine<false>::energy(double) const;
template Vec3 Engine<false>::momentum(double) const;
template void Engine<false>::check_particle(int) const;
template double Engine<false>::deepest_overlap_now(double) const;
template void Engine<false>::check_all(double) const;
template double Engine<false>::bytes_per_particle(bool) const;
template double Engine<true>::kinetic_energy(double) const;
template double Engine<true>::rotational_energy(double) const;
template EnergyReading Engine<true>::energy(double) const;
template Vec3 Engine<true>::momentum(double) const;
template void Engine<true>::check_particle(int) const;
template double Engine<true>::deepest_overlap_now(double) const;
template void Engine<true>::check_all(double) const;
template double Engine<true>::bytes_per_particle(bool) const;

} // namespace granshock::md
