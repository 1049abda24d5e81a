#pragma once
// The granshock subcommands. Each registers itself on the CLI11 app and returns the function that runs
// it after parsing; errors travel as exceptions (InputError: exit 2, anything else: exit 1).
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "shock/run_control.hpp"

namespace granshock::cli {

using Runner = std::function<int()>;

// Options every scene-reading command shares: the scene, --set overrides, output, --force, --quiet.
struct SceneArgs {
    std::string scene = "shock-frictionless";
    std::vector<std::string> sets;
    std::vector<std::pair<std::string, std::string>> overrides() const;
};
void add_scene_options(CLI::App* cmd, SceneArgs& a, bool scene_required);

struct CommonOutput {
    std::string output;
    bool force = false;
    bool quiet = false;
    std::string json; // --json FILE: the run's statistics, machine-readable (empty: none)
};
// --force, -q and --json of the engine commands.
void add_output_options(CLI::App* cmd, CommonOutput& o);

// --checkpoint-every N and --resume FILE of the MD commands; configure() puts them into a RunControl (the
// checkpoint is the output path with .ckpt appended).
struct CheckpointArgs {
    int every = 0;
    std::string resume;
};
void add_checkpoint_options(CLI::App* cmd, CheckpointArgs& c, const std::string& resume_help);
void configure_checkpoints(const CheckpointArgs& c, const std::string& output, RunControl& rc);

// Writes `doc` to `path` atomically (the path was checked before the work, with the same force).
void write_json_file(const std::string& path, bool force, const std::string& text);

Runner add_scene_command(CLI::App& app);
Runner add_md_command(CLI::App& app);
Runner add_patterns_command(CLI::App& app);
Runner add_continuum_command(CLI::App& app);
Runner add_run_command(CLI::App& app);
Runner add_compare_command(CLI::App& app);
Runner add_check_command(CLI::App& app);
Runner add_bench_command(CLI::App& app);
Runner add_sweep_command(CLI::App& app);

} // namespace granshock::cli
