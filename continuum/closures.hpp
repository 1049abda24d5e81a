#pragma once
// Constitutive closures of the 1D Jenkins-Richman equations (docs/physics.md §§3–4), reduced
// units sigma = m = g = 1. A closure is chosen by name from the scene ([continuum] closure,
// restitution, friction); the finite-volume core calls only through this interface and never names
// a model. Implementations live in closures.cpp (transport sets) and friction.cpp (friction models).
#include <memory>
#include <string>
#include <vector>

#include "physics/collision_params.hpp"
#include "physics/radial_distribution.hpp"

namespace granshock {
struct Scene;

namespace continuum {

using physics::nu_max; // random close packing, where g0 diverges (physics/radial_distribution.hpp)

// Radial distribution at contact g0(nu) = [1 - (nu/nu_max)^(4 nu_max/3)]^-1 and its derivative.
// Both return +infinity for nu >= nu_max (the divergence at random close packing; dg0_dnu also at
// nu = 0, where its slope ~ nu^(4 nu_max/3 - 1) is integrable but infinite) and throw
// std::domain_error for negative or NaN nu.
double g0(double nu);
double dg0_dnu(double nu);
inline double volume_fraction(double n) { return 0.5235987755982988 * n; } // pi/6 n

// Everything the flux and source terms need at one point. Derivatives are with respect to n and T
// at fixed other argument; they feed analytic Jacobians and wave-speed estimates.
struct Coefficients {
    double p = 0, dp_dn = 0, dp_dT = 0; // pressure
    double eta = 0;                     // shear viscosity
    double lambda = 0;                  // bulk viscosity
    double kappa = 0;                   // thermal conductivity
    double mu = 0;                      // density-gradient heat flux: q = -kappa dT/dz - mu dn/dz
                                        // (nonzero only if Closure::has_density_heat_flux())
    double gamma = 0;                   // collisional cooling rate per volume
    double dgamma_dn = 0, dgamma_dT = 0;
    double eta_b() const { return lambda + 4.0 / 3.0 * eta; } // longitudinal viscosity
};

// Collisional exchange of the two-temperature model: rates of change of the translational and
// rotational energy densities, (3/2) n dT/dt|coll and (3/2) n dTheta/dt|coll.
// When has_rotation() is true, ALL collisional energy changes are here and eval().gamma is 0 (so
// the cooling is not counted twice); the total dissipation rate is -(dET + dETheta).
struct Exchange {
    double dET = 0;     // (3/2) n dT/dt from collisions (includes inelastic loss)
    double dETheta = 0; // (3/2) n dTheta/dt from collisions
    // partial derivatives for Jacobians (each at fixed other two of n, T, Theta)
    double dET_dn = 0, dET_dT = 0, dET_dTheta = 0;
    double dETheta_dn = 0, dETheta_dT = 0, dETheta_dTheta = 0;
};

// Robustness contract: every member throws std::domain_error (with the offending values in the
// message) for non-finite or non-positive n or T, for Theta < 0, and for n at or above the jamming
// density (nu >= nu_max): the coefficients diverge there and returning inf/NaN would only move the
// failure. The solver keeps nu < nu_max by construction; a throw means a bug or a failed step.
class Closure {
public:
    virtual ~Closure() = default;
    virtual std::string name() const = 0;
    // Transport and cooling at number density n > 0 and temperature T > 0.
    virtual Coefficients eval(double n, double T) const = 0;
    // Adiabatic sound speed squared of the equation of state (docs/physics.md §3).
    virtual double sound_speed2(double n, double T) const = 0;
    // Whether eval().mu can be nonzero (the inelastic heat flux -mu dn/dz of Garzo-Dufty). The scheme
    // computes the term only when this is true, so closures without it keep their arithmetic bit for bit.
    virtual bool has_density_heat_flux() const { return false; }
    // Only the two-temperature friction model carries Theta; others return false.
    virtual bool has_rotation() const { return false; }
    virtual Exchange exchange(double n, double T, double Theta) const { (void)n; (void)T; (void)Theta; return {}; }
    // Energy absorbed per area and time by an inelastic plate (docs/physics.md §3), for the wall cell.
    virtual double wall_absorption(double n_w, double T_w) const = 0;
};

// What a closure is built from: the three model names and the two kinds of contact. The closures need no
// more of a scene than this.
struct ClosureChoice {
    std::string closure, restitution, friction; // registered names (continuum.closure, .restitution, .friction)
    CollisionParams grain_grain, grain_wall;
};
ClosureChoice closure_choice(const Scene& scene);

// Build the chosen closure (throws std::invalid_argument on an unknown name or bad collision parameters).
std::unique_ptr<Closure> make_closure(const ClosureChoice& choice);
inline std::unique_ptr<Closure> make_closure(const Scene& scene) { return make_closure(closure_choice(scene)); }

// Names registered for each scene key, for validation and --help.
std::vector<std::string> closure_set_names();   // "bougie", "enskog", "garzo-dufty"
std::vector<std::string> restitution_names();   // "temperature", "constant", "maxwell"
std::vector<std::string> friction_model_names(); // "none", "effective-restitution", "two-temperature"

} // namespace continuum
} // namespace granshock
