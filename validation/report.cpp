// The report: diagnostics and metrics of every input into metrics.json, then the page by the python
// script. The C++ side computes every number; the script only draws and lays out what it reads.
#include "validation/report.hpp"
#include "validation/json_number.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include "shock/errors.hpp"
#include "shock/output_file.hpp"
#include "shock/profile_io.hpp"
#include "shock/scene.hpp"
#include "validation/metrics.hpp"

extern char** environ;

namespace granshock::validation {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

// NaN and infinities become null: JSON has no such numbers, and the script reads null as NaN.
json nums(const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(json_number(x));
    return a;
}
json estimate(const shock::Estimate& e) { return json{{"value", json_number(e.value)}, {"err", json_number(e.err)}}; }

struct Loaded {
    ReportInput in;
    Profile profile;
    Scene scene;
    shock::ShockDiagnostics diag;
};

json diagnostics_json(const shock::ShockDiagnostics& d, const Profile& p) {
    json j;
    j["frequency"] = json_number(d.frequency);
    j["error_method"] = d.error_method;
    j["front_definition"] = d.front_definition;
    json imp;
    imp["found"] = d.impact.found;
    imp["phase"] = estimate(d.impact_phase);
    imp["pressure_max"] = json_number(d.impact.pressure_max);
    imp["flight_begin"] = json_number(d.impact.flight_begin);
    imp["flight_end"] = json_number(d.impact.flight_end);
    imp["note"] = d.impact.note;
    j["impact"] = imp;
    json sc;
    for (const auto& [name, e] : scalar_diagnostics(d)) sc[name] = estimate(e);
    j["scalars"] = sc;
    j["front_speed_lab_fit_se"] = json_number(d.front_speed_lab_fit_se);
    j["front_speed_plate_fit_se"] = json_number(d.front_speed_plate_fit_se);
    const shock::FrontTrack& f = d.front;
    j["front"] = json{{"points", f.index.size()},
                      {"phase", nums(f.phase)},
                      {"time", nums(f.time)},
                      {"height", nums(f.height)},
                      {"height_err", nums(f.height_err)},
                      {"height_above_plate", nums(f.height_above_plate)},
                      {"strength", nums(f.strength)},
                      {"layer_top", nums(f.layer_top)},
                      {"nu_ahead", nums(f.nu_ahead)},
                      {"T_ahead", nums(f.T_ahead)},
                      {"w_ahead_plate", nums(f.w_ahead_plate)},
                      {"sound_speed_ahead", nums(f.sound_speed_ahead)},
                      {"mach", nums(f.mach)},
                      {"stop_reason", f.stop_reason}};
    j["layer"] = json{{"phase", nums(p.phase)},
                      {"z_cm", nums(d.z_cm)},
                      {"z_cm_err", nums(d.z_cm_err)},
                      {"spread", nums(d.spread)},
                      {"spread_err", nums(d.spread_err)}};
    j["notes"] = d.notes;
    return j;
}

json comparison_json(const Comparison& c, const std::string& kind, const std::string& group, std::size_t ia,
                     std::size_t ib, const std::vector<Loaded>& in) {
    json j;
    j["kind"] = kind;
    j["group"] = group;
    j["a"] = ia;
    j["b"] = ib;
    j["a_label"] = in[ia].in.label;
    j["b_label"] = in[ib].in.label;
    j["title"] = fmt::format("{} against {}", in[ia].in.label, in[ib].in.label);
    j["resampled_z"] = c.resampled_z;
    j["resampled_phase"] = c.resampled_phase;
    j["z_lo"] = json_number(c.z_lo);
    j["z_hi"] = json_number(c.z_hi);
    j["bins_compared"] = c.bins_compared;
    j["statistical"] = c.statistical;
    j["notes"] = c.notes;
    j["summary"] = json{{"E_nu_mean", json_number(c.E_nu_mean)},       {"E_nu_max", json_number(c.E_nu_max)},
                        {"E_T_mean", json_number(c.E_T_mean)},         {"E_T_max", json_number(c.E_T_max)},
                        {"max_dev", json_number(c.max_dev)},           {"max_dev_field", c.max_dev_field},
                        {"max_dev_phase", json_number(c.max_dev_phase)}, {"max_dev_z", json_number(c.max_dev_z)}};
    j["per_phase"] = json{{"phase", nums(c.phase)},
                          {"E_nu", nums(c.E_nu)},
                          {"E_T", nums(c.E_T)},
                          {"dropped_weight_T", nums(c.dropped_weight_T)},
                          {"max_dev_nu", nums(c.max_dev_nu)},
                          {"max_dev_nu_z", nums(c.max_dev_nu_z)},
                          {"max_dev_T", nums(c.max_dev_T)},
                          {"max_dev_T_z", nums(c.max_dev_T_z)},
                          {"dz_cm", nums(c.dz_cm)},
                          {"dspread", nums(c.dspread)}};
    json d = json::array();
    for (const auto& x : c.diagnostics)
        d.push_back(json{{"name", x.name}, {"a", json_number(x.a)}, {"a_err", json_number(x.a_err)}, {"b", json_number(x.b)},
                         {"b_err", json_number(x.b_err)}, {"diff", json_number(x.diff)}, {"err", json_number(x.err)}});
    j["diagnostics"] = d;
    return j;
}

// Phases of the profile panels: around the impact of the reference input (the first MD input, else the
// first input), where the shock is; evenly spread over the cycle when there is no impact.
std::vector<double> default_phases(const std::vector<Loaded>& in) {
    const Loaded* ref = &in.front();
    for (const auto& x : in) if (x.in.role == "md") { ref = &x; break; }
    std::vector<double> out;
    const double imp = ref->diag.impact_phase.value;
    const std::vector<double> offsets = std::isfinite(imp) ? std::vector<double>{-0.05, 0.0, 0.05, 0.1, 0.2, 0.4}
                                                           : std::vector<double>{0.0, 1 / 6.0, 2 / 6.0, 3 / 6.0, 4 / 6.0, 5 / 6.0};
    const std::vector<double>& grid = ref->profile.phase;
    for (double o : offsets) {
        double x = (std::isfinite(imp) ? imp : 0.0) + o;
        x -= std::floor(x);
        // Snap to the reference's grid (the panels show stored phases, not interpolated ones): the first
        // stored phase at or after x, so that "impact + 0" shows the fresh shock, not the falling layer.
        if (grid.empty()) continue;
        std::size_t best = 0;
        double bd = HUGE_VAL;
        for (std::size_t k = 0; k < grid.size(); ++k) {
            double dist = grid[k] - x;
            dist -= std::floor(dist);
            if (dist > 1.0 - 1e-9) dist = 0.0; // x on a grid phase, up to rounding
            if (dist < bd) { bd = dist; best = k; }
        }
        const double g = grid[best];
        if (std::find(out.begin(), out.end(), g) == out.end()) out.push_back(g);
    }
    return out;
}

std::string read_text(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

// When and where the report was made, and how (its "Reproduce" block).
json reproduce_json(const ReportOptions& opt) {
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown");
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &utc);
    return json{{"granshock_version", GRANSHOCK_VERSION}, {"date", date}, {"host", host}, {"commands", opt.commands}};
}

} // namespace

