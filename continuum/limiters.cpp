#include "continuum/limiters.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace granshock::continuum {

namespace {

double minmod(double dl, double dr) {
    if (dl * dr <= 0.0) return 0.0;
    return dl > 0.0 ? std::min(dl, dr) : std::max(dl, dr);
}

// Monotonised central (van Leer 1977): the central slope, limited by twice either one-sided slope.
double monotonized_central(double dl, double dr) {
    if (dl * dr <= 0.0) return 0.0;
    const double c = 0.5 * (dl + dr);
    const double s = dl > 0.0 ? 1.0 : -1.0;
    return s * std::min({std::abs(c), 2.0 * std::abs(dl), 2.0 * std::abs(dr)});
}

// Van Leer's harmonic limiter: smooth away from extrema, which the Newton solvers appreciate.
double van_leer(double dl, double dr) {
    if (dl * dr <= 0.0) return 0.0;
    return 2.0 * dl * dr / (dl + dr);
}

std::map<std::string, SlopeLimiter>& registry() {
    static std::map<std::string, SlopeLimiter> r{
        {"minmod", &minmod}, {"mc", &monotonized_central}, {"vanleer", &van_leer}};
    return r;
}

} // namespace

SlopeLimiter find_limiter(const std::string& name) {
    const auto& r = registry();
    if (auto it = r.find(name); it != r.end()) return it->second;
    std::string known;
    for (const auto& [k, v] : r) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument("continuum.limiter = \"" + name + "\": unknown limiter; known: " + known);
}

void register_limiter(const std::string& name, SlopeLimiter limiter) {
    if (name.empty() || limiter == nullptr) throw std::invalid_argument("register_limiter: empty name or null limiter");
    registry()[name] = limiter;
}

std::vector<std::string> limiter_names() {
    std::vector<std::string> names;
    for (const auto& [k, v] : registry()) names.push_back(k);
    return names;
}

} // namespace granshock::continuum
