#pragma once
// What the engine's files share beyond engine.hpp (engine.cpp, engine_checks.cpp, engine_reorder.cpp,
// engine_state.cpp): number formatting for messages, the free flight of one sphere (stream) and the
// checking mode's neighbour visit. Private to md/.
#include <cstdio>
#include <limits>
#include <string>

#include "md/engine.hpp"
#include "md/periodic.hpp"
#include "md/roots.hpp" // md::detail::inf

namespace granshock::md {

namespace detail {

// Every digit of a double, for messages that must identify a state exactly.
inline std::string fmt_double(double x) {
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", x);
    return b;
}

} // namespace detail

// Moving sphere i to time t along its free flight. Inlined into every event: it is a handful of operations, and as a call it made the collision spill
// its registers around each of its two streams.
template <bool F>
inline void Engine<F>::stream(int i, double t) {
    Particle& p = part_[static_cast<std::size_t>(i)];
    const double dt = t - p.t;
    if (dt != 0.0) {
        p.r.x += p.v.x * dt;
        p.r.y += p.v.y * dt;
        p.r.z += (p.v.z - 0.5 * g_ * dt) * dt;
        p.v.z -= g_ * dt;
        p.t = t;
        ev_[static_cast<std::size_t>(i)].after_plate = false;
    }
}

// Every sphere j in the 27 cells around sphere i's cell, with the minimum-image separation r_i - r_j at
// time t. Used by the checking mode only (the hot path has its own screened loop).
template <bool F>
template <class Visit>
void Engine<F>::visit_neighbours(int i, double t, const Vec3& ri, Visit&& visit) const {
    const int c = cell_[static_cast<std::size_t>(i)];
    const int ix = c % nx_, iy = (c / nx_) % ny_, iz = c / (nx_ * ny_);
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                int jx = ix + dx, jy = iy + dy, jz = iz + dz;
                if (!per_x_ && (jx < 0 || jx >= nx_)) continue;
                if (!per_y_ && (jy < 0 || jy >= ny_)) continue;
                if (!per_z_ && (jz < 0 || jz >= nz_)) continue;
                jx = (jx + nx_) % nx_;
                jy = (jy + ny_) % ny_;
                jz = (jz + nz_) % nz_;
                for (int j = head_[static_cast<std::size_t>((jz * ny_ + jy) * nx_ + jx)]; j >= 0; j = next_[static_cast<std::size_t>(j)]) {
                    if (j == i) continue;
                    Vec3 dr = ri - state_at(j, t).r;
                    if (per_x_) dr.x = min_image(dr.x, cfg_.lx);
                    if (per_y_) dr.y = min_image(dr.y, cfg_.ly);
                    if (per_z_) dr.z = min_image(dr.z, cfg_.lz);
                    visit(j, dr);
                }
            }
}

} // namespace granshock::md
