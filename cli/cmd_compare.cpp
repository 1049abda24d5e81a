// granshock compare: the side-by-side report for any set of profile files.
#include <fmt/format.h>

#include "cli/commands.hpp"
#include "shock/profile_io.hpp"

namespace granshock::cli {

Runner add_compare_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("compare", "Compare profile files side by side and write a report");
    auto files = std::make_shared<std::vector<std::string>>();
    auto dir = std::make_shared<std::string>();
    cmd->add_option("files", *files, "Profile files (HDF5)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--report", *dir, "Report directory")->required();
    return [files]() -> int {
        for (const auto& f : *files) read_profile(f); // every input must be a readable profile file
        fmt::print(stderr, "granshock compare: the report is not built yet (issue 5); nothing written\n");
        return 1;
    };
}

} // namespace granshock::cli
