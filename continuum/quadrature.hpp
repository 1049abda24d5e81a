#pragma once
// Deterministic quadrature and special functions for the Maxwellian averages of the closures:
// Gauss-Legendre rules (composite, on graded panels) and the regularised incomplete gamma function.
#include <cmath>
#include <vector>

namespace granshock {
namespace continuum {

// An n-point Gauss-Legendre rule on [-1, 1]: exact for polynomials of degree 2n - 1.
struct GaussRule {
    std::vector<double> x, w;
};
const GaussRule& gauss_legendre(int n); // cached per n; n in [1, 128]

// Integral of f over [a, b] with the rule mapped onto it.
template <class F>
double integrate(F&& f, double a, double b, const GaussRule& rule) {
    const double h = 0.5 * (b - a), m = 0.5 * (a + b);
    double s = 0;
    for (std::size_t i = 0; i < rule.x.size(); ++i) s += rule.w[i] * f(m + h * rule.x[i]);
    return h * s;
}

// Panel edges on [0, b] graded geometrically towards 0 (ratio 1/2, `levels` panels below b/2),
// suitable for integrands with a power-law (non-analytic) behaviour at 0. Further break points in
// (0, b) (kinks of the integrand) are inserted so that no panel straddles them.
std::vector<double> graded_panels(double b, int levels, const std::vector<double>& kinks = {});

// Regularised incomplete gamma functions P(s, x) = gamma(s, x)/Gamma(s) and Q = 1 - P, s > 0,
// x >= 0, to about 1e-15 (series for x < s + 1, continued fraction otherwise).
double gamma_p(double s, double x);
double gamma_q(double s, double x);

} // namespace continuum
} // namespace granshock
