#pragma once
// Whole drive cycles of a plate scene on a bare engine, as md/simulation.cpp runs them (renumber, run,
// rebase), without the sampler: what the MD benchmarks and the pattern ramp time and step.
#include "md/engine.hpp"
#include "md/envelope.hpp"

namespace granshock::validation {

// Whole cycles of the plate scene, as simulate() runs them (reorder, run, rebase), no sampling.
template <bool F>
void cycles(md::Engine<F>& e, int n) {
    const double T = e.config().period();
    for (int c = 0; c < n; ++c) {
        e.reorder();
        e.run_until(T);
        e.rebase(T);
    }
}

// The same cycles with the envelope recorded once a cycle at ft = 1/4, as `granshock patterns` does
// (md/simulation.cpp): the trajectory is the same, so the collisions are too, and the time is the cost.
template <bool F>
void cycles_with_envelope(md::Engine<F>& e, int n, md::EnvelopeRecorder& rec) {
    const double T = e.config().period();
    for (int c = 0; c < n; ++c) {
        e.reorder();
        e.run_until(T * rec.phase());
        rec.record(rec.first_cycle() + rec.recorded(), e, T * rec.phase());
        e.run_until(T);
        e.rebase(T);
    }
}

} // namespace granshock::validation