std::string shell_command_line(const std::vector<std::string>& words) {
    std::string out;
    for (const auto& w : words) {
        if (!out.empty()) out += ' ';
        const bool plain = !w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                             "0123456789_-+=./,:@%") == std::string::npos;
        if (plain) {
            out += w;
            continue;
        }
        out += '\'';
        for (const char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
        out += '\'';
    }
    return out;
}

// The script beside an installed binary: <prefix>/bin/granshock finds <prefix>/share/granshock/report/.
std::string installed_report_script() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) return {};
    const fs::path p = exe.parent_path().parent_path() / "share" / "granshock" / "report" / "make_report.py";
    return fs::is_regular_file(p, ec) ? p.string() : std::string();
}

std::string report_script_path(const ReportOptions& opt) {
    // In order: the caller's, $GRANSHOCK_REPORT_SCRIPT, the installed copy next to the binary, and the
    // source tree's (a binary run from its build tree).
    std::string path = opt.script;
    if (path.empty()) {
        if (const char* env = std::getenv("GRANSHOCK_REPORT_SCRIPT"); env && *env) path = env;
    }
    if (path.empty()) path = installed_report_script();
#ifdef GRANSHOCK_REPORT_SCRIPT
    if (path.empty()) path = GRANSHOCK_REPORT_SCRIPT;
#endif
    if (path.empty()) throw InputError("the report script is unknown: set GRANSHOCK_REPORT_SCRIPT to make_report.py");
    if (!fs::is_regular_file(path))
        throw InputError(fmt::format("the report script {} does not exist (set GRANSHOCK_REPORT_SCRIPT to "
                                     "validation/report/make_report.py)",
                                     path));
    return path;
}

