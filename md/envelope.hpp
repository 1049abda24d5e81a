#pragma once
// The layer's envelope h(x[, y]) once a cycle, for `granshock patterns` (docs/physics.md, "Patterns"):
// at the instant the plate passes its mean position moving up (phase ft = 1/4), the grains are binned
// into columns of about one diameter, the volume fraction of each column is coarse-grained over about
// one diameter (cloud-in-cell weights to the nearest column centres horizontally, a unit-area tent of
// half-width 1 sigma vertically, sampled every sigma / 4), and h is the height at which it falls below
// 0.2 above the column's lowest dense stretch. A box narrower than quasi_2d_width in y has one column
// across it: its envelope is h(x).
//
// Memory is allocated once per run (the grains' positions sorted by column, one column's profile, and
// the record of every recorded cycle); a cycle allocates nothing.
#include <cstdint>
#include <string>
#include <vector>

#include "md/bytes.hpp"
#include "md/vec3.hpp"
#include "shock/pattern_analysis.hpp"
#include "shock/scene.hpp"

namespace granshock::md {

struct EnvelopeGrid {
    int nx = 1, ny = 1;         // columns
    double lx = 0, ly = 0;      // box
    double dz = 0.25;           // spacing of the vertical nodes
    int nodes = 0;              // nodes at z = j dz, j < nodes, covering [0, z_max]
    double threshold = 0.2;     // the volume fraction that marks the surface
};

// The documented rules (docs/physics.md, "Patterns"): columns of about sigma, one column across a box
// narrower than this in y.
constexpr double quasi_2d_width = 20.0;
EnvelopeGrid envelope_grid(const Scene& s);

class EnvelopeRecorder {
public:
    // Records cycles first, ..., first + count - 1 of a run of `grains` grains.
    EnvelopeRecorder(const EnvelopeGrid& g, int grains, int first, int count);
    const EnvelopeGrid& grid() const { return g_; }
    int first_cycle() const { return first_; }
    bool records(int cycle) const { return cycle >= first_ && cycle < first_ + count_; }
    double phase() const { return 0.25; } // ft of the recording instant

    // Records cycle `cycle` from an engine at time t (its for_each_at(t, f(i, state)) visits every grain).
    template <class Engine>
    void record(int cycle, const Engine& eng, double t) {
        begin();
        eng.for_each_at(t, [&](int, const auto& st) { tally(st.r); });
        place_start();
        eng.for_each_at(t, [&](int, const auto& st) { place(st.r); });
        finish(cycle);
    }

    // The recorded envelopes so far, as the analysis takes them (cycles recorded in order).
    EnvelopeSeries series() const;
    int recorded() const { return recorded_; }
    int empty_columns() const { return empty_columns_; } // column-cycles with no dense stretch (h = 0)
    double seconds() const { return seconds_; }          // wall time spent recording
    double work_bytes_per_particle() const;              // the sorting and column arrays, per grain
    double record_bytes() const { return 8.0 * static_cast<double>(h_.size()); }

    // For checkpoints: the recorded envelopes and the counters (not the wall time).
    void save(ByteWriter& w) const;
    void load(ByteReader& r);

    // The surface height of one column from its coarse-grained volume fraction at the nodes (public for tests).
    static double surface(const double* nu, int nodes, double dz, double threshold);

private:
    void begin();
    int column_of(const Vec3& r) const;
    void tally(const Vec3& r) { ++start_[static_cast<std::size_t>(column_of(r)) + 1]; }
    void place_start();
    void place(const Vec3& r);
    void finish(int cycle);
    double column_height(int ix, int iy);

    EnvelopeGrid g_;
    int grains_ = 0, first_ = 0, count_ = 0, recorded_ = 0, empty_columns_ = 0;
    double seconds_ = 0;
    std::vector<int> start_, fill_;   // [columns + 1] each column's first grain in the sorted arrays
    std::vector<float> x_, y_, z_;    // grains sorted by column
    std::vector<double> nu_;          // one column's volume fraction at the nodes
    std::vector<double> h_;           // [recorded cycle][ix][iy]
    std::int64_t t0_ = 0;             // steady-clock ticks at begin()
};

} // namespace granshock::md
