#include "continuum/grid_adaptation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

namespace granshock::continuum {

bool adapts_after_cycle(int completed_cycles, int transient_cycles) {
    if (completed_cycles < 1 || 2 * completed_cycles > transient_cycles) return false;
    return (completed_cycles & (completed_cycles - 1)) == 0;
}

GridMonitor::GridMonitor(double length) {
    if (!(length > 0.0) || !std::isfinite(length))
        throw std::invalid_argument(fmt::format("grid monitor: length {} must be positive and finite", length));
    z_.resize(adapt_aux_points);
    for (int k = 0; k < adapt_aux_points; ++k) z_[k] = length * k / (adapt_aux_points - 1);
    m_.assign(adapt_aux_points, 0.0);
}

void GridMonitor::clear() { std::fill(m_.begin(), m_.end(), 0.0); }

void GridMonitor::add(const Semidiscretization& sd, const double* U) {
    const int M = sd.cells(), d = sd.dof();
    // Gradient at interior face f (between cells f - 1 and f), placed at the face.
    std::vector<double> zf(static_cast<std::size_t>(M) + 1), g(static_cast<std::size_t>(M) + 1, 0.0);
    for (int f = 0; f <= M; ++f) zf[f] = sd.face(f);
    for (int f = 1; f < M; ++f) {
        const double dn = U[static_cast<std::size_t>(f) * d] - U[static_cast<std::size_t>(f - 1) * d];
        g[f] = std::abs(volume_fraction(dn)) / (sd.centre(f) - sd.centre(f - 1));
    }
    // Wall and lid faces: the neighbouring interior value (no gradient is defined across them).
    g[0] = g[1];
    g[M] = g[M - 1];
    int f = 0;
    for (int k = 0; k < adapt_aux_points; ++k) {
        const double z = z_[k];
        while (f < M - 1 && zf[f + 1] < z) ++f;
        const double a = std::clamp((z - zf[f]) / (zf[f + 1] - zf[f]), 0.0, 1.0);
        m_[k] = std::max(m_[k], (1.0 - a) * g[f] + a * g[f + 1]);
    }
}

std::vector<double> adapted_faces(const std::vector<double>& z, const std::vector<double>& M, int cells, double length) {
    if (cells < 4) throw std::invalid_argument(fmt::format("adapted grid: need at least 4 cells, got {}", cells));
    if (z.size() < 2 || z.size() != M.size())
        throw std::invalid_argument(fmt::format("adapted grid: {} monitor positions for {} values (need >= 2, equal)", z.size(), M.size()));
    if (!(length > 0.0) || !std::isfinite(length) || z.front() != 0.0 || std::abs(z.back() - length) > 1e-12 * length)
        throw std::invalid_argument(fmt::format("adapted grid: the monitor must cover [0, {}] (given {} .. {})", length,
                                                z.front(), z.back()));
    double top = 0.0;
    for (std::size_t k = 0; k < M.size(); ++k) {
        if (!(M[k] >= 0.0) || !std::isfinite(M[k]))
            throw std::invalid_argument(fmt::format("adapted grid: monitor value {} at z' = {} (need finite, >= 0)", M[k], z[k]));
        if (k > 0 && !(z[k] > z[k - 1])) throw std::invalid_argument("adapted grid: monitor positions must increase strictly");
        top = std::max(top, M[k]);
    }
    const std::size_t K = z.size();
    std::vector<double> m(K);
    for (std::size_t k = 0; k < K; ++k) m[k] = (top > 0.0 ? M[k] / top : 0.0) + adapt_floor;
    // Cumulative monitor (trapezoid) and its inverse at equal shares: the equidistributed faces.
    std::vector<double> C(K, 0.0);
    for (std::size_t k = 1; k < K; ++k) C[k] = C[k - 1] + 0.5 * (m[k] + m[k - 1]) * (z[k] - z[k - 1]);
    std::vector<double> faces(static_cast<std::size_t>(cells) + 1);
    std::size_t k = 0;
    for (int i = 0; i <= cells; ++i) {
        const double c = C[K - 1] * i / cells;
        while (k + 2 < K && C[k + 1] < c) ++k;
        const double a = C[k + 1] > C[k] ? std::clamp((c - C[k]) / (C[k + 1] - C[k]), 0.0, 1.0) : 0.0;
        faces[i] = z[k] + a * (z[k + 1] - z[k]);
    }
    faces[0] = 0.0;
    faces[cells] = length;
    // Smoothness: h_i = min_j h_j r^|i - j| (a forward and a backward sweep), then all widths scaled so
    // that they end at the lid; the scaling keeps every ratio.
    std::vector<double> h(static_cast<std::size_t>(cells));
    for (int i = 0; i < cells; ++i) h[i] = faces[i + 1] - faces[i];
    for (int i = 1; i < cells; ++i) h[i] = std::min(h[i], adapt_max_ratio * h[i - 1]);
    for (int i = cells - 2; i >= 0; --i) h[i] = std::min(h[i], adapt_max_ratio * h[i + 1]);
    double sum = 0.0;
    for (double w : h) sum += w;
    for (int i = 0; i < cells; ++i) faces[i + 1] = faces[i] + h[i] * (length / sum);
    faces[cells] = length;
    for (int i = 0; i < cells; ++i)
        if (!(faces[i + 1] > faces[i])) throw std::logic_error("adapted grid: a cell degenerated (report this as a bug)");
    return faces;
}

std::vector<double> remap_conservative(const Semidiscretization& sd, const double* U, const std::vector<double>& faces_to) {
    const int M = sd.cells(), d = sd.dof();
    const int Mn = static_cast<int>(faces_to.size()) - 1;
    if (Mn < 1 || faces_to.front() != 0.0 || std::abs(faces_to.back() - sd.length()) > 1e-12 * sd.length())
        throw std::invalid_argument("remap: the new faces must run from the wall to the lid");
    std::vector<double> out(static_cast<std::size_t>(Mn) * d, 0.0);
    int j = 0; // old cell overlapping the current new cell's lower part
    for (int i = 0; i < Mn; ++i) {
        const double a = faces_to[i], b = i + 1 == Mn ? sd.length() : faces_to[i + 1];
        if (!(b > a)) throw std::invalid_argument("remap: the new faces must increase strictly");
        while (j < M - 1 && sd.face(j + 1) <= a) ++j;
        double* o = &out[static_cast<std::size_t>(i) * d];
        for (int jj = j; jj < M && sd.face(jj) < b; ++jj) {
            const double w = std::min(b, sd.face(jj + 1)) - std::max(a, sd.face(jj));
            if (w <= 0.0) continue;
            for (int c = 0; c < d; ++c) o[c] += w * U[static_cast<std::size_t>(jj) * d + c];
        }
        for (int c = 0; c < d; ++c) o[c] /= b - a;
    }
    return out;
}

void restore_mass(const Semidiscretization& sd, std::vector<double>& U, double mass) {
    if (U.size() != static_cast<std::size_t>(sd.size()))
        throw std::invalid_argument(fmt::format("restore_mass: {} values for {} unknowns", U.size(), sd.size()));
    const double now = sd.mass(U.data());
    if (!(now > 0.0) || !std::isfinite(now) || !(mass > 0.0) || !std::isfinite(mass) ||
        !(std::abs(now - mass) <= 1e-6 * mass))
        throw std::invalid_argument(fmt::format("restore_mass: the state's mass {} is not within 1e-6 of {}", now, mass));
    const double f = mass / now;
    for (double& u : U) u *= f;
}

} // namespace granshock::continuum
