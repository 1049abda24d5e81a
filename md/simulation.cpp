#include "md/simulation.hpp"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "md/bytes.hpp"
#include "md/checkpoint.hpp"
#include "md/engine.hpp"
#include "md/envelope.hpp"
#include "md/initial_state.hpp"
#include "md/rng.hpp"
#include "md/sampler.hpp"
#include "md/series.hpp"
#include "md/stationarity.hpp"
#include "shock/errors.hpp"

namespace granshock::md {

namespace {

// What one replica contributes to the merged profile; shipped between ranks as bytes.
struct ReplicaResult {
    Sampler smp;
    Series series;
    Counters k, at_average;
    double worst_residual = 0, wall = 0, bytes_per_particle = 0;
};

void save_result(ByteWriter& w, const ReplicaResult& r) {
    r.smp.save(w);
    r.series.save(w);
    save_counters(w, r.k);
    save_counters(w, r.at_average);
    w.put(r.worst_residual);
    w.put(r.wall);
    w.put(r.bytes_per_particle);
}

ReplicaResult load_result(ByteReader& rd, const SamplerGrid& grid) {
    ReplicaResult r{Sampler(grid), {}, {}, {}, 0, 0, 0};
    r.smp.load(rd);
    r.series.load(rd);
    r.k = load_counters(rd);
    r.at_average = load_counters(rd);
    rd.get(r.worst_residual, "replica result");
    rd.get(r.wall, "replica result");
    rd.get(r.bytes_per_particle, "replica result");
    return r;
}

int block_count(const Scene& s) { return std::max(1, std::min(s.md.blocks, s.sampling.cycles)); }

SamplerGrid make_grid(const Scene& s, const EngineConfig& cfg, bool spin) {
    SamplerGrid grid;
    grid.phases = s.sampling.phases;
    grid.bins = s.sampling.bins();
    grid.bin_width = s.sampling.bin_width;
    grid.fine_phases = s.sampling.fine_phases;
    grid.blocks = block_count(s);
    grid.area = s.lx * s.ly;
    grid.period = cfg.period();
    grid.grains = s.grains;
    grid.spin = spin;
    return grid;
}

// One replica's run, cycle by cycle. Everything that decides the rest of the run is in the engine
// state, the sampler and the few loop variables below, which is what save() writes.
template <bool F>
class Replica {
public:
    // `envelope` (may be null) records the layer's envelope in the cycles it asks for (md/envelope.hpp).
    Replica(const Scene& s, const EngineConfig& cfg, EnvelopeRecorder* envelope = nullptr)
        : s_(s), cfg_(cfg), eng_(cfg), smp_(make_grid(s, cfg, F)), env_(envelope), wall0_(std::chrono::steady_clock::now()) {
        P_ = s.sampling.phases;
        Ct_ = s.sampling.transient_cycles;
        C_ = s.sampling.cycles;
        B_ = block_count(s);
        T_ = cfg.period();
        budget_ = static_cast<long long>(cfg.events_budget_per_grain_cycle() * s.grains) + 1000000;
    }
    void start() {
        Rng rng(cfg_.seed);
        const InitialState init = random_layer(cfg_, rng);
        eng_.set_state(init.r, init.v, init.w, 0.0);
    }
    int cycle() const { return c_; }
    int total() const { return Ct_ + C_; }
    bool done() const { return c_ >= total(); }

