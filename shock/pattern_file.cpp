#include "shock/pattern_file.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "shock/errors.hpp"
#include "shock/hdf5_file.hpp"

namespace granshock {

using namespace hdf5;

namespace {

constexpr const char* kFormat = "granshock-patterns";
constexpr double kFormatVersion = 1;

void write_contents(const PatternFile& f, hid_t file) {
    const EnvelopeSeries& e = f.envelope;
    if (e.nx < 1 || e.ny < 1 || e.cycles < 0 || e.h.size() != e.columns() * static_cast<std::size_t>(e.cycles) ||
        f.cycle.size() != static_cast<std::size_t>(e.cycles))
        throw std::invalid_argument("pattern file: the envelope's shape and the cycle list disagree");
    put_string_attr(file, "format", kFormat);
    put_double_attr(file, "format_version", kFormatVersion);
    put_string_attr(file, "scene", f.scene);
    put_string_attr(file, "scene_source", f.scene_source);
    put_string_attr(file, "granshock_version", f.granshock_version);
    put_double_attr(file, "lx", e.lx);
    put_double_attr(file, "ly", e.ly);
    put_double_attr(file, "envelope_phase", f.envelope_phase);

    const auto C = static_cast<hsize_t>(e.cycles), NX = static_cast<hsize_t>(e.nx), NY = static_cast<hsize_t>(e.ny);
    const bool two_d = e.ny > 1;
    std::vector<double> x(NX), y(NY);
    for (hsize_t i = 0; i < NX; ++i) x[i] = (static_cast<double>(i) + 0.5) * e.lx / e.nx;
    for (hsize_t j = 0; j < NY; ++j) y[j] = (static_cast<double>(j) + 0.5) * e.ly / e.ny;
    Handle cyc = put_dataset(file, "cycle", f.cycle, {C}, "1", "cycle index of the recorded envelope (0: the run's first)");
    Handle xs = put_dataset(file, "x", x, {NX}, "sigma", "column centre, x");
    check(H5DSset_scale(cyc.get(), "cycle"), "scale cycle");
    check(H5DSset_scale(xs.get(), "x"), "scale x");
    Handle ys;
    if (two_d) {
        ys = put_dataset(file, "y", y, {NY}, "sigma", "column centre, y");
        check(H5DSset_scale(ys.get(), "y"), "scale y");
    }
    const std::vector<hsize_t> dims = two_d ? std::vector<hsize_t>{C, NX, NY} : std::vector<hsize_t>{C, NX};
    Handle env = put_dataset(file, "envelope", e.h, dims, "sigma",
                             "height above the plate's lowest position at which the column's coarse-grained volume "
                             "fraction falls below 0.2, at the plate's upward passage through its mean position");
    check(H5DSattach_scale(env.get(), cyc.get(), 0), "attach cycle to envelope");
    check(H5DSattach_scale(env.get(), xs.get(), 1), "attach x to envelope");
    if (two_d) check(H5DSattach_scale(env.get(), ys.get(), 2), "attach y to envelope");
    write_stats(file, f.stats, f.stats_text);
}

double get_double_attr(hid_t obj, const char* name, const std::string& where) {
    if (H5Aexists(obj, name) <= 0) throw InputError(fmt::format("{}: not a granshock patterns file (no attribute '{}')", where, name));
    Handle attr = checked(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose, std::string("open attribute ") + name);
    Handle type = checked(H5Aget_type(attr.get()), H5Tclose, "attribute type");
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_FLOAT && cls != H5T_INTEGER) throw InputError(fmt::format("{}: attribute '{}' is not a number", where, name));
    require_single_value(attr.get(), name, where);
    double v = 0;
    if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0) throw InputError(fmt::format("{}: attribute '{}' cannot be read", where, name));
    return v;
}

void validate(const PatternFile& f, const std::vector<double>& x, const std::vector<double>& y, const std::string& path) {
    const EnvelopeSeries& e = f.envelope;
    require_increasing(f.cycle, "cycle", 0.0, 1e15, path);
    for (std::size_t i = 0; i < f.cycle.size(); ++i)
        if (f.cycle[i] != std::floor(f.cycle[i])) throw InputError(fmt::format("{}: /cycle[{}] = {:g} is not a whole cycle", path, i, f.cycle[i]));
    require_increasing(x, "x", 0.0, e.lx, path);
    if (e.ny > 1) require_increasing(y, "y", 0.0, e.ly, path);
    for (std::size_t i = 0; i < e.h.size(); ++i)
        if (!std::isfinite(e.h[i]) || e.h[i] < 0)
            throw InputError(fmt::format("{}: /envelope holds {:g} at flat index {}; a height is finite and >= 0", path, e.h[i], i));
    auto stat = [&](const char* name) {
        const auto it = f.stats.find(name);
        if (it == f.stats.end()) throw InputError(fmt::format("{}: /stats has no attribute '{}'", path, name));
        if (!std::isfinite(it->second) || it->second < 0)
            throw InputError(fmt::format("{}: /stats attribute '{}' = {:g}, expected a finite value >= 0", path, name, it->second));
        return it->second;
    };
    stat("pattern_amplitude");
    stat("pattern_wavelength");
    const double period = stat("pattern_period");
    if (period != 0 && period != 1 && period != 2 && period != 4)
        throw InputError(fmt::format("{}: /stats attribute 'pattern_period' = {:g}, expected 0, 1, 2 or 4", path, period));
    const auto kind = f.stats_text.find("pattern_kind");
    if (kind == f.stats_text.end()) throw InputError(fmt::format("{}: /stats has no attribute 'pattern_kind'", path));
    bool known = false;
    for (PatternKind k : {PatternKind::flat, PatternKind::stripes, PatternKind::squares, PatternKind::hexagons, PatternKind::disordered})
        known = known || kind->second == pattern_kind_name(k);
    if (!known)
        throw InputError(fmt::format("{}: /stats attribute 'pattern_kind' = \"{}\", expected flat, stripes, squares, hexagons or "
                                     "disordered", path, kind->second));
}

} // namespace

