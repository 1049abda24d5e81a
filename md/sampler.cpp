#include "md/sampler.hpp"

#include <string>

#include <fmt/format.h>

#include "md/blocking.hpp"
#include "md/bytes.hpp"
#include <stdexcept>

namespace granshock::md {

namespace {

constexpr double pi = 3.14159265358979323846;

// The neighbourhoods the errors' ratios are pooled over (md/blocking.hpp ErrorPool; measured with
// `granshock bench errors`, docs/dev/decisions/0020-local-error-pools.md): phases x z bins for the
// 2-D fields, phases for z_cm, fine phases for the plate pressure.
constexpr int pool_half_phases = 1, pool_half_bins = 2, pool_half_fine_phases = 5, pool_half_zcm = -1;

// One field's values and the pool that gives their errors.
struct FieldErrors {
    FieldErrors(const Blocking& b, const PoolShape& shape) : pool(b, shape), err(static_cast<std::size_t>(b.levels())) {}
    ErrorPool pool;
    std::vector<double> err; // scratch: the errors of one value at every level
};

// What the blocking analysis found, in the run's stats: whether the errors reached their plateau, how
// the replicas compare with a run's own blocks, and a note when the error bars may still be too small.
void error_analysis_stats(const Blocking& bl, int B, const ErrorPool& nu, const ErrorPool& T, const ErrorPool& zcm,
                          Profile& out) {
    out.stats["md_error_plateau"] = nu.plateau() ? 1.0 : 0.0;
    const int K = bl.replica_level() >= 0 ? bl.groups(bl.replica_level()) : 1;
    if (K > 1) out.stats["md_error_between_replicas_nu"] = nu.between_replicas();
    std::string note;
    if (bl.merged_levels() < 3)
        note = fmt::format("{} blocks per run are too few for the blocking analysis (it needs 32)", B / K);
    else if (!nu.plateau())
        note = fmt::format("the nu error bars still grow at the longest blocks of a run ({})", nu.describe(bl));
    if (K > 1 && nu.between_replicas() > 1.25 * nu.within_runs())
        note += fmt::format("{}the {} replicas differ by {:.2f} times the errors from within a run, more than the {:.2f} "
                            "that merged blocks show: the runs settle into states they keep longer than a run",
                            note.empty() ? "" : "; ", K, nu.between_replicas(), nu.within_runs());
    if (!note.empty()) {
        note += K >= Blocking::min_replicas
                    ? fmt::format("; the errors use the replicas' spread, pooled over neighbouring bins (nu: {:.2f} "
                                  "times the short blocks' errors over the field)", nu.scale())
                    : fmt::format("; scaled by {:.2f} (over the field), the errors may still be too small: average more "
                                  "cycles, or run at least {} replicas (--replicas or mpiexec -n K)", nu.scale(),
                                  Blocking::min_replicas);
        out.stats_text["md_error_note"] = note;
    }
    out.stats_text["md_error_blocking_nu"] = nu.describe(bl);
    out.stats_text["md_error_blocking_T"] = T.describe(bl);
    out.stats_text["md_error_blocking_z_cm"] = zcm.describe(bl);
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
    const Blocking bl(B, replica_blocks_);

    out.phase.resize(static_cast<std::size_t>(P));
    for (int k = 0; k < P; ++k) out.phase[static_cast<std::size_t>(k)] = static_cast<double>(k) / P;
    out.z.resize(static_cast<std::size_t>(Z));
    for (int i = 0; i < Z; ++i) out.z[static_cast<std::size_t>(i)] = (i + 0.5) * g_.bin_width;
    out.nu = out.nu_err = out.nu_vol = out.nu_vol_err = out.w = out.w_err = out.T = out.T_err = Field2(P, Z);
    if (g_.spin) out.Theta = out.Theta_err = Field2(P, Z);
    else out.Theta = out.Theta_err = Field2();

    const PoolShape field2{P, Z, pool_half_phases, pool_half_bins};
    FieldErrors e_nu(bl, field2), e_nv(bl, field2), e_w(bl, field2), e_T(bl, field2), e_th(bl, field2),
        e_p(bl, PoolShape{F, 1, pool_half_fine_phases, 0}), e_z(bl, PoolShape{P, 1, pool_half_zcm, 0});
    // Evaluate one estimator on per-block sums: value into v, level-0 error into e, pooled.
    auto run = [&](FieldErrors& fe, const auto* blocks, auto&& est, double& v, double& e) {
        v = bl.estimate(blocks, cycles_.data(), est, fe.err.data());
        e = fe.err[0];
        fe.pool.add(fe.err.data());
    };

    const double vol = g_.area * g_.bin_width;
    std::vector<BinSums> cell(static_cast<std::size_t>(B));
    for (int k = 0; k < P; ++k)
        for (int z = 0; z < Z; ++z) {
            for (int b = 0; b < B; ++b) cell[static_cast<std::size_t>(b)] = bin_[idx_bin(b, k, z)];
            run(e_nu, cell.data(), [&](const BinSums& s, int c, double& x) {
                if (c <= 0) return false;
                x = s.n * (pi / 6.0) / (vol * c);
                return true;
            }, out.nu(k, z), out.nu_err(k, z));
            run(e_nv, cell.data(), [&](const BinSums& s, int c, double& x) {
                if (c <= 0) return false;
                x = s.vol / (vol * c);
                return true;
            }, out.nu_vol(k, z), out.nu_vol_err(k, z));
            run(e_w, cell.data(), [](const BinSums& s, int, double& x) {
                if (!(s.n > 0)) return false;
                x = s.vz / s.n;
                return true;
            }, out.w(k, z), out.w_err(k, z));
            run(e_T, cell.data(), [](const BinSums& s, int, double& x) {
                if (!(s.n > 0)) return false;
                const double ux = s.vx / s.n, uy = s.vy / s.n, uz = s.vz / s.n;
                x = std::max(0.0, (s.v2 / s.n - (ux * ux + uy * uy + uz * uz)) / 3.0);
                return true;
            }, out.T(k, z), out.T_err(k, z));
            if (g_.spin)
                run(e_th, cell.data(), [](const BinSums& s, int, double& x) {
                    if (!(s.n > 0)) return false;
                    x = 0.1 / 3.0 * s.w2 / s.n;
                    return true;
                }, out.Theta(k, z), out.Theta_err(k, z));
        }

    // Plate pressure: impulse per fine bin / (bin duration * area * cycles).
    out.phase_fine.resize(static_cast<std::size_t>(F));
    out.plate_pressure.assign(static_cast<std::size_t>(F), 0.0);
    out.plate_pressure_err.assign(static_cast<std::size_t>(F), 0.0);
    const double dt = g_.period / F;
    std::vector<double> imp(static_cast<std::size_t>(B));
    for (int f = 0; f < F; ++f) {
        out.phase_fine[static_cast<std::size_t>(f)] = (f + 0.5) / F;
        for (int b = 0; b < B; ++b) imp[static_cast<std::size_t>(b)] = impulse_[static_cast<std::size_t>(b)][static_cast<std::size_t>(f)];
        run(e_p, imp.data(), [&](double s, int c, double& x) {
            if (c <= 0) return false;
            x = s / (dt * g_.area * c);
            return true;
        }, out.plate_pressure[static_cast<std::size_t>(f)], out.plate_pressure_err[static_cast<std::size_t>(f)]);
    }

    out.z_cm.assign(static_cast<std::size_t>(P), 0.0);
    out.z_cm_err.assign(static_cast<std::size_t>(P), 0.0);
    out.kinetic_energy.assign(static_cast<std::size_t>(P), 0.0);
    out.rotational_energy.assign(static_cast<std::size_t>(P), 0.0);
    int C = 0;
    for (int c : cycles_) C += c;
    std::vector<PhaseSums> ph(static_cast<std::size_t>(B));
    for (int k = 0; k < P; ++k) {
        PhaseSums s;
        for (int b = 0; b < B; ++b) {
            ph[static_cast<std::size_t>(b)] = phase_[idx_phase(b, k)];
            s += ph[static_cast<std::size_t>(b)];
        }
        run(e_z, ph.data(), [](const PhaseSums& q, int, double& x) {
            if (!(q.n > 0)) return false;
            x = q.z / q.n;
            return true;
        }, out.z_cm[static_cast<std::size_t>(k)], out.z_cm_err[static_cast<std::size_t>(k)]);
        if (C > 0) {
            out.kinetic_energy[static_cast<std::size_t>(k)] = s.ke / (g_.area * C);
            out.rotational_energy[static_cast<std::size_t>(k)] = s.rot / (g_.area * C);
        }
    }
    if (!g_.spin) out.rotational_energy.clear();

    // Every field's errors from its pool, and what was found.
    out.nu_err.v = e_nu.pool.errors();
    out.nu_vol_err.v = e_nv.pool.errors();
    out.w_err.v = e_w.pool.errors();
    out.T_err.v = e_T.pool.errors();
    out.plate_pressure_err = e_p.pool.errors();
    out.z_cm_err = e_z.pool.errors();
    out.stats["md_error_scale_nu"] = e_nu.pool.scale();
    out.stats["md_error_scale_nu_vol"] = e_nv.pool.scale();
    out.stats["md_error_scale_w"] = e_w.pool.scale();
    out.stats["md_error_scale_T"] = e_T.pool.scale();
    out.stats["md_error_scale_plate_pressure"] = e_p.pool.scale();
    out.stats["md_error_scale_z_cm"] = e_z.pool.scale();
    if (g_.spin) {
        out.Theta_err.v = e_th.pool.errors();
        out.stats["md_error_scale_Theta"] = e_th.pool.scale();
    }
    error_analysis_stats(bl, B, e_nu.pool, e_T.pool, e_z.pool, out);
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
        w.put(b.n); w.put(b.vx); w.put(b.vy); w.put(b.vz); w.put(b.v2); w.put(b.w2); w.put(b.vol);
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
        r.get(b.vol, what);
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
        if (s.replica_blocks_.empty()) out.replica_blocks_.push_back(s.g_.blocks);
        else out.replica_blocks_.insert(out.replica_blocks_.end(), s.replica_blocks_.begin(), s.replica_blocks_.end());
        out.bin_.insert(out.bin_.end(), s.bin_.begin(), s.bin_.end());
        out.phase_.insert(out.phase_.end(), s.phase_.begin(), s.phase_.end());
        out.impulse_.insert(out.impulse_.end(), s.impulse_.begin(), s.impulse_.end());
        out.cycles_.insert(out.cycles_.end(), s.cycles_.begin(), s.cycles_.end());
    }
    return out;
}

} // namespace granshock::md
