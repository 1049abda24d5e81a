#include "md/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "md/engine.hpp"
#include "md/initial_state.hpp"
#include "md/rng.hpp"
#include "md/sampler.hpp"

namespace granshock::md {

namespace {

template <bool F>
Profile run(const Scene& s, const EngineConfig& cfg, const RunControl& rc) {
    const auto wall0 = std::chrono::steady_clock::now();
    Engine<F> eng(cfg);
    Rng rng(cfg.seed);
    const InitialState init = random_layer(cfg, rng);
    eng.set_state(init.r, init.v, init.w, 0.0);

    const int P = s.sampling.phases, Ct = s.sampling.transient_cycles, C = s.sampling.cycles;
    const int B = std::max(1, std::min(s.md.blocks, C));
    const double T = cfg.period();
    SamplerGrid grid;
    grid.phases = P;
    grid.bins = s.sampling.bins();
    grid.bin_width = s.sampling.bin_width;
    grid.fine_phases = s.sampling.fine_phases;
    grid.blocks = B;
    grid.area = s.lx * s.ly;
    grid.period = T;
    grid.grains = s.grains;
    grid.spin = F;
    Sampler smp(grid);

    const long long budget = static_cast<long long>(cfg.stall_events_per_grain_cycle * s.grains) + 1000000;
    double worst_residual = 0;
    Counters at_average{};
    const int total = Ct + C;
    for (int c = 0; c < total; ++c) {
        const bool averaging = c >= Ct;
        const int block = averaging ? static_cast<int>((static_cast<long long>(c - Ct) * B) / C) : -1;
        if (c == Ct) at_average = eng.counters();
        // Renumber along the cell order once a cycle: neighbours in space become neighbours in memory.
        eng.reorder();
        eng.set_impulse_sink(averaging ? smp.impulse_sink(block) : nullptr);
        const double e0 = eng.total_energy(0.0);
        const Counters k0 = eng.counters();
        const long long ev0 = k0.events;
        for (int k = 0; k < P; ++k) {
            const double ts = T * k / P;
            eng.run_until(ts, budget - (eng.counters().events - ev0));
            if (averaging)
                eng.for_each_at(ts, [&](int, const typename Engine<F>::State& st) { smp.add(block, k, st.r, st.v, st.w); });
        }
        eng.run_until(T, budget - (eng.counters().events - ev0));
        if (cfg.check) eng.check_all(T);
        // Energy balance over the cycle: E(T) - E(0) = plate work - dissipation, to round-off.
        const double e1 = eng.total_energy(T);
        const Counters& k1 = eng.counters();
        const double work = k1.plate_work.value() - k0.plate_work.value();
        const double diss = (k1.dissipated_gg.value() - k0.dissipated_gg.value()) +
                            (k1.dissipated_gw.value() - k0.dissipated_gw.value());
        const double scale = std::abs(work) + std::abs(diss) + 1e-300;
        worst_residual = std::max(worst_residual, std::abs((e1 - e0) - (work - diss)) / scale);
        if (averaging) smp.end_cycle(block);
        eng.rebase(T);
        rc.report(static_cast<double>(c + 1) / total);
    }
    eng.set_impulse_sink(nullptr);
    if (C == 0) at_average = eng.counters();

    Profile out;
    out.engine = "md";
    out.scene = effective_toml(s);
    out.scene_source = s.source;
    out.granshock_version = GRANSHOCK_VERSION;
    smp.fill(out);
    const Counters& k = eng.counters();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const double NC = static_cast<double>(s.grains) * std::max(C, 1);
    auto& st = out.stats;
    // A grain-grain collision involves two grains: per grain it counts twice.
    st["collisions_per_grain_per_cycle_gg"] = 2.0 * static_cast<double>(k.pair_collisions - at_average.pair_collisions) / NC;
    st["collisions_per_grain_per_cycle_gp"] = static_cast<double>(k.plate_collisions - at_average.plate_collisions) / NC;
    if (cfg.wall_x) st["collisions_per_grain_per_cycle_gw"] = static_cast<double>(k.wall_collisions - at_average.wall_collisions) / NC;
    st["rot_to_trans_ke"] = smp.rot_to_trans_ke();
    st["energy_balance_residual"] = worst_residual;
    st["wall_seconds"] = wall;
    st["events"] = static_cast<double>(k.events);
    const double coll = static_cast<double>(k.pair_collisions + k.plate_collisions + k.wall_collisions);
    st["collisions"] = coll;
    st["collisions_per_second"] = wall > 0 ? coll / wall : 0.0;
    st["cycles_averaged"] = C;
    st["cycles_transient"] = Ct;
    st["blocks"] = B;
    st["zero_delay_events"] = static_cast<double>(k.zero_delay_events);
    st["deepest_overlap"] = k.deepest_overlap;
    st["tc_firings"] = static_cast<double>(k.tc_firings);
    st["fraction_above_zmax"] = smp.fraction_outside();
    st["soft_plate_contacts"] = static_cast<double>(k.soft_plate_contacts);
    st["stale_events"] = static_cast<double>(k.stale_events);
    st["cell_crossings"] = static_cast<double>(k.cell_crossings);
    st["not_approaching_contacts"] = static_cast<double>(k.not_approaching);
    const double ngg = static_cast<double>(k.pair_collisions), ngw = static_cast<double>(k.plate_collisions + k.wall_collisions);
    st["sticking_fraction_gg"] = ngg > 0 ? static_cast<double>(k.sticking_gg) / ngg : 0.0;
    st["sticking_fraction_gw"] = ngw > 0 ? static_cast<double>(k.sticking_gw) / ngw : 0.0;
    st["bytes_per_particle"] = eng.bytes_per_particle();
    out.stats_text["md_path"] = F ? "frictional" : "frictionless";
    out.stats_text["md_event_queue"] = "bucketed queue (Paul 2007)";
    out.stats_text["md_error_method"] = "jackknife over blocks of cycles";
    out.stats_text["md_rng"] = "xoshiro256** seeded by splitmix64";
    return out;
}

} // namespace

Profile simulate(const Scene& scene, const RunControl& control) {
    const EngineConfig cfg = EngineConfig::from_scene(scene);
    if (cfg.frictionless()) return run<false>(scene, cfg, control);
    return run<true>(scene, cfg, control);
}

} // namespace granshock::md
