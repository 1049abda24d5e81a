#include "validation/pattern_ramp.hpp"

#include <cmath>

#include <fmt/format.h>

#include "md/bytes.hpp"
#include "md/engine.hpp"
#include "md/envelope.hpp"
#include "md/initial_state.hpp"
#include "md/rng.hpp"
#include "shock/errors.hpp"
#include "shock/pattern_analysis.hpp"
#include "shock/scene.hpp"
#include "validation/md_cycles.hpp"
#include "validation/run_timer.hpp"

namespace granshock::validation {

namespace {

// The scene at Γ: the TC safety net on, then the options' overrides, then Γ.
Scene at_gamma(const PatternRampOptions& o, double gamma) {
    std::vector<std::pair<std::string, std::string>> ov = {{"md.tc", "1e-6"}};
    ov.insert(ov.end(), o.overrides.begin(), o.overrides.end());
    ov.emplace_back("drive.gamma", fmt::format("{:.6g}", gamma));
    return load_scene(o.scene, ov);
}

// The steps: gamma_low + i step up to gamma_high, then back down (each value from its index, no drift).
std::vector<std::pair<double, bool>> steps(const PatternRampOptions& o) {
    const int n = static_cast<int>(std::floor((o.gamma_high - o.gamma_low) / o.step + 1e-9));
    std::vector<std::pair<double, bool>> out;
    for (int i = 0; i <= n; ++i) out.push_back({o.gamma_low + i * o.step, true});
    for (int i = n - 1; i >= 0; --i) out.push_back({o.gamma_low + i * o.step, false});
    return out;
}

template <bool F>
void ramp(const PatternRampOptions& o, PatternRampResult& res) {
    const double grid_height = md::EngineConfig::from_scene(at_gamma(o, o.gamma_high)).grid_height;
    std::string state; // the last step's engine state
    for (const auto& [gamma, up] : steps(o)) {
        const Scene s = at_gamma(o, gamma);
        md::EngineConfig cfg = md::EngineConfig::from_scene(s);
        cfg.grid_height = grid_height;
        md::Engine<F> e(cfg);
        const RunTimer t;
        int wait = o.wait;
        if (state.empty()) {
            md::Rng rng(cfg.seed);
            const md::InitialState init = md::random_layer(cfg, rng);
            e.set_state(init.r, init.v, init.w);
            wait += s.sampling.transient_cycles;
        } else {
            md::ByteReader r(state);
            e.load_state(r);
        }
        const double tc0 = static_cast<double>(e.counters().tc_firings); // the loaded state carries the counters
        cycles(e, wait);
        md::EnvelopeRecorder rec(md::envelope_grid(s), s.grains, 0, o.average);
        cycles_with_envelope(e, o.average, rec);
        const PatternAnalysis a = analyse_pattern(rec.series());
        md::ByteWriter w;
        e.save_state(w);
        state = w.take();
        PatternRampPoint p;
        p.gamma = gamma;
        p.up = up;
        p.amplitude = a.amplitude;
        p.wavelength = a.wavelength;
        p.kind = pattern_kind_name(a.kind);
        p.period = a.period;
        p.cpu_seconds = t.cpu();
        p.tc_firings = static_cast<double>(e.counters().tc_firings) - tc0;
        res.points.push_back(p);
        if (o.log) o.log(fmt::format("patterns-ramp {}: Gamma {:.2f} {}: amplitude {:.3f}, wavelength {:.2f}, {}, period {} ({:.1f} s)",
                                     res.scene, gamma, up ? "up" : "down", p.amplitude, p.wavelength, p.kind, p.period, p.cpu_seconds));
    }
}

} // namespace

PatternRampResult pattern_ramp(const PatternRampOptions& o) {
    if (!(o.gamma_low > 0) || !(o.gamma_high > o.gamma_low) || !(o.step > 0) || !std::isfinite(o.gamma_high))
        throw InputError(fmt::format("patterns-ramp: the range needs 0 < low < high and step > 0 (got {:g}, {:g}, {:g})",
                                     o.gamma_low, o.gamma_high, o.step));
    if (o.wait < 0 || o.average < 1)
        throw InputError(fmt::format("patterns-ramp: cycles per step need wait >= 0 and average >= 1 (got {}, {})", o.wait, o.average));
    const Scene s = at_gamma(o, o.gamma_high); // refuses a bad scene before any work
    if (s.sidewalls != Sidewalls::none) throw InputError("patterns-ramp: box.sidewalls must be \"none\"");
    PatternRampResult res;
    res.scene = s.name;
    res.grains = s.grains;
    res.friction = !s.frictionless();
    const RunTimer t;
    if (s.frictionless()) ramp<false>(o, res);
    else ramp<true>(o, res);
    res.cpu_seconds = t.cpu();
    res.wall_seconds = t.wall();
    return res;
}

std::string format_pattern_ramp(const PatternRampResult& r) {
    std::string s = fmt::format("{} ({} grains, {}): {:.0f} s CPU, {:.0f} s wall\n  Gamma  dir   amplitude  wavelength  kind        period  TC firings\n",
                                r.scene, r.grains, r.friction ? "frictional" : "frictionless", r.cpu_seconds, r.wall_seconds);
    for (const auto& p : r.points)
        s += fmt::format("  {:5.2f}  {:<4}  {:9.3f}  {:10.2f}  {:<10}  {:6d}  {:10.0f}\n", p.gamma, p.up ? "up" : "down", p.amplitude,
                         p.wavelength, p.kind, p.period, p.tc_firings);
    return s;
}

} // namespace granshock::validation
