// The fidelity map: every registered continuum model against the MD, scene by scene (bench_fidelity.hpp).
#include "validation/bench_fidelity.hpp"
#include "validation/bench_files.hpp"
#include "validation/json_number.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "continuum/closures.hpp"
#include "continuum/solver.hpp"
#include "md/simulation.hpp"
#include "shock/diagnostics.hpp"
#include "shock/errors.hpp"
#include "shock/profile_io.hpp"
#include "shock/scene.hpp"
#include "validation/metrics.hpp"
#include "validation/run_timer.hpp"

namespace granshock::validation {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
using Overrides = std::vector<std::pair<std::string, std::string>>;

// The plate conditions the continuum's scheme knows (continuum/scheme_setup.cpp).
const std::vector<std::string> kPlateConditions = {"adiabatic", "inelastic"};

double median(std::vector<double> v) {
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
    if (v.empty()) return nan;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string label_of(const std::string& scene, const Overrides& variant) {
    std::string l = scene;
    for (const auto& [k, v] : variant) l += fmt::format(" {}={}", k, v);
    return l;
}

// The MD ensemble of `s` (K replicas), from the cache when a file there holds this very scene.
Profile md_ensemble(const Scene& s, int K, const fs::path& path, const FidelityOptions& opt, double& wall) {
    const std::string want = effective_toml(s);
    std::error_code ec;
    if (fs::is_regular_file(path, ec)) {
        try {
            Profile p = read_profile(path.string());
            const auto it = p.stats.find("replicas");
            if (p.engine == "md" && p.scene == want && it != p.stats.end() && it->second == K) {
                if (opt.log) opt.log(fmt::format("bench fidelity: MD {} from the cache", path.string()));
                return p;
            }
        } catch (const InputError&) {
            // A damaged or foreign file in the cache: computed again below and replaced.
        }
    }
    if (opt.log) opt.log(fmt::format("bench fidelity: MD {} ({} replicas x ({} + {}) cycles)", path.string(), K,
                                     s.sampling.transient_cycles, s.sampling.cycles));
    const RunTimer timer;
    Profile p = md::simulate_replicas(s, RunControl{}, 0, K);
    wall += timer.wall();
    p.scene = want;
    p.scene_source = s.source;
    p.granshock_version = GRANSHOCK_VERSION;
    write_profile(p, path.string(), true); // the cache is this benchmark's own directory
    return p;
}

// The measures of one comparison, A (tested) against the reference B.
struct Measures {
    double E_nu = nan, E_T = nan, E_nu_mean = nan, E_T_mean = nan, impact_diff = nan, peak_ratio = nan;
};
Measures measure(const Profile& a, const Profile& b, const shock::ShockDiagnostics& db) {
    const shock::ShockDiagnostics da = shock::diagnose(a);
    CompareOptions co;
    const Comparison c = compare_profiles(a, b, da, db, co);
    Measures m;
    m.E_nu = median(c.E_nu);
    m.E_T = median(c.E_T);
    m.E_nu_mean = c.E_nu_mean;
    m.E_T_mean = c.E_T_mean;
    // The comparison's own circular difference of the impact phases (NaN when either has none).
    for (const auto& d : c.diagnostics)
        if (d.name == "impact_phase") m.impact_diff = d.diff;
    if (db.impact.pressure_max > 0) m.peak_ratio = da.impact.pressure_max / db.impact.pressure_max;
    return m;
}

std::vector<std::string> or_all(const std::vector<std::string>& given, std::vector<std::string> all) {
    return given.empty() ? all : given;
}

} // namespace

namespace {

// One scene (variant) of the map, its MD ensemble and the floor's (same scene, other seeds).
struct Planned {
    std::string name;
    Overrides variant;
    Scene md, floor;
};

void require_registered(const std::vector<std::string>& given, const std::vector<std::string>& known, const char* what) {
    for (const auto& g : given)
        if (std::find(known.begin(), known.end(), g) == known.end())
            throw InputError(fmt::format("bench fidelity: {} \"{}\" is not registered (known: {})", what, g, fmt::join(known, ", ")));
}

// Every scene is loaded before the first run: a typo in the last variant must not cost the MD runs.
std::vector<Planned> plan_scenes(const FidelityOptions& opt) {
    std::vector<Planned> plan;
    for (const auto& name : opt.scenes)
        for (const auto& variant : opt.variants) {
            const Scene base = load_scene(name, variant);
            Overrides o = variant;
            const int K = opt.md_replicas;
            o.push_back({"sampling.cycles", std::to_string(opt.md_cycles > 0 ? opt.md_cycles
                                                                             : std::max(1, (base.sampling.cycles + K - 1) / K))});
            if (opt.md_transient >= 0) o.push_back({"sampling.transient_cycles", std::to_string(opt.md_transient)});
            Planned p{name, variant, load_scene(name, o), {}};
            // The floor: the same scene with other seeds (every replica's seed derives from md.seed).
            o.push_back({"md.seed", std::to_string(p.md.md.seed + 7919)});
            p.floor = load_scene(name, o);
            plan.push_back(std::move(p));
        }
    return plan;
}

// The MD reference of one planned scene and the floor: the second ensemble against the first.
FidelityScene md_reference(const Planned& pl, const FidelityOptions& opt, Profile& md, shock::ShockDiagnostics& dmd) {
    FidelityScene fs_;
    fs_.label = label_of(pl.md.name, pl.variant);
    fs_.frictionless = pl.md.frictionless();
    const fs::path dir(opt.md_dir);
    fs_.md_path = (dir / (file_stem(fs_.label) + fmt::format("-md-seed{}.h5", pl.md.md.seed))).string();
    fs_.md_floor_path = (dir / (file_stem(fs_.label) + fmt::format("-md-seed{}.h5", pl.floor.md.seed))).string();
    md = md_ensemble(pl.md, opt.md_replicas, fs_.md_path, opt, fs_.md_wall_seconds);
    const Profile floor = md_ensemble(pl.floor, opt.md_replicas, fs_.md_floor_path, opt, fs_.md_wall_seconds);
    dmd = shock::diagnose(md);
    fs_.md_impact_phase = dmd.impact_phase.value;
    fs_.md_impact_phase_err = dmd.impact_phase.err;
    fs_.md_peak = dmd.impact.pressure_max;
    const Measures fm = measure(floor, md, dmd);
    fs_.floor_E_nu = fm.E_nu;
    fs_.floor_E_T = fm.E_T;
    fs_.floor_impact_diff = fm.impact_diff;
    fs_.floor_peak_ratio = fm.peak_ratio;
    return fs_;
}

// One cell: the continuum with one model against the MD. A failure is a cell too, with its error.
FidelityCell map_cell(const Scene& base, FidelityCell c, const Profile& md, const shock::ShockDiagnostics& dmd) {
    // Set directly, not through the scene's keys: a model registered in the continuum is mapped even
    // before the scene schema lists it.
    Scene s = base;
    s.continuum.closure = c.closure;
    s.continuum.restitution = c.restitution;
    s.continuum.plate_bc = c.plate_bc;
    s.continuum.friction = c.friction;
    try {
        Profile p = continuum::solve(s, RunControl{});
        c.steps = p.stats["solver_steps"];
        c.rejected_steps = p.stats["solver_rejected_steps"];
        c.wall_seconds = p.stats["wall_seconds"];
        p.scene = md.scene; // the same physical scene (compared on its physical keys only)
        const Measures m = measure(p, md, dmd);
        c.E_nu = m.E_nu;
        c.E_T = m.E_T;
        c.E_nu_mean = m.E_nu_mean;
        c.E_T_mean = m.E_T_mean;
        c.impact_diff = m.impact_diff;
        c.peak_ratio = m.peak_ratio;
        c.ok = true;
    } catch (const std::exception& e) {
        c.error = e.what();
        c.E_nu = c.E_T = c.E_nu_mean = c.E_T_mean = c.impact_diff = c.peak_ratio = nan;
    }
    return c;
}

} // namespace

FidelityResult bench_fidelity(const FidelityOptions& opt) {
    if (opt.md_dir.empty()) throw InputError("bench fidelity: --md-dir is required (the MD ensembles are kept there)");
    if (opt.md_replicas < 2) throw InputError("bench fidelity: the MD ensembles need at least 2 replicas");
    const std::vector<std::string> closures = or_all(opt.closures, continuum::closure_set_names());
    const std::vector<std::string> restitutions = or_all(opt.restitutions, continuum::restitution_names());
    const std::vector<std::string> plates = or_all(opt.plate_bcs, kPlateConditions);
    const std::vector<Planned> plan = plan_scenes(opt);
    require_registered(opt.closures, continuum::closure_set_names(), "closure set");
    require_registered(opt.restitutions, continuum::restitution_names(), "restitution law");
    require_registered(opt.plate_bcs, kPlateConditions, "plate condition");
    require_registered(opt.frictions, continuum::friction_model_names(), "friction model");
    std::error_code ec;
    fs::create_directories(opt.md_dir, ec);
    if (!fs::is_directory(opt.md_dir)) throw InputError(fmt::format("bench fidelity: cannot create {}", opt.md_dir));

    FidelityResult r;
    for (const Planned& pl : plan) {
        Profile md;
        shock::ShockDiagnostics dmd;
        r.scenes.push_back(md_reference(pl, opt, md, dmd));
        const FidelityScene& sc = r.scenes.back();
        // The continuum as the main job runs it: at most continuum_transient transient cycles, then the average.
        Overrides co = pl.variant;
        co.insert(co.end(), opt.continuum_overrides.begin(), opt.continuum_overrides.end());
        const Scene cbase = load_scene(pl.name, co);
        co.push_back({"sampling.transient_cycles", std::to_string(std::min(cbase.sampling.transient_cycles, opt.continuum_transient))});
        co.push_back({"sampling.cycles", std::to_string(opt.continuum_cycles)});
        const Scene cscene = load_scene(pl.name, co);
        const std::vector<std::string> frictions =
            or_all(opt.frictions, sc.frictionless ? std::vector<std::string>{"none"} : continuum::friction_model_names());
        for (const auto& closure : closures)
            for (const auto& rest : restitutions)
                for (const auto& plate : plates)
                    for (const auto& fr : frictions) {
                        FidelityCell c;
                        c.scene = r.scenes.size() - 1;
                        c.closure = closure;
                        c.restitution = rest;
                        c.plate_bc = plate;
                        c.friction = fr;
                        if (opt.log) opt.log(fmt::format("bench fidelity: {}: continuum {}", sc.label, c.model()));
                        r.cells.push_back(map_cell(cscene, c, md, dmd));
                    }
    }
    return r;
}

std::string format_bench_fidelity(const FidelityResult& r) {
    std::string s;
    s += "Fidelity map: each continuum model against the MD (E_nu on the sphere-volume fraction, medians over phases)\n";
    for (std::size_t i = 0; i < r.scenes.size(); ++i) {
        const FidelityScene& sc = r.scenes[i];
        s += fmt::format("\n{}\n  MD impact phase {:.4f} +- {:.4f}, plate-pressure peak {:.4g}\n", sc.label, sc.md_impact_phase,
                         sc.md_impact_phase_err, sc.md_peak);
        s += fmt::format("  {:<52} {:>7} {:>7} {:>8} {:>6} {:>8} {:>8} {:>7}\n", "model (closure/restitution/plate/friction)",
                         "E_nu", "E_T", "d_impact", "peak", "steps", "rejected", "wall_s");
        s += fmt::format("  {:<52} {:>7.3f} {:>7.3f} {:>+8.4f} {:>6.3f} {:>8} {:>8} {:>7}\n", "MD floor (independent ensemble)",
                         sc.floor_E_nu, sc.floor_E_T, sc.floor_impact_diff, sc.floor_peak_ratio, "", "", "");
        for (const auto& c : r.cells) {
            if (c.scene != i) continue;
            if (!c.ok) {
                std::string e = c.error.substr(0, 90);
                std::replace(e.begin(), e.end(), '\n', ' ');
                s += fmt::format("  {:<52} FAILED: {}\n", c.model(), e);
                continue;
            }
            s += fmt::format("  {:<52} {:>7.3f} {:>7.3f} {:>+8.4f} {:>6.3f} {:>8.0f} {:>8.0f} {:>7.1f}\n", c.model(), c.E_nu, c.E_T,
                             c.impact_diff, c.peak_ratio, c.steps, c.rejected_steps, c.wall_seconds);
        }
    }
    return s;
}

json fidelity_json(const FidelityResult& r) {
    json doc = bench_document("granshock-bench-fidelity", json{
        {"E_nu", "median over the MD's phases of int |nu_c - nu_md| dz / int nu_md dz, nu_md the MD's sphere-volume fraction"},
        {"E_T", "median over phases of int nu_md |T_c - T_md| dz / int nu_md T_md dz over the bins with nu_md >= 0.01, "
                "nu_md the MD's centre count"},
        {"impact_diff", "impact phase, continuum minus MD (circular)"},
        {"peak_ratio", "cycle maximum of the plate pressure, continuum over MD"},
        {"floor", "a second MD ensemble (other seeds) against the first, by the same measures"}});
    json sc = json::array();
    for (const auto& s : r.scenes)
        sc.push_back(json{{"label", s.label},
                          {"frictionless", s.frictionless},
                          {"md_path", s.md_path},
                          {"md_floor_path", s.md_floor_path},
                          {"md_impact_phase", json_number(s.md_impact_phase)},
                          {"md_impact_phase_err", json_number(s.md_impact_phase_err)},
                          {"md_peak", json_number(s.md_peak)},
                          {"floor", json{{"E_nu", json_number(s.floor_E_nu)},
                                         {"E_T", json_number(s.floor_E_T)},
                                         {"impact_diff", json_number(s.floor_impact_diff)},
                                         {"peak_ratio", json_number(s.floor_peak_ratio)}}},
                          {"md_wall_seconds", json_number(s.md_wall_seconds)}});
    doc["scenes"] = sc;
    json cells = json::array();
    for (const auto& c : r.cells)
        cells.push_back(json{{"scene", c.scene},
                             {"closure", c.closure},
                             {"restitution", c.restitution},
                             {"plate_bc", c.plate_bc},
                             {"friction", c.friction},
                             {"ok", c.ok},
                             {"error", c.error},
                             {"E_nu", json_number(c.E_nu)},
                             {"E_T", json_number(c.E_T)},
                             {"E_nu_mean", json_number(c.E_nu_mean)},
                             {"E_T_mean", json_number(c.E_T_mean)},
                             {"impact_diff", json_number(c.impact_diff)},
                             {"peak_ratio", json_number(c.peak_ratio)},
                             {"steps", json_number(c.steps)},
                             {"rejected_steps", json_number(c.rejected_steps)},
                             {"wall_seconds", json_number(c.wall_seconds)}});
    doc["cells"] = cells;
    return doc;
}

} // namespace granshock::validation
