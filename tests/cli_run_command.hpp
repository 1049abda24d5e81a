#pragma once
// Running a shell command from a test and keeping what it printed: the CLI suites all need it.
#include <array>
#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace granshock::testing {

struct CommandResult {
    int code = -1;   // exit status, -1 if the command did not run or did not exit normally
    std::string out; // stdout and stderr together
};

inline CommandResult run_command(const std::string& cmd) {
    CommandResult r;
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf{};
    for (std::size_t n; (n = fread(buf.data(), 1, buf.size(), p)) > 0;) r.out.append(buf.data(), n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

#ifdef GRANSHOCK_BINARY
// `granshock ARGS`, the binary under test.
inline CommandResult run_granshock(const std::string& args) {
    return run_command(std::string(GRANSHOCK_BINARY) + " " + args);
}
#endif

} // namespace granshock::testing
