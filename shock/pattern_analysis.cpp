// docs/physics.md, "Patterns": the definitions and thresholds implemented here.
#include "shock/pattern_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <string>

namespace granshock {

namespace {

void check_series(const EnvelopeSeries& s) {
    if (s.nx < 1 || s.ny < 1) throw std::invalid_argument("pattern analysis: the grid needs at least one column each way");
    if (s.cycles < 1) throw std::invalid_argument("pattern analysis: no cycles recorded");
    if (!(s.lx > 0) || !(s.ly > 0) || !std::isfinite(s.lx) || !std::isfinite(s.ly))
        throw std::invalid_argument("pattern analysis: the box sides must be positive and finite");
    if (s.h.size() != s.columns() * static_cast<std::size_t>(s.cycles))
        throw std::invalid_argument("pattern analysis: " + std::to_string(s.h.size()) + " heights for " +
                                    std::to_string(s.cycles) + " cycles of " + std::to_string(s.columns()) + " columns");
    for (std::size_t i = 0; i < s.h.size(); ++i)
        if (!std::isfinite(s.h[i])) throw std::invalid_argument("pattern analysis: height " + std::to_string(i) + " is not finite");
}

std::size_t wrap(int i, int n) { return static_cast<std::size_t>(((i % n) + n) % n); }

// Power of mode (m, n) in signed indices, periodic in index space.
double power_at(const PowerSpectrum& sp, int m, int n) { return sp.power[wrap(m, sp.nx) * static_cast<std::size_t>(sp.ny) + wrap(n, sp.ny)]; }

// The modes a peak's band holds: itself and its neighbours along the axes the grid has.
template <class F>
void for_each_neighbour(const PowerSpectrum& sp, int m, int n, F&& f) {
    const int rx = sp.nx > 1 ? 1 : 0, ry = sp.ny > 1 ? 1 : 0;
    for (int dm = -rx; dm <= rx; ++dm)
        for (int dn = -ry; dn <= ry; ++dn)
            if (dm != 0 || dn != 0) f(m + dm, n + dn);
}

// One of each +-k pair: n' > 0, or n' = 0 and m' > 0 (signed indices).
bool in_half_plane(int m, int n) { return n > 0 || (n == 0 && m > 0); }

SpectralPeak make_peak(const PowerSpectrum& sp, int m, int n) {
    SpectralPeak p;
    p.m = m;
    p.n = n;
    p.power = power_at(sp, m, n);
    p.band_power = p.power;
    for_each_neighbour(sp, m, n, [&](int a, int b) { p.band_power += power_at(sp, a, b); });
    p.kx = m / sp.lx;
    p.ky = n / sp.ly;
    return p;
}

// Local maxima of the spectrum in the half-plane; a tie between neighbours goes to the earlier mode in
// index order, so a flat-topped peak is one peak.
std::vector<SpectralPeak> local_maxima(const PowerSpectrum& sp) {
    std::vector<SpectralPeak> out;
    for (int a = 0; a < sp.nx; ++a)
        for (int b = 0; b < sp.ny; ++b) {
            const int m = signed_index(a, sp.nx), n = signed_index(b, sp.ny);
            if (!in_half_plane(m, n)) continue;
            const double P = power_at(sp, m, n);
            if (!(P > 0)) continue;
            bool peak = true;
            for_each_neighbour(sp, m, n, [&](int c, int d) {
                const double Q = power_at(sp, c, d);
                const std::size_t here = wrap(m, sp.nx) * sp.ny + wrap(n, sp.ny), there = wrap(c, sp.nx) * sp.ny + wrap(d, sp.ny);
                if (Q > P || (Q == P && there < here)) peak = false;
            });
            if (peak) out.push_back(make_peak(sp, m, n));
        }
    std::sort(out.begin(), out.end(), [](const SpectralPeak& x, const SpectralPeak& y) { return x.power > y.power; });
    return out;
}

double wavenumber(const SpectralPeak& p) { return std::hypot(p.kx, p.ky); }

// Whether (m, n) is, within one index each way and up to sign and aliasing, a +- b.
bool is_combination(const SpectralPeak& k, const SpectralPeak& a, const SpectralPeak& b, int nx, int ny) {
    for (int sb : {1, -1})
        for (int sk : {1, -1}) {
            const int dm = static_cast<int>(wrap(sk * k.m - a.m - sb * b.m, nx)), dn = static_cast<int>(wrap(sk * k.n - a.n - sb * b.n, ny));
            const bool mx = dm <= 1 || dm >= nx - 1, my = dn <= 1 || dn >= ny - 1;
            if (mx && my) return true;
        }
    return false;
}

// The acute angle between two +-k pairs, in degrees.
double pair_angle(const SpectralPeak& a, const SpectralPeak& b) {
    const double c = std::abs(a.kx * b.kx + a.ky * b.ky) / (wavenumber(a) * wavenumber(b));
    return std::acos(std::min(1.0, c)) * 180.0 / std::numbers::pi;
}

bool similar_wavenumbers(const std::vector<SpectralPeak>& p, double tol) {
    double lo = HUGE_VAL, hi = 0;
    for (const auto& q : p) {
        lo = std::min(lo, wavenumber(q));
        hi = std::max(hi, wavenumber(q));
    }
    return hi - lo <= tol * hi;
}

// Correlation at lag d of the peaks' complex mode amplitudes a_c(k) over the cycles:
//   r(d) = sum_c sum_k Re[a_c(k) conj(a_{c+d}(k))] / sqrt(sum |a_c|^2 sum |a_{c+d}|^2).
std::vector<double> lag_correlations(const EnvelopeSeries& s, const std::vector<SpectralPeak>& peaks) {
    const int C = s.cycles, K = static_cast<int>(peaks.size());
    std::vector<std::complex<double>> a(static_cast<std::size_t>(C) * static_cast<std::size_t>(K));
    for (int c = 0; c < C; ++c)
        for (int k = 0; k < K; ++k) a[static_cast<std::size_t>(c * K + k)] = mode_amplitude(s.cycle(c), s.nx, s.ny, peaks[k].m, peaks[k].n);
    std::vector<double> r;
    for (int d = 0; d <= 4 && d < C; ++d) {
        double num = 0, n1 = 0, n2 = 0;
        for (int c = 0; c + d < C; ++c)
            for (int k = 0; k < K; ++k) {
                const auto x = a[static_cast<std::size_t>(c * K + k)], y = a[static_cast<std::size_t>((c + d) * K + k)];
                num += (x * std::conj(y)).real();
                n1 += std::norm(x);
                n2 += std::norm(y);
            }
        r.push_back(n1 > 0 && n2 > 0 ? num / std::sqrt(n1 * n2) : 0.0);
    }
    return r;
}

} // namespace

const char* pattern_kind_name(PatternKind k) {
    switch (k) {
    case PatternKind::flat: return "flat";
    case PatternKind::stripes: return "stripes";
    case PatternKind::squares: return "squares";
    case PatternKind::hexagons: return "hexagons";
    case PatternKind::disordered: return "disordered";
    }
    return "?";
}

PatternKind classify_peaks(const std::vector<SpectralPeak>& peaks, double amplitude, double peak_fraction,
                           bool two_dimensional, const PatternThresholds& th) {
    if (peaks.empty() || amplitude < th.flat_amplitude) return PatternKind::flat;
    if (peak_fraction < th.peak_fraction) return PatternKind::disordered;
    if (peaks.size() == 1) return PatternKind::stripes;
    if (!two_dimensional || peaks.size() > 3 || !similar_wavenumbers(peaks, th.wavenumber_tolerance)) return PatternKind::disordered;
    const double target = peaks.size() == 2 ? 90.0 : 60.0;
    for (std::size_t i = 0; i < peaks.size(); ++i)
        for (std::size_t j = i + 1; j < peaks.size(); ++j)
            if (std::abs(pair_angle(peaks[i], peaks[j]) - target) > th.angle_tolerance) return PatternKind::disordered;
    return peaks.size() == 2 ? PatternKind::squares : PatternKind::hexagons;
}

PatternAnalysis analyse_pattern(const EnvelopeSeries& s, const PatternThresholds& th) {
    check_series(s);
    PatternAnalysis out;
    // The mean power spectrum over the cycles: an f/2 pattern inverts every cycle, so its envelopes
    // would cancel in a mean, but its power does not.
    const Dft fx(static_cast<std::size_t>(s.nx)), fy(static_cast<std::size_t>(s.ny));
    std::vector<std::complex<double>> work;
    PowerSpectrum one;
    out.spectrum.power.assign(s.columns(), 0.0);
    for (int c = 0; c < s.cycles; ++c) {
        power_spectrum(s.cycle(c), fx, fy, s.lx, s.ly, work, one);
        for (std::size_t i = 0; i < one.power.size(); ++i) out.spectrum.power[i] += one.power[i] / s.cycles;
    }
    out.spectrum.nx = s.nx;
    out.spectrum.ny = s.ny;
    out.spectrum.lx = s.lx;
    out.spectrum.ly = s.ly;
    for (double p : out.spectrum.power) out.variance += p;

    std::vector<SpectralPeak> maxima = local_maxima(out.spectrum);
    if (maxima.empty()) return out; // a constant envelope: flat, amplitude 0
    out.amplitude = 2.0 * std::sqrt(maxima[0].power);
    out.wavelength = 1.0 / wavenumber(maxima[0]);

    // The peaks: maxima above peak_ratio of the strongest. A peak at a sum or difference of two stronger
    // fundamentals, at a wavenumber apart from the strongest's, is a harmonic of the pattern's shape (2k of
    // a non-sinusoidal stripe, k1 + k2 of squares) and does not count as a further wave; the third pair of
    // hexagons is k1 + k2 too, but at the same wavenumber, and counts.
    double in_peaks = 0;
    const double k0 = wavenumber(maxima[0]);
    for (const auto& p : maxima) {
        if (p.power < th.peak_ratio * maxima[0].power) break;
        in_peaks += 2.0 * p.band_power;
        bool harmonic = false;
        if (std::abs(wavenumber(p) - k0) > th.wavenumber_tolerance * k0)
            for (std::size_t i = 0; i < out.peaks.size() && !harmonic; ++i)
                for (std::size_t j = i; j < out.peaks.size() && !harmonic; ++j)
                    harmonic = is_combination(p, out.peaks[i], out.peaks[j], s.nx, s.ny);
        (harmonic ? out.harmonics : out.peaks).push_back(p);
    }
    out.peak_fraction = out.variance > 0 ? std::min(1.0, in_peaks / out.variance) : 0.0;
    out.kind = classify_peaks(out.peaks, out.amplitude, out.peak_fraction, s.nx > 1 && s.ny > 1, th);

    out.correlation = lag_correlations(s, out.peaks);
    if (out.kind != PatternKind::flat)
        for (int d : {1, 2, 4})
            if (d < static_cast<int>(out.correlation.size()) && out.correlation[static_cast<std::size_t>(d)] >= th.period_correlation) {
                out.period = d;
                break;
            }
    return out;
}

} // namespace granshock
