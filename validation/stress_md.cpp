#include "validation/stress_md.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <stdexcept>

#include <fmt/format.h>

#include "md/simulation.hpp"
#include "shock/scene.hpp"
#include "validation/run_timer.hpp"

namespace granshock::validation {

namespace {


std::string num(double v) { return fmt::format("{}", v); }

struct Case {
    std::string name;
    SceneOverrides ov; // on top of the base overrides
    int grains = 0; // 0: the base N
};

// Both contact kinds get the same collision parameter, as in the default scenes.
SceneOverrides both(const std::string& key, double v) {
    return {{"grain_grain." + key, num(v)}, {"grain_wall." + key, num(v)}};
}

// The sweep. Base values (frictional default scene): e0 0.9, mu 0.5, beta0 0.35, Gamma 3, f* 0.3.
std::vector<Case> all_cases(bool quick) {
    std::vector<Case> c;
    if (quick) {
        // Small and fast; each touches one extreme of a different parameter.
        c.push_back({"base", {}});
        c.push_back({"e0=0.3", both("e0", 0.3)});
        c.push_back({"mu=0", both("mu", 0.0)});
        c.push_back({"beta0=1", both("beta0", 1.0)});
        c.push_back({"gamma=8", {{"drive.gamma", "8"}}});
        c.push_back({"fstar=1", {{"drive.fstar", "1"}}});
        c.push_back({"N=100", {}, 100});
        return c;
    }
    c.push_back({"base", {}});
    for (double e : {0.3, 0.5, 0.7, 0.99, 1.0}) c.push_back({fmt::format("e0={}", e), both("e0", e)});
    for (double m : {0.0, 0.1, 0.25, 1.0}) c.push_back({fmt::format("mu={}", m), both("mu", m)});
    for (double b : {-1.0, -0.5, 0.0, 0.7, 1.0}) c.push_back({fmt::format("beta0={}", b), both("beta0", b)});
    for (double g : {1.2, 2.0, 5.0, 8.0}) c.push_back({fmt::format("gamma={}", g), {{"drive.gamma", num(g)}}});
    for (double f : {0.15, 0.2, 0.6, 1.0}) c.push_back({fmt::format("fstar={}", f), {{"drive.fstar", num(f)}}});
    for (int n : {100, 200, 2000, 10000, 50000, 200000}) c.push_back({fmt::format("N={}", n), {}, n});
    // Combined extremes.
    c.push_back({"gamma=8,e0=0.3", concat_overrides({{"drive.gamma", "8"}}, both("e0", 0.3))});
    c.push_back({"fstar=0.15,e0=0.3", concat_overrides({{"drive.fstar", "0.15"}}, both("e0", 0.3))});
    c.push_back({"gamma=8,fstar=1", {{"drive.gamma", "8"}, {"drive.fstar", "1"}}});
    c.push_back({"gamma=1.2,e0=1", concat_overrides({{"drive.gamma", "1.2"}}, both("e0", 1.0))});
    c.push_back({"e0=0.3,mu=1,beta0=1",
                 concat_overrides(both("e0", 0.3), concat_overrides(both("mu", 1.0), both("beta0", 1.0)))});
    c.push_back({"gamma=8,fstar=0.15,e0=0.3,mu=1,beta0=1",
                 concat_overrides({{"drive.gamma", "8"}, {"drive.fstar", "0.15"}},
                                  concat_overrides(both("e0", 0.3), concat_overrides(both("mu", 1.0), both("beta0", 1.0))))});
    return c;
}

template <class V>
bool any_nonfinite(const V& v) {
    return std::any_of(v.begin(), v.end(), [](double x) { return !std::isfinite(x); });
}


double stat(const Profile& p, const std::string& key) {
    const auto it = p.stats.find(key);
    if (it == p.stats.end()) throw std::runtime_error("md stress: the profile has no statistic " + key);
    return it->second;
}

MdStressResult run_case(const MdStressOptions& o, const Case& c, double tc) {
    MdStressResult r;
    r.name = c.name;
    r.grains = c.grains > 0 ? c.grains : o.grains;
    r.tc = tc;
    // A square box that keeps the depth: lx = ly = sqrt(N / H).
    const double side = std::sqrt(r.grains / o.depth);
    const SceneOverrides ov =
        concat_overrides({{"grains.count", std::to_string(r.grains)}, {"box.lx", num(side)}, {"box.ly", num(side)},
                          {"sampling.transient_cycles", std::to_string(o.transient_cycles)},
                          {"sampling.cycles", std::to_string(o.cycles)}, {"sampling.phases", std::to_string(o.phases)},
                          {"md.tc", num(tc)}, {"md.max_overlap", num(md_stress_max_overlap)}},
                         c.ov);
    const RunTimer timer; // CPU time: the runs are single-threaded and the machine is shared
    try {
        const Scene s = load_scene(o.scene, ov);
        const Profile p = md::simulate(s, RunControl{});
        r.completed = true;
        r.nan_found = profile_has_nonfinite(p);
        r.zero_delay_events = stat(p, "zero_delay_events");
        r.soft_plate_contacts = stat(p, "soft_plate_contacts");
        r.tc_firings = stat(p, "tc_firings");
        r.deepest_overlap = stat(p, "deepest_overlap");
        r.energy_balance_residual = stat(p, "energy_balance_residual");
        r.events = stat(p, "events");
        r.collisions_per_grain_per_cycle = stat(p, "collisions_per_grain_per_cycle_gg") +
                                           stat(p, "collisions_per_grain_per_cycle_gp");
        if (const auto it = p.stats.find("collisions_per_grain_per_cycle_gw"); it != p.stats.end())
            r.collisions_per_grain_per_cycle += it->second;
        if (r.nan_found) r.error = "a field or statistic is NaN or infinite";
        else if (!(r.deepest_overlap <= md_stress_max_overlap))
            r.error = fmt::format("deepest overlap {:.3e} exceeds {:.0e}", r.deepest_overlap, md_stress_max_overlap);
        r.ok = r.error.empty();
    } catch (const std::exception& e) {
        r.completed = false;
        r.error = e.what();
    }
    r.cpu_seconds = timer.cpu();
    return r;
}

} // namespace

bool profile_has_nonfinite(const Profile& p) {
    for (const Field2* f : {&p.nu, &p.T, &p.w, &p.nu_err, &p.T_err, &p.w_err, &p.Theta, &p.Theta_err})
        if (any_nonfinite(f->v)) return true;
    for (const std::vector<double>* v : {&p.phase, &p.z, &p.phase_fine, &p.plate_pressure, &p.plate_pressure_err,
                                         &p.z_cm, &p.z_cm_err, &p.kinetic_energy, &p.rotational_energy})
        if (any_nonfinite(*v)) return true;
    for (const auto& kv : p.stats)
        if (!std::isfinite(kv.second)) return true;
    return false;
}

std::vector<std::string> md_stress_case_names(bool quick) {
    std::vector<std::string> names;
    for (const Case& c : all_cases(quick)) names.push_back(c.name);
    return names;
}

std::vector<MdStressResult> stress_md(const MdStressOptions& o) {
    if (o.grains < 1) throw std::invalid_argument("md stress: grains must be >= 1");
    if (!(o.depth > 0)) throw std::invalid_argument("md stress: depth must be > 0");
    if (o.transient_cycles < 0 || o.cycles < 1) throw std::invalid_argument("md stress: need transient >= 0 and cycles >= 1");
    if (o.phases < 1) throw std::invalid_argument("md stress: phases must be >= 1");
    if (!(o.tc >= 0)) throw std::invalid_argument("md stress: tc must be >= 0");
    if (o.both_tc && o.tc == 0) throw std::invalid_argument("md stress: both_tc needs tc > 0 (the setting to compare with 0)");
    std::vector<Case> cases = all_cases(o.quick);
    if (!o.cases.empty()) {
        // Names may come from either list, so that a quick run can also pick a full-sweep case.
        std::vector<Case> pool = all_cases(false);
        for (const Case& q : all_cases(true))
            if (std::none_of(pool.begin(), pool.end(), [&](const Case& x) { return x.name == q.name; })) pool.push_back(q);
        std::vector<Case> picked;
        for (const std::string& n : o.cases) {
            const auto it = std::find_if(pool.begin(), pool.end(), [&](const Case& x) { return x.name == n; });
            if (it == pool.end()) throw std::invalid_argument("md stress: unknown case '" + n + "'");
            picked.push_back(*it);
        }
        cases = picked;
    }
    std::vector<double> tcs = {o.tc};
    if (o.both_tc) tcs.push_back(0.0);
    std::vector<MdStressResult> out;
    for (const Case& c : cases)
        for (double tc : tcs) {
            if (o.log) o.log(fmt::format("md stress: {} (tc = {})", c.name, tc));
            out.push_back(run_case(o, c, tc));
            if (o.log) {
                const MdStressResult& r = out.back();
                o.log(fmt::format("  {} in {:.1f} s cpu{}", r.ok ? "ok" : "FAILED", r.cpu_seconds,
                                  r.error.empty() ? "" : ": " + r.error));
            }
        }
    return out;
}

std::string format_stress_md(const std::vector<MdStressResult>& rs) {
    std::string s = fmt::format("{:<40} {:>7} {:>7} {:>4} {:>4} {:>10} {:>10} {:>10} {:>9} {:>9} {:>10} {:>9}  {}\n", "case",
                                "N", "tc", "ok", "NaN", "zero_delay", "soft_plate", "tc_firings", "overlap", "E_resid",
                                "coll/g/cyc", "cpu_s", "error");
    for (const auto& r : rs)
        s += fmt::format("{:<40} {:>7} {:>7.0e} {:>4} {:>4} {:>10.0f} {:>10.0f} {:>10.0f} {:>9.2e} {:>9.2e} {:>10.1f} {:>9.2f}  {}\n",
                         r.name, r.grains, r.tc, r.ok ? "yes" : "NO", r.completed ? (r.nan_found ? "YES" : "no") : "-",
                         r.zero_delay_events, r.soft_plate_contacts, r.tc_firings, r.deepest_overlap,
                         r.energy_balance_residual, r.collisions_per_grain_per_cycle, r.cpu_seconds, r.error);
    return s;
}

} // namespace granshock::validation