    void step() {
        const int c = c_;
        const bool averaging = c >= Ct_;
        const int block = averaging ? static_cast<int>((static_cast<long long>(c - Ct_) * B_) / C_) : -1;
        if (c == Ct_) at_average_ = eng_.counters();
        // Renumber along the cell order once a cycle: neighbours in space become neighbours in memory.
        // This also re-predicts every event, which is what makes a checkpoint here exact.
        eng_.reorder();
        eng_.set_impulse_sink(averaging ? smp_.impulse_sink(block) : nullptr);
        const EnergyReading e0 = eng_.energy(0.0);
        const Counters k0 = eng_.counters();
        const long long ev0 = k0.events;
        // The series' snapshot is at phase 0, the first sampling phase (the cycle starts there).
        PhaseZeroSnapshot snap(0.0, s_.lx * s_.ly);
        // The envelope's instant is one more stop, in time order among the sampling phases.
        bool envelope_due = env_ && env_->records(c);
        const double te = env_ ? T_ * env_->phase() : 0.0;
        auto record_envelope_before = [&](double t) {
            if (!envelope_due || te > t) return;
            eng_.run_until(te, budget_ - (eng_.counters().events - ev0));
            env_->record(c, eng_, te);
            envelope_due = false;
        };
        for (int k = 0; k < P_; ++k) {
            const double ts = T_ * k / P_;
            record_envelope_before(ts);
            eng_.run_until(ts, budget_ - (eng_.counters().events - ev0)); // (at ts = 0: no event, run_until is strict)
            if (k == 0) // one pass over the grains for the series' snapshot and, when averaging, the sampler
                eng_.for_each_at(ts, [&](int, const typename Engine<F>::State& st) {
                    snap.add(st.r, st.v, st.w);
                    if (averaging) smp_.add(block, 0, st.r, st.v, st.w);
                });
            else if (averaging)
                eng_.for_each_at(ts, [&](int, const typename Engine<F>::State& st) { smp_.add(block, k, st.r, st.v, st.w); });
        }
        record_envelope_before(T_);
        eng_.run_until(T_, budget_ - (eng_.counters().events - ev0));
        if (cfg_.check) eng_.check_all(T_);
        // Energy balance over the cycle: E(T) - E(0) = plate work - dissipation, to round-off.
        const Counters& k1 = eng_.counters();
        const double work = k1.plate_work.value() - k0.plate_work.value();
        const double diss = (k1.dissipated_gg.value() - k0.dissipated_gg.value()) +
                            (k1.dissipated_gw.value() - k0.dissipated_gw.value());
        worst_residual_ = std::max(worst_residual_, energy_balance_residual(e0, eng_.energy(T_), work, diss));
        if (averaging) smp_.end_cycle(block);
        series_.add(reading(snap, k0, k1));
        eng_.set_impulse_sink(nullptr);
        eng_.rebase(T_);
        ++c_;
    }

    // State layout: i32 cycle index, f64 worst residual, counters at the start of averaging, f64 wall
    // seconds so far, engine state, sampler accumulators, the series so far, and with an envelope its record.
    std::string save() const {
        ByteWriter w;
        w.put(static_cast<std::int32_t>(c_));
        w.put(worst_residual_);
        save_counters(w, at_average_);
        w.put(wall());
        eng_.save_state(w);
        smp_.save(w);
        series_.save(w);
        if (env_) env_->save(w);
        return w.take();
    }
    void load(const std::string& bytes) {
        ByteReader r(bytes);
        const int c = r.get<std::int32_t>("cycle index");
        if (c < 0 || c > total()) throw std::runtime_error("cycle index " + std::to_string(c) + " is out of range");
        c_ = c;
        r.get(worst_residual_, "loop state");
        at_average_ = load_counters(r);
        r.get(wall_before_, "loop state");
        eng_.load_state(r);
        smp_.load(r);
        series_.load(r);
        if (series_.cycles() != static_cast<std::size_t>(c_))
            throw std::runtime_error("the series holds " + std::to_string(series_.cycles()) + " cycles, the cycle index is " +
                                     std::to_string(c_));
        if (env_) env_->load(r);
        if (r.left() != 0) throw std::runtime_error("trailing bytes after the replica state");
    }

