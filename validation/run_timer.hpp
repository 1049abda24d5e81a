#pragma once
// Wall and process-CPU time since construction: every benchmark reports both, because this machine is
// shared and CPU time is the robust cost while wall time is what a user waits.
#include <chrono>
#include <ctime>

namespace granshock::validation {

struct RunTimer {
    std::chrono::steady_clock::time_point w0 = std::chrono::steady_clock::now();
    std::clock_t c0 = std::clock();
    double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count(); }
    double cpu() const { return static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC; }
};

} // namespace granshock::validation
