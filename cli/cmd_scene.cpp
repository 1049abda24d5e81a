// granshock scene: validate a scene and print the effective one, every default filled in. Given a
// profile file or a pattern file (.h5), prints the scene stored in it, re-validated.
#include <cstdio>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "shock/pattern_file.hpp"
#include "shock/profile_io.hpp"
#include "shock/scene.hpp"

namespace granshock::cli {

Runner add_scene_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("scene", "Validate a scene (TOML file, embedded name, or a profile or pattern file) and print "
                                            "the effective scene with every default filled in");
    auto a = std::make_shared<SceneArgs>();
    auto list = std::make_shared<bool>(false);
    add_scene_options(cmd, *a, false);
    cmd->add_flag("--list", *list, "List the embedded scenes");
    auto keys = std::make_shared<bool>(false);
    cmd->add_flag("--keys-markdown", *keys, "Print the reference of every scene key as Markdown (docs/scene-keys.md)");
    return [a, list, keys]() {
        if (*keys) {
            fmt::print("{}", scene_keys_markdown());
            return 0;
        }
        if (*list) {
            for (const auto& n : embedded_scene_names()) fmt::print("{}\n", n);
            return 0;
        }
        const std::string& s = a->scene;
        if (s.size() > 3 && s.compare(s.size() - 3, 3, ".h5") == 0 && is_pattern_file(s)) {
            const PatternFile f = read_pattern_file(s);
            Scene sc = parse_scene(f.scene, s + ":scene", a->overrides());
            fmt::print("# scene stored in {} (pattern file, granshock {})\n{}", s, f.granshock_version, effective_toml(sc));
            return 0;
        }
        if (s.size() > 3 && s.compare(s.size() - 3, 3, ".h5") == 0) {
            Profile p = read_profile(s);
            Scene sc = parse_scene(p.scene, s + ":scene", a->overrides());
            fmt::print("# scene stored in {} (engine {}, granshock {})\n{}", s, p.engine, p.granshock_version,
                       effective_toml(sc));
            return 0;
        }
        Scene sc = load_scene(s, a->overrides());
        fmt::print("{}", effective_toml(sc));
        return 0;
    };
}

} // namespace granshock::cli
