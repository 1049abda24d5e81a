#pragma once
// The scheme parameters the continuum's scheme- and integrator-level tests share: a domain of given
// cells and length, the default density floor (volume fraction 1e-6), a named limiter and a constant
// plate-frame gravity. Faces: empty for a uniform grid.
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/limiters.hpp"
#include "shock/scene.hpp"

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

// A scene's closure and a scheme on it, kept together: the scheme holds a reference to the closure.
struct SchemeOnScene {
    std::unique_ptr<Closure> closure;
    std::unique_ptr<Semidiscretization> sd;
    SchemeOnScene(const Scene& scene, SchemeSetup setup)
        : closure(make_closure(scene)), sd(std::make_unique<Semidiscretization>(*closure, std::move(setup))) {}
};

} // namespace granshock::continuum::test_support
