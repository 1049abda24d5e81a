#pragma once
// The discrete Fourier transform of the pattern analysis (docs/physics.md, "Patterns"), written here so
// that granshock needs no FFT library: a mixed-radix Cooley-Tukey transform for any length (each prime
// factor p of n costs n p operations, so a prime length is a plain O(n^2) DFT), applied separably along
// each axis for a 2D grid. Forward sign convention, no normalisation:
//     X[k] = sum_j x[j] exp(-2 pi i j k / n).
#include <complex>
#include <cstddef>
#include <vector>

namespace granshock {

class Dft {
public:
    explicit Dft(std::size_t n); // n >= 1
    std::size_t size() const { return n_; }
    // out[k] = sum_j in[j * stride] exp(-2 pi i j k / n), for k < n; out must not alias in.
    void forward(const std::complex<double>* in, std::size_t stride, std::complex<double>* out) const;

private:
    void step(const std::complex<double>* in, std::size_t stride, std::complex<double>* out, std::size_t n,
              std::size_t level) const;
    std::size_t n_;
    std::vector<std::size_t> factors_;           // prime factors of n, smallest first
    std::vector<std::complex<double>> twiddle_;  // exp(-2 pi i j / n), j < n
    mutable std::vector<std::complex<double>> scratch_;
};

// The power spectrum of a real field on a periodic grid of nx x ny columns (ny = 1: a line) with the
// mean removed: with H(m, n) = (1 / (nx ny)) sum_{i,j} h(i, j) exp(-2 pi i (m i / nx + n j / ny)),
// power(m, n) = |H(m, n)|^2 for every mode but (0, 0), which is 0. Parseval: the sum of the power over
// all modes is the variance of h over the grid. Layout [m][n], m < nx, n < ny; mode m stands for the
// signed wavenumber index m or m - nx, whichever is smaller in size (signed_index).
struct PowerSpectrum {
    int nx = 0, ny = 1;
    double lx = 0, ly = 0;    // the box: mode (m, n) has wave vector 2 pi (m' / lx, n' / ly) for signed m', n'
    std::vector<double> power;
    double at(int m, int n) const { return power[static_cast<std::size_t>(m) * static_cast<std::size_t>(ny) + static_cast<std::size_t>(n)]; }
};

// The signed wavenumber index of mode m on a grid of n: m for m <= n / 2, else m - n.
int signed_index(int m, int n);

// Computes the spectrum of h ([ix][iy], row-major) into `out` (reshaped as needed); `fx`, `fy` are
// transforms of lengths nx and ny. `work` is the complex work array, kept by the caller between calls so
// that a sequence of cycles allocates once.
void power_spectrum(const double* h, const Dft& fx, const Dft& fy, double lx, double ly,
                    std::vector<std::complex<double>>& work, PowerSpectrum& out);

// The complex mode amplitude H(m, n) as defined above for one mode: what the period analysis follows
// from cycle to cycle (a direct sum, O(nx ny)).
std::complex<double> mode_amplitude(const double* h, int nx, int ny, int m, int n);

} // namespace granshock
