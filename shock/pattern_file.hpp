#pragma once
// Pattern files, written by `granshock patterns`: a small format of their own (not a profile: they hold
// no (phase, z) fields), readable by h5py. Root attributes `format` = "granshock-patterns",
// `format_version` = 1, `scene` (effective TOML), `scene_source` (verbatim), `granshock_version`, `lx`, `ly`
// (the box, sigma) and `envelope_phase` (ft of the recording instant). Datasets, each with `units` and
// `long_name`: the dimension scales /cycle [C] (cycle index since the start of the run), /x [nx] and, for a
// 2D grid only, /y [ny] (column centres); /envelope [cycle, x] or [cycle, x, y], the envelope heights. The
// group /stats holds the run's scalars as attributes: the pattern's (pattern_amplitude, pattern_wavelength,
// pattern_kind, pattern_period, ...) and the MD run's (collisions_per_second, ...). Writes are atomic.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "shock/pattern_analysis.hpp"

namespace granshock {

struct PatternFile {
    std::string scene, scene_source, granshock_version;
    double envelope_phase = 0.25;
    EnvelopeSeries envelope;            // its lx, ly are the box's
    std::vector<double> cycle;          // [C] the run's cycle index of each recorded envelope
    std::map<std::string, double> stats;
    std::map<std::string, std::string> stats_text;
};

// The analysis as /stats entries: pattern_amplitude, pattern_wavelength (sigma), pattern_kind (a word),
// pattern_period (cycles; 0: none), and pattern_peaks, pattern_peak_fraction, pattern_correlation_1/2/4.
void put_pattern_stats(const PatternAnalysis& a, std::map<std::string, double>& stats,
                       std::map<std::string, std::string>& text);

// Throws InputError if `path` exists and !force; std::runtime_error on an HDF5 failure (no file is left),
// std::invalid_argument if the envelope's shape and the cycle list disagree.
void write_pattern_file(const PatternFile& f, const std::string& path, bool force);

// About how many bytes a pattern file of C cycles of nx x ny columns takes, with its scene text.
std::uint64_t expected_pattern_file_bytes(int nx, int ny, int cycles, std::size_t scene_bytes);

// Throws InputError naming the object if the file is missing, not HDF5, not a pattern file, or holds
// anything a reader could not rely on (shapes, scales in order and inside the box, heights finite and
// >= 0, the pattern statistics present and in range).
PatternFile read_pattern_file(const std::string& path);

// Whether `path` is an HDF5 file whose root says format = "granshock-patterns" (never throws): which
// reader a command that takes either kind of file should use.
bool is_pattern_file(const std::string& path);

} // namespace granshock