    ReplicaResult result() const {
        ReplicaResult out{smp_, series_, eng_.counters(), C_ == 0 ? eng_.counters() : at_average_, worst_residual_, wall(),
                          eng_.bytes_per_particle()};
        return out;
    }

private:
    // The cycle's series values: its collisions and plate impulse from the counters at its two ends.
    CycleReading reading(const PhaseZeroSnapshot& snap, const Counters& k0, const Counters& k1) const {
        CycleReading r;
        snap.read(r);
        r.collisions_gg = static_cast<double>(k1.pair_collisions - k0.pair_collisions);
        r.collisions_gp = static_cast<double>(k1.plate_collisions - k0.plate_collisions);
        r.collisions_gw = static_cast<double>(k1.wall_collisions - k0.wall_collisions);
        r.plate_impulse = (k1.plate_impulse.value() - k0.plate_impulse.value()) / s_.grains;
        return r;
    }
    double wall() const {
        return wall_before_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    }
    const Scene& s_;
    EngineConfig cfg_;
    Engine<F> eng_;
    Sampler smp_;
    EnvelopeRecorder* env_;
    Series series_;
    std::chrono::steady_clock::time_point wall0_;
    int P_ = 1, Ct_ = 0, C_ = 0, B_ = 1;
    double T_ = 1;
    long long budget_ = 0;
    int c_ = 0;
    double worst_residual_ = 0, wall_before_ = 0;
    Counters at_average_{};
};

// Hooks of one replica's run: its progress, and the checkpoint writer (empty: none).
struct RunHooks {
    std::function<void(double)> progress;
    int checkpoint_every = 0;
    std::function<void(const std::string&)> checkpoint;
    const std::string* resume_state = nullptr; // the replica's saved state, or null for a fresh start
    std::string resume_name;                   // for error messages
    EnvelopeRecorder* envelope = nullptr;      // records the envelope (granshock patterns), or null
};

template <bool F>
ReplicaResult run_replica(const Scene& s, EngineConfig cfg, int replica, const RunHooks& h) {
    cfg.seed = replica_seed(s.md.seed, replica);
    Replica<F> rep(s, cfg, h.envelope);
    if (h.resume_state) {
        try {
            rep.load(*h.resume_state);
        } catch (const std::exception& e) {
            // Whatever the loaded state trips (a truncated record, or a value the engine's first prediction
            // cannot take: std::invalid_argument), it is this checkpoint's fault: name it.
            throw InputError("checkpoint " + h.resume_name + ": replica " + std::to_string(replica) + ": " + e.what());
        }
    } else {
        rep.start();
    }
    while (!rep.done()) {
        rep.step();
        // Before the progress report, so that a run stopped there has its checkpoint on disk.
        if (h.checkpoint && h.checkpoint_every > 0 && rep.cycle() % h.checkpoint_every == 0 && !rep.done())
            h.checkpoint(rep.save());
        if (h.progress) h.progress(static_cast<double>(rep.cycle()) / rep.total());
    }
    return rep.result();
}

// The merge: a pure function of the replicas' results in replica order.
Profile merge(const Scene& s, const EngineConfig& cfg, bool F, const std::vector<ReplicaResult>& parts) {
    std::vector<Sampler> samplers;
    samplers.reserve(parts.size());
    for (const auto& p : parts) samplers.push_back(p.smp);
    const Sampler smp = Sampler::concat(samplers);
    const int K = static_cast<int>(parts.size());
    const int C = s.sampling.cycles, Ct = s.sampling.transient_cycles;

    Profile out;
    out.engine = "md";
    out.scene = effective_toml(s);
    out.scene_source = s.source;
    out.granshock_version = GRANSHOCK_VERSION;
    smp.fill(out);
    std::vector<const Series*> series;
    for (const auto& p : parts) series.push_back(&p.series);
    Series::fill(series, Ct, out);
    add_stationarity(out, s.grains);

    Counters k{}, a{};
    double worst = 0, wall = 0, deepest = 0, bpp = 0;
    for (const auto& p : parts) {
        for (auto [dst, src] : {std::pair{&k, &p.k}, std::pair{&a, &p.at_average}}) {
            dst->events += src->events;
            dst->pair_collisions += src->pair_collisions;
            dst->plate_collisions += src->plate_collisions;
            dst->wall_collisions += src->wall_collisions;
            dst->cell_crossings += src->cell_crossings;
            dst->stale_events += src->stale_events;
            dst->zero_delay_events += src->zero_delay_events;
            dst->not_approaching += src->not_approaching;
            dst->soft_plate_contacts += src->soft_plate_contacts;
            dst->tc_firings += src->tc_firings;
            dst->sticking_gg += src->sticking_gg;
            dst->sticking_gw += src->sticking_gw;
        }
        worst = std::max(worst, p.worst_residual);
        wall = std::max(wall, p.wall);
        deepest = std::max(deepest, p.k.deepest_overlap);
        bpp = std::max(bpp, p.bytes_per_particle);
    }
    const double NC = static_cast<double>(s.grains) * std::max(C, 1) * K;
    auto& st = out.stats;
    // A grain-grain collision involves two grains: per grain it counts twice.
    st["collisions_per_grain_per_cycle_gg"] = 2.0 * static_cast<double>(k.pair_collisions - a.pair_collisions) / NC;
    st["collisions_per_grain_per_cycle_gp"] = static_cast<double>(k.plate_collisions - a.plate_collisions) / NC;
    if (cfg.wall_x) st["collisions_per_grain_per_cycle_gw"] = static_cast<double>(k.wall_collisions - a.wall_collisions) / NC;
    st["rot_to_trans_ke"] = smp.rot_to_trans_ke();
    st["energy_balance_residual"] = worst;
    st["wall_seconds"] = wall;
    st["events"] = static_cast<double>(k.events);
    const double coll = static_cast<double>(k.pair_collisions + k.plate_collisions + k.wall_collisions);
    st["collisions"] = coll;
    st["collisions_per_second"] = wall > 0 ? coll / wall : 0.0; // of the whole job
    st["cycles_averaged"] = C;
    st["cycles_transient"] = Ct;
    st["blocks"] = smp.grid().blocks;
    st["replicas"] = K;
    st["zero_delay_events"] = static_cast<double>(k.zero_delay_events);
    st["deepest_overlap"] = deepest;
    st["tc_firings"] = static_cast<double>(k.tc_firings);
    st["fraction_above_zmax"] = smp.fraction_outside();
    st["soft_plate_contacts"] = static_cast<double>(k.soft_plate_contacts);
    st["stale_events"] = static_cast<double>(k.stale_events);
    st["cell_crossings"] = static_cast<double>(k.cell_crossings);
    st["not_approaching_contacts"] = static_cast<double>(k.not_approaching);
    const double ngg = static_cast<double>(k.pair_collisions), ngw = static_cast<double>(k.plate_collisions + k.wall_collisions);
    st["sticking_fraction_gg"] = ngg > 0 ? static_cast<double>(k.sticking_gg) / ngg : 0.0;
    st["sticking_fraction_gw"] = ngw > 0 ? static_cast<double>(k.sticking_gw) / ngw : 0.0;
    st["bytes_per_particle"] = bpp;
    out.stats_text["md_path"] = F ? "frictional" : "frictionless";
    out.stats_text["md_event_queue"] = "bucketed queue (Paul 2007)";
    out.stats_text["md_error_method"] = "jackknife over blocks of cycles (replicas as further blocks)";
    out.stats_text["md_rng"] = "xoshiro256** seeded by splitmix64";
    out.stats_text["md_replica_seeds"] = "replica 0: md.seed; replica r > 0: splitmix64(md.seed ^ r * 0xd1b54a32d192ed03)";
    return out;
}

// ---- MPI -------------------------------------------------------------------------------------

bool g_initialised_mpi = false; // this module called MPI_Init
bool g_failed = false;          // a replica of this process failed: abort the job at exit

void mpi_at_exit() {
    int fin = 0;
    MPI_Finalized(&fin);
    if (fin) return;
    if (g_failed) MPI_Abort(MPI_COMM_WORLD, 1);
    MPI_Finalize();
}

bool started_by_launcher() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
        if (std::getenv(v)) return true;
    return false;
}

struct World {
    int rank = 0, size = 1;
};

World mpi_world() {
    int init = 0, fin = 0;
    MPI_Initialized(&init);
    MPI_Finalized(&fin);
    if (fin) return {};
    if (!init) {
        if (!started_by_launcher()) return {}; // a plain process: one replica, no MPI at all
        int provided = 0;
        if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
            throw std::runtime_error("md: MPI_Init failed");
        g_initialised_mpi = true;
        std::atexit(mpi_at_exit);
    }
    World w;
    MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &w.size);
    return w;
}

