#pragma once
// The MD engine's own configuration: the few numbers the event loop needs, built either from a Scene
// (a layer on the oscillating plate in a horizontally periodic box, optional sidewalls) or directly
// for the gravity-free, plate-free, fully periodic cube of the standard hard-sphere benchmark. The
// engine never reads a Scene; this struct is the whole contract.
#include <cstdint>

#include "shock/scene.hpp"

namespace granshock::md {

struct EngineConfig {
    int grains = 0;
    double lx = 0, ly = 0;        // horizontal box; periodic unless walled
    double lz = 0;                // vertical period of the cube mode; unused with a plate
    bool periodic_z = false;      // cube mode: periodic in z, no gravity, no plate
    double gravity = 1.0;         // acceleration along -z (g = 1 in reduced units; 0 in the cube)
    bool plate = true;            // the oscillating plate z_p(t) = A [1 - cos(omega t)]
    double amplitude = 0;         // A
    double omega = 0;             // 2 pi f
    bool wall_x = false, wall_y = false; // hard sidewalls at x = 0, lx (and y = 0, ly)
    CollisionParams grain_grain;
    CollisionParams grain_wall;   // plate and sidewalls
    double tc = 0;                // TC safety net (0 = off)
    bool check = false;           // checking mode: overlaps and event order after every event
    double max_overlap = 1e-9;    // deepest overlap tolerated before the run stops
    double grid_height = 0;       // plate mode: height covered by cell layers (the top layer is open)
    std::uint64_t seed = 1;
    double soft_contact_speed = 1e-2; // plate contacts slower than this are counted as soft
    // Stall limits: the run stops with a message when this many consecutive events happen at one
    // instant, or when one cycle (plate mode) takes more than events_budget_per_grain_cycle() * N events.
    long long stall_same_time_events = 1000000;
    double stall_events_per_grain_cycle = 20000;
    // With the TC rule a grain has at most one dissipative collision per tc, so a bed resting on the
    // plate legitimately costs of order period / tc events per grain and cycle (Gamma = 1.2 with
    // tc = 1e-4: about 4e4). The budget allows twice that: it is a guard against a hang, not a cost cap.
    double events_budget_per_grain_cycle() const {
        const double tc_rate = tc > 0 ? 2.0 * period() / tc : 0.0;
        return tc_rate > stall_events_per_grain_cycle ? tc_rate : stall_events_per_grain_cycle;
    }

    double period() const { return omega > 0 ? 2.0 * 3.14159265358979323846 / omega : 0.0; }
    bool frictionless() const { return grain_grain.frictionless() && grain_wall.frictionless(); }

    // The plate scene. Throws std::invalid_argument naming the problem for boxes the engine cannot
    // hold (a periodic side shorter than 3 sigma, too many grains for the box, ...).
    static EngineConfig from_scene(const Scene& s);
    // The elastic (by default) periodic cube of `grains` spheres at volume fraction `nu`.
    static EngineConfig cube(int grains, double nu, std::uint64_t seed, double e0 = 1.0);
    void validate() const;
};

} // namespace granshock::md
