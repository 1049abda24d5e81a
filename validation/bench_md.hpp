#pragma once
// Speed of the MD engine: collisions per second, microseconds per collision and memory per
// particle on the benchmark cases (docs/benchmarks.md) - the frictional and frictionless default shock scenes (3938
// grains), a wide layer of 181,390 grains in 200 x 200 (Gamma 3, f* 0.27), and the elastic,
// gravity-free periodic cube of 4,000 and 171,500 spheres at volume fraction 0.45 (the standard
// hard-sphere benchmark). `granshock bench md` calls bench_md() and prints the table.
#include <functional>
#include <string>
#include <vector>

namespace granshock::validation {

struct MdBenchOptions {
    // Case names to run (empty = all): "shock-frictional", "shock-frictionless",
    // "shock-frictionless-spin-path" (the frictionless scene on the frictional engine), "layer-181390",
    // "layer-181390-frictionless", "cube-4000", "cube-171500", "pattern-square-frictional" (65,500 grains
    // in 100 x 100, Gamma 3, f* 0.27, e0 0.7) and "pattern-square-frictional-envelope" (the same cycles with
    // the envelope of `granshock patterns` recorded once a cycle: the ratio of the two is its cost).
    std::vector<std::string> cases;
    bool quick = false;        // shorter warm-up and measurement (smoke test, CI)
    // Measured intervals per case, back to back after one warm-up; the reported rates are the median
    // interval's, with the slowest and fastest kept (0 = 3, or 1 with quick). The machine is shared
    // and noisy: one interval is an anecdote.
    int repeats = 0;
    std::function<void(const std::string&)> log; // progress lines (may be empty)
};

struct MdBenchResult {
    std::string name;
    int grains = 0;
    bool friction = false;
    double collisions = 0;            // collisions in the measured interval
    double events = 0;                // events (collisions, cell crossings, stale, ...) in it
    double wall_seconds = 0, cpu_seconds = 0;
    double collisions_per_second = 0; // by CPU time (the machine is shared; wall time is also kept)
    double collisions_per_wall_second = 0;
    double us_per_collision = 0;      // CPU microseconds per collision
    double us_per_event = 0;          // CPU microseconds per event (the engine's unit of work)
    double seconds_per_cycle = 0;     // plate scenes: CPU seconds per drive cycle (0 for the cube)
    double bytes_per_particle = 0;    // engine memory (state, calendar, cells, spin) per particle
    int repeats = 1;                  // intervals measured; the fields above are the median one's
    double rate_min = 0, rate_max = 0;// slowest and fastest interval (collisions per CPU second)
    double envelope_seconds = 0;      // *-envelope cases: wall time spent recording the envelope in the interval
};

// Throws std::invalid_argument for an unknown case name.
std::vector<MdBenchResult> bench_md(const MdBenchOptions& options);

// The cases bench_md() knows, in the order an empty MdBenchOptions::cases runs them (also the CLI's help).
const std::vector<std::string>& md_bench_case_names();

// The table as text, one case per line.
std::string format_bench_md(const std::vector<MdBenchResult>& results);

} // namespace granshock::validation
