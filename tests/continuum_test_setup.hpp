#pragma once
// The scheme parameters the continuum's scheme- and integrator-level tests share: a domain of given
// cells and length, the default density floor (volume fraction 1e-6), a named limiter and a constant
// plate-frame gravity. Faces: empty for a uniform grid.
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "continuum/fv_scheme.hpp"
#include "continuum/limiters.hpp"

namespace granshock::continuum::test_support {

inline SchemeSetup scheme_setup_for_test(int cells, double length, double g = -1.0, const std::string& limiter = "vanleer",
                                         std::vector<double> faces = {}) {
    SchemeSetup s;
    s.cells = cells;
    s.length = length;
    s.faces = std::move(faces);
    s.n_floor = 1e-6 * 6.0 / std::numbers::pi;
    s.limiter = find_limiter(limiter);
    s.gravity = [g](double) { return g; };
    return s;
}

} // namespace granshock::continuum::test_support