namespace {

// Every input read, its scene parsed, its role, friction group and label settled (given or derived),
// and its shock diagnostics computed. Labels must be unique.
std::vector<Loaded> load_inputs(const std::vector<ReportInput>& inputs, const ReportOptions& opt) {
    if (inputs.empty()) throw InputError("report: no input files");
    std::vector<Loaded> in;
    for (const auto& x : inputs) {
        Loaded l;
        l.in = x;
        l.profile = read_profile(x.path);
        l.scene = parse_scene(l.profile.scene, x.path + " (its scene)");
        if (l.in.role.empty()) l.in.role = l.profile.engine;
        if (l.in.role != "md" && l.in.role != "continuum")
            throw InputError(fmt::format("report: {} has role '{}', allowed: md, continuum", x.path, l.in.role));
        if (l.in.friction_group.empty()) l.in.friction_group = l.scene.frictionless() ? "frictionless" : "frictional";
        if (l.in.label.empty()) l.in.label = fmt::format("{}, {}", l.in.role == "md" ? "MD" : "continuum", l.in.friction_group);
        for (const auto& o : in)
            if (o.in.label == l.in.label)
                throw InputError(fmt::format("report: two inputs have the label '{}' ({} and {})", l.in.label, o.in.path, x.path));
        l.diag = shock::diagnose(l.profile, opt.diagnostics);
        in.push_back(std::move(l));
    }
    return in;
}

// How every metric on the page is defined (the page shows these where it shows the numbers).
json metric_definitions(const ReportOptions& opt, const shock::ShockDiagnostics& d0) {
    return json{
        {"impact_phase", fmt::format("first upward crossing of {:g} x the cycle maximum of the plate pressure after the "
                                     "flight (the longest circular run of fine phases below {:g} x the maximum), "
                                     "interpolated linearly between fine phases",
                                     opt.diagnostics.impact_fraction, opt.diagnostics.flight_fraction)},
        {"front", d0.front_definition},
        {"front_speed", "least squares of front height against time t = ft/f over the tracked phases; lab frame (z) "
                        "and plate frame (z - z_plate)"},
        {"mach", "mean over the tracked phases of (U_plate - w_ahead_plate) / c(nu_ahead, T_ahead), "
                 "c^2 = T [1 + 4G + 4 nu G' + (2/3)(1 + 4G)^2], G = nu g0(nu)"},
        {"peak_T", fmt::format("largest T over all phases and bins inside the layer (nu >= {:g}, below the height "
                                "holding {:g} of the mass)",
                                opt.diagnostics.nu_layer, opt.diagnostics.top_mass_fraction)},
        {"z_cm", "sum nu z / sum nu per phase; spread = sqrt(<z^2> - <z>^2)"},
        {"errors", "standard errors; see each input's error_method"},
        {"E_nu", "int |nu_A - nu_B| dz / int nu_B dz per phase, B = the reference (MD, or the frictionless input); an MD "
                 "input's nu here is its sphere-volume fraction nu_vol (each sphere sliced exactly over the bins), the "
                 "quantity a continuum's nu is, not its centre count"},
        {"E_T", "int nu_B |T_A - T_B| dz / int nu_B T_B dz per phase over the layer (bins with nu_B >= 0.01), nu_B the "
                "reference's centre count (bins with non-finite T drop out)"},
        {"max_dev", "largest |x_A - x_B| / sqrt(err_A^2 + err_B^2) over bins inside the layer (nu_B >= 0.01) with a positive combined error, x = nu, T"},
        {"benchmark", "run cost against error: MD points E = sqrt(2/pi) sum err / sum value (the expected error against "
                      "the infinite-cycle mean, from the run's own error bars) at its wall time, with the 1/sqrt(cycles) "
                      "law through it; continuum points E against the finest grid of the same run (self-convergence)"},
        {"plot_masks", "T, Theta and w are drawn only in MD bins with nu >= md_nu_min and continuum cells with nu >= "
                       "continuum_nu_min"},
    };
}

// One entry per input: where it came from, its scene, its grids, its stats and its diagnostics.
json input_entries(const std::vector<Loaded>& in) {
    json ins = json::array();
    for (const auto& l : in) {
        const Profile& p = l.profile;
        json j;
        j["label"] = l.in.label;
        j["role"] = l.in.role;
        j["friction_group"] = l.in.friction_group;
        j["path"] = fs::absolute(l.in.path).string();
        j["engine"] = p.engine;
        j["granshock_version"] = p.granshock_version;
        j["scene_name"] = l.scene.name;
        j["scene"] = p.scene;
        j["frictionless"] = l.scene.frictionless();
        j["grains"] = l.scene.grains;
        j["depth"] = json_number(l.scene.depth());
        j["gamma"] = json_number(l.scene.drive.gamma);
        j["fstar"] = json_number(l.scene.drive.fstar);
        j["amplitude"] = json_number(l.scene.drive.amplitude);
        j["frequency"] = json_number(l.scene.drive.frequency);
        j["phases"] = p.P();
        j["bins"] = p.Z();
        j["bin_width"] = json_number(p.bin_width());
        json st = json::object(); // {} and not null when a file has no scalars: the script reads it as a dict
        for (const auto& [k, v] : p.stats) st[k] = json_number(v);
        j["stats"] = st;
        json stt = json::object();
        for (const auto& [k, v] : p.stats_text) stt[k] = v;
        j["stats_text"] = stt;
        j["diagnostics"] = diagnostics_json(l.diag, p);
        ins.push_back(j);
    }
    return ins;
}

// The comparisons the page shows: the continuum against the MD within each friction group, and each
// engine's later friction group against the earlier one. A pair that cannot be compared is a warning.
void comparisons(const std::vector<Loaded>& in, const std::vector<std::string>& groups, const ReportOptions& opt,
                 json& comps, json& warnings) {
    CompareOptions copt;
    copt.diagnostics = opt.diagnostics;
    auto run = [&](std::size_t ia, std::size_t ib, SceneMatch m, const std::string& kind, const std::string& group) {
        copt.match = m;
        try {
            const Comparison c = compare_profiles(in[ia].profile, in[ib].profile, in[ia].diag, in[ib].diag, copt);
            comps.push_back(comparison_json(c, kind, group, ia, ib, in));
        } catch (const InputError& e) {
            warnings.push_back(fmt::format("{} against {} not compared: {}", in[ia].in.label, in[ib].in.label, e.what()));
        }
    };
    // MD against continuum within each group (continuum = A, MD = the reference B).
    for (const auto& g : groups)
        for (std::size_t ib = 0; ib < in.size(); ++ib)
            for (std::size_t ia = 0; ia < in.size(); ++ia)
                if (in[ib].in.friction_group == g && in[ia].in.friction_group == g && in[ib].in.role == "md" &&
                    in[ia].in.role == "continuum")
                    run(ia, ib, SceneMatch::physical, "md_vs_continuum", g);
    // Between groups for each engine: the later group (A) against the earlier one (B).
    for (const char* role : {"md", "continuum"})
        for (std::size_t gi = 0; gi < groups.size(); ++gi)
            for (std::size_t gj = gi + 1; gj < groups.size(); ++gj)
                for (std::size_t ib = 0; ib < in.size(); ++ib)
                    for (std::size_t ia = 0; ia < in.size(); ++ia)
                        if (in[ib].in.role == role && in[ia].in.role == role && in[ib].in.friction_group == groups[gi] &&
                            in[ia].in.friction_group == groups[gj])
                            run(ia, ib, SceneMatch::except_collisions, "friction", role);
}

} // namespace

