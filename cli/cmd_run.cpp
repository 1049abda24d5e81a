// granshock run: the main job. MD and continuum, frictionless and frictional, side by side in a report.
#include <fmt/format.h>

#include "cli/commands.hpp"
#include "shock/scene.hpp"

namespace granshock::cli {

Runner add_run_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("run", "The main job: run the default shock scenes (or the given ones) by MD and by "
                                          "the continuum and write a side-by-side report");
    auto scenes = std::make_shared<std::vector<std::string>>();
    auto dir = std::make_shared<std::string>("granshock-report");
    auto quick = std::make_shared<bool>(false);
    auto force = std::make_shared<bool>(false);
    cmd->add_option("scenes", *scenes, "Scenes (files or embedded names); default: the embedded shock scenes");
    cmd->add_option("-o,--report", *dir, "Report directory")->capture_default_str();
    cmd->add_flag("--quick", *quick, "One-minute smoke version");
    cmd->add_flag("--force", *force, "Overwrite an existing report directory");
    return [scenes, dir]() -> int {
        std::vector<std::string> names = *scenes;
        if (names.empty()) names = embedded_scene_names();
        for (const auto& n : names) {
            Scene s = load_scene(n);
            fmt::print("scene {}: N = {}, Gamma = {}, f* = {}, valid\n", s.name, s.grains, s.drive.gamma, s.drive.fstar);
        }
        fmt::print(stderr, "granshock run: not built yet: the MD engine (issue 3), the continuum solver (issue 4) and "
                           "the report (issue 5); no report written\n");
        return 1;
    };
}

} // namespace granshock::cli
