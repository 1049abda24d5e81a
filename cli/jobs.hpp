#pragma once
// Runs granshock subcommands as child processes, a few at a time. The main job uses it to put both
// cores to work (the MD engine is single-threaded by design: replicas, not threads, are its parallelism),
// and a child that fails cannot take the others down with it. Each child's output goes to a log file.
#include <functional>
#include <string>
#include <vector>

namespace granshock::cli {

struct Job {
    std::string label;
    std::vector<std::string> args; // arguments after the executable
    std::string log;               // stdout+stderr of the child
    int exit_code = -1;
    double wall_seconds = 0;
};

// The path of the running granshock executable.
std::string self_executable();

// Runs every job, at most `parallel` at once; fills exit_code and wall_seconds. `on_done` is told of each
// finished job (for progress lines).
void run_jobs(std::vector<Job>& jobs, int parallel, const std::function<void(const Job&)>& on_done);

// The last `lines` lines of a job's log, each indented, for the line that says it failed.
std::string log_tail(const std::string& path, std::size_t lines);

} // namespace granshock::cli