// Every rank's bytes, in rank order, on rank 0 (others get an empty list).
std::vector<std::string> gather_bytes(const std::string& mine, const World& w) {
    if (mine.size() > static_cast<std::size_t>(INT_MAX)) throw std::runtime_error("md: replica data too large for MPI_Gatherv");
    const int n = static_cast<int>(mine.size());
    std::vector<int> counts(w.rank == 0 ? static_cast<std::size_t>(w.size) : 0);
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<int> displs(counts.size(), 0);
    long long total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
        displs[r] = static_cast<int>(total);
        total += counts[r];
    }
    if (total > INT_MAX) throw std::runtime_error("md: replica data too large for MPI_Gatherv");
    std::string all(static_cast<std::size_t>(total), '\0');
    MPI_Gatherv(mine.data(), n, MPI_CHAR, all.data(), counts.data(), displs.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (std::size_t r = 0; r < counts.size(); ++r) out.push_back(all.substr(static_cast<std::size_t>(displs[r]), static_cast<std::size_t>(counts[r])));
    return out;
}

template <bool F>
Profile simulate_world(const Scene& s, const EngineConfig& cfg, const RunControl& rc, const World& w,
                       EnvelopeRecorder* envelope = nullptr) {
    const std::string scene_text = effective_toml(s);
    RunHooks h;
    h.envelope = envelope;
    h.progress = rc.progress;
    h.checkpoint_every = rc.checkpoint_every;
    std::string resume_state;
    if (!rc.resume_path.empty()) {
        std::vector<ReplicaState> saved = read_checkpoint(rc.resume_path, scene_text);
        if (static_cast<int>(saved.size()) != w.size)
            throw InputError("checkpoint " + rc.resume_path + ": holds " + std::to_string(saved.size()) +
                             " replica(s), this run has " + std::to_string(w.size) + " (resume with mpiexec -n " +
                             std::to_string(saved.size()) + ")");
        bool found = false;
        for (auto& r : saved)
            if (static_cast<int>(r.replica) == w.rank) {
                resume_state = std::move(r.state);
                found = true;
            }
        if (!found) throw InputError("checkpoint " + rc.resume_path + ": no state for replica " + std::to_string(w.rank));
        h.resume_state = &resume_state;
        h.resume_name = rc.resume_path;
    }
    if (rc.checkpoint_every > 0) {
        if (rc.checkpoint_path.empty()) throw std::invalid_argument("md: checkpoint_every is set but checkpoint_path is empty");
        h.checkpoint = [&, w](const std::string& state) {
            if (w.size == 1) {
                write_checkpoint(rc.checkpoint_path, scene_text, {ReplicaState{0, state}});
                return;
            }
            const std::vector<std::string> all = gather_bytes(state, w);
            int ok = 1;
            std::string why;
            if (w.rank == 0) {
                std::vector<ReplicaState> reps;
                for (std::size_t r = 0; r < all.size(); ++r) reps.push_back(ReplicaState{static_cast<std::uint32_t>(r), all[r]});
                try {
                    write_checkpoint(rc.checkpoint_path, scene_text, reps);
                } catch (const std::exception& e) {
                    ok = 0;
                    why = e.what();
                }
            }
            MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
            if (!ok) throw std::runtime_error(w.rank == 0 ? why : "md: rank 0 could not write the checkpoint");
        };
    }
    try {
        const ReplicaResult mine = run_replica<F>(s, cfg, w.rank, h);
        if (w.size == 1) return merge(s, cfg, F, {mine});
        ByteWriter bw;
        save_result(bw, mine);
        const std::vector<std::string> all = gather_bytes(bw.bytes(), w);
        if (w.rank != 0) return merge(s, cfg, F, {mine});
        const SamplerGrid grid = make_grid(s, cfg, F);
        std::vector<ReplicaResult> parts;
        for (const std::string& b : all) {
            ByteReader r(b);
            parts.push_back(load_result(r, grid));
        }
        return merge(s, cfg, F, parts);
    } catch (...) {
        if (w.size > 1) g_failed = true;
        throw;
    }
}

} // namespace

