#pragma once
// The scene: one physical system (grains, box, drive, collision parameters) and how to sample it.
// The MD engine and the continuum solver read the same Scene. Everything here is in reduced units
// (sigma = m = g = 1). A Scene is always complete and valid: parse_scene() fills every default and
// rejects bad input with SceneError, so the engines never re-check what is guaranteed here.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "physics/collision_params.hpp"
#include "shock/errors.hpp"

namespace granshock {

// One bad-input problem: key, offending value, what is allowed. Raised for every class of bad scene
// input; the command line turns it into one error line and exit code 2.
class SceneError : public InputError {
public:
    explicit SceneError(const std::string& msg) : InputError(msg) {}
};

enum class Sidewalls { none, x, xy };

struct Drive {
    // Both pairs are always filled in: the scene gives one, the other is derived.
    double gamma = 0;     // Gamma = A omega^2 / g
    double fstar = 0;     // f* = f sqrt(H / g)
    double amplitude = 0; // A
    double frequency = 0; // f
    bool given_as_gamma_fstar = true; // which pair the scene gave (the other is derived)
    double omega() const;  // 2 pi f
    double period() const; // 1 / f
    // Plate motion z_p(t) = A [1 - cos(omega t)], lowest at t = 0 (docs/physics.md §1).
    double plate_z(double t) const;
    double plate_v(double t) const;
    double plate_a(double t) const;
};

struct Sampling {
    int phases = 0;             // profiles per cycle, ft = k / phases
    double bin_width = 0;       // z bin width
    int transient_cycles = 0;   // cycles run before averaging starts
    int cycles = 0;             // cycles averaged
    int fine_phases = 200;      // phase bins of the plate-pressure curve
    double z_max = 0;           // top of the sampled z range; default 2A + 6H + 10
    int bins() const;           // number of z bins covering [0, z_max)
};

struct MdSettings {
    std::uint64_t seed = 1;
    int blocks = 10;            // blocks of cycles for standard errors (1: none); parse_scene: min(64, cycles)
    double tc = 0.0;            // TC safety net: collisions within tc of a partner's last are elastic; 0 = off
    bool check = false;         // verify overlaps and event-time order after every event (slow)
    double max_overlap = 1e-9;  // deepest tolerated overlap before the run stops
};

struct ContinuumSettings {
    std::string closure = "bougie";          // registered closure set: "bougie", "enskog"
    std::string restitution = "temperature"; // "temperature" (Bougie's e(T)), "constant", "maxwell"
    std::string friction = "none";           // "none", "effective-restitution", "two-temperature"
    std::string plate_bc = "adiabatic";      // "adiabatic", "inelastic"
    std::string integrator = "sundials";     // "sundials", "petsc", "explicit"
    std::string limiter = "vanleer";         // "vanleer", "minmod", "mc"
    int cells = 400;                         // finite volumes between wall and lid
    std::string grid = "adapted";            // "adapted", "stretched" (fine cells up to fine_height, then growing), "uniform"
    double fine_height = 0;                  // stretched: top of the fine region above the wall; 0 = from the scene
    double stretch = 4;                      // stretched: top cell width over fine cell width (> 1)
    double lid_height = 0;                   // lid above the wall; default max(60, z_max)
    double rtol = 1e-5;
    double atol = 1e-8;
    double density_floor = 1e-6;             // volume-fraction floor of the vacuum above the layer
    double cfl = 0.4;                        // step limit factor of the explicit reference integrator
    int max_order = 5;                       // sundials: highest BDF order CVODE may use (1-5)
    std::string explicit_scheme = "ssprk3";  // explicit: "ssprk3" (Shu-Osher) or "euler" (forward Euler)
};

struct Scene {
    std::string name;
    int grains = 0;             // N
    double lx = 0, ly = 0;      // horizontal periodic box
    Sidewalls sidewalls = Sidewalls::none;
    Drive drive;
    CollisionParams grain_grain;
    CollisionParams grain_wall;
    Sampling sampling;
    MdSettings md;
    ContinuumSettings continuum;

    std::string source;         // the scene text as given (before overrides)
    std::vector<std::pair<std::string, std::string>> overrides; // --set key=value, in order

    double depth() const { return grains / (lx * ly); } // H = N sigma^3 / (lx ly)
    bool frictionless() const { return grain_grain.frictionless() && grain_wall.frictionless(); }
};

// Scene overrides (key, value), applied in order: a later value for the same key wins.
using SceneOverrides = std::vector<std::pair<std::string, std::string>>;
// a's overrides, then b's.
inline SceneOverrides concat_overrides(SceneOverrides a, const SceneOverrides& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

// Parse, apply overrides (dotted keys, values in TOML syntax; bare words are taken as strings),
// fill defaults and validate. `origin` names the input in error messages. Throws SceneError.
Scene parse_scene(const std::string& text, const std::string& origin,
                  const std::vector<std::pair<std::string, std::string>>& overrides = {});

// Read a scene from a file path, or from an embedded scene by name (see embedded_scene_names()) when no
// such path exists. Only a regular file of at most 1 MiB is read (never more than that): a directory, a
// device, a FIFO or a larger file is refused by its type and size before anything is read.
Scene load_scene(const std::string& path_or_name,
                 const std::vector<std::pair<std::string, std::string>>& overrides = {});

// The effective scene as TOML text with every default filled in. parse_scene(effective_toml(s))
// reproduces s (round trip, tested).
std::string effective_toml(const Scene& s);

// Scenes compiled into the executable (the default shock scenes of Moon, Swift & Swinney 2004).
std::vector<std::string> embedded_scene_names();
const std::string* embedded_scene_text(const std::string& name); // nullptr if unknown

// The reference of every scene key (type, default, allowed values, meaning) as Markdown: docs/scene-keys.md
// is this text, so the documentation cannot drift from the schema (a test compares them).
std::string scene_keys_markdown();

// Parse "key=value" as given to --set. Throws SceneError on a missing '='.
std::pair<std::string, std::string> parse_override(const std::string& kv);

const char* to_string(Sidewalls s);

} // namespace granshock
