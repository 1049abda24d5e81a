#include "validation/sweep_table.hpp"

#include <cmath>
#include <filesystem>
#include <map>

#include <fmt/format.h>

#include "shock/errors.hpp"
#include "shock/profile_io.hpp"
#include "validation/json_number.hpp"
#include "validation/metrics.hpp"

namespace granshock::validation {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

// The shock diagnostics of the table, each with its standard error where it has one.
std::vector<std::pair<std::string, shock::Estimate>> table_diagnostics(const shock::ShockDiagnostics& d) {
    return {{"impact_phase", d.impact_phase},
            {"front_speed_lab", d.front_speed_lab},
            {"front_speed_plate", d.front_speed_plate},
            {"mach", d.mach},
            {"peak_T", d.peak_T},
            {"plate_pressure_peak", {d.impact.pressure_max, shock::nan_value}}};
}

// The /stats of the table. The MD's collision rates (per grain per cycle, grain-grain, grain-plate and
// grain-wall), its energy ratios (rotational over translational kinetic energy, the share of sticking
// contacts) and its energy balance's residual; the continuum's mass drift; every run's wall time.
std::vector<std::string> table_stats(const std::string& engine) {
    if (engine == "md")
        return {"collisions_per_grain_per_cycle_gg", "collisions_per_grain_per_cycle_gp", "collisions_per_grain_per_cycle_gw",
                "rot_to_trans_ke", "sticking_fraction_gg", "sticking_fraction_gw", "energy_balance_residual", "wall_seconds"};
    return {"mass_relative_drift", "wall_seconds"};
}

std::vector<std::string> columns_of(const SweepPlan& plan) {
    std::vector<std::string> c = {"label", "scene"};
    for (const auto& a : plan.axes) c.push_back(a.key);
    const shock::ShockDiagnostics none;
    for (const auto& e : plan.spec.engines) {
        for (const auto& [name, est] : table_diagnostics(none)) {
            c.push_back(e + "." + name);
            if (name != "plate_pressure_peak") c.push_back(e + "." + name + "_err");
        }
        for (const auto& s : table_stats(e)) c.push_back(e + "." + s);
    }
    if (plan.spec.engines.size() == 2) {
        c.push_back("E_nu");
        c.push_back("E_T");
    }
    return c;
}

Profile read_run(const std::string& dir, const SweepRun& r) {
    const std::string path = (fs::path(dir) / r.path).string();
    if (!fs::exists(path)) throw InputError(fmt::format("{}: missing; the sweep's table needs every run's profile", path));
    return read_profile(path);
}

std::string csv_cell(const json& v) {
    if (v.is_null()) return "";
    if (v.is_number()) return fmt::format("{:.10g}", v.get<double>());
    const std::string s = v.is_string() ? v.get<std::string>() : v.dump();
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

} // namespace

json sweep_table(const SweepPlan& plan, const std::string& dir, const shock::DiagnosticOptions& opt) {
    const std::vector<std::string> columns = columns_of(plan);
    std::vector<json> rows(plan.points.size());
    for (std::size_t i = 0; i < plan.points.size(); ++i) {
        const SweepPoint& p = plan.points[i];
        for (const auto& c : columns) rows[i][c] = nullptr;
        rows[i]["label"] = p.label;
        rows[i]["scene"] = p.scene_name;
        for (const auto& [k, v] : p.overrides) rows[i][k] = v;
    }
    // Each point's profiles, kept until its comparison is made.
    std::map<std::size_t, std::map<std::string, std::pair<Profile, shock::ShockDiagnostics>>> got;
    for (const auto& r : plan.runs) {
        Profile prof = read_run(dir, r);
        shock::ShockDiagnostics d = shock::diagnose(prof, opt);
        json& row = rows[r.point];
        for (const auto& [name, est] : table_diagnostics(d)) {
            row[r.engine + "." + name] = json_number(est.value);
            if (name != "plate_pressure_peak") row[r.engine + "." + name + "_err"] = json_number(est.err);
        }
        for (const auto& s : table_stats(r.engine))
            if (auto it = prof.stats.find(s); it != prof.stats.end()) row[r.engine + "." + s] = json_number(it->second);
        got[r.point][r.engine] = {std::move(prof), std::move(d)};
    }
    json notes = json::array();
    for (auto& [i, by_engine] : got) {
        const auto md = by_engine.find("md"), co = by_engine.find("continuum");
        if (md == by_engine.end() || co == by_engine.end()) continue;
        CompareOptions copt;
        copt.diagnostics = opt;
        try {
            // The continuum (A) against the MD (B), the reference, as the report compares them.
            const Comparison c = compare_profiles(co->second.first, md->second.first, co->second.second, md->second.second, copt);
            rows[i]["E_nu"] = json_number(c.E_nu_mean);
            rows[i]["E_T"] = json_number(c.E_T_mean);
        } catch (const InputError& e) {
            notes.push_back(fmt::format("{}: continuum against MD not compared: {}", plan.points[i].label, e.what()));
        }
    }

    json t;
    t["format"] = "granshock-sweep";
    t["format_version"] = 1;
    t["granshock_version"] = GRANSHOCK_VERSION;
    json axes = json::array();
    for (const auto& a : plan.axes) axes.push_back({{"key", a.key}, {"values", a.values}});
    t["axes"] = axes;
    t["engines"] = plan.spec.engines;
    t["command"] = sweep_command(plan.spec, dir);
    t["columns"] = columns;
    t["definitions"] = {
        {"impact_phase", "first upward crossing of 10% of the plate pressure's cycle maximum after the flight (docs/physics.md §5)"},
        {"front_speed_lab", "least squares of the shock front's height against time, lab frame"},
        {"front_speed_plate", "the same in the plate's frame"},
        {"mach", "mean over the tracked phases of the front's speed relative to the material ahead over its sound speed"},
        {"peak_T", "largest granular temperature inside the layer over the cycle"},
        {"plate_pressure_peak", "cycle maximum of the plate pressure (force per area)"},
        {"E_nu", "phase average of int |nu_continuum - nu_MD| dz / int nu_MD dz (nu_MD: the sphere-volume fraction)"},
        {"E_T", "phase average of int nu_MD |T_continuum - T_MD| dz / int nu_MD T_MD dz over bins with nu_MD >= 0.01"},
    };
    t["rows"] = rows;
    t["notes"] = notes;
    return t;
}

std::string sweep_table_csv(const json& table) {
    std::string out;
    const auto& cols = table.at("columns");
    // Separator and cell appended one at a time: `"," + cell` trips GCC 12's -Wrestrict false positive.
    for (std::size_t c = 0; c < cols.size(); ++c) {
        if (c) out += ',';
        out += csv_cell(cols[c]);
    }
    out += "\n";
    for (const auto& row : table.at("rows")) {
        for (std::size_t c = 0; c < cols.size(); ++c) {
            if (c) out += ',';
            out += csv_cell(row.at(cols[c].get<std::string>()));
        }
        out += "\n";
    }
    return out;
}

} // namespace granshock::validation
