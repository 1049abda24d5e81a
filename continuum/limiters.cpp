#include "continuum/limiters.hpp"

#include "continuum/named_registry.hpp"

namespace granshock::continuum {

namespace {

NamedRegistry<SlopeLimiter>& registry() {
    static NamedRegistry<SlopeLimiter> r("continuum.limiter", "limiter",
                                         {{"minmod", &limiter_rules::minmod},
                                          {"mc", &limiter_rules::monotonized_central},
                                          {"vanleer", &limiter_rules::van_leer}});
    return r;
}

} // namespace

SlopeLimiter find_limiter(const std::string& name) { return registry().at(name); }

void register_limiter(const std::string& name, SlopeLimiter limiter) { registry().add(name, limiter); }

std::vector<std::string> limiter_names() { return registry().names(); }

} // namespace granshock::continuum
