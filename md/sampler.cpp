#include "md/sampler.hpp"

#include <functional>
#include <string>

#include "md/bytes.hpp"
#include <stdexcept>

namespace granshock::md {

namespace {

constexpr double pi = 3.14159265358979323846;

// Jackknife over blocks of an estimator computed from summed moments. `est(b)` returns the estimate
// with block b left out (b = -1: all blocks) and whether it exists.
struct Estimate {
    double value = 0, err = 0;
};
Estimate jackknife(int B, const std::function<bool(int, double&)>& est) {
    Estimate r;
    double all = 0;
    if (!est(-1, all)) return r; // no data at all: 0 +- 0
    r.value = all;
    std::vector<double> loo;
    loo.reserve(static_cast<std::size_t>(B));
    for (int b = 0; b < B; ++b) {
        double x = 0;
        if (est(b, x)) loo.push_back(x);
    }
    const std::size_t m = loo.size();
    if (m >= 2) {
        double mean = 0;
        for (double x : loo) mean += x;
        mean /= static_cast<double>(m);
        double s = 0;
        for (double x : loo) s += (x - mean) * (x - mean);
        r.err = std::sqrt(s * static_cast<double>(m - 1) / static_cast<double>(m));
    }
    return r;
}

} // namespace

Sampler::Sampler(const SamplerGrid& g) : g_(g) {
    if (g_.phases < 1 || g_.bins < 1 || g_.blocks < 1 || g_.fine_phases < 1 || !(g_.bin_width > 0))
        throw std::invalid_argument("md sampler: phases, bins, blocks, fine phases and bin width must be positive");
    bin_.assign(static_cast<std::size_t>(g_.blocks) * g_.phases * g_.bins, BinSums{});
    phase_.assign(static_cast<std::size_t>(g_.blocks) * g_.phases, PhaseSums{});
    impulse_.assign(static_cast<std::size_t>(g_.blocks), std::vector<double>(static_cast<std::size_t>(g_.fine_phases), 0.0));
    cycles_.assign(static_cast<std::size_t>(g_.blocks), 0);
}

void Sampler::fill(Profile& out) const {
    const int P = g_.phases, Z = g_.bins, B = g_.blocks, F = g_.fine_phases;
    int C = 0;
    for (int c : cycles_) C += c;
    auto cycles_without = [&](int b) { return b < 0 ? C : C - cycles_[static_cast<std::size_t>(b)]; };

    out.phase.resize(static_cast<std::size_t>(P));
    for (int k = 0; k < P; ++k) out.phase[static_cast<std::size_t>(k)] = static_cast<double>(k) / P;
    out.z.resize(static_cast<std::size_t>(Z));
    for (int i = 0; i < Z; ++i) out.z[static_cast<std::size_t>(i)] = (i + 0.5) * g_.bin_width;
    out.nu = out.nu_err = out.w = out.w_err = out.T = out.T_err = Field2(P, Z);
    if (g_.spin) out.Theta = out.Theta_err = Field2(P, Z);
    else out.Theta = out.Theta_err = Field2();

    const double vol = g_.area * g_.bin_width;
    for (int k = 0; k < P; ++k)
        for (int z = 0; z < Z; ++z) {
            // The sums over all blocks but `skip`.
            auto sums = [&](int skip) {
                BinSums s;
                for (int b = 0; b < B; ++b) {
                    if (b == skip) continue;
                    const BinSums& x = bin_[idx_bin(b, k, z)];
                    s.n += x.n; s.vx += x.vx; s.vy += x.vy; s.vz += x.vz; s.v2 += x.v2; s.w2 += x.w2;
                }
                return s;
            };
            const Estimate nu = jackknife(B, [&](int b, double& x) {
                const int c = cycles_without(b);
                if (c <= 0) return false;
                x = sums(b).n * (pi / 6.0) / (vol * c);
                return true;
            });
            const Estimate w = jackknife(B, [&](int b, double& x) {
                const BinSums s = sums(b);
                if (!(s.n > 0)) return false;
                x = s.vz / s.n;
                return true;
            });
            const Estimate T = jackknife(B, [&](int b, double& x) {
                const BinSums s = sums(b);
                if (!(s.n > 0)) return false;
                const double ux = s.vx / s.n, uy = s.vy / s.n, uz = s.vz / s.n;
                x = std::max(0.0, (s.v2 / s.n - (ux * ux + uy * uy + uz * uz)) / 3.0);
                return true;
            });
            out.nu(k, z) = nu.value; out.nu_err(k, z) = nu.err;
            out.w(k, z) = w.value; out.w_err(k, z) = w.err;
            out.T(k, z) = T.value; out.T_err(k, z) = T.err;
            if (g_.spin) {
                const Estimate th = jackknife(B, [&](int b, double& x) {
                    const BinSums s = sums(b);
                    if (!(s.n > 0)) return false;
                    x = 0.1 / 3.0 * s.w2 / s.n;
                    return true;
                });
                out.Theta(k, z) = th.value; out.Theta_err(k, z) = th.err;
            }
        }

    // Plate pressure: impulse per fine bin / (bin duration * area * cycles).
    out.phase_fine.resize(static_cast<std::size_t>(F));
    out.plate_pressure.assign(static_cast<std::size_t>(F), 0.0);
    out.plate_pressure_err.assign(static_cast<std::size_t>(F), 0.0);
    const double dt = g_.period / F;
    for (int f = 0; f < F; ++f) {
        out.phase_fine[static_cast<std::size_t>(f)] = (f + 0.5) / F;
        const Estimate p = jackknife(B, [&](int skip, double& x) {
            const int c = cycles_without(skip);
            if (c <= 0) return false;
            double s = 0;
            for (int b = 0; b < B; ++b)
                if (b != skip) s += impulse_[static_cast<std::size_t>(b)][static_cast<std::size_t>(f)];
            x = s / (dt * g_.area * c);
            return true;
        });
        out.plate_pressure[static_cast<std::size_t>(f)] = p.value;
        out.plate_pressure_err[static_cast<std::size_t>(f)] = p.err;
    }

    out.z_cm.assign(static_cast<std::size_t>(P), 0.0);
    out.z_cm_err.assign(static_cast<std::size_t>(P), 0.0);
    out.kinetic_energy.assign(static_cast<std::size_t>(P), 0.0);
    out.rotational_energy.assign(static_cast<std::size_t>(P), 0.0);
    for (int k = 0; k < P; ++k) {
        auto sums = [&](int skip) {
            PhaseSums s;
            for (int b = 0; b < B; ++b) {
                if (b == skip) continue;
                const PhaseSums& x = phase_[idx_phase(b, k)];
                s.n += x.n; s.z += x.z; s.ke += x.ke; s.rot += x.rot;
            }
            return s;
        };
        const Estimate zc = jackknife(B, [&](int b, double& x) {
            const PhaseSums s = sums(b);
            if (!(s.n > 0)) return false;
            x = s.z / s.n;
            return true;
        });
        out.z_cm[static_cast<std::size_t>(k)] = zc.value;
        out.z_cm_err[static_cast<std::size_t>(k)] = zc.err;
        const PhaseSums s = sums(-1);
        if (C > 0) {
            out.kinetic_energy[static_cast<std::size_t>(k)] = s.ke / (g_.area * C);
            out.rotational_energy[static_cast<std::size_t>(k)] = s.rot / (g_.area * C);
        }
    }
    if (!g_.spin) out.rotational_energy.clear();
}

double Sampler::rot_to_trans_ke() const {
    double ke = 0, rot = 0;
    for (const auto& p : phase_) {
        ke += p.ke;
        rot += p.rot;
    }
    return ke > 0 ? rot / ke : 0.0;
}

double Sampler::fraction_outside() const {
    double n = 0, out = 0;
    for (const auto& p : phase_) {
        n += p.n;
        out += p.outside;
    }
    return n > 0 ? out / n : 0.0;
}

void Sampler::save(ByteWriter& w) const {
    w.put(static_cast<std::int32_t>(g_.phases));
    w.put(static_cast<std::int32_t>(g_.bins));
    w.put(static_cast<std::int32_t>(g_.fine_phases));
    w.put(static_cast<std::int32_t>(g_.blocks));
    for (const BinSums& b : bin_) {
        w.put(b.n); w.put(b.vx); w.put(b.vy); w.put(b.vz); w.put(b.v2); w.put(b.w2);
    }
    for (const PhaseSums& p : phase_) {
        w.put(p.n); w.put(p.z); w.put(p.ke); w.put(p.rot); w.put(p.outside);
    }
    for (const auto& v : impulse_) w.put_vector(v);
    w.put_vector(cycles_);
}

void Sampler::load(ByteReader& r) {
    const int P = r.get<std::int32_t>("sampler grid"), Z = r.get<std::int32_t>("sampler grid"),
              F = r.get<std::int32_t>("sampler grid"), B = r.get<std::int32_t>("sampler grid");
    if (P != g_.phases || Z != g_.bins || F != g_.fine_phases || B != g_.blocks)
        throw std::runtime_error("md sampler: saved accumulators have " + std::to_string(P) + " phases, " +
                                 std::to_string(Z) + " bins, " + std::to_string(F) + " fine phases and " +
                                 std::to_string(B) + " blocks; this run has " + std::to_string(g_.phases) + ", " +
                                 std::to_string(g_.bins) + ", " + std::to_string(g_.fine_phases) + " and " +
                                 std::to_string(g_.blocks));
    const char* what = "sampler accumulators";
    for (BinSums& b : bin_) {
        r.get(b.n, what); r.get(b.vx, what); r.get(b.vy, what); r.get(b.vz, what); r.get(b.v2, what); r.get(b.w2, what);
    }
    for (PhaseSums& p : phase_) {
        r.get(p.n, what); r.get(p.z, what); r.get(p.ke, what); r.get(p.rot, what); r.get(p.outside, what);
    }
    for (auto& v : impulse_) {
        auto x = r.get_vector<double>(what);
        if (x.size() != v.size()) throw std::runtime_error("md sampler: saved impulse bins have the wrong size");
        v = std::move(x);
    }
    auto c = r.get_vector<int>(what);
    if (c.size() != cycles_.size()) throw std::runtime_error("md sampler: saved cycle counts have the wrong size");
    cycles_ = std::move(c);
}

Sampler Sampler::concat(const std::vector<Sampler>& parts) {
    if (parts.empty()) throw std::invalid_argument("md sampler: nothing to merge");
    SamplerGrid g = parts.front().g_;
    g.blocks = 0;
    for (const Sampler& s : parts) {
        const SamplerGrid& h = s.g_;
        if (h.phases != g.phases || h.bins != g.bins || h.fine_phases != g.fine_phases || h.bin_width != g.bin_width ||
            h.area != g.area || h.period != g.period || h.grains != g.grains || h.spin != g.spin)
            throw std::invalid_argument("md sampler: replicas to merge have different sampling grids");
        g.blocks += h.blocks;
    }
    Sampler out(g);
    out.bin_.clear();
    out.phase_.clear();
    out.impulse_.clear();
    out.cycles_.clear();
    for (const Sampler& s : parts) {
        out.bin_.insert(out.bin_.end(), s.bin_.begin(), s.bin_.end());
        out.phase_.insert(out.phase_.end(), s.phase_.begin(), s.phase_.end());
        out.impulse_.insert(out.impulse_.end(), s.impulse_.begin(), s.impulse_.end());
        out.cycles_.insert(out.cycles_.end(), s.cycles_.begin(), s.cycles_.end());
    }
    return out;
}

} // namespace granshock::md
