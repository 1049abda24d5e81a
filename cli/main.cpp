// granshock: granular shock physics, particle by particle (event-driven MD) and by granular
// hydrodynamics (1D Jenkins-Richman), on the same scene and the same axes.
//
// Exit codes: 0 success, 2 bad input (scene, arguments, files), 1 anything else (a result that could
// not be written to stdout included).
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <map>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <mpi.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cli/commands.hpp"
#include "shock/edit_distance.hpp"
#include "shock/errors.hpp"

namespace {

// This process's rank under an MPI launcher: from MPI once it is initialised, before that (a scene or an
// argument refused before the engine starts MPI) from the launcher's environment; 0 for a plain process.
int process_rank() {
    int initialized = 0, finalized = 0;
    MPI_Initialized(&initialized);
    MPI_Finalized(&finalized);
    if (initialized && !finalized) {
        int rank = 0;
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        return rank;
    }
    for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
        if (const char* v = std::getenv(var); v && *v) return std::atoi(v);
    return 0;
}

bool mpi_running() {
    int initialized = 0, finalized = 0;
    MPI_Initialized(&initialized);
    MPI_Finalized(&finalized);
    return initialized && !finalized;
}

// Bad input ("granshock: error:") is the same for every rank (each reads the same scene, arguments and
// files), so only rank 0 says it. A failure (exit 1) once the ranks run their replicas may be one rank's
// own (its replica stalled), so another rank says it too, naming itself; a failure before that is every
// rank's and is said by rank 0 alone. Every rank returns the same exit code either way.
void say_error(const std::string& msg) {
    if (process_rank() == 0) std::fprintf(stderr, "granshock: error: %s\n", msg.c_str());
}
void say_failure(const std::string& msg) {
    const int rank = process_rank();
    if (rank == 0) std::fprintf(stderr, "granshock: failed: %s\n", msg.c_str());
    else if (mpi_running()) std::fprintf(stderr, "granshock: failed (rank %d): %s\n", rank, msg.c_str());
}

// A word from the command line, safe to print: at most 40 characters, control characters as '?'.
std::string shown(const std::string& s) {
    std::string out;
    for (unsigned char c : s.substr(0, 40)) out += (c < 0x20 || c == 0x7f) ? '?' : static_cast<char>(c);
    return s.size() > 40 ? out + "..." : out;
}

// Whether stdout took everything printed to it: flushed now, so that a full disk or a closed pipe is
// an error and not an exit code 0 with an empty or truncated result. The errno, or 0.
int stdout_error() {
    errno = 0;
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) return errno ? errno : EIO;
    return 0;
}

int write_failure(int err) {
    say_failure(fmt::format("cannot write the output: {}", std::strerror(err)));
    return 1;
}

// The command line: every subcommand with the function that runs it once parsed.
struct Commands {
    CLI::App app{"granshock: shock waves in vertically oscillated granular layers, by event-driven MD and by "
                 "Jenkins-Richman granular hydrodynamics, side by side."};
    std::map<CLI::App*, granshock::cli::Runner> runners;
    std::vector<std::string> names; // in the order registered
    std::string list;               // "scene, md, ..." for messages
};

void add_commands(Commands& c) {
    using namespace granshock;
    c.app.require_subcommand(1);
    c.app.set_version_flag("--version", "granshock " GRANSHOCK_VERSION);
    for (auto add : {cli::add_scene_command, cli::add_md_command, cli::add_patterns_command, cli::add_continuum_command,
                     cli::add_run_command, cli::add_sweep_command, cli::add_compare_command, cli::add_check_command, cli::add_bench_command}) {
        cli::Runner r = add(c.app);
        c.runners[c.app.get_subcommands({}).back()] = std::move(r);
    }
    for (auto* sub : c.app.get_subcommands({})) {
        c.names.push_back(sub->get_name());
        if (!c.list.empty()) c.list += ", ";
        c.list += sub->get_name();
    }
}

