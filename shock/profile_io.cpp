// HDF5 serialisation of Profile, on the shared helpers of shock/hdf5_file.hpp.
#include "shock/profile_io.hpp"

#include <cmath>
#include <filesystem>
#include <functional>
#include <vector>

#include <fmt/format.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include "shock/errors.hpp"
#include "shock/hdf5_file.hpp"

namespace granshock {

using namespace hdf5;

namespace {

struct Meta { const char* units; const char* long_name; };

// The file's units are products of the reduced-unit symbols of kReducedUnits with integer exponents,
// "sigma^2 tau^-2", so that a unit library parses them once the three symbols are defined (docs/manual.md,
// "Conventions and units"; docs/physics.md §1 states the reduced units themselves).
constexpr const char* kConventions = "granshock-profile-1";
constexpr const char* kReducedUnits =
    "sigma: grain diameter (length); m: grain mass (mass); tau: sqrt(sigma/g), the time unit, with g the "
    "gravitational acceleration (g = sigma tau^-2)";
constexpr const char* kLength = "sigma";
constexpr const char* kSpeed = "sigma tau^-1";              // sqrt(g sigma)
constexpr const char* kTemperature = "sigma^2 tau^-2";      // g sigma, energy per unit mass
constexpr const char* kPressure = "m sigma^-1 tau^-2";      // m g / sigma^2, force per area
constexpr const char* kEnergyPerArea = "m tau^-2";          // m g / sigma

// CF bounds [n, 2] of bins whose centres are c. The engines' grids are uniform, centre k halfway between
// edge(k) and edge(k + 1) (z: multiples of the bin width; fine phases: k/F): those edges are written as the
// grid defines them. Any other grid gets edges halfway between centres, the outer halves mirrored.
std::vector<double> bin_bounds(const std::vector<double>& c, const std::function<double(std::size_t)>& edge) {
    const std::size_t n = c.size();
    bool uniform = true;
    for (std::size_t k = 0; uniform && k < n; ++k) {
        const double lo = edge(k), hi = edge(k + 1);
        uniform = hi > lo && std::abs(c[k] - 0.5 * (lo + hi)) <= 1e-9 * (hi - lo);
    }
    std::vector<double> b(2 * n);
    for (std::size_t k = 0; k < n; ++k) {
        if (uniform) {
            b[2 * k] = edge(k);
            b[2 * k + 1] = edge(k + 1);
        } else {
            b[2 * k] = k > 0 ? 0.5 * (c[k - 1] + c[k]) : (n > 1 ? c[0] - 0.5 * (c[1] - c[0]) : c[0] - 0.5);
            b[2 * k + 1] = k + 1 < n ? 0.5 * (c[k] + c[k + 1]) : (n > 1 ? c[k] + 0.5 * (c[k] - c[k - 1]) : c[0] + 0.5);
        }
    }
    return b;
}

// /NAME_bounds [n, 2] for the scale /NAME, and the scale's bounds attribute (CF §7.1).
void put_bounds(hid_t file, hid_t scale, const std::string& name, const std::vector<double>& centres, const char* units,
                const char* what, const std::function<double(std::size_t)>& edge) {
    const std::string bname = name + "_bounds";
    put_dataset(file, bname, bin_bounds(centres, edge), {centres.size(), 2}, units,
                fmt::format("lower and upper edge of each {} bin", what));
    put_string_attr(scale, "bounds", bname);
}

// The per-cycle series (MD): group /series with a /series/cycle scale, one [replica, cycle] dataset per
// series, and the attribute first_averaged_cycle.
void write_series(const Profile& p, hid_t file) {
    if (p.series.empty()) return;
    const std::size_t K = p.series.begin()->second.v.P, C = p.series.begin()->second.v.Z;
    Handle g = checked(H5Gcreate2(file, "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "group series");
    put_double_attr(g.get(), "first_averaged_cycle", p.series_first_averaged_cycle);
    std::vector<double> cycles(C);
    for (std::size_t c = 0; c < C; ++c) cycles[c] = static_cast<double>(c);
    Handle cycle = put_dataset(g.get(), "cycle", cycles, {C}, "1", "cycle of the run (0: the first transient cycle)");
    check(H5DSset_scale(cycle.get(), "cycle"), "scale series/cycle");
    for (const auto& [name, cs] : p.series) {
        if (name == "cycle" || cs.v.P != K || cs.v.Z != C || cs.v.v.size() != K * C)
            throw std::runtime_error(fmt::format("profile series {} has shape {}x{}, expected {}x{}", name, cs.v.P, cs.v.Z, K, C));
        Handle ds = put_dataset(g.get(), name, cs.v.v, {K, C}, cs.units, cs.long_name);
        check(H5DSattach_scale(ds.get(), cycle.get(), 1), "attach cycle to series/" + name);
    }
}

// A field X whose standard error X_err is in the file names it (CF's ancillary_variables). The errors are
// written after their fields, so the link is made from the error's side once both exist.
void link_error(hid_t file, const std::string& name) {
    const std::string base = name.size() > 4 && name.compare(name.size() - 4, 4, "_err") == 0 ? name.substr(0, name.size() - 4) : "";
    if (base.empty() || H5Lexists(file, base.c_str(), H5P_DEFAULT) <= 0) return;
    Handle field = checked(H5Dopen2(file, base.c_str(), H5P_DEFAULT), H5Dclose, "open " + base);
    put_string_attr(field.get(), "ancillary_variables", name);
}

void write_contents(const Profile& p, hid_t file_id) {
    const std::size_t P = p.P(), Z = p.Z();
    auto field_ok = [&](const Field2& f, const char* name) {
        if (!f.empty() && (f.P != P || f.Z != Z || f.v.size() != P * Z))
            throw std::runtime_error(fmt::format("profile field {} has shape {}x{}, expected {}x{}", name, f.P, f.Z, P, Z));
    };
    const hid_t file = file_id;
    put_string_attr(file, "engine", p.engine);
    put_string_attr(file, "scene", p.scene);
    put_string_attr(file, "scene_source", p.scene_source);
    put_string_attr(file, "granshock_version", p.granshock_version);
    put_string_attr(file, "Conventions", kConventions);
    put_string_attr(file, "reduced_units", kReducedUnits);

    // The phases are instants ft = k/P (docs/physics.md §5), not bins: /phase has no bounds.
    Handle phase = put_dataset(file, "phase", p.phase, {P}, "1", "phase ft of the drive (0: plate lowest)");
    Handle z = put_dataset(file, "z", p.z, {Z}, kLength, "height of grain centres above the plate's lowest position (bin centre)");
    check(H5DSset_scale(phase.get(), "phase"), "scale phase");
    check(H5DSset_scale(z.get(), "z"), "scale z");
    const double dz = Z ? 2 * p.z[0] : 0; // centres (i + 1/2) dz (docs/physics.md §1)
    put_bounds(file, z.get(), "z", p.z, kLength, "z", [&](std::size_t i) { return static_cast<double>(i) * dz; });

    struct F { const Field2* f; const char* name; Meta m; };
    const F fields[] = {
        {&p.nu, "nu", {"1", "volume fraction"}},
        {&p.nu_err, "nu_err", {"1", "standard error of the volume fraction"}},
        {&p.nu_vol, "nu_vol", {"1", "volume fraction of sphere material (each sphere sliced exactly over the bins)"}},
        {&p.nu_vol_err, "nu_vol_err", {"1", "standard error of the sphere-volume fraction"}},
        {&p.T, "T", {kTemperature, "granular temperature"}},
        {&p.T_err, "T_err", {kTemperature, "standard error of the granular temperature"}},
        {&p.w, "w", {kSpeed, "mean vertical velocity"}},
        {&p.w_err, "w_err", {kSpeed, "standard error of the mean vertical velocity"}},
        {&p.Theta, "Theta", {kTemperature, "rotational temperature"}},
        {&p.Theta_err, "Theta_err", {kTemperature, "standard error of the rotational temperature"}},
    };
    for (const auto& f : fields) {
        if (f.f->empty()) continue;
        field_ok(*f.f, f.name);
        Handle ds = put_dataset(file, f.name, f.f->v, {P, Z}, f.m.units, f.m.long_name);
        check(H5DSattach_scale(ds.get(), phase.get(), 0), std::string("attach phase to ") + f.name);
        check(H5DSattach_scale(ds.get(), z.get(), 1), std::string("attach z to ") + f.name);
        link_error(file, f.name);
    }

    const std::size_t F = p.phase_fine.size();
    Handle fine = put_dataset(file, "phase_fine", p.phase_fine, {F}, "1", "phase ft (fine grid, bin centres)");
    check(H5DSset_scale(fine.get(), "phase_fine"), "scale phase_fine");
    put_bounds(file, fine.get(), "phase_fine", p.phase_fine, "1", "fine phase", // centres (k + 1/2)/F (§5)
               [&](std::size_t k) { return static_cast<double>(k) / static_cast<double>(F); });
    struct S { const std::vector<double>* v; const char* name; std::size_t n; hid_t scale; Meta m; };
    const S series[] = {
        {&p.plate_pressure, "plate_pressure", F, fine.get(), {kPressure, "force per area on the plate"}},
        {&p.plate_pressure_err, "plate_pressure_err", F, fine.get(), {kPressure, "standard error of the plate pressure"}},
        {&p.z_cm, "z_cm", P, phase.get(), {kLength, "centre-of-mass height of the layer"}},
        {&p.z_cm_err, "z_cm_err", P, phase.get(), {kLength, "standard error of the centre-of-mass height"}},
        {&p.kinetic_energy, "kinetic_energy", P, phase.get(), {kEnergyPerArea, "translational kinetic energy per area"}},
        {&p.rotational_energy, "rotational_energy", P, phase.get(), {kEnergyPerArea, "rotational kinetic energy per area"}},
    };
    for (const auto& s : series) {
        if (s.v->empty()) continue;
        if (s.v->size() != s.n)
            throw std::runtime_error(fmt::format("profile series {} has {} values, expected {}", s.name, s.v->size(), s.n));
        Handle ds = put_dataset(file, s.name, *s.v, {s.n}, s.m.units, s.m.long_name);
        check(H5DSattach_scale(ds.get(), s.scale, 0), std::string("attach scale to ") + s.name);
        link_error(file, s.name);
    }

    write_series(p, file);
    write_stats(file, p.stats, p.stats_text);
}

// ---- reading ------------------------------------------------------------------------------------

// What every reader may rely on: scales in order, phases in [0, 1), errors never negative (NaN: unknown).
void validate_profile(const Profile& p, const std::string& path) {
    require_increasing(p.phase, "phase", 0.0, 1.0, path);
    require_increasing(p.phase_fine, "phase_fine", 0.0, 1.0, path);
    require_increasing(p.z, "z", -HUGE_VAL, HUGE_VAL, path);
    auto errors = [&](const std::vector<double>& v, const char* name) {
        for (std::size_t i = 0; i < v.size(); ++i)
            if (v[i] < 0 || std::isinf(v[i]))
                throw InputError(fmt::format("{}: /{} holds {:g} at flat index {}; a standard error is >= 0 (NaN: unknown)",
                                             path, name, v[i], i));
    };
    errors(p.nu_err.v, "nu_err");
    errors(p.nu_vol_err.v, "nu_vol_err");
    errors(p.T_err.v, "T_err");
    errors(p.w_err.v, "w_err");
    errors(p.Theta_err.v, "Theta_err");
    errors(p.plate_pressure_err, "plate_pressure_err");
    errors(p.z_cm_err, "z_cm_err");
}

// /NAME_bounds, when present (files of older granshocks have none): [n, 2] for the n centres of /NAME,
// each bin's lower edge below its centre and its upper edge above it, bins in order and not overlapping,
// inside [lo, hi].
void validate_bounds(hid_t file, const std::vector<double>& centres, const std::string& name, double lo, double hi,
                     const std::string& path) {
    const std::string bname = name + "_bounds";
    std::vector<double> b;
    std::vector<hsize_t> dims;
    if (!get_dataset(file, bname.c_str(), b, dims, path)) return;
    const std::size_t n = centres.size();
    if (dims.size() != 2 || dims[0] != n || dims[1] != 2)
        throw InputError(fmt::format("{}: dataset /{} is not [{}={}, 2] (lower and upper edge of each bin)", path, bname, name, n));
    for (std::size_t k = 0; k < n; ++k) {
        const double l = b[2 * k], u = b[2 * k + 1];
        if (!(l >= lo && u <= hi && l <= centres[k] && centres[k] <= u && l < u))
            throw InputError(fmt::format("{}: /{}[{}] = [{:g}, {:g}] is not a bin around /{}[{}] = {:g} inside [{:g}, {:g}]", path,
                                         bname, k, l, u, name, k, centres[k], lo, hi));
        if (k > 0 && l < b[2 * k - 1])
            throw InputError(fmt::format("{}: /{}[{}] starts at {:g}, below the end {:g} of the bin before (bins overlap or are "
                                         "out of order)", path, bname, k, l, b[2 * k - 1]));
    }
}

// The group /series, when present: every dataset [replica, cycle] over the /series/cycle scale, values finite.
void read_series(hid_t file, Profile& p, const std::string& path) {
    if (!has_object(file, "series", H5I_GROUP, path, "is not a group")) return;
    Handle g = checked(H5Gopen2(file, "series", H5P_DEFAULT), H5Gclose, "open /series");
    std::vector<double> cycle;
    std::vector<hsize_t> dims;
    if (!get_dataset(file, "series/cycle", cycle, dims, path))
        throw InputError(fmt::format("{}: has /series but no /series/cycle, its cycle scale", path));
    if (dims.size() != 1) throw InputError(fmt::format("{}: /series/cycle is not one-dimensional", path));
    for (std::size_t c = 0; c < cycle.size(); ++c)
        if (cycle[c] != static_cast<double>(c))
            throw InputError(fmt::format("{}: /series/cycle[{}] = {:g}, expected {}", path, c, cycle[c], c));
    const std::size_t C = cycle.size();
    if (H5Aexists(g.get(), "first_averaged_cycle") <= 0)
        throw InputError(fmt::format("{}: /series has no attribute first_averaged_cycle", path));
    {
        Handle attr = checked(H5Aopen(g.get(), "first_averaged_cycle", H5P_DEFAULT), H5Aclose, "open first_averaged_cycle");
        require_single_value(attr.get(), "/series first_averaged_cycle", path);
        double first = -1;
        if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &first) < 0 || !(first >= 0 && first <= static_cast<double>(C)) ||
            first != std::floor(first))
            throw InputError(fmt::format("{}: /series attribute first_averaged_cycle is not a cycle index in [0, {}]", path, C));
        p.series_first_averaged_cycle = static_cast<int>(first);
    }
    H5G_info_t info;
    check(H5Gget_info(g.get(), &info), "info of /series");
    std::size_t K = 0;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        const ssize_t len = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
        if (len < 0) throw InputError(fmt::format("{}: /series cannot be listed", path));
        std::string name(static_cast<std::size_t>(len) + 1, '\0');
        H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
        name.resize(static_cast<std::size_t>(len));
        if (name == "cycle") continue;
        const std::string full = "series/" + name;
        CycleSeries cs;
        get_dataset(file, full.c_str(), cs.v.v, dims, path);
        if (dims.size() != 2 || dims[1] != C || dims[0] < 1 || (K > 0 && dims[0] != K))
            throw InputError(fmt::format("{}: dataset /{} is not [replica{}, cycle={}]", path, full,
                                         K > 0 ? fmt::format("={}", K) : std::string(), C));
        K = static_cast<std::size_t>(dims[0]);
        cs.v.P = K;
        cs.v.Z = C;
        for (std::size_t j = 0; j < cs.v.v.size(); ++j)
            if (!std::isfinite(cs.v.v[j]))
                throw InputError(fmt::format("{}: /{} holds {:g} at replica {}, cycle {}; series values are finite", path, full,
                                             cs.v.v[j], j / C, j % C));
        Handle ds = checked(H5Dopen2(file, full.c_str(), H5P_DEFAULT), H5Dclose, "open " + full);
        if (H5Aexists(ds.get(), "units") > 0) cs.units = get_string_attr(ds.get(), "units", path);
        if (H5Aexists(ds.get(), "long_name") > 0) cs.long_name = get_string_attr(ds.get(), "long_name", path);
        p.series[name] = std::move(cs);
    }
}

} // namespace

