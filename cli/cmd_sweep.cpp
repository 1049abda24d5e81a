// granshock sweep: a parameter study. The plan (validation/sweep.hpp) names every point and its engine
// runs, checked whole before anything runs; the runs go as child processes a few at a time
// (cli/jobs.hpp), skipping those an earlier invocation finished; then the table (validation/sweep_table.hpp)
// and its page (validation/sweep_report.hpp). --snakefile writes the same runs as a Snakemake workflow
// instead, and --collect makes the table and page from runs already there.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/jobs.hpp"
#include "shock/errors.hpp"
#include "shock/output_file.hpp"
#include "shock/profile_io.hpp"
#include "shock/scene.hpp"
#include "validation/sweep.hpp"
#include "validation/sweep_report.hpp"
#include "validation/sweep_snakefile.hpp"
#include "validation/sweep_table.hpp"

namespace granshock::cli {

namespace fs = std::filesystem;
using validation::ResumeAction;
using validation::SweepPlan;

namespace {

struct SweepArgs {
    std::vector<std::string> scenes, vary, sets;
    std::vector<std::string> engines = {"md", "continuum"};
    bool zip = false, force = false, collect = false, no_report = false, quiet = false;
    int jobs = 2, replicas = 1;
    std::string dir, json, snakefile;
};

// The record of the sweep in its directory: its identity and the options that made it.
const char* const kPlanFile = "sweep-plan.json";

std::string read_small_text(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

// A scene given as a file becomes its absolute path, so the runs (and a Snakefile) find it from anywhere.
std::vector<std::string> absolute_scenes(const std::vector<std::string>& scenes) {
    std::vector<std::string> out;
    for (const auto& s : scenes) {
        std::error_code ec;
        out.push_back(fs::is_regular_file(s, ec) ? fs::absolute(s).lexically_normal().string() : s);
    }
    return out;
}

// Refuses a directory that holds anything but this sweep (unless --force): a file, another sweep's
// record, or files without a record (not a sweep's directory at all). A --collect reads a directory a
// workflow filled, which has no record yet.
void check_sweep_dir(const SweepPlan& plan, const SweepArgs& a) {
    const fs::path d(a.dir);
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(d, ec);
    if (!fs::exists(st)) return;
    if (!fs::is_directory(st)) throw InputError(fmt::format("{}: exists and is not a directory", a.dir));
    const fs::path rec = d / kPlanFile;
    if (fs::exists(rec, ec)) {
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(read_small_text(rec));
        } catch (const nlohmann::json::exception&) {
            if (!a.force) throw InputError(fmt::format("{}: unreadable; refusing to run a sweep here (use --force)", rec.string()));
            return;
        }
        const std::string id = j.value("identity", std::string());
        if (id != plan.identity && !a.force)
            throw InputError(fmt::format("{} holds another sweep (other scenes, varied keys, --set, engines, --zip or "
                                         "--replicas); use another directory, or --force to run this sweep there",
                                         a.dir));
        return;
    }
    if (a.collect || a.force) return;
    // Without a record, a directory is this sweep's when it holds nothing but this sweep's points (a
    // workflow that the Snakefile started and that has not reached its last step).
    std::set<std::string> ours = {"sweep.csv", "sweep.json", "report"};
    for (const auto& p : plan.points) ours.insert(p.label);
    for (const auto& e : fs::directory_iterator(d, ec))
        if (!ours.count(e.path().filename().string()))
            throw InputError(fmt::format("{}: not empty and not a sweep's directory (no {}, and {} is none of this sweep's "
                                         "points); use another directory, or --force",
                                         a.dir, kPlanFile, e.path().filename().string()));
}

std::optional<validation::ExistingProfile> existing_profile(const fs::path& path) {
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(path, ec))) return std::nullopt;
    validation::ExistingProfile e;
    try {
        const Profile p = read_profile(path.string());
        e.readable = true;
        e.engine = p.engine;
        e.effective_scene = p.scene;
    } catch (const std::exception&) {
        e.readable = false;
    }
    return e;
}

