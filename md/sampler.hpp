#pragma once
// Measurement of the MD run (docs/physics.md §5). The sampler observes the engine at exact phases
// and never changes it: positions are evaluated at the sample time from each particle's lazily
// streamed state. Sums are kept per block of cycles, so that standard errors come from independent
// blocks, not from the scatter of single particles.
//
// Estimators. Every reported value is a function of cycle-summed moments (counts, sums of v, |v|^2,
// |w|^2 per phase and z bin; plate impulse per fine phase bin). Its standard error is the jackknife
// over blocks: the value is recomputed with one block left out, and
//     err^2 = (B' - 1)/B' * sum_b (theta_(-b) - mean)^2
// over the B' leave-one-out estimates that exist (a ratio needs a nonzero count). For quantities
// linear in the sums (nu, plate pressure, energies) this equals the usual spread of block means; for
// ratio estimators (w, T, Theta, z_cm) it is the delta method's first order without its bias.
// Bins where no grain was ever seen report 0 with error 0. Blocks of cycles are not independent when
// the layer fluctuates slowly, so the jackknife is repeated on merged blocks and by replica, and each
// value's error is its short blocks' error times the honest level's ratio pooled over its neighbours
// (md/blocking.hpp ErrorPool); fill() writes the field-wide ratios, whether the errors reached their
// plateau and the ratio at each level to the profile's stats.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "md/vec3.hpp"
#include "shock/profile.hpp"

namespace granshock::md {

class ByteWriter;
class ByteReader;

struct SamplerGrid {
    int phases = 1;       // P
    int bins = 1;         // Z
    double bin_width = 1; // z bin width
    int fine_phases = 200;// F
    int blocks = 1;       // B
    double area = 1;      // lx ly
    double period = 1;
    int grains = 1;
    bool spin = false;
};

class Sampler {
public:
    explicit Sampler(const SamplerGrid& g);

    // One grain seen at phase k in block b.
    void add(int block, int k, const Vec3& r, const Vec3& v, const Vec3& w) {
        const double z = r.z;
        const double ke = 0.5 * norm2(v);
        const double rot = 0.5 * 0.1 * norm2(w); // I = K/4 = 0.1
        PhaseSums& ps = phase_[idx_phase(block, k)];
        ps.z += z;
        ps.ke += ke;
        ps.rot += rot;
        ps.n += 1;
        const double zb = std::floor(z / g_.bin_width);
        if (zb >= 0 && zb < g_.bins) {
            BinSums& b = bin_[idx_bin(block, k, static_cast<int>(zb))];
            b.n += 1;
            b.vx += v.x;
            b.vy += v.y;
            b.vz += v.z;
            b.v2 += norm2(v);
            b.w2 += norm2(w);
        } else {
            ps.outside += 1;
        }
        add_sphere_volume(block, k, z);
    }
    // The engine's plate impulses for block b go here (F bins).
    std::vector<double>* impulse_sink(int block) { return &impulse_[static_cast<std::size_t>(block)]; }
    // Cycles completed in each block.
    void end_cycle(int block) { ++cycles_[static_cast<std::size_t>(block)]; }

    // Fill the profile's fields (phase, z, nu, w, T, Theta, errors, plate pressure, z_cm, energies).
    void fill(Profile& out) const;
    // Bit-exact (de)serialization of every accumulator (restart files, replicas across MPI ranks).
    // load() requires the same grid and throws std::runtime_error otherwise or on truncated data.
    void save(ByteWriter& w) const;
    void load(ByteReader& r);
    // Independent replicas as further blocks: a sampler whose blocks are those of `parts`, in order
    // (part 0's blocks first). All parts must share one grid apart from the block count. Exact: the
    // sums are copied, so the merge is a pure function of the parts and their order. The merged
    // sampler remembers which blocks came from which replica, for the replica level of its errors.
    static Sampler concat(const std::vector<Sampler>& parts);
    const SamplerGrid& grid() const { return g_; }

    // Pooled ratio of rotational to translational kinetic energy over all samples.
    double rot_to_trans_ke() const;
    // Fraction of grain samples outside [0, z_max).
    double fraction_outside() const;

private:
    // The volume of a unit-diameter sphere centred at z that lies in each bin it spans, added to those bins'
    // `vol` sums: the slab [a, b] of the sphere (a, b measured from its centre, within [-1/2, 1/2]) holds
    // pi (b/4 - b^3/3) - pi (a/4 - a^3/3) (docs/physics.md §6). Material below z = 0 or above z_max is
    // not in any bin.
    void add_sphere_volume(int block, int k, double z) {
        const double w = g_.bin_width;
        const double lo = std::max(z - 0.5, 0.0), hi = std::min(z + 0.5, w * g_.bins);
        if (!(hi > lo)) return;
        auto slab = [](double u) { return (3.14159265358979323846 / 12.0) * u * (3.0 - 4.0 * u * u); };
        const int j0 = static_cast<int>(lo / w), j1 = std::min(g_.bins - 1, static_cast<int>(hi / w));
        BinSums* row = &bin_[idx_bin(block, k, 0)];
        for (int j = j0; j <= j1; ++j) {
            const double a = std::max(j * w, lo) - z, b = std::min((j + 1) * w, hi) - z;
            if (b > a) row[j].vol += slab(b) - slab(a);
        }
    }
    struct BinSums {
        double n = 0, vx = 0, vy = 0, vz = 0, v2 = 0, w2 = 0, vol = 0;
        BinSums& operator+=(const BinSums& o) {
            n += o.n; vx += o.vx; vy += o.vy; vz += o.vz; v2 += o.v2; w2 += o.w2; vol += o.vol;
            return *this;
        }
        BinSums& operator-=(const BinSums& o) {
            n -= o.n; vx -= o.vx; vy -= o.vy; vz -= o.vz; v2 -= o.v2; w2 -= o.w2; vol -= o.vol;
            return *this;
        }
    };
    struct PhaseSums {
        double n = 0, z = 0, ke = 0, rot = 0, outside = 0;
        PhaseSums& operator+=(const PhaseSums& o) {
            n += o.n; z += o.z; ke += o.ke; rot += o.rot; outside += o.outside;
            return *this;
        }
        PhaseSums& operator-=(const PhaseSums& o) {
            n -= o.n; z -= o.z; ke -= o.ke; rot -= o.rot; outside -= o.outside;
            return *this;
        }
    };
    std::size_t idx_phase(int b, int k) const { return static_cast<std::size_t>(b) * g_.phases + k; }
    std::size_t idx_bin(int b, int k, int z) const {
        return (static_cast<std::size_t>(b) * g_.phases + k) * g_.bins + z;
    }
    SamplerGrid g_;
    std::vector<BinSums> bin_;
    std::vector<PhaseSums> phase_;
    std::vector<std::vector<double>> impulse_;
    std::vector<int> cycles_;
    std::vector<int> replica_blocks_; // blocks of each merged replica (empty: one run)
};

} // namespace granshock::md