json report_metrics(const std::vector<ReportInput>& inputs, const ReportOptions& opt) {
    const std::vector<Loaded> in = load_inputs(inputs, opt);

    json doc;
    doc["format"] = "granshock-report-metrics";
    doc["format_version"] = 1;
    doc["granshock_version"] = GRANSHOCK_VERSION;
    doc["title"] = opt.title;
    doc["definitions"] = metric_definitions(opt, in.front().diag);
    doc["inputs"] = input_entries(in);

    // Friction groups in the order they first appear.
    std::vector<std::string> groups;
    for (const auto& l : in)
        if (std::find(groups.begin(), groups.end(), l.in.friction_group) == groups.end()) groups.push_back(l.in.friction_group);
    doc["groups"] = groups;

    json comps = json::array(), warnings = json::array();
    comparisons(in, groups, opt, comps, warnings);
    doc["comparisons"] = comps;
    doc["warnings"] = warnings;
    doc["profile_phases"] = nums(opt.profile_phases.empty() ? default_phases(in) : opt.profile_phases);
    if (!(opt.mask_nu_md >= 0) || !(opt.mask_nu_continuum >= 0))
        throw InputError(fmt::format("report: plot masks must be volume fractions >= 0 (md {:g}, continuum {:g})",
                                     opt.mask_nu_md, opt.mask_nu_continuum));
    doc["reproduce"] = reproduce_json(opt);
    doc["plot_masks"] = json{{"md_nu_min", opt.mask_nu_md}, {"continuum_nu_min", opt.mask_nu_continuum}};
    if (!opt.benchmark.is_null()) {
        if (!opt.benchmark.is_array()) throw InputError("report: the benchmark data must be an array of points");
        for (const auto& b : opt.benchmark)
            if (!b.is_object() || !b.contains("label") || !b["label"].is_string())
                throw InputError("report: every benchmark point must be an object with a string label");
        doc["benchmark"] = opt.benchmark;
    }
    return doc;
}

