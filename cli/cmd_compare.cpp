// granshock compare: the side-by-side report of `granshock run`, for any set of profile files, from
// either engine, of any scene. Labels and friction groups come from each file unless given.
#include <filesystem>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "shock/errors.hpp"
#include "shock/profile_io.hpp"
#include "shock/scene.hpp"
#include "validation/report.hpp"

namespace granshock::cli {

Runner add_compare_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("compare", "Compare profile files side by side (MD against continuum within each "
                                              "friction group, frictionless against frictional) and write a report");
    auto files = std::make_shared<std::vector<std::string>>();
    auto labels = std::make_shared<std::vector<std::string>>();
    auto dir = std::make_shared<std::string>();
    auto force = std::make_shared<bool>(false);
    cmd->add_option("files", *files, "Profile files (HDF5)")->required();
    cmd->add_option("--label", *labels, "A label per file, in order (default: engine and scene name)");
    cmd->add_option("--report", *dir, "Report directory")->required();
    cmd->add_flag("--force", *force, "Replace an existing report");
    return [files, labels, dir, force]() -> int {
        if (!labels->empty() && labels->size() != files->size())
            throw InputError(fmt::format("--label given {} times for {} files: give one per file or none", labels->size(),
                                         files->size()));
        std::vector<validation::ReportInput> inputs;
        for (std::size_t i = 0; i < files->size(); ++i) {
            std::string label = labels->empty() ? std::string() : (*labels)[i];
            if (label.empty()) {
                // Engine, friction model (continuum) and scene name tell the files of one run apart.
                const Profile p = read_profile((*files)[i]);
                const Scene s = parse_scene(p.scene, (*files)[i] + ":scene");
                label = p.engine == "md" ? fmt::format("MD, {}", s.name)
                                         : fmt::format("continuum ({}), {}", s.continuum.friction, s.name);
            }
            inputs.push_back({(*files)[i], label, "", ""});
        }
        validation::ReportOptions opt;
        opt.force = *force;
        std::vector<std::string> words = {"granshock", "compare"};
        words.insert(words.end(), files->begin(), files->end());
        for (const auto& l : *labels) words.insert(words.end(), {"--label", l});
        words.insert(words.end(), {"--report", *dir});
        if (*force) words.push_back("--force");
        opt.commands = {validation::shell_command_line(words)};
        const auto res = validation::write_report(inputs, *dir, opt);
        for (const auto& w : res.warnings) fmt::print("note: {}\n", w);
        fmt::print("{} comparisons\nreport: {}\nmetrics: {}\n", res.comparisons,
                   std::filesystem::absolute(res.index_html).string(), std::filesystem::absolute(res.metrics_json).string());
        return 0;
    };
}

} // namespace granshock::cli
