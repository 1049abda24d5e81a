// granshock md: simulate a scene with the event-driven MD engine and write its profile file.
#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "shock/output_file.hpp"
#include "shock/scene.hpp"

namespace granshock::cli {

Runner add_md_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("md", "Simulate a scene with the event-driven MD engine and write its profile file");
    auto a = std::make_shared<SceneArgs>();
    auto o = std::make_shared<CommonOutput>();
    add_scene_options(cmd, *a, true);
    cmd->add_option("-o,--output", o->output, "Profile file to write (HDF5)")->required();
    cmd->add_flag("--force", o->force, "Overwrite an existing output file");
    cmd->add_flag("-q,--quiet", o->quiet, "No progress bar");
    return [a, o]() -> int {
        Scene s = load_scene(a->scene, a->overrides());
        check_output_path(o->output, o->force);
        fmt::print(stderr, "granshock md: the MD engine is not built yet (issue 3); nothing written\n");
        return 1;
    };
}

} // namespace granshock::cli