namespace {

// Runs the report script on `dir` (which holds metrics.json) and throws with the script's stderr if it
// fails or leaves no index.html.
void run_report_script(const ReportOptions& opt, const std::string& script, const fs::path& dir) {
    std::error_code ec;
    const fs::path errfile = dir / ".make_report.stderr";
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, errfile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    std::vector<std::string> args = {opt.python, script, dir.string()};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // The child's environment: ours, with matplotlib's non-interactive backend.
    std::vector<std::string> envs;
    for (char** e = environ; e && *e; ++e)
        if (std::strncmp(*e, "MPLBACKEND=", 11) != 0) envs.emplace_back(*e);
    envs.emplace_back("MPLBACKEND=Agg");
    std::vector<char*> envp;
    for (auto& e : envs) envp.push_back(e.data());
    envp.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, opt.python.c_str(), &fa, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error(fmt::format("cannot run {}: {}", opt.python, std::strerror(rc)));
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR) throw std::runtime_error(fmt::format("waiting for the report script: {}", std::strerror(errno)));
    }
    const std::string err = read_text(errfile);
    fs::remove(errfile, ec);
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok || !fs::exists(dir / "index.html")) {
        const std::string how = WIFEXITED(status) ? fmt::format("exit code {}", WEXITSTATUS(status))
                                                  : fmt::format("signal {}", WIFSIGNALED(status) ? WTERMSIG(status) : -1);
        throw std::runtime_error(fmt::format("the report script {} failed ({}){}{}", script, ok ? "no index.html" : how,
                                             err.empty() ? "" : ":\n", err));
    }
}

// The report's own parts in DIR; everything else there (the main job's profiles/) is not the report's.
const char* const kReportParts[] = {"metrics.json", "figures", "index.html"};

