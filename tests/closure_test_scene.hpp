#pragma once
// What the closure and friction tests share: a scene of the default layer's size and drive (3,938 grains,
// 20 sigma x 20 sigma, Gamma = 3, f* = 0.3) with the models and collision parameters under test, and a
// relative comparison that names what it compares.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "shock/scene.hpp"

namespace granshock::continuum::test_support {

inline Scene closure_test_scene(const std::string& name, const std::string& closure, const std::string& restitution,
                                const std::string& friction, CollisionParams gg, CollisionParams gw) {
    Scene s;
    s.name = name;
    s.grains = 3938;
    s.lx = s.ly = 20.0;
    s.drive.gamma = 3.0;
    s.drive.fstar = 0.3;
    s.drive.frequency = 0.3 / std::sqrt(s.depth());
    s.drive.amplitude = 3.0 / std::pow(2.0 * std::numbers::pi * s.drive.frequency, 2);
    s.grain_grain = gg;
    s.grain_wall = gw;
    s.continuum.closure = closure;
    s.continuum.restitution = restitution;
    s.continuum.friction = friction;
    return s;
}

inline void expect_rel(double got, double want, double tol, const std::string& what) {
    EXPECT_NEAR(got, want, tol * std::max(std::abs(want), 1e-300)) << what;
}

} // namespace granshock::continuum::test_support
