#pragma once
// What `granshock md`, `continuum` and `patterns` share: read the scene, refuse a bad output path before
// any work is done, run the engine with a progress bar, stamp the profile with the scene and version,
// write it atomically (rank 0 only under MPI), and print the run's statistics block.
#include <cstdint>
#include <functional>
#include <string>

#include "cli/commands.hpp"
#include "shock/profile.hpp"
#include "shock/run_control.hpp"
#include "shock/scene.hpp"

namespace granshock::cli {

using Engine = std::function<Profile(const Scene&, const RunControl&)>;

// What the run writes: by default the profile file (shock/profile_io.hpp). `expected_bytes` is what the
// output's filesystem must have free before the run starts; `write` writes the file atomically.
struct OutputFormat {
    std::function<std::uint64_t(const Scene&)> expected_bytes;
    std::function<void(const Profile&, const std::string& path, bool force)> write;
};

int run_engine(const std::string& label, const SceneArgs& args, const CommonOutput& out, const Engine& engine,
               const std::function<void(RunControl&)>& configure = {}, const OutputFormat& format = {});

// The run's statistics as JSON (--json): engine, scene, output, every /stats value (NaN as null).
std::string stats_json(const Profile& p, const Scene& scene, const std::string& output);

// Print a profile's /stats as an aligned block (the statistics every run ends with).
void print_stats(const Profile& p);

} // namespace granshock::cli
