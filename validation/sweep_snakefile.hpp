#pragma once
// A sweep as a Snakemake workflow (`granshock sweep ... --snakefile DIR`): one rule per engine run, each
// calling the granshock binary with the point's --set overrides (the MD's replicas as `mpiexec -n K`
// ranks, the rule's threads), and the table and report as the final target, made by the same command
// with --collect. A cluster user runs it with the scheduler's Snakemake profile; the workflow's files
// are absolute paths, so it runs from any directory.
#include <string>

#include "validation/sweep.hpp"

namespace granshock::validation {

// The Snakefile's text. `exe`: the granshock binary the rules call; `out`: the sweep directory (absolute).
std::string sweep_snakefile(const SweepPlan& plan, const std::string& exe, const std::string& out);

// `s` quoted for a POSIX shell (single quotes).
std::string shell_quote(const std::string& s);

} // namespace granshock::validation