void put_pattern_stats(const PatternAnalysis& a, std::map<std::string, double>& stats, std::map<std::string, std::string>& text) {
    stats["pattern_amplitude"] = a.amplitude;
    stats["pattern_wavelength"] = a.wavelength;
    stats["pattern_period"] = a.period;
    stats["pattern_peaks"] = static_cast<double>(a.peaks.size());
    stats["pattern_peak_fraction"] = a.peak_fraction;
    stats["envelope_variance"] = a.variance;
    for (int d : {1, 2, 4})
        if (d < static_cast<int>(a.correlation.size())) stats[fmt::format("pattern_correlation_{}", d)] = a.correlation[static_cast<std::size_t>(d)];
    text["pattern_kind"] = pattern_kind_name(a.kind);
}

void write_pattern_file(const PatternFile& f, const std::string& path, bool force) {
    write_file_atomically(path, force, [&](hid_t file) { write_contents(f, file); });
}

std::uint64_t expected_pattern_file_bytes(int nx, int ny, int cycles, std::size_t scene_bytes) {
    const auto cols = static_cast<std::uint64_t>(nx) * static_cast<std::uint64_t>(ny);
    return 8 * (cols * static_cast<std::uint64_t>(cycles) + static_cast<std::uint64_t>(nx + ny + cycles)) + 4 * scene_bytes + (256u << 10);
}

PatternFile read_pattern_file(const std::string& path) {
    const Handle file = open_for_reading(path, "patterns");
    const char* kind = "patterns";
    PatternFile f;
    const std::string format = get_string_attr(file.get(), "format", path, kind);
    if (format != kFormat) throw InputError(fmt::format("{}: format = \"{}\", expected \"{}\"", path, format, kFormat));
    const double version = get_double_attr(file.get(), "format_version", path);
    if (version != kFormatVersion)
        throw InputError(fmt::format("{}: format_version = {:g}; this granshock reads version {:g}", path, version, kFormatVersion));
    f.scene = get_string_attr(file.get(), "scene", path, kind);
    f.scene_source = get_string_attr(file.get(), "scene_source", path, kind);
    f.granshock_version = get_string_attr(file.get(), "granshock_version", path, kind);
    EnvelopeSeries& e = f.envelope;
    e.lx = get_double_attr(file.get(), "lx", path);
    e.ly = get_double_attr(file.get(), "ly", path);
    f.envelope_phase = get_double_attr(file.get(), "envelope_phase", path);
    for (auto [v, name] : {std::pair{e.lx, "lx"}, std::pair{e.ly, "ly"}})
        if (!std::isfinite(v) || !(v > 0)) throw InputError(fmt::format("{}: attribute '{}' = {:g}, expected a box side > 0", path, name, v));
    if (!(f.envelope_phase >= 0 && f.envelope_phase < 1))
        throw InputError(fmt::format("{}: attribute 'envelope_phase' = {:g} is outside [0, 1)", path, f.envelope_phase));

    std::vector<hsize_t> dims;
    std::vector<double> x, y;
    if (!get_dataset(file.get(), "cycle", f.cycle, dims, path) || dims.size() != 1)
        throw InputError(fmt::format("{}: no /cycle dataset of rank 1", path));
    if (!get_dataset(file.get(), "x", x, dims, path) || dims.size() != 1) throw InputError(fmt::format("{}: no /x dataset of rank 1", path));
    const bool has_y = get_dataset(file.get(), "y", y, dims, path);
    if (has_y && dims.size() != 1) throw InputError(fmt::format("{}: /y is not of rank 1", path));
    if (!get_dataset(file.get(), "envelope", e.h, dims, path, 3)) throw InputError(fmt::format("{}: no /envelope dataset", path));
    const std::size_t want = has_y ? 3 : 2;
    if (dims.size() != want || dims[0] != f.cycle.size() || dims[1] != x.size() || (has_y && dims[2] != y.size()))
        throw InputError(fmt::format("{}: /envelope is not [cycle={}, x={}{}]", path, f.cycle.size(), x.size(),
                                     has_y ? fmt::format(", y={}", y.size()) : std::string()));
    if (x.empty() || (has_y && y.empty())) throw InputError(fmt::format("{}: /x or /y holds no column", path));
    e.cycles = static_cast<int>(f.cycle.size());
    e.nx = static_cast<int>(x.size());
    e.ny = has_y ? static_cast<int>(y.size()) : 1;
    read_stats(file.get(), path, f.stats, f.stats_text);
    validate(f, x, y, path);
    return f;
}

bool is_pattern_file(const std::string& path) {
    try {
        const Handle file = open_for_reading(path, "patterns");
        return H5Aexists(file.get(), "format") > 0 && get_string_attr(file.get(), "format", path, "patterns") == kFormat;
    } catch (const std::exception&) {
        return false;
    }
}

} // namespace granshock
