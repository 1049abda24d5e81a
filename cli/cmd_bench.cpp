// granshock bench: the benchmarks. MD: collisions per second, microseconds per collision and bytes per
// particle on the cases. Continuum: run time per cycle against the error of nu and T, for each
// backend over a ladder of grids and tolerances. Also the continuum stability sweep.
#include <cstdio>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "validation/bench_continuum.hpp"
#include "validation/bench_md.hpp"
#include "validation/stress_md.hpp"

namespace granshock::cli {

Runner add_bench_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("bench", "Benchmarks: MD collision rates and memory; continuum run time against error; "
                                            "the stability sweeps (md-stress, continuum-stress)");
    auto what = std::make_shared<std::string>("all");
    auto quick = std::make_shared<bool>(false);
    auto cases = std::make_shared<std::vector<std::string>>();
    cmd->add_option("what", *what, "md, continuum, md-stress, continuum-stress or all (the benchmarks, not the sweeps)")
        ->check(CLI::IsMember({"md", "continuum", "md-stress", "continuum-stress", "all"}))
        ->capture_default_str();
    cmd->add_flag("--quick", *quick, "Short measurements (smoke test)");
    cmd->add_option("--case", *cases, "MD cases to run (shock-frictional, shock-frictionless, layer-181390, layer-181390-frictionless, "
                                      "cube-4000, cube-171500); default all");
    return [what, quick, cases]() -> int {
        auto log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
        if (*what == "md" || *what == "all") {
            validation::MdBenchOptions o;
            o.cases = *cases;
            o.quick = *quick;
            o.log = log;
            fmt::print("{}\n", validation::format_bench_md(validation::bench_md(o)));
        }
        if (*what == "continuum" || *what == "all") {
            validation::ContinuumBenchOptions o;
            if (*quick) {
                o.cells = {100, 200};
                o.rtols = {1e-3};
                o.reference_cells = 400;
                o.transient_cycles = 1;
                o.cycles = 1;
            }
            o.log = log;
            fmt::print("{}\n", validation::format_bench_continuum(validation::bench_continuum(o)));
        }
        if (*what == "md-stress") {
            validation::MdStressOptions o;
            o.quick = *quick;
            o.both_tc = !*quick; // the full sweep shows each case with and without the TC safety net
            o.log = log;
            const auto res = validation::stress_md(o);
            fmt::print("{}\n", validation::format_stress_md(res));
            for (const auto& r : res)
                if (!r.ok && r.tc > 0) return 1; // with the safety net on, every case must pass
        }
        if (*what == "continuum-stress") {
            validation::StressOptions o;
            o.log = log;
            const auto res = validation::stress_continuum(o);
            fmt::print("{}\n", validation::format_stress_continuum(res));
            for (const auto& r : res)
                if (!r.ok) return 1;
        }
        return 0;
    };
}

} // namespace granshock::cli
