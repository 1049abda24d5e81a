#include "cli/engine_run.hpp"

#include <filesystem>
#include <system_error>

#include <mpi.h>

#include <fmt/format.h>

#include "cli/progress.hpp"
#include "shock/errors.hpp"
#include "shock/output_file.hpp"
#include "shock/profile_io.hpp"
#include "validation/json_number.hpp"

namespace granshock::cli {

namespace {
int mpi_rank() {
    int initialized = 0, finalized = 0;
    MPI_Initialized(&initialized);
    MPI_Finalized(&finalized);
    if (!initialized || finalized) return 0;
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    return rank;
}
} // namespace

std::string stats_json(const Profile& p, const Scene& scene, const std::string& output) {
    nlohmann::ordered_json j;
    j["format"] = "granshock-run-statistics";
    j["format_version"] = 1;
    j["granshock_version"] = p.granshock_version;
    j["engine"] = p.engine;
    j["scene"] = scene.name;
    j["output"] = output;
    nlohmann::ordered_json st = nlohmann::ordered_json::object(), tx = nlohmann::ordered_json::object();
    for (const auto& [k, v] : p.stats) st[k] = validation::json_number(v);
    for (const auto& [k, v] : p.stats_text) tx[k] = v;
    j["stats"] = st;
    j["stats_text"] = tx;
    return j.dump(1) + "\n";
}

void print_stats(const Profile& p) {
    std::size_t w = 0;
    for (const auto& [k, v] : p.stats) w = std::max(w, k.size());
    for (const auto& [k, v] : p.stats_text) w = std::max(w, k.size());
    fmt::print("statistics ({}):\n", p.engine);
    for (const auto& [k, v] : p.stats_text) fmt::print("  {:<{}}  {}\n", k, w, v);
    for (const auto& [k, v] : p.stats) fmt::print("  {:<{}}  {:.6g}\n", k, w, v);
}

int run_engine(const std::string& label, const SceneArgs& args, const CommonOutput& out, const Engine& engine,
               const std::function<void(RunControl&)>& configure, const OutputFormat& format) {
    const Scene scene = load_scene(args.scene, args.overrides());
    // Before hours of work, not after: the profile's path, and the checkpoint's when there will be one.
    check_output_path(out.output, out.force, format.expected_bytes ? format.expected_bytes(scene) : expected_profile_bytes(scene));
    if (!out.json.empty()) check_output_path(out.json, out.force);
    ProgressBar bar(label + " " + scene.name, out.quiet);
    RunControl rc = bar.control();
    if (configure) configure(rc);
    // The checkpoint is rewritten every few cycles by design, and a resumed run rewrites the file it read;
    // an older checkpoint of another run is replaced only with --force.
    if (rc.checkpoint_every > 0 && !rc.checkpoint_path.empty()) {
        std::error_code ec;
        const bool resuming_it = !rc.resume_path.empty() && std::filesystem::equivalent(rc.checkpoint_path, rc.resume_path, ec);
        try {
            check_output_path(rc.checkpoint_path, out.force || resuming_it);
        } catch (const InputError& e) {
            const std::string why = e.what();
            if (why.find("use --force") == std::string::npos) throw;
            throw InputError(why + "; it may be an earlier run's checkpoint: continue that run with --resume " +
                             rc.checkpoint_path);
        }
    }
    Profile p = engine(scene, rc);
    bar.finish();
    if (p.scene.empty()) p.scene = effective_toml(scene);
    if (p.scene_source.empty()) p.scene_source = scene.source;
    if (p.granshock_version.empty()) p.granshock_version = GRANSHOCK_VERSION;
    if (mpi_rank() != 0) return 0; // replicas were merged onto rank 0, which writes
    if (format.write) format.write(p, out.output, out.force);
    else write_profile(p, out.output, out.force);
    if (!out.json.empty()) write_json_file(out.json, out.force, stats_json(p, scene, out.output));
    print_stats(p);
    if (auto it = p.stats_text.find("md_error_note"); it != p.stats_text.end()) fmt::print("note: {}\n", it->second);
    fmt::print("wrote {}\n", out.output);
    return 0;
}

} // namespace granshock::cli
