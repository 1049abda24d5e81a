#include "validation/sweep_snakefile.hpp"

#include <fmt/format.h>

namespace granshock::validation {

namespace {

// A Python string literal of `s`, with the braces doubled: Snakemake formats every shell command with
// str.format, and a literal brace in an argument must not be taken for a placeholder.
std::string shell_literal(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '\\' || c == '"') out += '\\';
        if (c == '{' || c == '}') out += c;
        if (c == '\n') {
            out += "\\n";
            continue;
        }
        out += c;
    }
    return out + "\"";
}

std::string python_literal(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '\\' || c == '"') out += '\\';
        out += c == '\n' ? std::string("\\n") : std::string(1, c);
    }
    return out + "\"";
}

std::string command_line(const std::vector<std::string>& words) {
    std::string out;
    for (const auto& w : words) {
        if (!out.empty()) out += ' '; // appended apart: `" " + word` trips GCC 12's -Wrestrict false positive
        out += shell_quote(w);
    }
    return out;
}

} // namespace

std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string sweep_snakefile(const SweepPlan& plan, const std::string& exe, const std::string& out) {
    const std::string dir = out.empty() || out.back() == '/' ? out : out + "/";
    std::string s;
    s += fmt::format("# A granshock sweep as a Snakemake workflow, written by granshock {} (granshock sweep --snakefile):\n"
                     "# {} points, {} engine runs, one rule each; the table and report (sweep.csv, sweep.json, report/) are\n"
                     "# the final target, made by `granshock sweep --collect`. Run it with\n"
                     "#   snakemake -s THIS_FILE -j N                 (locally), or\n"
                     "#   snakemake -s THIS_FILE --profile PROFILE    (with a cluster scheduler's profile).\n"
                     "# The MD's replicas run as mpiexec ranks, the rule's threads.\n\n",
                     GRANSHOCK_VERSION, plan.points.size(), plan.runs.size());
    s += "rule all:\n    input:\n        " + python_literal(dir + "sweep.csv") + ",\n\n";
    // Under mpiexec every rank is a replica: the MD rules' runs have no --replicas.
    SweepPlan ranks = plan;
    ranks.spec.replicas = 1;
    for (std::size_t i = 0; i < plan.runs.size(); ++i) {
        const SweepRun& r = plan.runs[i];
        const bool mpi = r.engine == "md" && plan.spec.replicas > 1;
        std::vector<std::string> args = {exe};
        for (const auto& a : sweep_run_args(mpi ? ranks : plan, r, dir)) args.push_back(a);
        std::string cmd = command_line(args);
        if (mpi) cmd = fmt::format("mpiexec -n {} {}", plan.spec.replicas, cmd);
        s += fmt::format("# {}, {}\nrule run_{}:\n", plan.points[r.point].label, r.engine, i);
        s += "    output:\n        " + python_literal(dir + r.path) + ",\n";
        s += "    log:\n        " + python_literal(dir + r.log) + ",\n";
        s += fmt::format("    threads: {}\n", mpi ? plan.spec.replicas : 1);
        s += "    shell:\n        " + shell_literal(cmd + " > " + shell_quote(dir + r.log) + " 2>&1") + "\n\n";
    }
    std::vector<std::string> collect = sweep_command(plan.spec, out);
    collect.front() = exe;
    collect.push_back("--collect");
    s += "rule collect:\n    input:\n";
    for (const auto& r : plan.runs) s += "        " + python_literal(dir + r.path) + ",\n";
    s += "    output:\n        " + python_literal(dir + "sweep.csv") + ",\n        " + python_literal(dir + "sweep.json") + ",\n";
    s += "    shell:\n        " + shell_literal(command_line(collect)) + "\n";
    return s;
}

} // namespace granshock::validation
