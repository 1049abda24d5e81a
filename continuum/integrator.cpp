#include "continuum/integrator.hpp"

#include <map>
#include <stdexcept>

namespace granshock::continuum {

namespace {
// Built-ins are listed here rather than self-registered from their own files: static registration
// from a static library is silently dropped by the linker when nothing else references the object.
std::map<std::string, IntegratorFactory>& registry() {
    static std::map<std::string, IntegratorFactory> r{
        {"explicit", &make_explicit_integrator},
        {"sundials", &make_sundials_integrator},
        {"petsc", &make_petsc_integrator}};
    return r;
}
} // namespace

std::unique_ptr<TimeIntegrator> make_integrator(const std::string& name, const Semidiscretization& sd,
                                                const IntegratorSetup& setup) {
    const auto& r = registry();
    if (auto it = r.find(name); it != r.end()) return it->second(sd, setup);
    std::string known;
    for (const auto& [k, v] : r) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument("continuum.integrator = \"" + name + "\": unknown integrator; known: " + known);
}

void register_integrator(const std::string& name, IntegratorFactory factory) {
    if (name.empty() || !factory) throw std::invalid_argument("register_integrator: empty name or factory");
    registry()[name] = std::move(factory);
}

std::vector<std::string> integrator_names() {
    std::vector<std::string> n;
    for (const auto& [k, v] : registry()) n.push_back(k);
    return n;
}

} // namespace granshock::continuum
