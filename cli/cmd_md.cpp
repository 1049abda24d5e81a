// granshock md: simulate a scene with the event-driven MD engine and write its profile file.
#include "cli/commands.hpp"
#include "cli/engine_run.hpp"
#include "md/simulation.hpp"

namespace granshock::cli {

Runner add_md_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("md", "Simulate a scene with the event-driven MD engine and write its profile file "
                                         "(under mpiexec -n K: K independent replicas merged into one file)");
    auto a = std::make_shared<SceneArgs>();
    auto o = std::make_shared<CommonOutput>();
    auto every = std::make_shared<int>(0);
    auto resume = std::make_shared<std::string>();
    add_scene_options(cmd, *a, true);
    cmd->add_option("-o,--output", o->output, "Profile file to write (HDF5)")->required();
    cmd->add_flag("--force", o->force, "Overwrite an existing output file");
    cmd->add_flag("-q,--quiet", o->quiet, "No progress bar");
    cmd->add_option("--checkpoint-every", *every, "Write a restart file OUT.ckpt every N cycles")->check(CLI::NonNegativeNumber);
    cmd->add_option("--resume", *resume, "Continue from a restart file")->check(CLI::ExistingFile);
    return [a, o, every, resume]() -> int {
        return run_engine("md", *a, *o, md::simulate, [&](RunControl& rc) {
            rc.checkpoint_every = *every;
            rc.checkpoint_path = o->output + ".ckpt";
            rc.resume_path = *resume;
        });
    };
}

} // namespace granshock::cli