std::uint64_t replica_seed(std::uint64_t seed, int replica) {
    if (replica == 0) return seed;
    std::uint64_t st = seed ^ (static_cast<std::uint64_t>(replica) * 0xd1b54a32d192ed03ULL);
    return splitmix64(st);
}

Profile simulate(const Scene& scene, const RunControl& control) {
    const EngineConfig cfg = EngineConfig::from_scene(scene);
    const World w = mpi_world();
    if (cfg.frictionless()) return simulate_world<false>(scene, cfg, control, w);
    return simulate_world<true>(scene, cfg, control, w);
}

Profile simulate_with_envelope(const Scene& scene, const RunControl& control, EnvelopeRecorder& envelope) {
    const EngineConfig cfg = EngineConfig::from_scene(scene);
    const World w = mpi_world();
    if (w.size > 1) throw InputError("patterns: runs one replica (a pattern is one layer's, not an average); run it without mpiexec");
    if (cfg.frictionless()) return simulate_world<false>(scene, cfg, control, w, &envelope);
    return simulate_world<true>(scene, cfg, control, w, &envelope);
}

namespace {

std::vector<ReplicaResult> run_replicas_here(const Scene& scene, const RunControl& control, int first, int count) {
    if (first < 0 || count < 1) throw std::invalid_argument("md: simulate_replicas needs first >= 0 and count >= 1");
    if (control.checkpoint_every > 0 || !control.resume_path.empty())
        throw std::invalid_argument("md: simulate_replicas does not checkpoint or resume (use simulate under MPI)");
    const EngineConfig cfg = EngineConfig::from_scene(scene);
    std::vector<ReplicaResult> parts;
    for (int r = first; r < first + count; ++r) {
        RunHooks h;
        if (control.progress) {
            const int done = r - first;
            h.progress = [&control, done, count](double f) { control.report((done + f) / count); };
        }
        parts.push_back(cfg.frictionless() ? run_replica<false>(scene, cfg, r, h) : run_replica<true>(scene, cfg, r, h));
    }
    return parts;
}

} // namespace

