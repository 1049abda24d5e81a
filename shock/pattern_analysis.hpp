#pragma once
// What an oscillated layer's envelope says about its pattern (docs/physics.md, "Patterns"): the mean
// power spectrum over the recorded cycles, its most intense mode's amplitude and wavelength, the
// period in cycles from how the pattern's modes correlate across cycles, and a classification from the
// spectrum's peaks and their angles. Pure arithmetic on a sequence of envelopes, no I/O.
#include <string>
#include <vector>

#include "shock/fourier.hpp"

namespace granshock {

// Envelopes h(x[, y]) of `cycles` consecutive cycles on a periodic grid of nx x ny columns (ny = 1: a
// line along x), layout [cycle][ix][iy]; column (ix, iy) is centred at ((ix + 1/2) lx / nx, (iy + 1/2) ly / ny).
struct EnvelopeSeries {
    int nx = 0, ny = 1, cycles = 0;
    double lx = 0, ly = 0;
    std::vector<double> h;
    std::size_t columns() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
    const double* cycle(int c) const { return h.data() + static_cast<std::size_t>(c) * columns(); }
};

enum class PatternKind { flat, stripes, squares, hexagons, disordered };
const char* pattern_kind_name(PatternKind k);

// The classification's thresholds, documented in docs/physics.md ("Patterns").
struct PatternThresholds {
    double flat_amplitude = 0.2;   // sigma: below this cosine amplitude of the strongest mode, flat
    double peak_ratio = 0.25;      // a peak counts when its mode's power is at least this share of the strongest's
    double peak_fraction = 0.1;    // disordered when the peaks carry less than this share of the variance
    double angle_tolerance = 10.0; // degrees: squares' pairs at 90 +- this, hexagons' at 60 +- this
    double wavenumber_tolerance = 0.15; // relative spread of |k| allowed among a square's or hexagon's pairs
    double period_correlation = 0.5;    // the pattern repeats after d cycles when its correlation at lag d is above this
};

// One spectral peak: a local maximum of the mean power over the half-plane of modes (a +-k pair counted
// once), at signed wavenumber indices (m, n).
struct SpectralPeak {
    int m = 0, n = 0;
    double power = 0;      // mean |H|^2 at the mode itself
    double band_power = 0; // mean |H|^2 of the mode and its neighbours (leakage of an incommensurate wave)
    double kx = 0, ky = 0; // wave vector / (2 pi), 1/sigma
};

struct PatternAnalysis {
    PowerSpectrum spectrum;            // mean over the cycles
    double variance = 0;               // mean over the cycles of the envelope's variance (sum of the spectrum)
    double amplitude = 0;              // sigma: 2 sqrt(power) of the strongest mode (a cosine's amplitude)
    double wavelength = 0;             // sigma: 1 / |k| of the strongest mode
    std::vector<SpectralPeak> peaks;   // the pattern's waves: strongest first, above peak_ratio of the strongest
    std::vector<SpectralPeak> harmonics; // peaks above peak_ratio that are sums or differences of stronger waves
    double peak_fraction = 0;          // share of the variance in the bands of the peaks and harmonics (both of each +-k pair)
    PatternKind kind = PatternKind::flat;
    std::vector<double> correlation;   // [d] for d = 0 .. 4 (fewer with fewer cycles): the peaks' lag-d correlation
    int period = 0;                    // cycles after which the pattern repeats: 1, 2 or 4; 0 = none found (or flat)
};

// Throws std::invalid_argument for an empty or inconsistent series (sizes, box, a value not finite).
PatternAnalysis analyse_pattern(const EnvelopeSeries& s, const PatternThresholds& th = {});

// The classification alone, from a mean spectrum and its variance (what analyse_pattern uses).
PatternKind classify_peaks(const std::vector<SpectralPeak>& peaks, double amplitude, double peak_fraction,
                           bool two_dimensional, const PatternThresholds& th);

} // namespace granshock