void write_text(const fs::path& path, const std::string& text) { write_json_file(path.string(), true, text); }

// The table, its CSV, the record and (unless --no-report) the page; --json FILE gets the table too.
void write_outputs(const SweepArgs& a, const nlohmann::ordered_json& table) {
    const fs::path d(a.dir);
    write_text(d / "sweep.json", table.dump(1) + "\n");
    write_text(d / "sweep.csv", validation::sweep_table_csv(table));
    fmt::print("table: {}\n", fs::absolute(d / "sweep.csv").string());
    if (!a.json.empty()) write_json_file(a.json, a.force, table.dump(1) + "\n");
    if (!a.no_report) fmt::print("report: {}\n", fs::absolute(validation::write_sweep_report(table, a.dir)).string());
}

void write_record(const SweepPlan& plan, const SweepArgs& a) {
    nlohmann::ordered_json j;
    j["format"] = "granshock-sweep-plan";
    j["format_version"] = 1;
    j["identity"] = plan.identity;
    j["spec"] = validation::sweep_spec_json(plan.spec);
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const auto& p : plan.points) {
        nlohmann::ordered_json o = nlohmann::ordered_json::object();
        for (const auto& [k, v] : p.overrides) o[k] = v;
        pts.push_back({{"label", p.label}, {"scene", p.scene}, {"overrides", o}});
    }
    j["points"] = pts;
    write_text(fs::path(a.dir) / kPlanFile, j.dump(1) + "\n");
}

int export_snakefile(const SweepPlan& plan, const SweepArgs& a) {
    const fs::path wf = fs::path(a.snakefile) / "Snakefile";
    std::error_code ec;
    if (!fs::is_directory(a.snakefile, ec)) fs::create_directories(a.snakefile, ec);
    if (ec || !fs::is_directory(a.snakefile))
        throw InputError(fmt::format("--snakefile {}: cannot create the directory: {}", a.snakefile, ec.message()));
    const std::string text =
        validation::sweep_snakefile(plan, self_executable(), fs::absolute(a.dir).lexically_normal().string());
    write_json_file(wf.string(), a.force, text);
    fmt::print("granshock sweep: {} points, {} engine runs as a Snakemake workflow: {}\n"
               "run it with: snakemake -s {} -j N   (or --profile PROFILE for a cluster)\n",
               plan.points.size(), plan.runs.size(), fs::absolute(wf).string(), fs::absolute(wf).string());
    return 0;
}

} // namespace

