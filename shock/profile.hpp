#pragma once
// The profile data model shared by the MD engine and the continuum solver: phase-resolved,
// horizontally averaged fields on a common (phase, z) grid, plus per-run scalars. This header is pure
// data; profile_io.hpp reads and writes it as HDF5 (the file contract of the foundation issue).
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace granshock {

// A field sampled on [P phases] x [Z bins], row-major (phase-major). Empty when absent.
struct Field2 {
    std::size_t P = 0, Z = 0;
    std::vector<double> v;
    Field2() = default;
    Field2(std::size_t p, std::size_t z, double fill = 0.0) : P(p), Z(z), v(p * z, fill) {}
    double& operator()(std::size_t p, std::size_t z) { return v[p * Z + z]; }
    double operator()(std::size_t p, std::size_t z) const { return v[p * Z + z]; }
    bool empty() const { return v.empty(); }
};

// One per-cycle time series of an MD run: values [replica, cycle] (Field2's P = replicas, Z = cycles).
struct CycleSeries {
    Field2 v;
    std::string units, long_name;
};

struct Profile {
    std::string engine;            // "md" or "continuum"
    std::string scene;             // effective scene, TOML text
    std::string scene_source;      // scene text as given, verbatim
    std::string granshock_version;

    std::vector<double> phase;     // [P] ft in [0, 1), ft = 0 with the plate lowest
    std::vector<double> z;         // [Z] bin centres, height above the plate's lowest position

    // nu: the volume fraction. The continuum's is its hydrodynamic field; the MD's counts sphere centres
    // (pi/6 times the centre density in the bin), which resolves a dense bed's layering and can exceed close
    // packing in bins narrower than sigma. nu_vol (MD only) is the fraction of the bin's volume that sphere
    // material fills, each sphere sliced exactly over the bins it spans (docs/physics.md §6): the quantity
    // a continuum's nu is compared with.
    Field2 nu, T, w;               // volume fraction, granular temperature, mean vertical velocity
    Field2 nu_err, T_err, w_err;   // standard errors (MD); empty for the continuum
    Field2 nu_vol, nu_vol_err;     // sphere-volume fraction and its error (MD); empty for the continuum
    Field2 Theta, Theta_err;       // rotational temperature where rotation exists; else empty

    std::vector<double> phase_fine;         // [F]
    std::vector<double> plate_pressure;     // [F] force per area on the plate
    std::vector<double> plate_pressure_err; // [F] (MD) or empty
    std::vector<double> z_cm, z_cm_err;     // [P] centre-of-mass height; error empty if unknown
    std::vector<double> kinetic_energy;     // [P] translational KE per area (optional)
    std::vector<double> rotational_energy;  // [P] rotational KE per area (optional)

    // Per-cycle time series (MD only; empty for the continuum): every cycle of the run, transient ones
    // included, one row per replica; cycles from series_first_averaged_cycle on are the averaged ones.
    // Comparisons and checks ignore them.
    std::map<std::string, CycleSeries> series;
    int series_first_averaged_cycle = 0;

    std::map<std::string, double> stats;           // run scalars, stored as attributes of /stats
    std::map<std::string, std::string> stats_text; // textual run facts (backend names, ...)

    // The volume fraction to compare with another profile's: the sphere-volume fraction where the profile
    // has one (MD), else nu; and its error (empty when there is none).
    const Field2& material_nu() const { return nu_vol.empty() ? nu : nu_vol; }
    const Field2& material_nu_err() const { return nu_vol.empty() ? nu_err : nu_vol_err; }

    std::size_t P() const { return phase.size(); }
    std::size_t Z() const { return z.size(); }
    double bin_width() const { return z.size() > 1 ? z[1] - z[0] : 0.0; }
};

// The fixed output grid of a scene: phases k/P and bin centres (i + 1/2) * bin_width.
struct Scene;
std::vector<double> phase_grid(int phases);
std::vector<double> z_grid(const Scene& s);
std::vector<double> fine_phase_grid(int fine_phases); // bin centres (k + 1/2)/F

} // namespace granshock