Profile simulate_replicas(const Scene& scene, const RunControl& control, int first, int count) {
    const std::vector<ReplicaResult> parts = run_replicas_here(scene, control, first, count);
    const EngineConfig cfg = EngineConfig::from_scene(scene);
    return merge(scene, cfg, !cfg.frictionless(), parts);
}

std::string simulate_replicas_raw(const Scene& scene, const RunControl& control, int first, int count) {
    const std::vector<ReplicaResult> parts = run_replicas_here(scene, control, first, count);
    ByteWriter w;
    w.put(static_cast<std::uint32_t>(parts.size()));
    for (const auto& p : parts) save_result(w, p);
    return w.take();
}

namespace {

std::vector<ReplicaResult> load_raw(const Scene& scene, const EngineConfig& cfg, const std::string& raw) {
    const SamplerGrid grid = make_grid(scene, cfg, !cfg.frictionless());
    ByteReader r(raw);
    const auto K = r.get<std::uint32_t>("replica count");
    if (K < 1) throw std::runtime_error("md: raw replica results hold no replica");
    std::vector<ReplicaResult> parts;
    for (std::uint32_t k = 0; k < K; ++k) parts.push_back(load_result(r, grid));
    if (r.left() != 0) throw std::runtime_error("md: trailing bytes after the raw replica results");
    return parts;
}

} // namespace

Profile merge_replicas(const Scene& scene, const std::string& raw) {
    const EngineConfig cfg = EngineConfig::from_scene(scene);
    return merge(scene, cfg, !cfg.frictionless(), load_raw(scene, cfg, raw));
}

std::vector<std::string> split_replicas(const Scene& scene, const std::string& raw) {
    const EngineConfig cfg = EngineConfig::from_scene(scene);
    std::vector<std::string> out;
    for (const ReplicaResult& p : load_raw(scene, cfg, raw)) {
        ByteWriter w;
        w.put(std::uint32_t{1});
        save_result(w, p);
        out.push_back(w.take());
    }
    return out;
}

std::string join_replicas(const std::vector<std::string>& replicas) {
    ByteWriter w;
    w.put(static_cast<std::uint32_t>(replicas.size()));
    std::string out = w.take();
    for (const std::string& r : replicas) {
        ByteReader head(r);
        if (head.get<std::uint32_t>("replica count") != 1) throw std::runtime_error("md: join_replicas takes one replica per part");
        out.append(r, 4, std::string::npos); // each part is one replica: its count (1) dropped
    }
    return out;
}

} // namespace granshock::md