Runner add_sweep_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("sweep", "A parameter study: run scenes over the product (or --zip pairs) of varied "
                                            "scene keys, by MD and/or continuum, and tabulate the shock diagnostics");
    auto a = std::make_shared<SweepArgs>();
    cmd->add_option("scenes", a->scenes, "Scenes (files or embedded names)")->required();
    cmd->add_option("--vary", a->vary, "A varied key: KEY=V1,V2,... or KEY=START:STOP:STEP (STOP included; repeatable)")
        ->type_name("KEY=VALUES")->required();
    cmd->add_flag("--zip", a->zip, "Pair the i-th values of every --vary (equal lengths) instead of their product");
    cmd->add_option("--engines", a->engines, "Engines per point: md, continuum or both")->delimiter(',')->capture_default_str();
    cmd->add_option("--set", a->sets, "Override a scene key at every point (repeatable)")->type_name("KEY=VALUE");
    cmd->add_option("-o,--output", a->dir, "Sweep directory (an existing one of the same sweep is resumed)")->required();
    cmd->add_option("-j,--jobs", a->jobs, "Engine runs at a time")->capture_default_str()->check(CLI::Range(1, 64));
    cmd->add_option("--replicas", a->replicas, "MD replicas per point (merged; under Snakemake: mpiexec -n K)")
        ->capture_default_str()->check(CLI::Range(1, 100000));
    cmd->add_option("--json", a->json, "Also write the table to this JSON file")->type_name("FILE");
    cmd->add_option("--snakefile", a->snakefile, "Write the sweep as a Snakemake workflow, DIR/Snakefile, and run nothing")
        ->type_name("DIR");
    cmd->add_flag("--collect", a->collect, "Run nothing: make the table and report from the runs in the directory "
                                           "(every run must be there; the Snakefile's last step)");
    cmd->add_flag("--no-report", a->no_report, "Write the table only, no report page");
    cmd->add_flag("-q,--quiet", a->quiet, "No line per finished run (failures are still said)");
    cmd->add_flag("--force", a->force, "Use a directory that holds something else (another sweep's record: replaced)");
    return [a]() -> int {
        validation::SweepSpec spec;
        spec.scenes = absolute_scenes(a->scenes);
        spec.vary = a->vary;
        spec.zip = a->zip;
        spec.engines = a->engines;
        spec.sets = a->sets;
        spec.replicas = a->replicas;
        if (a->collect && !a->snakefile.empty()) throw InputError("--collect and --snakefile: give one or the other");
        const SweepPlan plan = validation::plan_sweep(spec, [](const std::string& s, const SceneOverrides& ov) {
            return load_scene(s, ov);
        });
        check_sweep_dir(plan, *a);
        if (!a->no_report) validation::sweep_report_script(); // a missing script is found now, not after the runs
        if (!a->snakefile.empty()) return export_snakefile(plan, *a);
        if (!a->json.empty()) check_output_path(a->json, a->force);

        // What the directory already holds, run by run.
        const fs::path d(a->dir);
        std::vector<Job> jobs;
        std::size_t kept = 0;
        std::string stale;
        for (const auto& r : plan.runs) {
            const auto dec = validation::decide_resume(plan, r, existing_profile(d / r.path));
            if (dec.action == ResumeAction::keep) {
                ++kept;
                continue;
            }
            if (a->collect) {
                stale += fmt::format("\n  {}: {}", (d / r.path).string(), dec.reason);
                continue;
            }
            Job j;
            j.label = fmt::format("{} {}", plan.points[r.point].label, r.engine);
            j.args = validation::sweep_run_args(plan, r, a->dir);
            j.log = (d / r.log).string();
            jobs.push_back(std::move(j));
        }
        if (a->collect) {
            if (!stale.empty())
                throw InputError(fmt::format("--collect: {} of the sweep's runs are not in {}:{}", plan.runs.size() - kept,
                                             a->dir, stale));
        } else {
            std::error_code ec;
            fs::create_directories(d, ec);
            if (ec) throw InputError(fmt::format("cannot create the sweep directory {}: {}", a->dir, ec.message()));
            for (const auto& p : plan.points) {
                fs::create_directories(d / p.label, ec);
                if (ec) throw InputError(fmt::format("cannot create {}: {}", (d / p.label).string(), ec.message()));
            }
        }
        write_record(plan, *a);
        if (!a->collect) {
            fmt::print("granshock sweep: {} points, {} engine runs ({} done earlier), {} at a time; in {}\n", plan.points.size(),
                       plan.runs.size(), kept, a->jobs, a->dir);
            std::fflush(stdout);
            std::size_t failed = 0;
            run_jobs(jobs, a->jobs, [&](const Job& j) {
                if (!a->quiet || j.exit_code != 0)
                    fmt::print("  {:<62} {} in {:.1f} s\n", j.label, j.exit_code == 0 ? "done" : "FAILED", j.wall_seconds);
                if (j.exit_code != 0) {
                    ++failed;
                    fmt::print("{}", log_tail(j.log, 5));
                }
                std::fflush(stdout);
            });
            if (failed > 0)
                throw std::runtime_error(fmt::format("{} of {} engine runs failed (logs beside their profiles in {}); no table "
                                                     "written; the same command runs them again and keeps the rest",
                                                     failed, jobs.size(), a->dir));
        }
        write_outputs(*a, validation::sweep_table(plan, a->dir));
        return 0;
    };
}

} // namespace granshock::cli
