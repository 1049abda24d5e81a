// granshock run: the main job, planned by validation/main_job.hpp (which engine runs make the report),
// run here as child processes a few at a time, then reported side by side.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/jobs.hpp"
#include "shock/errors.hpp"
#include "shock/scene.hpp"
#include "validation/bench_accuracy.hpp"
#include "validation/main_job.hpp"
#include "validation/report.hpp"

namespace granshock::cli {

namespace fs = std::filesystem;

namespace {

struct RunArgs {
    std::vector<std::string> scenes;
    std::vector<std::string> sets;
    std::string dir = "granshock-report";
    bool quick = false, force = false, no_benchmark = false;
    int jobs = 2;
};

// The job's own command line and every engine run's, as the report's "Reproduce" block shows them.
std::vector<std::string> run_commands(const RunArgs& a, const validation::MainJobPlan& plan) {
    std::vector<std::string> w = {"granshock", "run"};
    w.insert(w.end(), a.scenes.begin(), a.scenes.end());
    for (const auto& s : a.sets) w.insert(w.end(), {"--set", s});
    w.insert(w.end(), {"-o", a.dir, "-j", std::to_string(a.jobs)});
    if (a.quick) w.push_back("--quick");
    if (a.no_benchmark) w.push_back("--no-benchmark");
    if (a.force) w.push_back("--force");
    std::vector<std::string> out = {validation::shell_command_line(w)};
    for (const auto& r : plan.runs) {
        std::vector<std::string> e = {"granshock"};
        const auto args = validation::engine_run_args(r);
        e.insert(e.end(), args.begin(), args.end());
        out.push_back(validation::shell_command_line(e));
    }
    return out;
}

// Runs the plan's engine runs, `jobs` at a time, printing a line per finished run. A failed report run
// stops the job; a failed coarse benchmark grid is only left out of the figure (returned).
std::vector<std::string> run_plan(const validation::MainJobPlan& plan, int jobs_at_once, const fs::path& profiles) {
    std::vector<Job> jobs;
    for (const auto& r : plan.runs) {
        Job j;
        j.label = r.label;
        j.args = validation::engine_run_args(r);
        j.log = r.log;
        jobs.push_back(j);
    }
    fmt::print("granshock run: {} engine runs, {} at a time; profiles in {}\n", jobs.size(), jobs_at_once, profiles.string());
    std::fflush(stdout);
    bool failed = false;
    std::vector<std::string> failed_points;
    run_jobs(jobs, jobs_at_once, [&](const Job& j) {
        fmt::print("  {:<62} {} in {:.1f} s\n", j.label, j.exit_code == 0 ? "done" : "FAILED", j.wall_seconds);
        if (j.exit_code != 0) {
            fmt::print("{}", log_tail(j.log, 5));
            const auto it = std::find_if(plan.runs.begin(), plan.runs.end(), [&](const auto& r) { return r.log == j.log; });
            if (it != plan.runs.end() && it->benchmark_only) failed_points.push_back(it->path);
            else failed = true;
        }
        std::fflush(stdout);
    });
    if (failed) throw std::runtime_error(fmt::format("some engine runs failed (logs in {}); no report written", profiles.string()));
    return failed_points;
}

// The run-time-against-error points of the report; without them the report is still complete, and says why.
nlohmann::json benchmark_points(validation::MainJobPlan& plan, const std::vector<std::string>& failed_points) {
    auto& bc = plan.bench_continuum;
    for (auto& b : bc)
        b.paths.erase(std::remove_if(b.paths.begin(), b.paths.end(), [&](const std::string& p) {
                          return std::find(failed_points.begin(), failed_points.end(), p) != failed_points.end();
                      }),
                      b.paths.end());
    bc.erase(std::remove_if(bc.begin(), bc.end(), [](const auto& b) { return b.paths.size() < 2; }), bc.end());
    for (const auto& p : failed_points) fmt::print("  note: benchmark grid {} failed; left out of the figure\n", p);
    try {
        return validation::main_job_benchmark(plan.bench_md, bc);
    } catch (const std::exception& e) {
        fmt::print("  note: no run-time-against-error figure: {}\n", e.what());
        return nullptr;
    }
}

} // namespace

Runner add_run_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("run", "The main job: run the default shock scenes (or the given ones) by MD and by "
                                          "the continuum and write a side-by-side report");
    auto a = std::make_shared<RunArgs>();
    cmd->add_option("scenes", a->scenes, "Scenes (files or embedded names); default: the embedded shock scenes");
    cmd->add_option("--set", a->sets, "Override a scene key in every scene (repeatable)")->type_name("KEY=VALUE");
    cmd->add_option("-o,--report", a->dir, "Report directory")->capture_default_str();
    cmd->add_flag("--quick", a->quick, "One-minute smoke version (few cycles, coarse grid)");
    cmd->add_flag("--force", a->force, "Replace an existing report directory");
    cmd->add_flag("--no-benchmark", a->no_benchmark, "Skip the coarser continuum grids of the run-time-against-error figure");
    cmd->add_option("-j,--jobs", a->jobs, "Engine runs at a time")->capture_default_str()->check(CLI::Range(1, 64));
    return [a]() -> int {
        if (fs::exists(a->dir) && !a->force)
            throw InputError(fmt::format("{}: exists; refusing to replace the report (use --force)", a->dir));
        const fs::path profiles = fs::path(a->dir) / "profiles";
        validation::MainJobOptions mo;
        mo.scenes = a->scenes;
        mo.sets = a->sets;
        mo.profiles_dir = profiles.string();
        mo.quick = a->quick;
        mo.benchmark = !a->no_benchmark;
        validation::MainJobPlan plan = validation::plan_main_job(mo); // every scene checked before any run
        fs::create_directories(profiles);

        const std::vector<std::string> failed_points = run_plan(plan, a->jobs, profiles);
        validation::ReportOptions opt;
        opt.force = true; // the directory is ours: checked above
        if (!a->no_benchmark) opt.benchmark = benchmark_points(plan, failed_points);
        opt.commands = run_commands(*a, plan);
        const auto res = validation::write_report(plan.inputs, a->dir, opt);
        for (const auto& w : res.warnings) fmt::print("  note: {}\n", w);
        fmt::print("report: {}\n", fs::absolute(res.index_html).string());
        fmt::print("metrics: {}\n", fs::absolute(res.metrics_json).string());
        return 0;
    };
}

} // namespace granshock::cli
