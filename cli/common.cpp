#include "cli/commands.hpp"

#include "shock/output_file.hpp"
#include "shock/run_control.hpp"
#include "shock/scene.hpp"

namespace granshock::cli {

std::vector<std::pair<std::string, std::string>> SceneArgs::overrides() const {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& s : sets) out.push_back(parse_override(s));
    return out;
}

void add_scene_options(CLI::App* cmd, SceneArgs& a, bool scene_required) {
    std::string names;
    for (const auto& n : embedded_scene_names()) names += (names.empty() ? "" : ", ") + n;
    auto* opt = cmd->add_option("scene", a.scene,
                                "Scene: a TOML file, or the name of an embedded scene (" + names + ")");
    if (scene_required) opt->required();
    else opt->capture_default_str();
    cmd->add_option("--set", a.sets, "Override a scene key, e.g. --set drive.gamma=2.5 (repeatable)")
        ->type_name("KEY=VALUE")
        ->allow_extra_args(false);
}

void add_output_options(CLI::App* cmd, CommonOutput& o) {
    cmd->add_flag("--force", o.force, "Overwrite an existing output file");
    cmd->add_flag("-q,--quiet", o.quiet, "No progress bar or progress lines");
    cmd->add_option("--json", o.json, "Also write the run's statistics (the /stats of the profile) to this JSON file")
        ->type_name("FILE");
}

void add_checkpoint_options(CLI::App* cmd, CheckpointArgs& c, const std::string& resume_help) {
    cmd->add_option("--checkpoint-every", c.every, "Write a restart file every N cycles: the output path with .ckpt appended (-o run.h5: run.h5.ckpt)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--resume", c.resume, resume_help)->check(CLI::ExistingFile);
}

void configure_checkpoints(const CheckpointArgs& c, const std::string& output, RunControl& rc) {
    rc.checkpoint_every = c.every;
    rc.checkpoint_path = output + ".ckpt";
    rc.resume_path = c.resume;
}

void write_json_file(const std::string& path, bool force, const std::string& text) {
    AtomicOutput out(path, force);
    write_durably(out, text.data(), text.size());
    out.commit();
}

} // namespace granshock::cli
