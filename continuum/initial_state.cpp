#include "continuum/initial_state.hpp"

#include <algorithm>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

namespace granshock::continuum {

std::vector<double> settled_slab(const Semidiscretization& sd, const SlabSpec& spec) {
    const double n_s = spec.nu_slab * 6.0 / std::numbers::pi;
    const double nf = sd.n_floor(), L = sd.length();
    if (!(spec.depth > 0.0)) throw std::invalid_argument(fmt::format("continuum: layer depth {} must be positive", spec.depth));
    if (!(spec.nu_slab > 0.0 && spec.nu_slab < nu_max) || n_s <= nf)
        throw std::invalid_argument(fmt::format("continuum: slab volume fraction {} must lie between the floor and {}",
                                                spec.nu_slab, nu_max));
    // The floor already holds nf L; the slab carries the rest as an excess over the floor.
    const double h = (spec.depth - nf * L) / (n_s - nf);
    if (!(h > 0.0) || h > 0.9 * L)
        throw std::invalid_argument(fmt::format("continuum: a slab of depth {} at nu = {} is {:.4g} high, which does not "
                                                "fit below the lid at {} (raise continuum.lid_height)", spec.depth,
                                                spec.nu_slab, h, L));
    const int d = sd.dof();
    std::vector<double> U(static_cast<std::size_t>(sd.size()));
    for (int i = 0; i < sd.cells(); ++i) {
        // Filled fraction of cell i (the uniform grid's arithmetic on a uniform grid).
        const double frac = sd.uniform() ? std::clamp(h / sd.width(0) - i, 0.0, 1.0)
                                         : std::clamp((h - sd.face(i)) / sd.width(i), 0.0, 1.0);
        const double n = nf + (n_s - nf) * frac;
        double* u = &U[static_cast<std::size_t>(i) * d];
        u[0] = n;
        u[1] = 0.0;
        u[2] = 1.5 * n * spec.T0;
        if (d == 4) u[3] = 1.5 * n * spec.Theta0;
    }
    return U;
}

} // namespace granshock::continuum
