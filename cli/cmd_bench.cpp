// granshock bench: benchmarks of run time against error for both engines.
#include <fmt/format.h>

#include "cli/commands.hpp"

namespace granshock::cli {

Runner add_bench_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("bench", "Benchmarks: MD collision rates, continuum run time against error");
    auto what = std::make_shared<std::string>("all");
    cmd->add_option("what", *what, "md, continuum or all")->check(CLI::IsMember({"md", "continuum", "all"}))->capture_default_str();
    return [what]() -> int {
        fmt::print(stderr, "granshock bench {}: the benchmarks are not built yet (issues 3, 4, 5)\n", *what);
        return 1;
    };
}

} // namespace granshock::cli
