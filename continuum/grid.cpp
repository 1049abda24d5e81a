#include "continuum/grid.hpp"

#include "continuum/named_registry.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

namespace granshock::continuum {

namespace {

// Total width of n cells starting at dz r and growing by r: dz r (r^n - 1) / (r - 1), dz n at r = 1
// (expm1 keeps it exact near r = 1; it overflows to +inf harmlessly for large r^n).
double geometric_span(double dz, double r, int n) {
    if (r == 1.0) return dz * n;
    return dz * r * std::expm1(n * std::log(r)) / (r - 1.0);
}

void check_common(const GridSpec& s, const char* grid) {
    if (s.cells < 4) throw std::invalid_argument(fmt::format("continuum.grid = \"{}\": need at least 4 cells, got {}", grid, s.cells));
    if (!(s.length > 0.0) || !std::isfinite(s.length))
        throw std::invalid_argument(fmt::format("continuum.grid = \"{}\": the lid height {} must be positive and finite", grid, s.length));
}

std::vector<double> stretched_faces_of(const GridSpec& s, const char* grid);

NamedRegistry<GridBuilder>& registry() {
    static NamedRegistry<GridBuilder> r("continuum.grid", "grid", {{"uniform", &uniform_faces}, {"stretched", &stretched_faces},
                                                                 // starts stretched; solve() moves it (grid_adaptation.hpp)
                                                                 {"adapted", [](const GridSpec& s) { return stretched_faces_of(s, "adapted"); }}});
    return r;
}

} // namespace

std::vector<double> uniform_faces(const GridSpec& s) {
    check_common(s, "uniform");
    std::vector<double> z(static_cast<std::size_t>(s.cells) + 1);
    const double dz = s.length / s.cells;
    for (int i = 0; i <= s.cells; ++i) z[i] = i * dz;
    z[s.cells] = s.length;
    return z;
}

std::vector<double> stretched_faces(const GridSpec& s) { return stretched_faces_of(s, "stretched"); }

namespace {

// The stretched grid, its errors naming the grid the scene chose: "adapted" starts from it, and an
// error that named "stretched" there would point at a key the user never set.
std::vector<double> stretched_faces_of(const GridSpec& s, const char* grid) {
    check_common(s, grid);
    const double L = s.length, hf = s.fine_height, S = s.stretch;
    if (!(hf > 0.0 && hf < L))
        throw std::invalid_argument(fmt::format("continuum.fine_height = {}: must lie between 0 and the lid height {}", hf, L));
    if (!(S > 1.0 && std::isfinite(S)))
        throw std::invalid_argument(fmt::format("continuum.stretch = {}: must be a finite number > 1", S));
    const int M = s.cells;
    const double target = L - hf;
    // m fine cells of width hf / m, then n = M - m cells growing by r = S^(1/n), so that the top cell
    // is S fine widths wide. Their span f(m) falls as m grows (finer cells, fewer of them, growing
    // faster); the largest m with f(m) >= L - hf gives the finest fine region, and r is then lowered
    // (by bisection) until the coarse cells end exactly at the lid.
    auto span_at = [&](int m) {
        const int n = M - m;
        return geometric_span(hf / m, std::pow(S, 1.0 / n), n);
    };
    if (!(span_at(1) >= target))
        throw std::invalid_argument(fmt::format("continuum.grid = \"{}\": {} cells cannot reach the lid at {} from a fine "
                                                "region of height {} with a stretch of {} (raise continuum.stretch)", grid, M, L, hf, S));
    int lo = 1, hi = M - 1;
    while (lo < hi) {
        const int mid = lo + (hi - lo + 1) / 2;
        if (span_at(mid) >= target) lo = mid;
        else hi = mid - 1;
    }
    const int m = lo, n = M - m;
    const double dz = hf / m;
    // The coarse region no wider than the fine cells (a stretch the cells do not need): uniform.
    if (geometric_span(dz, 1.0, n) >= target) return uniform_faces(s);
    double r0 = 1.0, r1 = std::pow(S, 1.0 / n);
    for (int it = 0; it < 200 && r1 - r0 > 1e-15 * r1; ++it) {
        const double r = 0.5 * (r0 + r1);
        (geometric_span(dz, r, n) >= target ? r1 : r0) = r;
    }
    const double r = r1;
    // Neighbouring widths must vary smoothly for the second-order reconstruction (fv_scheme.hpp).
    if (r > max_neighbour_ratio)
        throw std::invalid_argument(fmt::format("continuum.grid = \"{}\": {} cells with a stretch of {} make neighbouring "
                                                "cells differ by a factor {:.3g} (at most {}); use more cells or a smaller "
                                                "continuum.stretch", grid, M, S, r, max_neighbour_ratio));
    std::vector<double> z(static_cast<std::size_t>(M) + 1);
    for (int i = 0; i <= m; ++i) z[i] = i * dz;
    z[m] = hf;
    double w = dz;
    for (int k = 1; k <= n; ++k) {
        w *= r;
        z[m + k] = z[m + k - 1] + w;
    }
    // Bisection leaves the last face within ~1e-14 L of the lid; put it there exactly (the top cell's
    // width changes by that much).
    z[M] = L;
    if (!(z[M] > z[M - 1]))
        throw std::invalid_argument(fmt::format("continuum.grid = \"{}\": the top cell degenerated (report this as a bug)", grid));
    return z;
}

} // namespace

std::vector<double> make_faces(const std::string& name, const GridSpec& spec) { return registry().at(name)(spec); }

void register_grid(const std::string& name, GridBuilder builder) { registry().add(name, std::move(builder)); }

std::vector<std::string> grid_names() { return registry().names(); }

double inelastic_ball_flight_height(double gamma, double omega, int cycles) {
    if (!(gamma > 0.0) || !(omega > 0.0) || cycles < 2)
        throw std::invalid_argument("inelastic_ball_flight_height: need gamma > 0, omega > 0 and at least 2 cycles");
    if (gamma <= 1.0) return 0.0;
    // Plate frame: s'' = -(1 + Gamma cos omega t); the ball rests on the plate (s = 0) while that is
    // negative and sticks on landing (completely inelastic). Free flight is integrated exactly
    // between grid instants (velocity and position are closed-form in t), so the only error is where
    // take-off and landing fall inside a sub-interval: O(period / steps).
    constexpr int steps = 4000;
    const double period = 2.0 * std::numbers::pi / omega, dt = period / steps;
    const double a = gamma / omega; // velocity amplitude of the drive term
    double s = 0.0, v = 0.0, best = 0.0;
    for (int c = 0; c < cycles; ++c)
        for (int k = 0; k < steps; ++k) {
            const double t0 = (c * steps + k) * dt, t1 = t0 + dt;
            const bool resting = s <= 0.0 && v <= 0.0;
            if (resting && -(1.0 + gamma * std::cos(omega * t0)) <= 0.0) continue;
            // v(t) = v0 - (t - t0) - a (sin wt - sin wt0); s(t) = s0 + (v0 + a sin wt0)(t - t0) - (t - t0)^2/2
            //        + (a / w)(cos wt - cos wt0)
            const double tau = t1 - t0;
            const double sn0 = std::sin(omega * t0);
            const double s1 = s + (v + a * sn0) * tau - 0.5 * tau * tau + (a / omega) * (std::cos(omega * t1) - std::cos(omega * t0));
            const double v1 = v - tau - a * (std::sin(omega * t1) - sn0);
            if (s1 <= 0.0) { s = 0.0; v = 0.0; }
            else { s = s1; v = v1; }
            if (c >= cycles / 2) best = std::max(best, s);
        }
    return best;
}

double default_fine_height(const Scene& scene) {
    const double H = scene.depth();
    const double fly = inelastic_ball_flight_height(scene.drive.gamma, scene.drive.omega());
    return std::min(fly + layer_thickness_factor * H, scene.continuum.lid_height);
}

} // namespace granshock::continuum
