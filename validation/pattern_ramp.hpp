#pragma once
// The Γ ramp of a pattern scene (`granshock bench patterns-ramp`): Γ stepped up from gamma_low to
// gamma_high and back down at fixed f*, each step continuing from the last one's state, waiting `wait`
// cycles and then recording the envelope over `average` cycles; per step the pattern's amplitude,
// wavelength, kind and period (docs/physics.md §7). Up against down shows the onset and its hysteresis.
//
// The plate z_p = A [1 - cos(omega t)] is at rest at its lowest point at every cycle boundary whatever A
// is, so changing Γ there (at fixed f*, the frequency stays and A = Γ g / omega^2 changes) moves nothing
// discontinuously. The engine's cell grid is the one of the highest Γ throughout, so that every step's
// engine takes the previous state as it is. The TC safety net is on (md.tc = 1e-6): towards Γ = 2 the
// layer rests on the plate for much of a cycle, and the e0 = 0.7 layer collapses inelastically against it
// without the net (the run stopped in its first cycle at Γ = 2.0); each step reports how often it fired.
// 1e-6, not the stress sweep's 1e-4: at 1e-4 the net made about 5 % of the frictional layer's collisions
// elastic at Γ = 3 and changed its pattern (25 sigma against the 22.2 of the run without it), at 1e-6 it
// fires on 0.1 % there and the pattern is the one without it (docs/benchmarks.md, "Patterns"). The default
// range starts at 2.4: at Γ = 2.0 the bed resting under the net cost 2.3 s per cycle against 0.33 s at
// Γ = 3 (quasi-2D frictional layer, md.tc = 1e-4), and was flat. `overrides` apply after it (--set md.tc=0 turns it off).
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace granshock::validation {

struct PatternRampOptions {
    std::string scene = "pattern-quasi2d-frictional"; // an embedded name or a file
    double gamma_low = 2.4, gamma_high = 3.2, step = 0.1;
    int wait = 10, average = 10; // cycles per step; the first step also runs the scene's transient cycles
    std::vector<std::pair<std::string, std::string>> overrides; // scene keys set in every step (after md.tc = 1e-6)
    std::function<void(const std::string&)> log;
};

struct PatternRampPoint {
    double gamma = 0;
    bool up = true;
    double amplitude = 0, wavelength = 0; // sigma
    std::string kind;
    int period = 0;
    double tc_firings = 0; // collisions the TC rule made elastic in the step
    double cpu_seconds = 0;
};

struct PatternRampResult {
    std::string scene;
    bool friction = false;
    int grains = 0;
    std::vector<PatternRampPoint> points; // up, then down
    double cpu_seconds = 0, wall_seconds = 0;
};

// Throws InputError for a bad scene or range (gamma_low > 0, gamma_low < gamma_high, step > 0, wait >= 0,
// average >= 1).
PatternRampResult pattern_ramp(const PatternRampOptions& o);

std::string format_pattern_ramp(const PatternRampResult& r);

} // namespace granshock::validation
