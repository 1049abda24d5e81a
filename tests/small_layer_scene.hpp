#pragma once
// A small layer for the benchmark tests: 300 grains in 6 sigma x 6 sigma, a run of a few cycles in well
// under a second. `friction` adds the frictional contacts (and so the rotation fields).
#include <filesystem>
#include <fstream>
#include <string>

namespace granshock::testing {

inline std::string small_layer_scene(const std::filesystem::path& dir, bool friction, const std::string& extra = "") {
    const std::filesystem::path p = dir / (friction ? "small-frictional.toml" : "small.toml");
    const char* contact = friction ? "e0 = 0.9\nmu = 0.5\nbeta0 = 0.35\n" : "e0 = 0.9\nmu = 0.0\nbeta0 = -1.0\n";
    std::ofstream(p) << "name = \"small\"\n[grains]\ncount = 300\n[box]\nlx = 6.0\nly = 6.0\n[drive]\ngamma = 3.0\n"
                        "fstar = 0.3\n[grain_grain]\n" << contact << "[grain_wall]\n" << contact
                     << "[sampling]\nphases = 10\nbin_width = 0.5\ntransient_cycles = 3\ncycles = 4\n" << extra
                     << "[md]\nseed = 5\n";
    return p.string();
}

} // namespace granshock::testing
