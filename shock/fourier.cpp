#include "shock/fourier.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granshock {

Dft::Dft(std::size_t n) : n_(n) {
    if (n == 0) throw std::invalid_argument("Dft: length must be at least 1");
    for (std::size_t m = n, p = 2; m > 1;) {
        if (p * p > m) p = m; // what is left is prime
        if (m % p == 0) {
            factors_.push_back(p);
            m /= p;
        } else {
            ++p;
        }
    }
    twiddle_.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
        const double a = -2.0 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(n);
        twiddle_[j] = {std::cos(a), std::sin(a)};
    }
    std::size_t pmax = 1;
    for (auto p : factors_) pmax = std::max(pmax, p);
    scratch_.resize(pmax);
}

void Dft::forward(const std::complex<double>* in, std::size_t stride, std::complex<double>* out) const {
    step(in, stride, out, n_, 0);
}

// Decimation in time: a length-n transform with smallest prime factor p is p transforms of length m = n / p
// of the inputs j = q (mod p), then for each k < m the p outputs k + m s (s < p) from
//     X[k + m s] = sum_q exp(-2 pi i q (k + m s) / n) X_q[k],
// = sum_q exp(-2 pi i q s / p) [exp(-2 pi i q k / n) X_q[k]], which reads exactly the p places it writes, so
// the combination is in place.
void Dft::step(const std::complex<double>* in, std::size_t stride, std::complex<double>* out, std::size_t n,
               std::size_t level) const {
    if (n == 1) {
        out[0] = in[0];
        return;
    }
    const std::size_t p = factors_[level], m = n / p, scale = n_ / n; // exp(-2 pi i e / n) = twiddle_[(e mod n) scale]
    for (std::size_t q = 0; q < p; ++q) step(in + q * stride, stride * p, out + q * m, m, level + 1);
    std::complex<double>* t = scratch_.data();
    for (std::size_t k = 0; k < m; ++k) {
        for (std::size_t q = 0; q < p; ++q) t[q] = twiddle_[((q * k) % n) * scale] * out[q * m + k];
        for (std::size_t s = 0; s < p; ++s) {
            std::complex<double> acc = t[0];
            for (std::size_t q = 1; q < p; ++q) acc += t[q] * twiddle_[((q * m * s) % n) * scale]; // exp(-2 pi i q s / p)
            out[k + m * s] = acc;
        }
    }
}

int signed_index(int m, int n) { return m <= n / 2 ? m : m - n; }

void power_spectrum(const double* h, const Dft& fx, const Dft& fy, double lx, double ly,
                    std::vector<std::complex<double>>& work, PowerSpectrum& out) {
    const std::size_t nx = fx.size(), ny = fy.size(), N = nx * ny;
    work.resize(2 * N + std::max(nx, ny));
    std::complex<double>* a = work.data();     // the field, then its transform along y
    std::complex<double>* b = a + N;           // the 2D transform
    std::complex<double>* line = b + N;        // one column's transform along x
    double mean = 0;
    for (std::size_t i = 0; i < N; ++i) mean += h[i];
    mean /= static_cast<double>(N);
    for (std::size_t i = 0; i < N; ++i) b[i] = h[i] - mean;
    for (std::size_t ix = 0; ix < nx; ++ix) fy.forward(b + ix * ny, 1, a + ix * ny);
    for (std::size_t iy = 0; iy < ny; ++iy) {
        fx.forward(a + iy, ny, line);
        for (std::size_t m = 0; m < nx; ++m) b[m * ny + iy] = line[m];
    }
    out.nx = static_cast<int>(nx);
    out.ny = static_cast<int>(ny);
    out.lx = lx;
    out.ly = ly;
    out.power.resize(N);
    const double norm = 1.0 / static_cast<double>(N);
    for (std::size_t i = 0; i < N; ++i) out.power[i] = std::norm(b[i] * norm);
    out.power[0] = 0.0; // the mean is removed; its round-off is not a mode
}

std::complex<double> mode_amplitude(const double* h, int nx, int ny, int m, int n) {
    std::complex<double> acc = 0;
    double mean = 0;
    const std::size_t N = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
    for (std::size_t i = 0; i < N; ++i) mean += h[i];
    mean /= static_cast<double>(N);
    for (int ix = 0; ix < nx; ++ix)
        for (int iy = 0; iy < ny; ++iy) {
            const double a = -2.0 * std::numbers::pi *
                             (static_cast<double>((static_cast<long long>(m) * ix) % nx) / nx +
                              static_cast<double>((static_cast<long long>(n) * iy) % ny) / ny);
            acc += (h[static_cast<std::size_t>(ix) * static_cast<std::size_t>(ny) + static_cast<std::size_t>(iy)] - mean) *
                   std::complex<double>(std::cos(a), std::sin(a));
        }
    return acc / static_cast<double>(N);
}

} // namespace granshock
