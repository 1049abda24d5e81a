#include "continuum/integrator.hpp"

#include "continuum/named_registry.hpp"

namespace granshock::continuum {

namespace {
// Built-ins are listed here rather than self-registered from their own files: static registration
// from a static library is silently dropped by the linker when nothing else references the object.
NamedRegistry<IntegratorFactory>& registry() {
    static NamedRegistry<IntegratorFactory> r("continuum.integrator", "integrator",
                                              {{"explicit", &make_explicit_integrator},
                                               {"sundials", &make_sundials_integrator},
                                               {"petsc", &make_petsc_integrator}});
    return r;
}
} // namespace

std::unique_ptr<TimeIntegrator> make_integrator(const std::string& name, const Semidiscretization& sd,
                                                const IntegratorSetup& setup) {
    return registry().at(name)(sd, setup);
}

void register_integrator(const std::string& name, IntegratorFactory factory) { registry().add(name, std::move(factory)); }

std::vector<std::string> integrator_names() { return registry().names(); }

} // namespace granshock::continuum
