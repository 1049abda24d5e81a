#include "md/series.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "md/bytes.hpp"

namespace granshock::md {

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double slab_bin = 0.25; // the slab grid: quarter diameters
constexpr int bins_per_slab = 4;  // a slab is one diameter thick

// pi * integral of (R^2 - u^2) du from -R to u, R = 1/2: the volume of a unit-diameter sphere below the
// height u above its centre (u clamped to the sphere).
double volume_below(double u) {
    u = std::clamp(u, -0.5, 0.5);
    return pi * (0.25 * (u + 0.5) - (u * u * u + 0.125) / 3.0);
}

} // namespace

void PhaseZeroSnapshot::add(const Vec3& r, const Vec3& v, const Vec3& w) {
    n_ += 1;
    z_ += r.z;
    ke_ += 0.5 * norm2(v);
    rot_ += 0.5 * 0.1 * norm2(w); // I = m sigma^2 / 10, as the sampler's (docs/physics.md)
    // The sphere spans [zc - 1/2, zc + 1/2] above the plate; a grain a round-off below the plate counts
    // in the lowest bin.
    const double zc = r.z - z0_;
    const int lo = std::max(0, static_cast<int>(std::floor((zc - 0.5) / slab_bin)));
    const int hi = std::max(lo, static_cast<int>(std::floor((zc + 0.5) / slab_bin)));
    if (static_cast<std::size_t>(hi) >= vol_.size()) vol_.resize(static_cast<std::size_t>(hi) + 1, 0.0);
    double below = volume_below(lo * slab_bin - zc);
    if (lo == 0) below = 0; // the lowest bin takes what lies under its floor as well
    for (int b = lo; b <= hi; ++b) {
        const double top = volume_below((b + 1) * slab_bin - zc);
        vol_[static_cast<std::size_t>(b)] += top - below;
        below = top;
    }
}

void PhaseZeroSnapshot::read(CycleReading& out) const {
    out.z_cm = n_ > 0 ? z_ / n_ : 0.0;
    out.kinetic_energy = n_ > 0 ? ke_ / n_ : 0.0;
    out.rotational_energy = n_ > 0 ? rot_ / n_ : 0.0;
    double best = 0, slab = 0;
    for (std::size_t b = 0; b < vol_.size(); ++b) {
        slab += vol_[b];
        if (b >= static_cast<std::size_t>(bins_per_slab)) slab -= vol_[b - bins_per_slab];
        best = std::max(best, slab);
    }
    out.slab_fraction_max = best / (area_ * slab_bin * bins_per_slab);
}

const std::vector<Series::Quantity>& Series::quantities() {
    static const std::vector<Quantity> q = {
        {"collisions_gg", "1", "grain-grain collisions in the cycle", &CycleReading::collisions_gg},
        {"collisions_gp", "1", "grain-plate collisions in the cycle", &CycleReading::collisions_gp},
        {"collisions_gw", "1", "grain-sidewall collisions in the cycle", &CycleReading::collisions_gw},
        {"plate_impulse", "m sigma tau^-1", "normal impulse the plate gave the layer over the cycle, per grain",
         &CycleReading::plate_impulse},
        {"z_cm", "sigma", "centre-of-mass height of the layer at phase 0", &CycleReading::z_cm},
        {"kinetic_energy", "m sigma^2 tau^-2", "translational kinetic energy per grain at phase 0", &CycleReading::kinetic_energy},
        {"rotational_energy", "m sigma^2 tau^-2", "rotational kinetic energy per grain at phase 0", &CycleReading::rotational_energy},
        {"slab_fraction_max", "1",
         "largest sphere-volume fraction of a 1-sigma slab (floors on a sigma/4 grid from the plate) at phase 0",
         &CycleReading::slab_fraction_max},
    };
    return q;
}

void Series::save(ByteWriter& w) const {
    w.put(static_cast<std::uint64_t>(rows_.size()));
    for (const CycleReading& r : rows_)
        for (const Quantity& q : quantities()) w.put(r.*q.member);
}

void Series::load(ByteReader& rd) {
    const auto n = rd.get<std::uint64_t>("series length");
    const std::size_t per_row = quantities().size() * sizeof(double);
    if (n > rd.left() / per_row) throw std::runtime_error("data ends early while reading the series");
    rows_.assign(static_cast<std::size_t>(n), CycleReading{});
    for (CycleReading& r : rows_)
        for (const Quantity& q : quantities()) rd.get(r.*q.member, "series");
}

void Series::fill(const std::vector<const Series*>& replicas, int first_averaged_cycle, Profile& out) {
    out.series.clear();
    out.series_first_averaged_cycle = first_averaged_cycle;
    if (replicas.empty()) return;
    const std::size_t K = replicas.size(), C = replicas.front()->cycles();
    for (const Series* s : replicas)
        if (s->cycles() != C)
            throw std::invalid_argument("md series: replicas to merge have " + std::to_string(C) + " and " +
                                        std::to_string(s->cycles()) + " cycles");
    for (const Quantity& q : quantities()) {
        CycleSeries& cs = out.series[q.name];
        cs.units = q.units;
        cs.long_name = q.long_name;
        cs.v = Field2(K, C);
        for (std::size_t k = 0; k < K; ++k)
            for (std::size_t c = 0; c < C; ++c) cs.v(k, c) = replicas[k]->rows_[c].*q.member;
    }
}

} // namespace granshock::md
