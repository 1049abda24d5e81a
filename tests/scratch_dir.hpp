#pragma once
// A scratch directory of the calling test process: TempDir()/NAME_PID, created, and removed when the
// process exits (set GRANSHOCK_KEEP_TEST_FILES to keep it for a look). Fixed names under /tmp collide
// when two test runs (two build trees) run at the same time, and one run's clean-up then breaks the
// other's files; the process id keeps them apart (ctest runs each test in its own process).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

namespace granshock::testing {

namespace detail {
struct ScratchDirs {
    std::vector<std::filesystem::path> dirs;
    ~ScratchDirs() {
        if (std::getenv("GRANSHOCK_KEEP_TEST_FILES")) return;
        std::error_code ec; // best effort: a test's leftovers must not fail the test
        for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
    }
};
inline ScratchDirs& scratch_dirs() {
    static ScratchDirs s;
    return s;
}
} // namespace detail

inline std::filesystem::path scratch_dir(const std::string& name) {
    const std::filesystem::path d =
        std::filesystem::path(::testing::TempDir()) / (name + "_" + std::to_string(static_cast<long>(getpid())));
    std::filesystem::create_directories(d);
    auto& reg = detail::scratch_dirs().dirs;
    if (std::find(reg.begin(), reg.end(), d) == reg.end()) reg.push_back(d);
    return d;
}

// A fresh path NAME inside the scratch directory DIR (whatever was there removed).
inline std::string scratch_path(const std::string& dir, const std::string& name) {
    const std::filesystem::path d = scratch_dir(dir);
    std::error_code ec;
    std::filesystem::remove_all(d / name, ec);
    return (d / name).string();
}

} // namespace granshock::testing
