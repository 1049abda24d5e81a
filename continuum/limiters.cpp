#include "continuum/limiters.hpp"

#include <map>
#include <stdexcept>

namespace granshock::continuum {

namespace {

std::map<std::string, SlopeLimiter>& registry() {
    static std::map<std::string, SlopeLimiter> r{
        {"minmod", &limiter_rules::minmod}, {"mc", &limiter_rules::monotonized_central}, {"vanleer", &limiter_rules::van_leer}};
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
