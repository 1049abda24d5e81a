#include "validation/bench_md.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <optional>
#include <stdexcept>

#include "md/engine.hpp"
#include "md/envelope.hpp"
#include "validation/md_cycles.hpp"
#include "md/initial_state.hpp"
#include "shock/scene.hpp"
#include "validation/run_timer.hpp"

namespace granshock::validation {

namespace {

using md::Engine;
using md::EngineConfig;

using Timer = RunTimer;

template <bool F>
void finish(MdBenchResult& r, const Engine<F>& e, const md::Counters& k0, const Timer& t) {
    const md::Counters& k = e.counters();
    r.wall_seconds = t.wall();
    r.cpu_seconds = t.cpu();
    r.collisions = static_cast<double>((k.pair_collisions + k.plate_collisions + k.wall_collisions) -
                                       (k0.pair_collisions + k0.plate_collisions + k0.wall_collisions));
    r.events = static_cast<double>(k.events - k0.events);
    r.collisions_per_second = r.cpu_seconds > 0 ? r.collisions / r.cpu_seconds : 0;
    r.collisions_per_wall_second = r.wall_seconds > 0 ? r.collisions / r.wall_seconds : 0;
    r.us_per_collision = r.collisions > 0 ? 1e6 * r.cpu_seconds / r.collisions : 0;
    r.us_per_event = r.events > 0 ? 1e6 * r.cpu_seconds / r.events : 0;
    r.bytes_per_particle = e.bytes_per_particle(true); // what the run holds allocated
    r.friction = F;
}

// `repeats` intervals measured by `one` back to back; the median interval (by CPU rate) is the result.
template <class Measure>
MdBenchResult measured(const std::string& name, int grains, int repeats, Measure&& one) {
    std::vector<MdBenchResult> rs(static_cast<std::size_t>(repeats));
    for (auto& r : rs) {
        r.name = name;
        r.grains = grains;
        one(r);
    }
    std::sort(rs.begin(), rs.end(), [](const MdBenchResult& a, const MdBenchResult& b) {
        return a.collisions_per_second < b.collisions_per_second;
    });
    MdBenchResult m = rs[rs.size() / 2];
    m.repeats = repeats;
    m.rate_min = rs.front().collisions_per_second;
    m.rate_max = rs.back().collisions_per_second;
    return m;
}

// With `envelope`, the cycles record it (cycles_with_envelope), and the memory counts its work arrays.
template <bool F>
MdBenchResult bench_scene(const std::string& name, const Scene& s, int warm, int measure, int repeats, bool envelope = false) {
    const EngineConfig cfg = EngineConfig::from_scene(s);
    Engine<F> e(cfg);
    md::Rng rng(cfg.seed);
    const md::InitialState init = md::random_layer(cfg, rng);
    e.set_state(init.r, init.v, init.w);
    std::optional<md::EnvelopeRecorder> rec;
    if (envelope) rec.emplace(md::envelope_grid(s), s.grains, 0, warm + measure * repeats);
    auto run = [&](int n) {
        if (rec) cycles_with_envelope(e, n, *rec);
        else cycles(e, n);
    };
    run(warm);
    return measured(name, s.grains, repeats, [&](MdBenchResult& r) {
        const md::Counters k0 = e.counters();
        const double env0 = rec ? rec->seconds() : 0.0;
        const Timer t;
        run(measure);
        finish(r, e, k0, t);
        r.seconds_per_cycle = r.cpu_seconds / measure;
        if (rec) {
            r.bytes_per_particle += rec->work_bytes_per_particle();
            r.envelope_seconds = rec->seconds() - env0;
        }
    });
}

MdBenchResult bench_cube(const std::string& name, int n, double warm_per_grain, double measure_per_grain, int repeats) {
    const EngineConfig cfg = EngineConfig::cube(n, 0.45, 2022);
    Engine<false> e(cfg);
    md::Rng rng(cfg.seed);
    const md::InitialState init = md::cube_lattice(cfg, rng, 1.0);
    e.set_state(init.r, init.v);
    // Melt the lattice, then renumber along the cells for locality, as a long run would.
    e.run_events(static_cast<long long>(warm_per_grain * n));
    e.reorder();
    return measured(name, n, repeats, [&](MdBenchResult& r) {
        const md::Counters k0 = e.counters();
        const Timer t;
        e.run_events(static_cast<long long>(measure_per_grain * n));
        finish(r, e, k0, t);
    });
}

Scene layer_scene(const std::string& base, int grains, double L, double fstar) {
    return load_scene(base, {{"grains.count", std::to_string(grains)},
                             {"box.lx", std::to_string(L)},
                             {"box.ly", std::to_string(L)},
                             {"drive.fstar", std::to_string(fstar)}});
}

} // namespace

const std::vector<std::string>& md_bench_case_names() {
    static const std::vector<std::string> all{"shock-frictional", "shock-frictionless", "shock-frictionless-spin-path",
                                              "layer-181390", "layer-181390-frictionless", "cube-4000", "cube-171500",
                                              "pattern-square-frictional", "pattern-square-frictional-envelope"};
    return all;
}

std::vector<MdBenchResult> bench_md(const MdBenchOptions& o) {
    const std::vector<std::string>& all = md_bench_case_names();
    const std::vector<std::string>& names = o.cases.empty() ? all : o.cases;
    for (const auto& n : names) {
        bool known = false;
        for (const auto& a : all) known |= a == n;
        if (!known) {
            std::string list;
            for (const auto& a : all) list += (list.empty() ? "" : ", ") + a;
            throw std::invalid_argument("bench md: unknown case '" + n + "' (known: " + list + ")");
        }
    }
    if (o.repeats < 0) throw std::invalid_argument("bench md: repeats must be >= 0 (0 = the default)");
    const int R = o.repeats > 0 ? o.repeats : (o.quick ? 1 : 3);
    std::vector<MdBenchResult> out;
    for (const auto& n : names) {
        if (o.log) o.log("bench md: " + n);
        if (n == "shock-frictional") out.push_back(bench_scene<true>(n, load_scene(n), o.quick ? 1 : 3, o.quick ? 1 : 2, R));
        else if (n == "shock-frictionless") out.push_back(bench_scene<false>(n, load_scene(n), o.quick ? 1 : 3, o.quick ? 1 : 2, R));
        // The frictionless scene on the frictional engine: the same trajectory (mu = 0 changes no
        // tangential velocity and no spin), so its rate against "shock-frictionless" is what the
        // compile-time frictionless path saves.
        else if (n == "shock-frictionless-spin-path")
            out.push_back(bench_scene<true>(n, load_scene("shock-frictionless"), o.quick ? 1 : 3, o.quick ? 1 : 2, R));
        else if (n == "layer-181390") out.push_back(bench_scene<true>(n, layer_scene("shock-frictional", 181390, 200.0, 0.27), 1, 1, R));
        else if (n == "layer-181390-frictionless")
            out.push_back(bench_scene<false>(n, layer_scene("shock-frictionless", 181390, 200.0, 0.27), 1, 1, R));
        else if (n == "cube-4000") out.push_back(bench_cube(n, 4000, 200, o.quick ? 200 : 500, R));
        // The pattern layer without and with the envelope: the same cycles, so the ratio is its cost.
        else if (n == "pattern-square-frictional") out.push_back(bench_scene<true>(n, load_scene(n), o.quick ? 1 : 3, o.quick ? 1 : 2, R));
        else if (n == "pattern-square-frictional-envelope")
            out.push_back(bench_scene<true>(n, load_scene("pattern-square-frictional"), o.quick ? 1 : 3, o.quick ? 1 : 2, R, true));
        else if (n == "cube-171500") out.push_back(bench_cube(n, 171500, o.quick ? 20 : 100, o.quick ? 20 : 30, R));
        if (o.log) o.log(format_bench_md({out.back()}));
    }
    return out;
}

std::string format_bench_md(const std::vector<MdBenchResult>& rs) {
    std::string s;
    char b[512];
    for (const auto& r : rs) {
        std::snprintf(b, sizeof b,
                      "%-28s N=%-7d %-12s %11.0f collisions  %6.3f M/s (cpu)  %6.3f M/s (wall)  %6.3f us/collision  "
                      "%6.3f us/event  %5.2f events/collision  %6.1f bytes/particle  %7.2f s/cycle  "
                      "median of %d (%.3f-%.3f M/s)\n",
                      r.name.c_str(), r.grains, r.friction ? "frictional" : "frictionless", r.collisions,
                      r.collisions_per_second / 1e6, r.collisions_per_wall_second / 1e6, r.us_per_collision,
                      r.us_per_event, r.collisions > 0 ? r.events / r.collisions : 0.0, r.bytes_per_particle,
                      r.seconds_per_cycle, r.repeats, r.rate_min / 1e6, r.rate_max / 1e6);
        s += b;
        if (r.envelope_seconds > 0) {
            s.pop_back();
            std::snprintf(b, sizeof b, "  envelope %.3f s = %.2f %% of the wall time\n", r.envelope_seconds,
                          r.wall_seconds > 0 ? 100.0 * r.envelope_seconds / r.wall_seconds : 0.0);
            s += b;
        }
    }
    return s;
}

} // namespace granshock::validation
