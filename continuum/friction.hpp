#pragma once
// Friction in the continuum (docs/physics.md §4): Walton's collision rule averaged over Maxwellian
// pairs, and the cooling models built from it.
//
// The averaging. Pairs meet with relative velocity g from a Maxwellian of temperature T (each
// component of g has variance 2T) and spins from a Maxwellian of rotational temperature Theta (each
// component of each w has variance Theta/I, I = K/4), weighted by the collision frequency |g.n| over
// the approaching hemisphere. By isotropy n can be fixed; then
//   g_n  has density ~ g_n exp(-g_n^2/4T) on g_n > 0, i.e. y = g_n^2/4T is Exp(1);
//   g_t  is a 2D Gaussian of variance a = 2T per component;
//   s = (1/2) n x (w_i + w_j) is a 2D Gaussian of variance b = 2 Theta/K, independent of g_t;
//   the slip v_s = g_t + s has variance a + b, and |v_s|^2 / (2(a+b)) = u is Exp(1).
// Per collision (m = sigma = 1, eta_t = K(1+beta)/(2(1+K))):
//   dE_tr  = -(1-e^2) g_n^2/4 - eta_t g_t.v_s + eta_t^2 |v_s|^2,
//   dE_rot = -eta_t s.v_s + (eta_t^2/K) |v_s|^2,
// and beta depends only on g_n and |v_s|, so E[s | v_s] = b/(a+b) v_s reduces everything to the two
// Exp(1) variables y and u. On the sticking branch (|v_s| <= mu(1+e)(1+1/K) g_n/(1+beta0)) beta =
// beta0; on the sliding branch eta_t |v_s| = mu (1+e) g_n / 2 (Coulomb). The u-integral is therefore
// closed form (incomplete gamma functions of order 2, 3/2 and 1), and the remaining g_n integral is
// done by composite Gauss-Legendre quadrature in t = sqrt(y) on panels graded towards t = 0 (where
// e(g) ~ g^(3/4) is not analytic) with an edge at the kink of e(g). Deterministic, and it converges
// geometrically in the Gauss order (tests/continuum_friction_test.cpp shows it).
//
// Normalisation: the collision rate per volume is R = (12/sqrt(pi)) n G sqrt(T), so
// (3/2) n dT/dt|coll = R <dE_tr> and (3/2) n dTheta/dt|coll = R <dE_rot>; frictionless,
// <dE_tr> = -(1-e^2) T, which gives gamma of docs/physics.md §3. The loss factor 1 - e_eff^2 is
// -<dE_tr + dE_rot>/T at the Theta where <dE_rot> = 0.
//
// A sphere against the plate (full mass): with v_n, v_t of variance T and slip s = (1/2) z x w of
// variance Theta/K, the energies are twice the pair forms at (T/2, Theta/2); per unit T the wall
// averages are the pair averages at T/2 (with e(g) read at the wall's own impact speeds).
#include "continuum/restitution.hpp"
#include "physics/walton.hpp"
#include "physics/collision_params.hpp"

#include <functional>
#include <memory>
#include <string>

