#include "continuum/quadrature.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace granshock {
namespace continuum {

namespace {

// Nodes are the roots of P_n, found by Newton's method from Tricomi's initial guess; weights
// 2 / ((1 - x^2) P_n'(x)^2).
GaussRule build_gauss_legendre(int n) {
    constexpr double pi = 3.14159265358979323846;
    GaussRule r;
    r.x.resize(n);
    r.w.resize(n);
    for (int i = 0; i < (n + 1) / 2; ++i) {
        double x = std::cos(pi * (i + 0.75) / (n + 0.5));
        double dp = 0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1, p1 = x;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (x * p1 - p0) / (x * x - 1);
            const double dx = p1 / dp;
            x -= dx;
            if (std::abs(dx) < 1e-16) break;
        }
        // one more derivative evaluation at the converged root
        double p0 = 1, p1 = x;
        for (int k = 2; k <= n; ++k) {
            const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
            p0 = p1;
            p1 = p2;
        }
        dp = (n == 1) ? 1.0 : n * (x * p1 - p0) / (x * x - 1);
        const double w = 2.0 / ((1 - x * x) * dp * dp);
        r.x[i] = -x;
        r.w[i] = w;
        r.x[n - 1 - i] = x;
        r.w[n - 1 - i] = w;
    }
    if (n % 2 == 1) r.x[n / 2] = 0.0;
    return r;
}

} // namespace

const GaussRule& gauss_legendre(int n) {
    if (n < 1 || n > 128) {
        std::ostringstream os;
        os << "gauss_legendre: order " << n << " outside [1, 128]";
        throw std::invalid_argument(os.str());
    }
    static std::array<std::unique_ptr<GaussRule>, 129> cache;
    static std::mutex mtx;
    std::lock_guard<std::mutex> lock(mtx);
    if (!cache[n]) cache[n] = std::make_unique<GaussRule>(build_gauss_legendre(n));
    return *cache[n];
}

std::vector<double> graded_panels(double b, int levels, const std::vector<double>& kinks) {
    std::vector<double> e{0.0};
    for (int j = levels; j >= 1; --j) e.push_back(b * std::ldexp(1.0, -j));
    e.push_back(b);
    for (double k : kinks)
        if (k > 0 && k < b) e.push_back(k);
    std::sort(e.begin(), e.end());
    // drop edges closer than a relative 1e-12 (a kink sitting on a grading point)
    std::vector<double> out{e.front()};
    for (std::size_t i = 1; i < e.size(); ++i)
        if (e[i] - out.back() > 1e-12 * b) out.push_back(e[i]);
    return out;
}

namespace {

void check_gamma_args(double s, double x) {
    if (!(s > 0) || !(x >= 0) || !std::isfinite(s)) {
        std::ostringstream os;
        os << "incomplete gamma: needs s > 0 and x >= 0, got s = " << s << ", x = " << x;
        throw std::invalid_argument(os.str());
    }
}

// P(s, x) by its power series x^s e^-x / Gamma(s+1) sum_k x^k / ((s+1)...(s+k)).
double p_series(double s, double x) {
    double term = 1.0 / s, sum = term;
    for (int k = 1; k < 10000; ++k) {
        term *= x / (s + k);
        sum += term;
        if (term < sum * 1e-17) break;
    }
    return sum * std::exp(-x + s * std::log(x) - std::lgamma(s));
}

// Q(s, x) by the continued fraction of Legendre, evaluated with the modified Lentz method.
double q_fraction(double s, double x) {
    constexpr double tiny = 1e-300;
    double b = x + 1 - s, c = 1 / tiny, d = 1 / b, h = d;
    for (int i = 1; i < 10000; ++i) {
        const double an = -i * (i - s);
        b += 2;
        d = an * d + b;
        if (std::abs(d) < tiny) d = tiny;
        c = b + an / c;
        if (std::abs(c) < tiny) c = tiny;
        d = 1 / d;
        const double del = d * c;
        h *= del;
        if (std::abs(del - 1) < 1e-16) break;
    }
    return std::exp(-x + s * std::log(x) - std::lgamma(s)) * h;
}

} // namespace

double gamma_p(double s, double x) {
    check_gamma_args(s, x);
    if (x == 0) return 0;
    if (std::isinf(x)) return 1;
    return x < s + 1 ? p_series(s, x) : 1.0 - q_fraction(s, x);
}

double gamma_q(double s, double x) {
    check_gamma_args(s, x);
    if (x == 0) return 1;
    if (std::isinf(x)) return 0;
    return x < s + 1 ? 1.0 - p_series(s, x) : q_fraction(s, x);
}

} // namespace continuum
} // namespace granshock
