// granshock bench: the benchmarks. MD: collisions per second, microseconds per collision and bytes per
// particle on the benchmark cases. Continuum: run time per cycle against the error of nu and T, for each
// backend over a ladder of grids and tolerances. MD error: statistical error against cycles averaged,
// with the fitted exponent. Accuracy: both, and the cost of each engine to reach the same E_nu (also as
// JSON with --json). Also the stability sweeps.
#include <cstdio>
#include <functional>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "shock/errors.hpp"
#include "shock/output_file.hpp"
#include "shock/scene.hpp"
#include "validation/bench_accuracy.hpp"
#include "validation/bench_continuum.hpp"
#include "validation/bench_errors.hpp"
#include "validation/bench_fidelity.hpp"
#include "validation/bench_md.hpp"
#include "validation/pattern_ramp.hpp"
#include "validation/stress_md.hpp"

namespace granshock::cli {

namespace {

// The options `bench fidelity` adds; registered on the bench command, read only by that mode.
struct FidelityArgs {
    std::string md_dir;
    std::vector<std::string> variants, closures, restitutions, plates, frictions;
    int replicas = 4;
};

void add_fidelity_options(CLI::App* cmd, FidelityArgs& f) {
    cmd->add_option("--md-dir", f.md_dir, "fidelity, errors: directory of the MD ensembles (reused when they hold the same "
                                          "scene)");
    cmd->add_option("--variant", f.variants, "fidelity: a scene variant, KEY=VALUE[;KEY=VALUE...], run beside each scene "
                                             "itself (repeatable), e.g. --variant drive.gamma=2.5");
    cmd->add_option("--closure", f.closures, "fidelity: closure sets to map (default: every registered one)")->delimiter(',');
    cmd->add_option("--restitution", f.restitutions, "fidelity: restitution laws (default: all)")->delimiter(',');
    cmd->add_option("--plate", f.plates, "fidelity: plate conditions (default: all)")->delimiter(',');
    cmd->add_option("--friction", f.frictions, "fidelity: friction models (default: all for frictional scenes, none for "
                                               "frictionless ones)")->delimiter(',');
    cmd->add_option("--replicas", f.replicas, "fidelity, errors: MD replicas per ensemble")->capture_default_str()->check(CLI::Range(2, 1000));
}

// bench fidelity: the map, printed and optionally kept as JSON.
validation::FidelityResult run_fidelity(const FidelityArgs& f, const std::vector<std::string>& cases,
                                        const std::vector<std::string>& sets, const std::vector<int>& cycles, int transient,
                                        bool quick, const std::function<void(const std::string&)>& log) {
    validation::FidelityOptions o;
    if (!cases.empty()) o.scenes = cases;
    for (const auto& v : f.variants) {
        std::vector<std::pair<std::string, std::string>> ov;
        std::size_t start = 0;
        while (start <= v.size()) {
            const std::size_t end = std::min(v.find(';', start), v.size());
            if (end > start) ov.push_back(parse_override(v.substr(start, end - start)));
            start = end + 1;
        }
        if (ov.empty()) throw InputError(fmt::format("bench fidelity: --variant '{}' sets no key", v));
        o.variants.push_back(ov);
    }
    o.md_dir = f.md_dir;
    o.md_replicas = f.replicas;
    if (cycles.size() > 1) throw InputError("bench fidelity: --cycles takes one number (the MD's averaged cycles per replica)");
    if (!cycles.empty()) o.md_cycles = cycles.front();
    o.md_transient = transient;
    if (quick) {
        o.md_cycles = cycles.empty() ? 6 : o.md_cycles;
        o.md_transient = transient >= 0 ? transient : 3;
        o.continuum_transient = 3;
        o.continuum_cycles = 1;
    }
    o.closures = f.closures;
    o.restitutions = f.restitutions;
    o.plate_bcs = f.plates;
    o.frictions = f.frictions;
    for (const auto& kv : sets) o.continuum_overrides.push_back(parse_override(kv));
    o.log = log;
    return validation::bench_fidelity(o);
}

// Every option of `granshock bench`; each mode reads the ones it documents.
struct BenchArgs {
    std::string what = "all";
    bool quick = false, force = false;
    std::vector<std::string> cases, sets;
    std::vector<int> cycles;
    int transient = -1;
    std::string json_path;
    std::vector<int> c_cells;
    std::vector<double> c_rtols;
    std::vector<std::string> c_backends, c_limiters;
    int c_ref_cells = 0;
    std::string c_ref_dir;
    FidelityArgs fid;
    std::vector<double> ramp;       // patterns-ramp: LOW, HIGH, STEP of Gamma
    std::vector<int> ramp_cycles;   // patterns-ramp: WAIT, AVERAGE cycles per step
};

void add_bench_options(CLI::App* cmd, BenchArgs& a) {
    add_fidelity_options(cmd, a.fid);
    cmd->add_option("what", a.what, "md, continuum, md-error, accuracy, fidelity, errors, md-stress, continuum-stress, "
                                    "patterns-ramp or all (md, continuum and accuracy; not the sweeps, not fidelity, not "
                                    "errors, not the ramp)")
        ->check(CLI::IsMember({"md", "continuum", "md-error", "accuracy", "fidelity", "errors", "md-stress", "continuum-stress",
                               "patterns-ramp",
                               "all"}))
        ->capture_default_str();
    cmd->add_flag("--quick", a.quick, "Short measurements (smoke test)");
    cmd->add_option("--case", a.cases, fmt::format("md: cases to run ({}); md-error, accuracy and continuum: scenes (default: both "
                                                   "shock scenes); continuum-stress: case names, e.g. gamma=8 (default: all); "
                                                   "patterns-ramp: scenes (default: both quasi-2D pattern scenes)",
                                                   fmt::join(validation::md_bench_case_names(), ", ")));
    cmd->add_option("--set", a.sets, "md-error, errors: override a scene key in every scene; continuum: in every ladder run, not the "
                                     "reference; fidelity: in every continuum run, not the MD; patterns-ramp: in every step "
                                     "(repeatable)")->type_name("KEY=VALUE");
    cmd->add_option("--cycles", a.cycles, "md-error, accuracy: cycles averaged per MD run, increasing; the last run is the "
                                          "reference (default 5 10 20 40 80; --quick 2 4 8); errors: cycles averaged per "
                                          "replica (default: the scene's cycles / --replicas)")
        ->delimiter(',');
    cmd->add_option("--transient", a.transient, "md-error, accuracy, errors: transient cycles per MD run (default: the scene's; --quick 2); "
                                                "continuum-stress: cycles before the sampled one (default 199; --quick 2)");
    cmd->add_option("--json", a.json_path, "continuum: also write the rows (for validation/report/plot_pareto.py); accuracy, all: "
                                           "also write the accuracy results (MD runs, continuum rows, the "
                                           "equal-accuracy table) to this JSON file");
    cmd->add_flag("--force", a.force, "Replace an existing --json file");
    cmd->add_option("--cells", a.c_cells, "continuum: the ladder's grids (default 100 200 400 800 1600 3200)")->delimiter(',');
    cmd->add_option("--rtol", a.c_rtols, "continuum: the implicit backends' tolerances (default 1e-3 1e-4 1e-5)")->delimiter(',');
    cmd->add_option("--backend", a.c_backends, "continuum: integrators of the ladder (default sundials petsc explicit)")
        ->delimiter(',');
    cmd->add_option("--limiter", a.c_limiters, "continuum: slope limiters of the ladder (default vanleer, the scenes' default)")->delimiter(',');
    cmd->add_option("--reference-cells", a.c_ref_cells, "continuum: cells of the (uniform, sundials rtol 1e-7) reference "
                                                        "(default 3200)");
    cmd->add_option("--ramp", a.ramp, "patterns-ramp: LOW,HIGH,STEP of Gamma, up and back down (default 2.4,3.2,0.1; --quick "
                                      "2.6,3.0,0.2)")
        ->delimiter(',')
        ->expected(3);
    cmd->add_option("--ramp-cycles", a.ramp_cycles, "patterns-ramp: WAIT,AVERAGE cycles per step (default 10,10; --quick 2,4)")
        ->delimiter(',')
        ->expected(2);
    cmd->add_option("--reference-dir", a.c_ref_dir, "continuum: read the reference profiles from this directory if there, "
                                                    "else compute and store them there");
}

// Options given to a mode that does not read them are errors, before any benchmark runs.
void check_bench_options(const BenchArgs& a) {
    const bool acc = a.what == "accuracy" || a.what == "all";
    if (!a.json_path.empty() && !acc && a.what != "continuum" && a.what != "fidelity" && a.what != "errors")
        throw InputError("bench: --json is written by 'continuum', 'accuracy', 'fidelity', 'errors' and 'all' only");
    const FidelityArgs& f = a.fid;
    const bool f_opts = !f.variants.empty() || !f.closures.empty() || !f.restitutions.empty() || !f.plates.empty() ||
                        !f.frictions.empty();
    if (f_opts && a.what != "fidelity")
        throw InputError("bench: --variant, --closure, --restitution, --plate and --friction apply to 'fidelity' only");
    if ((!f.md_dir.empty() || f.replicas != 4) && a.what != "fidelity" && a.what != "errors")
        throw InputError("bench: --md-dir and --replicas apply to 'fidelity' and 'errors' only");
    if ((!a.ramp.empty() || !a.ramp_cycles.empty()) && a.what != "patterns-ramp")
        throw InputError("bench: --ramp and --ramp-cycles apply to 'patterns-ramp' only");
    if (!a.json_path.empty()) check_output_path(a.json_path, a.force); // before hours of benchmarks, not after
    if (!a.sets.empty() && a.what != "md-error" && a.what != "continuum" && a.what != "fidelity" && a.what != "errors" &&
        a.what != "patterns-ramp")
        throw InputError("bench: --set applies to md-error, continuum, fidelity, errors and patterns-ramp only (the continuum "
                         "ladder of 'accuracy' "
                         "runs the scenes as they are, so MD and continuum would differ)");
    const bool c_opts = !a.c_cells.empty() || !a.c_rtols.empty() || !a.c_backends.empty() || !a.c_limiters.empty() ||
                        a.c_ref_cells > 0 || !a.c_ref_dir.empty();
    if (c_opts && a.what != "continuum")
        throw InputError("bench: --cells, --rtol, --backend, --limiter, --reference-cells and --reference-dir apply to "
                         "'continuum' only");
}

void write_json(const BenchArgs& a, const nlohmann::ordered_json& doc, const char* what_results) {
    write_json_file(a.json_path, a.force, doc.dump(1) + "\n");
    fmt::print("{} results: {}\n", what_results, a.json_path);
}

validation::MdErrorOptions md_error_options(const BenchArgs& a, const std::function<void(const std::string&)>& log) {
    validation::MdErrorOptions mo;
    if (!a.cases.empty()) mo.scenes = a.cases;
    for (const auto& s : a.sets) mo.overrides.push_back(parse_override(s));
    if (a.quick) mo.cycles = {2, 4, 8};
    if (!a.cycles.empty()) mo.cycles = a.cycles;
    mo.transient_cycles = a.transient >= 0 ? a.transient : (a.quick ? 2 : -1);
    mo.log = log;
    return mo;
}

validation::ContinuumBenchOptions continuum_options(const BenchArgs& a, const std::function<void(const std::string&)>& log) {
    validation::ContinuumBenchOptions o;
    if (a.quick) {
        o.cells = {100, 200};
        o.rtols = {1e-3};
        o.reference_cells = 400;
        o.transient_cycles = 1;
        o.cycles = 1;
    }
    if (a.what == "continuum") {
        if (!a.cases.empty()) o.scenes = a.cases;
        if (!a.c_cells.empty()) o.cells = a.c_cells;
        if (!a.c_rtols.empty()) o.rtols = a.c_rtols;
        if (!a.c_backends.empty()) o.integrators = a.c_backends;
        if (!a.c_limiters.empty()) o.limiters = a.c_limiters;
        if (a.c_ref_cells > 0) o.reference_cells = a.c_ref_cells;
        o.reference_dir = a.c_ref_dir;
        // --set: the ladder runs only; the reference stays the fine uniform solution.
        for (const auto& kv : a.sets) o.overrides.push_back(parse_override(kv));
    }
    o.log = log;
    return o;
}

void run_accuracy(const BenchArgs& a, const std::vector<validation::ContinuumBenchRow>* measured,
                  const std::function<void(const std::string&)>& log) {
    validation::AccuracyOptions o;
    o.md = md_error_options(a, log);
    o.continuum = continuum_options(a, log);
    // The cheapest backend (the continuum benchmark compares backends; 'all' passes its rows in).
    o.continuum.integrators = {"sundials"};
    if (!a.quick) {
        // The error-against-grid ladder of the continuum's accuracy table (sundials, rtol 1e-4).
        o.continuum.rtols = {1e-4};
        o.continuum.cells = {100, 200, 400, 800};
        o.continuum.reference_cells = 1600;
    }
    const auto r = validation::bench_accuracy(o, measured);
    fmt::print("{}", validation::format_bench_md_error(r.md));
    if (a.what == "accuracy") fmt::print("{}\n", validation::format_bench_continuum(r.continuum));
    fmt::print("{}\n", validation::format_equal_accuracy(r.table));
    if (!a.json_path.empty()) write_json(a, validation::accuracy_json(r), "accuracy");
}

// The stability sweeps fail the command when a case fails (with the MD's safety net on).
int run_md_stress(const BenchArgs& a, const std::function<void(const std::string&)>& log) {
    validation::MdStressOptions o;
    o.quick = a.quick;
    o.both_tc = !a.quick; // the full sweep shows each case with and without the TC safety net
    o.log = log;
    const auto res = validation::stress_md(o);
    fmt::print("{}\n", validation::format_stress_md(res));
    for (const auto& r : res)
        if (!r.ok && r.tc > 0) return 1;
    return 0;
}

int run_continuum_stress(const BenchArgs& a, const std::function<void(const std::string&)>& log) {
    validation::StressOptions o;
    o.log = log;
    // Every case runs 200 cycles (199 transient + 1 sampled); --quick for 2 + 1, the fewest in which the
    // default (adapted) grid moves once (grid_adaptation.hpp).
    o.transient_cycles = a.transient >= 0 ? a.transient : (a.quick ? 2 : 199);
    o.cases = a.cases;
    const auto res = validation::stress_continuum(o);
    fmt::print("{}\n", validation::format_stress_continuum(res));
    for (const auto& r : res)
        if (!r.ok) return 1;
    return 0;
}

// bench errors: two independent ensembles per scene against each other; fails when a field is outside the band.
int run_errors(const BenchArgs& a, const std::function<void(const std::string&)>& log) {
    validation::ErrorsOptions o;
    if (!a.cases.empty()) o.scenes = a.cases;
    for (const auto& kv : a.sets) o.overrides.push_back(parse_override(kv));
    if (a.cycles.size() > 1) throw InputError("bench errors: --cycles takes one number (the averaged cycles per replica)");
    if (!a.cycles.empty()) o.cycles = a.cycles.front();
    if (a.quick) {
        o.cycles = a.cycles.empty() ? 8 : o.cycles;
        o.transient = 3;
    }
    if (a.transient >= 0) o.transient = a.transient;
    o.replicas = a.fid.replicas;
    o.md_dir = a.fid.md_dir;
    o.log = log;
    const auto r = validation::bench_errors(o);
    fmt::print("{}", validation::format_bench_errors(r, o));
    if (!a.json_path.empty()) write_json(a, validation::errors_json(r, o), "errors");
    return r.pass() ? 0 : 1;
}

// The Gamma ramp of each scene given (default: both quasi-2D pattern scenes), one after the other.
int run_patterns_ramp(const BenchArgs& a, const std::function<void(const std::string&)>& log) {
    validation::PatternRampOptions o;
    o.log = log;
    for (const auto& kv : a.sets) o.overrides.push_back(parse_override(kv));
    if (a.quick) {
        o.gamma_low = 2.6;
        o.gamma_high = 3.0;
        o.step = 0.2;
        o.wait = 2;
        o.average = 4;
    }
    if (!a.ramp.empty()) {
        o.gamma_low = a.ramp[0];
        o.gamma_high = a.ramp[1];
        o.step = a.ramp[2];
    }
    if (!a.ramp_cycles.empty()) {
        o.wait = a.ramp_cycles[0];
        o.average = a.ramp_cycles[1];
    }
    const std::vector<std::string> scenes =
        a.cases.empty() ? std::vector<std::string>{"pattern-quasi2d-frictional", "pattern-quasi2d-frictionless"} : a.cases;
    for (const auto& sc : scenes) {
        o.scene = sc;
        fmt::print("{}\n", validation::format_pattern_ramp(validation::pattern_ramp(o)));
    }
    return 0;
}

int run_bench(const BenchArgs& a) {
    auto log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    check_bench_options(a);
    if (a.what == "fidelity") {
        const auto r = run_fidelity(a.fid, a.cases, a.sets, a.cycles, a.transient, a.quick, log);
        fmt::print("{}", validation::format_bench_fidelity(r));
        if (!a.json_path.empty()) write_json(a, validation::fidelity_json(r), "fidelity");
        return 0;
    }
    if (a.what == "errors") return run_errors(a, log);
    if (a.what == "md" || a.what == "all") {
        validation::MdBenchOptions o;
        o.cases = a.cases; // 'all': the same names are the accuracy benchmark's scenes
        o.quick = a.quick;
        o.log = log;
        fmt::print("{}\n", validation::format_bench_md(validation::bench_md(o)));
    }
    std::vector<validation::ContinuumBenchRow> continuum_rows;
    if (a.what == "continuum" || a.what == "all") {
        const validation::ContinuumBenchOptions co = continuum_options(a, log);
        continuum_rows = validation::bench_continuum(co);
        fmt::print("{}\n", validation::format_bench_continuum(continuum_rows));
        if (a.what == "continuum" && !a.json_path.empty()) write_json(a, validation::continuum_bench_json(continuum_rows, co), "continuum");
    }
    if (a.what == "md-error") fmt::print("{}", validation::format_bench_md_error(validation::bench_md_error(md_error_options(a, log))));
    // 'all' has just measured the continuum: the accuracy table uses those rows (every backend and tolerance).
    if (a.what == "accuracy" || a.what == "all") run_accuracy(a, a.what == "all" ? &continuum_rows : nullptr, log);
    if (a.what == "md-stress") return run_md_stress(a, log);
    if (a.what == "continuum-stress") return run_continuum_stress(a, log);
    if (a.what == "patterns-ramp") return run_patterns_ramp(a, log);
    return 0;
}

} // namespace

Runner add_bench_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("bench", "Benchmarks: MD collision rates and memory; continuum run time against error; MD "
                                            "statistical error against cycles (md-error); the cost of each engine at equal "
                                            "accuracy (accuracy); every continuum model against the MD (fidelity); the MD's "
                                            "error bars, two independent ensembles against each other (errors); the "
                                            "stability sweeps (md-stress, continuum-stress)");
    auto a = std::make_shared<BenchArgs>();
    add_bench_options(cmd, *a);
    return [a]() -> int { return run_bench(*a); };
}

} // namespace granshock::cli
