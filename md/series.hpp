#pragma once
// Per-cycle time series of one MD replica (docs/md-method.md, "Per-cycle time series"): for every cycle of
// the run, transient ones included, the collisions in the cycle, the plate's impulse over the cycle, and a
// snapshot of the layer at phase 0 (centre-of-mass height, kinetic energies per grain, a packing order
// parameter). They are what tells whether the averaged cycles are stationary. Reading them costs one pass
// over the grains per cycle, against the hundreds of collisions per grain a cycle takes.
#include <cstddef>
#include <vector>

#include "md/vec3.hpp"
#include "shock/profile.hpp"

namespace granshock::md {

class ByteWriter;
class ByteReader;

// One cycle's values. Counts are exact integers held as doubles (exact below 2^53).
struct CycleReading {
    double collisions_gg = 0;     // grain-grain collisions in the cycle
    double collisions_gp = 0;     // grain-plate collisions in the cycle
    double collisions_gw = 0;     // grain-sidewall collisions in the cycle (0 without sidewalls)
    double plate_impulse = 0;     // normal impulse the plate gave the layer over the cycle, per grain
    double z_cm = 0;              // centre-of-mass height at phase 0
    double kinetic_energy = 0;    // translational kinetic energy per grain at phase 0
    double rotational_energy = 0; // rotational kinetic energy per grain at phase 0 (0 without friction)
    double slab_fraction_max = 0; // packing order parameter at phase 0 (PhaseZeroSnapshot)
};

// The snapshot at phase 0: add every grain's state once, then read(). The packing order parameter is the
// largest sphere-volume fraction of any 1-sigma-thick horizontal slab whose floor lies on a grid of
// quarter diameters from the plate (docs/md-method.md says why): each sphere's volume is sliced exactly
// into quarter-diameter bins (docs/physics.md §5, as for nu_vol), and a slab is four consecutive bins.
class PhaseZeroSnapshot {
public:
    // plate_z: the plate's height at the snapshot; area: the box's horizontal area lx ly.
    PhaseZeroSnapshot(double plate_z, double area) : z0_(plate_z), area_(area) {}
    void add(const Vec3& r, const Vec3& v, const Vec3& w);
    // Fills z_cm, the energies and the order parameter of `out` (per grain: n grains were added).
    void read(CycleReading& out) const;

private:
    double z0_, area_;
    double n_ = 0, z_ = 0, ke_ = 0, rot_ = 0;
    std::vector<double> vol_; // sphere volume per quarter-diameter bin above z0_
};

class Series {
public:
    // What a profile file says of each value: dataset name, units, long name, and the member.
    struct Quantity {
        const char* name;
        const char* units;
        const char* long_name;
        double CycleReading::*member;
    };
    static const std::vector<Quantity>& quantities();

    void add(const CycleReading& r) { rows_.push_back(r); }
    std::size_t cycles() const { return rows_.size(); }
    const std::vector<CycleReading>& rows() const { return rows_; }

    // Bit-exact, for checkpoints and the replica merge. load throws std::runtime_error on truncated data.
    void save(ByteWriter& w) const;
    void load(ByteReader& r);

    // The profile's series block: one row per replica in the given order, one column per cycle, and the
    // index of the first averaged cycle. Throws std::invalid_argument when the replicas' lengths differ.
    static void fill(const std::vector<const Series*>& replicas, int first_averaged_cycle, Profile& out);

private:
    std::vector<CycleReading> rows_;
};

} // namespace granshock::md