// Moves a complete report from `stage` into `dir`, replacing the report parts there: the old page goes
// first and the new page comes last, so at no moment does an index.html sit beside parts of another report.
void install_report(const fs::path& stage, const fs::path& dir) {
    std::error_code ec;
    fs::remove(dir / "index.html", ec);
    if (ec) throw std::runtime_error(fmt::format("cannot remove the old {}: {}", (dir / "index.html").string(), ec.message()));
    for (const char* part : kReportParts) {
        const fs::path from = stage / part, to = dir / part;
        if (fs::exists(fs::symlink_status(to, ec)) && fs::is_directory(fs::symlink_status(to, ec))) {
            // A directory cannot be renamed over a non-empty one: the old one goes aside, into the stage.
            fs::rename(to, stage / (std::string(part) + ".old"), ec);
            if (ec) throw std::runtime_error(fmt::format("cannot move the old {} aside: {}", to.string(), ec.message()));
        }
        if (!fs::exists(from)) continue;
        fs::rename(from, to, ec);
        if (ec) throw std::runtime_error(fmt::format("cannot move {} into place: {}", to.string(), ec.message()));
    }
}

} // namespace

void run_page_script(const ReportOptions& opt, const std::string& script, const std::string& dir) {
    run_report_script(opt, script, dir);
}

ReportResult write_report(const std::vector<ReportInput>& inputs, const std::string& dir, const ReportOptions& opt) {
    const std::string script = report_script_path(opt);
    const fs::path d(dir);
    std::error_code ec;
    const fs::file_status dst = fs::symlink_status(d, ec);
    if (fs::exists(dst) && !fs::is_directory(dst))
        throw InputError(fmt::format("{}: exists and is not a directory", dir));
    for (const char* part : kReportParts) {
        const fs::file_status st = fs::symlink_status(d / part, ec);
        if (!fs::exists(st)) continue;
        if (!opt.force) throw InputError(fmt::format("{} already holds a report (use --force to replace it)", dir));
        const bool dir_part = std::string(part) == "figures";
        if (fs::is_symlink(st) || (dir_part ? !fs::is_directory(st) : !fs::is_regular_file(st)))
            throw InputError(fmt::format("{}: is not a report's {}; refusing to replace it", (d / part).string(),
                                         dir_part ? "directory" : "file"));
    }
    // Everything is computed before anything is touched: bad inputs leave an old report as it was.
    const json doc = report_metrics(inputs, opt);
    const bool made_dir = !fs::exists(dst);
    fs::create_directories(d, ec);
    if (ec || !fs::is_directory(d)) throw InputError(fmt::format("cannot create the report directory {}: {}", dir, ec.message()));

    // The new report is built whole in a staging directory inside DIR (same filesystem: the moves are
    // renames) and moved into place only when complete; a failure leaves DIR as it was.
    const fs::path stage = d / fmt::format(".report-staging-{}", static_cast<long>(::getpid()));
    fs::remove_all(stage, ec);
    auto discard = [&] {
        std::error_code e2;
        fs::remove_all(stage, e2);
        if (made_dir) fs::remove(d, e2); // only if empty: a directory we made and nothing else wrote to
    };
    try {
        if (!fs::create_directory(stage, ec) || ec)
            throw std::runtime_error(fmt::format("cannot create {}: {}", stage.string(), ec.message()));
        {
            std::ofstream f(stage / "metrics.json");
            f << doc.dump(1) << '\n';
            f.close();
            if (!f) throw std::runtime_error(fmt::format("cannot write {} (disk full?)", (d / "metrics.json").string()));
        }
        run_report_script(opt, script, stage);
        install_report(stage, d);
    } catch (...) {
        discard();
        throw;
    }
    fs::remove_all(stage, ec);
    ReportResult r;
    r.index_html = (d / "index.html").string();
    r.metrics_json = (d / "metrics.json").string();
    r.comparisons = doc["comparisons"].size();
    for (const auto& w : doc["warnings"]) r.warnings.push_back(w.get<std::string>());
    return r;
}

} // namespace granshock::validation