std::uint64_t expected_profile_bytes(const Scene& s) {
    const auto P = static_cast<std::uint64_t>(s.sampling.phases), Z = static_cast<std::uint64_t>(s.sampling.bins());
    const auto F = static_cast<std::uint64_t>(s.sampling.fine_phases);
    // Eight [P, Z] fields (nu, T, w, Theta and their errors), three fine-phase series, eight per-phase
    // series, the scales, the bounds of the z and fine-phase bins, and the scene text, attributes and
    // HDF5's own structures.
    // The per-cycle series: eight values and the scale per cycle of one replica (more replicas are rare
    // and fit the margin for a short run).
    const auto cycles = static_cast<std::uint64_t>(s.sampling.cycles + s.sampling.transient_cycles);
    return 8 * (8 * P * Z + 3 * F + 8 * P + P + Z + 9 * cycles + 2 * Z + 2 * F) + 4 * s.source.size() + (256u << 10);
}

void write_profile(const Profile& p, const std::string& path, bool force) {
    write_file_atomically(path, force, [&](hid_t file) { write_contents(p, file); });
}

Profile read_profile(const std::string& path) {
    const Handle file = open_for_reading(path, "profile");
    Profile p;
    p.engine = get_string_attr(file.get(), "engine", path);
    if (p.engine != "md" && p.engine != "continuum")
        throw InputError(fmt::format("{}: engine = \"{}\", expected \"md\" or \"continuum\"", path, p.engine));
    p.scene = get_string_attr(file.get(), "scene", path);
    p.scene_source = H5Aexists(file.get(), "scene_source") > 0 ? get_string_attr(file.get(), "scene_source", path) : "";
    p.granshock_version = get_string_attr(file.get(), "granshock_version", path);

    std::vector<hsize_t> dims;
    if (!get_dataset(file.get(), "phase", p.phase, dims, path)) throw InputError(fmt::format("{}: no /phase dataset", path));
    if (!get_dataset(file.get(), "z", p.z, dims, path)) throw InputError(fmt::format("{}: no /z dataset", path));
    const std::size_t P = p.phase.size(), Z = p.z.size();
    auto field = [&](const char* name, Field2& f) {
        std::vector<double> v;
        if (!get_dataset(file.get(), name, v, dims, path)) return;
        if (dims.size() != 2 || dims[0] != P || dims[1] != Z)
            throw InputError(fmt::format("{}: dataset /{} is not [phase={}, z={}]", path, name, P, Z));
        f = Field2(P, Z);
        f.v = std::move(v);
    };
    field("nu", p.nu); field("nu_err", p.nu_err);
    field("nu_vol", p.nu_vol); field("nu_vol_err", p.nu_vol_err);
    field("T", p.T); field("T_err", p.T_err);
    field("w", p.w); field("w_err", p.w_err);
    field("Theta", p.Theta); field("Theta_err", p.Theta_err);
    if (p.nu.empty() || p.T.empty() || p.w.empty()) throw InputError(fmt::format("{}: missing /nu, /T or /w", path));
    get_dataset(file.get(), "phase_fine", p.phase_fine, dims, path);
    if (p.phase_fine.empty() && H5Lexists(file.get(), "plate_pressure", H5P_DEFAULT) > 0)
        throw InputError(fmt::format("{}: has /plate_pressure but no /phase_fine, its phase scale", path));
    auto series = [&](const char* name, std::vector<double>& v, std::size_t n) {
        if (get_dataset(file.get(), name, v, dims, path) && (dims.size() != 1 || v.size() != n))
            throw InputError(fmt::format("{}: dataset /{} has {} values, expected {}", path, name, v.size(), n));
    };
    series("plate_pressure", p.plate_pressure, p.phase_fine.size());
    series("plate_pressure_err", p.plate_pressure_err, p.phase_fine.size());
    series("z_cm", p.z_cm, P);
    series("z_cm_err", p.z_cm_err, P);
    series("kinetic_energy", p.kinetic_energy, P);
    series("rotational_energy", p.rotational_energy, P);

    validate_profile(p, path);
    validate_bounds(file.get(), p.z, "z", -HUGE_VAL, HUGE_VAL, path);
    validate_bounds(file.get(), p.phase_fine, "phase_fine", 0.0, 1.0, path);
    // The file's conventions, when named, must be text (a reader keys on them).
    for (const char* a : {"Conventions", "reduced_units"})
        if (H5Aexists(file.get(), a) > 0) get_string_attr(file.get(), a, path);
    read_series(file.get(), p, path);

    read_stats(file.get(), path, p.stats, p.stats_text);
    return p;
}

} // namespace granshock
