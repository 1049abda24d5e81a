#include "md/engine_config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace granshock::md {

EngineConfig EngineConfig::from_scene(const Scene& s) {
    EngineConfig c;
    c.grains = s.grains;
    c.lx = s.lx;
    c.ly = s.ly;
    c.periodic_z = false;
    c.gravity = 1.0;
    c.plate = true;
    c.amplitude = s.drive.amplitude;
    c.omega = s.drive.omega();
    c.wall_x = s.sidewalls == Sidewalls::x || s.sidewalls == Sidewalls::xy;
    c.wall_y = s.sidewalls == Sidewalls::xy;
    c.grain_grain = s.grain_grain;
    c.grain_wall = s.grain_wall;
    c.tc = s.md.tc;
    c.check = s.md.check;
    c.max_overlap = s.md.max_overlap;
    c.seed = s.md.seed;
    // Cell layers up to the plate's top plus a generous multiple of the depth: the layer's flight
    // stays well below, and the rare grain thrown higher lives in the open top layer.
    c.grid_height = std::max(2.0 * c.amplitude + 4.0 * s.depth() + 20.0, 8.0);
    c.validate();
    return c;
}

EngineConfig EngineConfig::cube(int grains, double nu, std::uint64_t seed, double e0) {
    if (!(nu > 0 && nu < 0.74)) throw std::invalid_argument("md cube: volume fraction " + std::to_string(nu) +
                                                            " must lie in (0, 0.74)");
    EngineConfig c;
    c.grains = grains;
    const double L = std::cbrt(grains * (3.14159265358979323846 / 6.0) / nu);
    c.lx = c.ly = c.lz = L;
    c.periodic_z = true;
    c.gravity = 0.0;
    c.plate = false;
    c.grain_grain = CollisionParams{e0, 0.0, -1.0};
    c.grain_wall = CollisionParams{1.0, 0.0, -1.0};
    c.seed = seed;
    c.validate();
    return c;
}

void EngineConfig::validate() const {
    auto fail = [](const std::string& m) { throw std::invalid_argument("md engine: " + m); };
    if (grains < 1) fail("grains = " + std::to_string(grains) + ": need at least 1");
    if (!(lx > 0) || !(ly > 0)) fail("box lx, ly must be positive");
    // A periodic side needs at least 3 cells of width >= 1 so that the 27 neighbour cells are distinct.
    if (!wall_x && lx < 3.0) fail("lx = " + std::to_string(lx) + ": a periodic side must be at least 3 sigma");
    if (!wall_y && ly < 3.0) fail("ly = " + std::to_string(ly) + ": a periodic side must be at least 3 sigma");
    if (wall_x && lx < 1.0) fail("lx = " + std::to_string(lx) + ": a walled side must be at least 1 sigma");
    if (wall_y && ly < 1.0) fail("ly = " + std::to_string(ly) + ": a walled side must be at least 1 sigma");
    if (periodic_z) {
        if (lz < 3.0) fail("lz = " + std::to_string(lz) + ": the periodic cube must be at least 3 sigma");
        if (plate || gravity != 0.0) fail("the periodic cube has neither gravity nor plate");
    } else {
        if (!plate) fail("without a periodic z the plate is required (no floor otherwise)");
        if (!(gravity > 0)) fail("plate mode needs gravity > 0");
        if (!(amplitude >= 0) || !(omega > 0)) fail("plate amplitude must be >= 0 and omega > 0");
        if (!(grid_height > 1)) fail("grid_height must exceed 1");
    }
    if (!(tc >= 0)) fail("tc must be >= 0");
    if (!(max_overlap > 0)) fail("max_overlap must be > 0");
}

} // namespace granshock::md