// No arguments: a short usage. A first word that is no subcommand: say so, and which there are (CLI11
// would only say that a subcommand is required). The exit code, or -1 to go on.
int refuse_missing_subcommand(const Commands& c, int argc, char** argv) {
    if (argc < 2) {
        if (process_rank() == 0)
            std::fprintf(stderr,
                         "usage: granshock SUBCOMMAND [OPTIONS]\n"
                         "subcommands: %s\n"
                         "granshock --help describes them; granshock SUBCOMMAND --help lists a subcommand's options\n",
                         c.list.c_str());
        return 2;
    }
    const std::string first = argv[1];
    if (first.empty() || first[0] == '-' || std::find(c.names.begin(), c.names.end(), first) != c.names.end()) return -1;
    std::string hint;
    std::size_t best = 3;
    for (const auto& n : c.names)
        if (const std::size_t d = granshock::edit_distance(first, n); d < best) {
            best = d;
            hint = fmt::format(" (did you mean '{}'?)", n);
        }
    say_error(fmt::format("unknown subcommand '{}'{}; the subcommands are {} (granshock --help describes them)",
                          shown(first), hint, c.list));
    return 2;
}

// Parses the arguments. The exit code (help and version printed, or a parse error said), or -1 to go on.
int parse_arguments(Commands& c, int argc, char** argv) {
    auto printed = [&](const CLI::Error& e) {
        const int code = c.app.exit(e);
        if (const int err = stdout_error()) return write_failure(err);
        return code;
    };
    try {
        c.app.parse(argc, argv);
        return -1;
    } catch (const CLI::CallForHelp& e) {
        return printed(e);
    } catch (const CLI::CallForAllHelp& e) {
        return printed(e);
    } catch (const CLI::CallForVersion& e) {
        return printed(e);
    } catch (const CLI::ParseError& e) {
        if (c.app.get_subcommands().empty()) // e.g. `granshock --bogus`: no subcommand was reached
            say_error(fmt::format("{}; the subcommands are {} (granshock --help describes them)",
                                  argv[1][0] == '-' ? fmt::format("unknown option '{}' before the subcommand",
                                                                  shown(argv[1]))
                                                    : std::string(e.what()),
                                  c.list));
        else
            say_error(e.what());
        return 2;
    }
}

// Runs the chosen subcommand and maps what it throws to one message and the exit code.
int run_subcommand(const Commands& c) {
    try {
        for (auto* sub : c.app.get_subcommands())
            if (auto it = c.runners.find(sub); it != c.runners.end()) {
                const int code = it->second();
                if (const int err = stdout_error()) return write_failure(err);
                return code;
            }
        return 2;
    } catch (const granshock::InputError& e) {
        // One line per problem, each marked, so a scene with three bad values says three things.
        std::string msg = e.what();
        std::size_t pos = 0;
        while ((pos = msg.find('\n', pos)) != std::string::npos) { msg.replace(pos, 1, "\ngranshock: error: "); pos += 18; }
        say_error(msg);
        return 2;
    } catch (const std::invalid_argument& e) {
        // Engines reject settings they cannot honour with invalid_argument naming the key: bad input.
        say_error(e.what());
        return 2;
    } catch (const std::system_error& e) {
        // fmt::print throws this when stdout refuses a write (a full disk, a closed pipe).
        if (std::ferror(stdout)) return write_failure(e.code().value() ? e.code().value() : EIO);
        say_failure(e.what());
        return 1;
    } catch (const std::exception& e) {
        if (std::ferror(stdout)) return write_failure(EIO);
        say_failure(e.what());
        return 1;
    }
}

} // namespace

int main(int argc, char** argv) {
    Commands commands;
    add_commands(commands);
    if (const int code = refuse_missing_subcommand(commands, argc, argv); code >= 0) return code;
    if (const int code = parse_arguments(commands, argc, argv); code >= 0) return code;
    return run_subcommand(commands);
}
