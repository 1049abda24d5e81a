// granshock: granular shock physics, particle by particle (event-driven MD) and by granular
// hydrodynamics (1D Jenkins-Richman), on the same scene and the same axes.
//
// Exit codes: 0 success, 2 bad input (scene, arguments, files), 1 anything else.
#include <cstdio>
#include <exception>
#include <map>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cli/commands.hpp"
#include "shock/errors.hpp"

int main(int argc, char** argv) {
    using namespace granshock;
    CLI::App app{"granshock: shock waves in vertically oscillated granular layers, by event-driven MD and by "
                 "Jenkins-Richman granular hydrodynamics, side by side."};
    app.require_subcommand(1);
    app.set_version_flag("--version", "granshock " GRANSHOCK_VERSION);
    std::map<CLI::App*, cli::Runner> runners;
    auto reg = [&](cli::Runner (*add)(CLI::App&)) {
        auto before = app.get_subcommands({});
        cli::Runner r = add(app);
        auto after = app.get_subcommands({});
        runners[after.back()] = std::move(r);
        (void)before;
    };
    reg(cli::add_scene_command);
    reg(cli::add_md_command);
    reg(cli::add_continuum_command);
    reg(cli::add_run_command);
    reg(cli::add_compare_command);
    reg(cli::add_check_command);
    reg(cli::add_bench_command);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "granshock: error: %s\n", e.what());
        return 2;
    }
    try {
        for (auto* sub : app.get_subcommands())
            if (auto it = runners.find(sub); it != runners.end()) return it->second();
        return 2;
    } catch (const InputError& e) {
        // One line per problem, each marked, so a scene with three bad values says three things.
        std::string msg = e.what();
        std::size_t pos = 0;
        while ((pos = msg.find('\n', pos)) != std::string::npos) { msg.replace(pos, 1, "\ngranshock: error: "); pos += 18; }
        std::fprintf(stderr, "granshock: error: %s\n", msg.c_str());
        return 2;
    } catch (const std::invalid_argument& e) {
        // Engines reject settings they cannot honour with invalid_argument naming the key: bad input.
        std::fprintf(stderr, "granshock: error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "granshock: failed: %s\n", e.what());
        return 1;
    }
}
