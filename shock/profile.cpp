#include "shock/profile.hpp"

#include "shock/scene.hpp"

namespace granshock {

std::vector<double> phase_grid(int phases) {
    std::vector<double> p(static_cast<std::size_t>(phases));
    for (int k = 0; k < phases; ++k) p[static_cast<std::size_t>(k)] = static_cast<double>(k) / phases;
    return p;
}

std::vector<double> z_grid(const Scene& s) {
    const int Z = s.sampling.bins();
    std::vector<double> z(static_cast<std::size_t>(Z));
    for (int i = 0; i < Z; ++i) z[static_cast<std::size_t>(i)] = (i + 0.5) * s.sampling.bin_width;
    return z;
}

std::vector<double> fine_phase_grid(int fine_phases) {
    std::vector<double> p(static_cast<std::size_t>(fine_phases));
    for (int k = 0; k < fine_phases; ++k) p[static_cast<std::size_t>(k)] = (k + 0.5) / fine_phases;
    return p;
}

} // namespace granshock