namespace granshock {
namespace continuum {

struct ClosureChoice; // closures.hpp

// Normal restitution of one collision as a function of its normal relative speed, with the speed
// where it has a kink (0 = none).
struct NormalRestitution {
    std::function<double(double)> e;
    double kink = 0.0;
};
NormalRestitution constant_restitution(double e);
NormalRestitution speed_restitution(double e0); // MD's e(g) = max[e0, 1 - (1-e0) g^(3/4)]
NormalRestitution law_restitution(const RestitutionLaw& law, double T); // what the law gives at T

// Quadrature of the g_n integral: Gauss order per panel, number of geometric grading levels
// towards g_n = 0, and the cut-off t_max = g_n / (2 sqrt(T)) (weight exp(-t^2)).
struct WaltonQuadrature {
    int order = 12;
    int levels = 12;
    double t_max = 6.5;
};

// Per-collision Maxwellian averages of a pair collision at temperature T and Theta = r T, in units
// of T: <dE_tr>/T, <dE_rot>/T, and the fraction of collisions on the sticking branch.
struct WaltonAverages {
    double tr = 0, rot = 0, sticking = 0;
};
WaltonAverages walton_pair_average(const CollisionParams& p, const NormalRestitution& e, double T,
                                   double theta_over_T, const WaltonQuadrature& q = {});

// The rotational balance <dE_rot> = 0 and what follows from it. For a frictionless contact spin is
// decoupled: coupled = false, theta_over_T = 0, and loss is the plain Maxwellian (1 - e^2).
struct WaltonBalance {
    bool coupled = false;
    double theta_over_T = 0; // Theta/T at zero net rotational energy change
    double loss = 0;         // 1 - e_eff^2 = -<dE_tr>/T there
    double e_eff = 0;        // sqrt(1 - loss)
    double sticking = 0;     // fraction of sticking collisions there
};
WaltonBalance walton_pair_balance(const CollisionParams& p, const NormalRestitution& e, double T,
                                  const WaltonQuadrature& q = {});
// Sphere against a flat wall at rest (full mass): the pair forms at T/2, see above.
WaltonBalance walton_wall_balance(const CollisionParams& p, const NormalRestitution& e, double T,
                                  const WaltonQuadrature& q = {});

// Closed forms for a constant tangential restitution beta (every collision at beta), K = 2/5:
// 1 - e_eff^2 = (1 - e^2) + 2K(1 - beta^2)/(1 + 2K - beta), at Theta/T = K eta_t/(K - eta_t).
double constant_beta_loss(double e, double beta);
double constant_beta_theta_over_T(double beta);
// Lun's two-temperature constants: eta_t, A, B, C of docs/physics.md §4.
struct TwoTemperatureConstants {
    double eta_t = 0, A = 0, B = 0, C = 0;
};
TwoTemperatureConstants two_temperature_constants(double e, double beta);

// ----------------------------------------------------------------------------------------------
// Cooling models: what a closure's gamma, pressure restitution, plate loss and (optionally) the
// rotational exchange read. Built by make_cooling_model() from the chosen restitution law and friction
// model and the two kinds of contact (ClosureChoice, closures.hpp).

// Per-collision averages <dE_tr>, <dE_rot> (absolute, not per T) and their partial derivatives.
struct RotationalRates {
    double tr = 0, rot = 0;
    double tr_T = 0, tr_Theta = 0, rot_T = 0, rot_Theta = 0;
};

class CoolingModel {
public:
    virtual ~CoolingModel() = default;
    virtual std::string restitution_name() const = 0;
    virtual std::string friction_name() const = 0;
    // 1 - e_eff^2 of the cooling term gamma, grain-grain, with its T-derivative.
    virtual ValueSlope loss(double T) const = 0;
    // e in the pressure's (1 + e): friction leaves the normal impulse, hence p, unchanged.
    virtual ValueSlope pressure_restitution(double T) const = 0;
    // 1 - e_w,eff^2 of grain-plate collisions.
    virtual double wall_loss(double T) const = 0;
    // Two-temperature models carry rotation; rates() is then the collisional exchange.
    virtual bool has_rotation() const { return false; }
    virtual RotationalRates rates(double T, double Theta) const {
        (void)T;
        (void)Theta;
        return {};
    }
    // Milliseconds spent tabulating when the model was built (reported by benchmarks and tests).
    double build_ms() const { return build_ms_; }

protected:
    double build_ms_ = 0;
};

// Validates the collision parameters and names (std::invalid_argument with the key and the allowed
// values) and builds the tables the models need, once.
std::unique_ptr<CoolingModel> make_cooling_model(const ClosureChoice& choice);

} // namespace continuum
} // namespace granshock
