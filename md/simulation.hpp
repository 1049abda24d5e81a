#pragma once
// The MD run the command line calls: `granshock md SCENE -o OUT.h5`. Builds the engine from the
// scene (frictional or frictionless path, chosen at compile time by the scene), places the grains,
// runs sampling.transient_cycles cycles, then averages sampling.cycles cycles and returns the profile
// (engine = "md"). Deterministic: the same scene and seed give bitwise-identical fields and counters
// (only the timing stats wall_seconds and collisions_per_second vary). Physics only; no I/O.
#include "shock/profile.hpp"
#include "shock/run_control.hpp"
#include "shock/scene.hpp"

namespace granshock::md {

// Throws std::invalid_argument for a scene the engine cannot hold and std::runtime_error (naming
// particles and simulated time) when the run stalls, overlaps past md.max_overlap or fails a check.
Profile simulate(const Scene& scene, const RunControl& control);

} // namespace granshock::md
