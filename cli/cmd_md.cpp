// granshock md: simulate a scene with the event-driven MD engine and write its profile file.
#include <cstdlib>

#include "cli/commands.hpp"
#include "cli/engine_run.hpp"
#include "md/simulation.hpp"

namespace granshock::cli {

Runner add_md_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("md", "Simulate a scene with the event-driven MD engine and write its profile file "
                                         "(under mpiexec -n K: K independent replicas merged into one file)");
    auto a = std::make_shared<SceneArgs>();
    auto o = std::make_shared<CommonOutput>();
    auto ck = std::make_shared<CheckpointArgs>();
    auto replicas = std::make_shared<int>(1);
    add_scene_options(cmd, *a, true);
    cmd->add_option("-o,--output", o->output, "Profile file to write (HDF5)")->required();
    add_output_options(cmd, *o);
    add_checkpoint_options(cmd, *ck, "Continue from a restart file");
    cmd->add_option("--replicas", *replicas,
                    "Run K independent replicas one after another and merge them, as mpiexec -n K does in parallel "
                    "(K >= 4 gives error bars that include the spread between runs)")
        ->check(CLI::Range(1, 100000));
    return [a, o, ck, replicas]() -> int {
        const int K = *replicas;
        if (K > 1) {
            if (ck->every > 0 || !ck->resume.empty())
                throw InputError("--replicas runs replicas one after another and does not checkpoint; use mpiexec -n K "
                                 "for replicas with --checkpoint-every or --resume");
            for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
                if (const char* n = std::getenv(var); n && std::atoi(n) > 1)
                    throw InputError("--replicas under mpiexec: every rank already runs a replica; use one or the other");
        }
        const Engine engine = K > 1 ? Engine([K](const Scene& s, const RunControl& rc) {
            return md::simulate_replicas(s, rc, 0, K);
        })
                                    : Engine(md::simulate);
        return run_engine("md", *a, *o, engine, [&](RunControl& rc) { configure_checkpoints(*ck, o->output, rc); });
    };
}

} // namespace granshock::cli
