// Scene parsing and validation. The schema below is the contract of the scene file: every key, its
// type, its default and what is allowed. Unknown keys are errors (a typo must never pass silently),
// and every problem is reported as one line naming the key, the value and what is allowed.
#include "shock/scene.hpp"

#include "shock/edit_distance.hpp"
#include "shock/toml_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <tuple>
#include <variant>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

namespace granshock {

const std::vector<std::pair<std::string, std::string>>& embedded_scenes(); // generated

double Drive::omega() const { return 2.0 * std::numbers::pi * frequency; }
double Drive::period() const { return 1.0 / frequency; }
double Drive::plate_z(double t) const { return amplitude * (1.0 - std::cos(omega() * t)); }
double Drive::plate_v(double t) const { return amplitude * omega() * std::sin(omega() * t); }
double Drive::plate_a(double t) const { return gamma * std::cos(omega() * t); }

int Sampling::bins() const { return static_cast<int>(std::ceil(z_max / bin_width - 1e-9)); }

const char* to_string(Sidewalls s) {
    switch (s) {
    case Sidewalls::none: return "none";
    case Sidewalls::x: return "x";
    case Sidewalls::xy: return "xy";
    }
    return "none";
}

namespace {

// ---- limits -------------------------------------------------------------------------------------
// Every limit an engine enforces is checked here too, so that `granshock scene` refuses what `md` or
// `continuum` would, naming the key. The engines' own checks stay as a second line of defence.

// The drive (docs/physics.md §1). Gamma = A omega^2 / g from a plate that barely moves (a thousandth of
// g) to one a hundred times stronger than gravity; f* = f sqrt(H / g) from a plate period of a hundred
// fall times sqrt(H / g) (quasi-static) to one of a hundredth (the layer sees a vibrating floor). Within
// these ranges every derived drive value (A, f, omega, period) is finite and positive; outside them the
// engines fail: f* = 1e308 makes omega infinite (the MD plate root finder stops with "non-finite
// input", CVODE with "hmin > hmax": continuum/solver.cpp bounds its steps by the period), Gamma = 1000
// pins grains against the plate in inelastic collapse (measured).
constexpr double kGammaMin = 1e-3, kGammaMax = 100.0;
constexpr double kFstarMin = 0.01, kFstarMax = 100.0;
// The MD engine resolves a plate contact to the round-off of the plate's height, 8 eps (2A + ...)
// (md/roots.cpp, GapState::htol): 3.6e-11 at A = 1e4, well below md.max_overlap's default 1e-9; at
// A = 1e5 a run stopped on a plate overlap of 1.5e-9 (measured, Gamma = 50, f* = 0.01, md.tc = 1e-4).
constexpr double kAmplitudeMax = 1e4;
// The MD cell grid (md/engine.cpp): cells of at least min_cell along each side, a periodic side at
// least 3 cells (so the 27 neighbour cells are distinct; engine_config.cpp refuses a periodic side
// below 3 sigma, a walled one below 1), layers up to the plate's top plus 4H + 20, at most 4e8 cells.
constexpr double kMdMinCell = 1.0 + 1e-6;
constexpr double kMdMaxCells = 4e8;
constexpr double kPeriodicSideMin = 3.0, kWalledSideMin = 1.0;
// The TC safety net: the MD stall guard allows 2 period / tc events per grain and cycle
// (md/engine_config.hpp) in a signed 64-bit count; with T <= sqrt(200) / 0.01 and N <= 1e7 that fits
// for tc >= 1e-8 (below, the guard would overflow and silently switch off). A contact lasting longer
// than the fall time over one diameter (tc = 1) has no physical meaning.
constexpr double kTcMin = 1e-8, kTcMax = 1.0;
// The continuum's initial slab (continuum/initial_state.cpp): volume fraction 0.5 over a floor.
constexpr double kSlabNu = 0.5;
// Memory: refuse a run whose estimated peak exceeds this or the machine's physical memory.
constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;
constexpr double kMemoryCap = 8.0 * kGiB;
// Scene files are a few kB; anything larger is not a scene and is not read.
constexpr std::size_t kSceneFileMax = 1u << 20;

// ---- formatting for error lines -----------------------------------------------------------------

// Text as given by the user (a key, a --set value), at most 40 characters, control bytes escaped; a
// longer text shows its start and its length.
std::string abbrev(const std::string& s) {
    std::string out;
    for (unsigned char c : s.substr(0, s.size() > 40 ? 24 : 40))
        out += (c < 0x20 || c == 0x7f) ? fmt::format("\\x{:02x}", c) : std::string(1, static_cast<char>(c));
    return s.size() > 40 ? fmt::format("{}...({} characters)", out, s.size()) : out;
}
// A computed number: six significant digits at most, never a 300-digit expansion.
std::string g6(double v) { return fmt::format("{:.6g}", v); }
// An amount of memory in GiB: "0.5", "23.5", "4415".
std::string gib(double bytes) {
    const double v = bytes / (1024.0 * 1024.0 * 1024.0);
    return v < 100 ? fmt::format("{:.3g}", v) : fmt::format("{:.0f}", v);
}

// The machine's physical memory in bytes (0 if unknown).
double physical_memory() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

// ---- the schema ---------------------------------------------------------------------------------

enum class Kind { integer, number, string, boolean };

struct KeySpec {
    std::string key;     // dotted, e.g. "drive.gamma"
    Kind kind;
    bool required;       // required keys have no default
    std::string allowed; // human-readable statement of what is allowed, for error lines
    // Validates a present value; returns false if out of range. Absent optional keys get defaults later.
    std::function<bool(const TomlValue&)> ok = nullptr;
};

using VK = TomlValue::Kind;

bool is_file_safe_name(const std::string& s) {
    auto alnum = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'); };
    if (s.empty() || s.size() > 100 || !alnum(s[0])) return false;
    return std::all_of(s.begin(), s.end(), [&](char c) { return alnum(c) || c == '.' || c == '_' || c == '+' || c == '-'; });
}

bool finite_num(const TomlValue& n, double& v) {
    if (n.kind == VK::integer) { v = static_cast<double>(n.i); return true; }
    if (n.kind == VK::floating) { v = n.f; return std::isfinite(v); }
    return false;
}
auto num_in(double lo, double hi) {
    return [=](const TomlValue& n) { double v; return finite_num(n, v) && v >= lo && v <= hi; };
}
auto num_gt(double lo) {
    return [=](const TomlValue& n) { double v; return finite_num(n, v) && v > lo; };
}
auto int_in(std::int64_t lo, std::int64_t hi) {
    return [=](const TomlValue& n) { return n.kind == VK::integer && n.i >= lo && n.i <= hi; };
}
auto one_of(std::vector<std::string> names) {
    return [names = std::move(names)](const TomlValue& n) {
        return n.kind == VK::string && std::find(names.begin(), names.end(), n.s) != names.end();
    };
}
std::string list(const std::vector<std::string>& v) {
    std::string out;
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", \"" : "\"") + v[i] + "\"";
    return out;
}

const std::vector<std::string> kSidewalls{"none", "x", "xy"};
// The continuum's named models. Their registries (continuum::NamedRegistry, one per key) live in the
// continuum, above this library, so the scene check cannot ask them; these lists are the registries'
// names, and ContinuumRegistries.TheSceneAcceptsExactlyTheRegisteredModels fails when the two differ.
const std::vector<std::string> kClosures{"bougie", "enskog", "garzo-dufty"};
const std::vector<std::string> kRestitution{"temperature", "constant", "maxwell"};
const std::vector<std::string> kFriction{"none", "effective-restitution", "two-temperature"};
const std::vector<std::string> kPlateBc{"adiabatic", "inelastic"};
const std::vector<std::string> kIntegrators{"sundials", "petsc", "explicit"};
const std::vector<std::string> kLimiters{"minmod", "mc", "vanleer"};
const std::vector<std::string> kExplicitSchemes{"ssprk3", "euler"};
const std::vector<std::string> kGrids{"uniform", "stretched", "adapted"};

// What each key means, and the default of every optional key: the one place the defaults live. A
// default is a TOML literal, which parse_scene takes from here, or (starting with '=') the rule by which
// parse_scene derives it from other keys, stated for the documentation (docs/scene-keys.md is generated
// from this table and the schema: `granshock scene --keys-markdown`).
struct KeyDoc {
    const char* key;
    const char* meaning;
    const char* default_value; // nullptr: a required key
};
const std::vector<KeyDoc>& key_docs() {
    static const std::vector<KeyDoc> d = {
        {"name", "the scene's name; it names the main job's output files", nullptr},
        {"grains.count", "N, the number of grains", nullptr},
        {"box.lx", "width of the box in x (periodic unless box.sidewalls walls it)", nullptr},
        {"box.ly", "width of the box in y", nullptr},
        {"box.sidewalls", "hard walls on the x sides (\"x\") or on all four (\"xy\"); the 1D continuum ignores them", "\"none\""},
        {"drive.gamma", "Gamma = A omega^2 / g; give it with drive.fstar, or give drive.amplitude and drive.frequency",
         "= from drive.amplitude and drive.frequency"},
        {"drive.fstar", "f* = f sqrt(H / g), with H = N / (lx ly) the layer's depth", "= from drive.amplitude and drive.frequency"},
        {"drive.amplitude", "A, the plate's amplitude: z_p(t) = A [1 - cos(omega t)]", "= from drive.gamma and drive.fstar"},
        {"drive.frequency", "f, the plate's frequency (omega = 2 pi f)", "= from drive.gamma and drive.fstar"},
        {"grain_grain.e0", "normal restitution at high impact speed, grain against grain (docs/physics.md §2)", nullptr},
        {"grain_grain.mu", "Coulomb friction coefficient, grain against grain", nullptr},
        {"grain_grain.beta0", "largest tangential restitution, grain against grain (-1: no tangential change)", nullptr},
        {"grain_wall.e0", "normal restitution at high impact speed, grain against plate and walls", nullptr},
        {"grain_wall.mu", "Coulomb friction coefficient, grain against plate and walls", nullptr},
        {"grain_wall.beta0", "largest tangential restitution, grain against plate and walls", nullptr},
        {"sampling.phases", "profiles per cycle, at ft = k / phases", nullptr},
        {"sampling.bin_width", "height of the z bins", nullptr},
        {"sampling.transient_cycles", "cycles run before averaging starts", nullptr},
        {"sampling.cycles", "cycles averaged", nullptr},
        {"sampling.fine_phases", "phase bins of the plate-pressure curve", "200"},
        {"sampling.z_max", "top of the sampled heights: bins cover [0, z_max)", "= 2A + 6H + 10"},
        {"md.seed", "seed of the MD's random initial state (replica r > 0 derives its own)", nullptr},
        {"md.blocks", "blocks of cycles for the MD's standard errors and their blocking analysis",
         "= min(64, sampling.cycles), fewer if the block sums would pass 512 MB"},
        {"md.tc", "TC safety net: a collision within tc of a partner's last one is elastic (counted); 0: off", "0.0"},
        {"md.check", "check after every event that nothing overlaps and event times never decrease (slow)", "false"},
        {"md.max_overlap", "deepest overlap tolerated before the run stops", "1e-09"},
        {"continuum.closure", "closure set of the transport coefficients (docs/physics.md §3)", "\"bougie\""},
        {"continuum.restitution", "normal restitution law of the cooling term", "\"temperature\""},
        {"continuum.friction", "how friction enters the continuum (docs/physics.md §4)",
         "= \"none\" for frictionless grain-grain contacts, else \"effective-restitution\""},
        {"continuum.plate_bc", "energy condition at the plate", "\"adiabatic\""},
        {"continuum.integrator", "time integrator: CVODE BDF, PETSc TSBDF, or the explicit reference", "\"sundials\""},
        {"continuum.limiter", "slope limiter of the reconstruction", "\"vanleer\""},
        {"continuum.cells", "finite volumes between the plate and the lid", "400"},
        {"continuum.lid_height", "height of the impermeable lid above the plate", "= max(60, sampling.z_max)"},
        {"continuum.grid", "the grid: adapted to the layer, stretched, or uniform", "\"adapted\""},
        {"continuum.fine_height", "stretched grid (and the adapted grid's start): top of the fine region; 0: the layer's "
                                  "flight height + 2H", "0.0"},
        {"continuum.stretch", "stretched grid: top cell width over fine cell width", "4.0"},
        {"continuum.rtol", "relative tolerance of the implicit integrators", "1e-05"},
        {"continuum.atol", "absolute tolerance of the implicit integrators", "1e-08"},
        {"continuum.density_floor", "volume fraction of the near-vacuum above the layer", "1e-06"},
        {"continuum.cfl", "step-limit factor of the explicit integrator", "0.4"},
        {"continuum.max_order", "sundials only: the highest BDF order CVODE may use", "5"},
        {"continuum.explicit_scheme", "explicit only: Shu-Osher SSP-RK3, or forward Euler", "\"ssprk3\""},
    };
    return d;
}

// The literal default of an optional key (throws std::logic_error for a key without one: a bug).
const std::string& literal_default(const std::string& key) {
    static const std::map<std::string, std::string> m = [] {
        std::map<std::string, std::string> out;
        for (const auto& d : key_docs())
            if (d.default_value && d.default_value[0] != '=') out[d.key] = d.default_value;
        return out;
    }();
    const auto it = m.find(key);
    if (it == m.end()) throw std::logic_error("scene schema: no literal default for " + key);
    return it->second;
}
double default_num(const std::string& key) { return std::stod(literal_default(key)); }
std::int64_t default_int(const std::string& key) { return std::stoll(literal_default(key)); }
bool default_bool(const std::string& key) { return literal_default(key) == "true"; }
std::string default_str(const std::string& key) {
    const std::string& v = literal_default(key);
    return v.size() >= 2 && v.front() == '"' ? v.substr(1, v.size() - 2) : v;
}

const std::vector<KeySpec>& schema() {
    static const std::vector<KeySpec> s = [] {
        std::vector<KeySpec> v;
        auto add = [&](std::string k, Kind kind, bool req, std::string allowed,
                       std::function<bool(const TomlValue&)> ok = nullptr) {
            v.push_back({std::move(k), kind, req, std::move(allowed), std::move(ok)});
        };
        // The name becomes part of output file names (the main job's profiles), so it must be a plain file
        // name: no separator, no leading dot (nothing hidden, no "..").
        add("name", Kind::string, true,
            "a non-empty name of at most 100 letters, digits, '.', '_', '+' or '-', starting with a letter or digit",
            [](const TomlValue& n) { return n.kind == VK::string && is_file_safe_name(n.s); });
        add("grains.count", Kind::integer, true, "an integer from 1 to 10000000", int_in(1, 10'000'000));
        // The sides' lower bound depends on box.sidewalls (a periodic side needs 3): a cross-key rule below.
        add("box.lx", Kind::number, true, "a number in [1, 1e6] (grain diameters; at least 3 unless box.sidewalls walls it)",
            num_in(1.0, 1e6));
        add("box.ly", Kind::number, true, "a number in [1, 1e6] (grain diameters; at least 3 unless box.sidewalls = \"xy\")",
            num_in(1.0, 1e6));
        add("box.sidewalls", Kind::string, false, "one of " + list(kSidewalls), one_of(kSidewalls));
        add("drive.gamma", Kind::number, false,
            fmt::format("a number in [{}, {}] (Gamma = A (2 pi f)^2 / g, the plate's peak acceleration in g)", kGammaMin, kGammaMax),
            num_in(kGammaMin, kGammaMax));
        add("drive.fstar", Kind::number, false,
            fmt::format("a number in [{}, {}] (f* = f sqrt(H / g), the frequency in units of the layer's fall rate)",
                        kFstarMin, kFstarMax),
            num_in(kFstarMin, kFstarMax));
        // The (amplitude, frequency) pair: the Gamma and f* it gives must lie in the ranges above (a rule below).
        add("drive.amplitude", Kind::number, false,
            fmt::format("a number in (0, {:g}] (grain diameters; with Gamma and f* in range)", kAmplitudeMax),
            [](const TomlValue& n) { double x; return finite_num(n, x) && x > 0 && x <= kAmplitudeMax; });
        add("drive.frequency", Kind::number, false, "a number > 0 (with Gamma and f* in range)", num_gt(0.0));
        for (std::string c : {"grain_grain", "grain_wall"}) {
            add(c + ".e0", Kind::number, true, "a number in [0, 1]", num_in(0.0, 1.0));
            // Real materials have mu below about 1.5; beyond a few, every contact but the most grazing sticks.
            add(c + ".mu", Kind::number, true, "a number in [0, 100]", num_in(0.0, 100.0));
            add(c + ".beta0", Kind::number, true, "a number in [-1, 1]", num_in(-1.0, 1.0));
        }
        add("sampling.phases", Kind::integer, true, "an integer from 1 to 10000", int_in(1, 10'000));
        add("sampling.bin_width", Kind::number, true, "a number > 0 (at most 10^6 bins below sampling.z_max)", num_gt(0.0));
        add("sampling.transient_cycles", Kind::integer, true, "an integer from 0 to 100000000", int_in(0, 100'000'000));
        add("sampling.cycles", Kind::integer, true, "an integer from 1 to 100000000", int_in(1, 100'000'000));
        add("sampling.fine_phases", Kind::integer, false, "an integer from 1 to 1000000", int_in(1, 1'000'000));
        add("sampling.z_max", Kind::number, false,
            "a number above 2A + 1 (the plate's highest point plus one diameter) and at most 1e6; default 2A + 6H + 10",
            [](const TomlValue& n) { double x; return finite_num(n, x) && x > 0 && x <= 1e6; });
        add("md.seed", Kind::integer, true, "an integer from 0 to 9223372036854775807", int_in(0, INT64_MAX));
        add("md.blocks", Kind::integer, false, "an integer from 1 to sampling.cycles (1: no error bars)", int_in(1, 100'000'000));
        add("md.tc", Kind::number, false, "0 (the TC rule off) or a number in [1e-8, 1]",
            [](const TomlValue& n) { double x; return finite_num(n, x) && (x == 0 || (x >= kTcMin && x <= kTcMax)); });
        add("md.check", Kind::boolean, false, "true or false");
        add("md.max_overlap", Kind::number, false, "a number in (0, 0.5]", [](const TomlValue& n) {
            double x; return finite_num(n, x) && x > 0 && x <= 0.5; });
        add("continuum.closure", Kind::string, false, "one of " + list(kClosures), one_of(kClosures));
        add("continuum.restitution", Kind::string, false, "one of " + list(kRestitution), one_of(kRestitution));
        add("continuum.friction", Kind::string, false, "one of " + list(kFriction), one_of(kFriction));
        add("continuum.plate_bc", Kind::string, false, "one of " + list(kPlateBc), one_of(kPlateBc));
        add("continuum.integrator", Kind::string, false, "one of " + list(kIntegrators), one_of(kIntegrators));
        add("continuum.limiter", Kind::string, false, "one of " + list(kLimiters), one_of(kLimiters));
        add("continuum.cells", Kind::integer, false, "an integer from 10 to 1000000", int_in(10, 1'000'000));
        add("continuum.lid_height", Kind::number, false,
            "a number from 2 H / 0.65 (the settled layer fits with room to fly) to 1e6; default max(60, sampling.z_max)",
            [](const TomlValue& n) { double x; return finite_num(n, x) && x > 0 && x <= 1e6; });
        add("continuum.grid", Kind::string, false, "one of " + list(kGrids), one_of(kGrids));
        add("continuum.fine_height", Kind::number, false, "a number >= 0 and below continuum.lid_height (0: derived from the scene)",
            num_in(0.0, std::numeric_limits<double>::max()));
        add("continuum.stretch", Kind::number, false, "a number in (1, 1000]", [](const TomlValue& n) {
            double x; return finite_num(n, x) && x > 1 && x <= 1000; });
        add("continuum.rtol", Kind::number, false, "a number in (0, 0.1]", [](const TomlValue& n) {
            double x; return finite_num(n, x) && x > 0 && x <= 0.1; });
        add("continuum.atol", Kind::number, false, "a number in (0, 0.1]", [](const TomlValue& n) {
            double x; return finite_num(n, x) && x > 0 && x <= 0.1; });
        add("continuum.density_floor", Kind::number, false, "a number in (0, 0.01]", [](const TomlValue& n) {
            double x; return finite_num(n, x) && x > 0 && x <= 0.01; });
        add("continuum.max_order", Kind::integer, false, "an integer from 1 to 5", int_in(1, 5));
        add("continuum.cfl", Kind::number, false, "a number in (0, 1]", [](const TomlValue& n) {
            double x; return finite_num(n, x) && x > 0 && x <= 1; });
        add("continuum.explicit_scheme", Kind::string, false, "one of " + list(kExplicitSchemes), one_of(kExplicitSchemes));
        return v;
    }();
    return s;
}

const KeySpec* find_spec(const std::string& key) {
    for (const auto& k : schema())
        if (k.key == key) return &k;
    return nullptr;
}

std::string suggestion(const std::string& key) {
    if (key.size() > 64) return std::string(); // no scene key is that long
    const KeySpec* best = nullptr;
    std::size_t bd = 4;
    for (const auto& k : schema()) {
        std::size_t d = edit_distance(key, k.key);
        if (d < bd) { bd = d; best = &k; }
    }
    return best ? fmt::format(" (did you mean '{}'?)", best->key) : std::string();
}

// A short, safe rendering of a value for error lines (never the whole of a huge string or number).
std::string show(const TomlValue& n) {
    switch (n.kind) {
    case VK::string: {
        std::string v = n.s.size() > 40 ? n.s.substr(0, 40) + "..." : n.s;
        std::string esc;
        for (unsigned char c : v) esc += (c < 0x20 || c == 0x7f) ? '?' : static_cast<char>(c);
        return "\"" + esc + "\"";
    }
    case VK::boolean: return n.b ? "true" : "false";
    case VK::integer:
    case VK::floating:
        // As written when that is short ("1e300", "0.5"); else the value, compactly ("1e+300" for 1 and 300
        // zeros): a raw text cut at 40 characters would look like a different number.
        if (!n.raw.empty() && n.raw.size() <= 24) return n.raw;
        if (n.kind == VK::integer) return fmt::format("{}", n.i);
        if (std::isnan(n.f)) return "nan";
        if (std::isinf(n.f)) return n.f > 0 ? "inf" : "-inf";
        return fmt::format("{:.6g}", n.f);
    }
    return "";
}

const char* kind_name(Kind k) {
    switch (k) {
    case Kind::integer: return "an integer";
    case Kind::number: return "a number";
    case Kind::string: return "a string";
    case Kind::boolean: return "true or false";
    }
    return "";
}

bool kind_matches(Kind k, const TomlValue& n) {
    switch (k) {
    case Kind::integer: return n.kind == VK::integer;
    case Kind::number: return n.kind == VK::integer || n.kind == VK::floating;
    case Kind::string: return n.kind == VK::string;
    case Kind::boolean: return n.kind == VK::boolean;
    }
    return false;
}

// Apply a --set value at a dotted key. The value is TOML syntax (2.5, true, "x"); a bare word that is not a
// TOML value is taken as a string, so --set box.sidewalls=xy works without shell quoting.
void apply_override(std::map<std::string, TomlValue>& kv, const std::string& key, const std::string& value,
                    std::vector<std::string>& errors) {
    const bool malformed = key.empty() || key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos ||
                           std::any_of(key.begin(), key.end(), [](char c) {
                               return !(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
                           });
    if (malformed) {
        errors.push_back(fmt::format("--set {}: malformed key (expected section.key, e.g. drive.gamma)", abbrev(key)));
        return;
    }
    for (std::size_t d = key.find('.'); d != std::string::npos; d = key.find('.', d + 1))
        if (kv.count(key.substr(0, d))) {
            errors.push_back(fmt::format("--set {}: '{}' is not a table", abbrev(key), abbrev(key.substr(0, d))));
            return;
        }
    TomlValue v;
    std::string why;
    if (!read_toml_value(value, v, &why)) {
        // A bare word is a string, but a value that starts like a string or is an integer too large for
        // 64 bits was meant as that: taking it as a bare word would keep a stray quote, or turn a number
        // into a string, silently.
        const KeySpec* spec = find_spec(key);
        const bool quoted = !value.empty() && (value.front() == '"' || value.front() == '\'');
        const bool huge = why.find("integer out of range") != std::string::npos && !(spec && spec->kind == Kind::string);
        if (quoted || huge) {
            errors.push_back(fmt::format("--set {}={}: {} = {}: {}{}", abbrev(key), abbrev(value), abbrev(key), abbrev(value),
                                         quoted ? "not a valid string: " + why
                                                : std::string("an integer beyond the 64-bit range"),
                                         spec ? fmt::format("; must be {} ({})", kind_name(spec->kind), spec->allowed)
                                              : std::string()));
            return;
        }
        v = TomlValue{};
        v.kind = VK::string;
        v.s = value;
    }
    kv[key] = v;
}

using Values = std::map<std::string, TomlValue>;

double get_num(const Values& kv, const std::string& key, double dflt) {
    auto it = kv.find(key);
    if (it == kv.end()) return dflt;
    double v = dflt;
    finite_num(it->second, v);
    return v + 0.0; // -0 is 0 (md.tc = -0.0 is off, and the effective scene says 0.0)
}
std::int64_t get_int(const Values& kv, const std::string& key, std::int64_t dflt) {
    auto it = kv.find(key);
    if (it == kv.end() || it->second.kind != VK::integer) return dflt;
    return it->second.i;
}
std::string get_str(const Values& kv, const std::string& key, const std::string& dflt) {
    auto it = kv.find(key);
    if (it == kv.end() || it->second.kind != VK::string) return dflt;
    return it->second.s;
}

} // namespace

std::pair<std::string, std::string> parse_override(const std::string& kv) {
    auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
        throw SceneError(fmt::format("--set '{}': expected key=value, e.g. --set drive.gamma=2.5", abbrev(kv)));
    return {kv.substr(0, eq), kv.substr(eq + 1)};
}

namespace {

// The problems found so far as one SceneError, one line each; at most 20 lines (a file of garbage is
// not worth a thousand).
[[noreturn]] void throw_errors(const std::vector<std::string>& errors) {
    constexpr std::size_t max_lines = 20;
    std::string msg;
    for (std::size_t i = 0; i < errors.size() && i < max_lines; ++i) msg += (i ? "\n" : "") + errors[i];
    if (errors.size() > max_lines) msg += fmt::format("\n(and {} more problems)", errors.size() - max_lines);
    throw SceneError(msg);
}

// Cells of the MD grid along one side (md/engine.cpp, cells_along).
double md_cells_along(double L, bool periodic) {
    double n = std::floor(L / kMdMinCell);
    if (periodic && n < 3) n = 3;
    return std::max(n, 1.0);
}

const char* file_kind(mode_t m) {
    if (S_ISDIR(m)) return "a directory";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    if (S_ISFIFO(m)) return "a FIFO (named pipe)";
    if (S_ISSOCK(m)) return "a socket";
    return "not a regular file";
}

} // namespace

namespace {

// One scene being read: the values as given (all), the valid ones (kv), the problems found so far, and
// where each value came from (a --set override or the file), for the messages.
struct SceneReading {
    std::string origin;
    const SceneOverrides& overrides;
    Values all, kv;
    std::vector<std::string> errors;

    // A bad value that came from --set is reported against the override, not the file; a rule about
    // several keys against the latest override of any of them.
    std::string where_of(std::initializer_list<const char*> keys) const {
        for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)
            for (const char* k : keys)
                if (it->first == k) return fmt::format("--set {}={}", abbrev(it->first), abbrev(it->second));
        return origin;
    }
    std::string where(const std::string& key) const {
        for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)
            if (it->first == key) return fmt::format("--set {}={}", abbrev(it->first), abbrev(it->second));
        return origin;
    }
    // A value for a message: as given when it was given, else (a default or a derived value) compactly.
    std::string shown(const std::string& key, double v) const {
        auto it = kv.find(key);
        return it != kv.end() ? show(it->second) : g6(v);
    }
};

// What later rules need from earlier steps.
struct Derived {
    std::string sidewalls;
    bool wall_x = false, wall_y = false, gamma_fstar = true;
    double H = 0;
    bool too_many_bins = false, z_max_low = false;
    double md_cells = 0;
};

// Every key known, of its kind and in its range (docs/scene-keys.md); the required ones present.
void check_values(SceneReading& r) {
    auto& kv = r.kv;
    auto& errors = r.errors;
    auto& all = r.all;
    const std::string& origin = r.origin;
    auto where = [&](const std::string& key) { return r.where(key); };
    for (const auto& [key, node] : all) {
        const KeySpec* spec = find_spec(key);
        if (!spec) {
            errors.push_back(fmt::format("{}: unknown key '{}'{}", where(key), abbrev(key), suggestion(key)));
            continue;
        }
        if (!kind_matches(spec->kind, node)) {
            errors.push_back(fmt::format("{}: {} = {}: must be {} ({})", where(key), key, show(node), kind_name(spec->kind),
                                         spec->allowed));
            continue;
        }
        if (spec->ok && !spec->ok(node)) {
            errors.push_back(fmt::format("{}: {} = {}: must be {}", where(key), key, show(node), spec->allowed));
            continue;
        }
        kv[key] = node;
    }
    for (const auto& spec : schema())
        if (spec.required && !all.count(spec.key))
            errors.push_back(fmt::format("{}: missing required key '{}' ({})", origin, spec.key, spec.allowed));
}

// The drive: exactly one of the pairs (gamma, fstar) and (amplitude, frequency). Returns whether it is
// the first.
bool check_drive_pair(SceneReading& r) {
    auto& errors = r.errors;
    const std::string& origin = r.origin;
    auto& all = r.all;
    auto has = [&](const char* k) { return all.count(k) > 0; };
    bool g = has("drive.gamma"), f = has("drive.fstar"), a = has("drive.amplitude"), fr = has("drive.frequency");
    if ((g || f) && (a || fr))
        errors.push_back(fmt::format("{}: [drive] gives both (gamma, fstar) and (amplitude, frequency): give exactly one pair", origin));
    else if (!g && !f && !a && !fr)
        errors.push_back(fmt::format("{}: [drive] needs exactly one pair: (gamma, fstar) or (amplitude, frequency)", origin));
    else if (g != f)
        errors.push_back(fmt::format("{}: [drive] gives {} without {}: give both gamma and fstar", origin, g ? "gamma" : "fstar", g ? "fstar" : "gamma"));
    else if (a != fr)
        errors.push_back(fmt::format("{}: [drive] gives {} without {}: give both amplitude and frequency", origin,
                                     a ? "amplitude" : "frequency", a ? "frequency" : "amplitude"));
    return g;
}

// The box and the drive (every later rule depends on them).
void read_box_and_drive(SceneReading& r, Scene& s, Derived& x) {
    auto& kv = r.kv;
    auto& errors = r.errors;
    auto where_of = [&](std::initializer_list<const char*> keys) { return r.where_of(keys); };
    auto shown = [&](const std::string& key, double v) { return r.shown(key, v); };
    s.name = get_str(kv, "name", "");
    s.grains = static_cast<int>(get_int(kv, "grains.count", 0));
    s.lx = get_num(kv, "box.lx", 0);
    s.ly = get_num(kv, "box.ly", 0);
    x.sidewalls = get_str(kv, "box.sidewalls", default_str("box.sidewalls"));
    const std::string& sw = x.sidewalls;
    s.sidewalls = sw == "x" ? Sidewalls::x : sw == "xy" ? Sidewalls::xy : Sidewalls::none;
    x.wall_x = s.sidewalls != Sidewalls::none;
    x.wall_y = s.sidewalls == Sidewalls::xy;
    const bool wall_x = x.wall_x, wall_y = x.wall_y;
    // The MD engine's side rule (md/engine_config.cpp): a periodic side needs 3 distinct cells of width >= 1.
    for (auto [key, L, walled, walls] : {std::tuple{"box.lx", s.lx, wall_x, "x"}, std::tuple{"box.ly", s.ly, wall_y, "xy"}})
        if (!walled && L < kPeriodicSideMin)
            errors.push_back(fmt::format("{}: {} = {}: a periodic side must be at least {:g} grain diameters (the MD cell grid "
                                         "needs 3 cells across it), and box.sidewalls = \"{}\" leaves it periodic (a walled "
                                         "side may be down to {:g}: box.sidewalls = \"{}\")",
                                         where_of({key, "box.sidewalls"}), key, shown(key, L), kPeriodicSideMin, sw, kWalledSideMin, walls));

    x.H = s.depth();
    const double H = x.H;
    // A shallow-layer tool: the settled layer must fit well below any reasonable lid, and the initial
    // placement assumes a layer of at most a few hundred diameters.
    if (H > 200.0)
        errors.push_back(fmt::format("{}: box.lx x box.ly = {} x {} is too small for grains.count = {}: depth "
                                     "H = N/(lx ly) = {:.4g} exceeds 200 diameters", where_of({"grains.count", "box.lx", "box.ly"}),
                                     s.lx, s.ly, s.grains, H));

    Drive& d = s.drive;
    d.given_as_gamma_fstar = x.gamma_fstar;
    const bool g = x.gamma_fstar;
    if (g) {
        d.gamma = get_num(kv, "drive.gamma", 0);
        d.fstar = get_num(kv, "drive.fstar", 0);
        d.frequency = d.fstar / std::sqrt(H);
        const double w = 2.0 * std::numbers::pi * d.frequency;
        d.amplitude = d.gamma / (w * w);
    } else {
        d.amplitude = get_num(kv, "drive.amplitude", 0);
        d.frequency = get_num(kv, "drive.frequency", 0);
        const double w = 2.0 * std::numbers::pi * d.frequency;
        d.gamma = d.amplitude * w * w;
        d.fstar = d.frequency * std::sqrt(H);
        // The given pair's Gamma and f* must lie where the engines work (the limits above).
        const bool gamma_ok = d.gamma >= kGammaMin && d.gamma <= kGammaMax;
        const bool fstar_ok = d.fstar >= kFstarMin && d.fstar <= kFstarMax;
        std::vector<std::string> bad;
        if (!gamma_ok) bad.push_back(fmt::format("Gamma = A (2 pi f)^2 / g = {} must be in [{}, {}]", g6(d.gamma), kGammaMin, kGammaMax));
        if (!fstar_ok)
            bad.push_back(fmt::format("f* = f sqrt(H / g) = {} (depth H = {}) must be in [{}, {}]", g6(d.fstar), g6(H),
                                      kFstarMin, kFstarMax));
        if (!bad.empty())
            errors.push_back(fmt::format("{}: drive.amplitude = {}, drive.frequency = {}: {}",
                                         where_of({"drive.amplitude", "drive.frequency"}), shown("drive.amplitude", d.amplitude),
                                         shown("drive.frequency", d.frequency), bad.size() == 2 ? bad[0] + ", and " + bad[1] : bad[0]));
    }
    if (d.given_as_gamma_fstar && !(d.amplitude <= kAmplitudeMax))
        errors.push_back(fmt::format("{}: drive.gamma = {}, drive.fstar = {} with depth H = {} give the plate amplitude A = "
                                     "Gamma H / (2 pi f*)^2 = {}: must be at most {:g} grain diameters (the MD engine "
                                     "resolves plate contacts to the round-off of the plate's height); raise drive.fstar "
                                     "or lower drive.gamma", where_of({"drive.gamma", "drive.fstar"}), shown("drive.gamma", d.gamma),
                                     shown("drive.fstar", d.fstar), g6(H), g6(d.amplitude), kAmplitudeMax));
}

// Walton's parameters of each kind of contact.
void read_collisions(SceneReading& r, Scene& s) {
    auto& kv = r.kv;
    auto coll = [&](const std::string& c) {
        CollisionParams p;
        p.e0 = get_num(kv, c + ".e0", 0.9);
        p.mu = get_num(kv, c + ".mu", 0.0);
        p.beta0 = get_num(kv, c + ".beta0", -1.0);
        return p;
    };
    s.grain_grain = coll("grain_grain");
    s.grain_wall = coll("grain_wall");
}

// Sampling: phases, bins, cycles and the height range.
void read_sampling(SceneReading& r, Scene& s, Derived& x) {
    auto& kv = r.kv;
    auto& errors = r.errors;
    auto where_of = [&](std::initializer_list<const char*> keys) { return r.where_of(keys); };
    auto shown = [&](const std::string& key, double v) { return r.shown(key, v); };
    const Drive& d = s.drive;
    const double H = x.H;
    Sampling& sm = s.sampling;
    sm.phases = static_cast<int>(get_int(kv, "sampling.phases", 1));
    sm.bin_width = get_num(kv, "sampling.bin_width", 0.5);
    sm.transient_cycles = static_cast<int>(get_int(kv, "sampling.transient_cycles", 0));
    sm.cycles = static_cast<int>(get_int(kv, "sampling.cycles", 1));
    sm.fine_phases = static_cast<int>(get_int(kv, "sampling.fine_phases", default_int("sampling.fine_phases")));
    sm.z_max = get_num(kv, "sampling.z_max", 2.0 * d.amplitude + 6.0 * H + 10.0);
    const bool z_max_given = kv.count("sampling.z_max") > 0;
    x.too_many_bins = sm.z_max / sm.bin_width > 1e6;
    const bool too_many_bins = x.too_many_bins;
    if (too_many_bins)
        errors.push_back(fmt::format("{}: sampling.bin_width = {}: gives more than 10^6 bins below sampling.z_max = {}; use "
                                     "wider bins{}", where_of({"sampling.bin_width", "sampling.z_max"}),
                                     shown("sampling.bin_width", sm.bin_width), shown("sampling.z_max", sm.z_max),
                                     z_max_given ? std::string()
                                                 : fmt::format(" (z_max defaults to 2A + 6H + 10, with the plate amplitude "
                                                               "A = {} from the drive)", g6(d.amplitude))));
    // At the top of its stroke the plate stands at 2A and no grain centre is below 2A + 1/2: a range that
    // ends there samples nothing at that phase, which would be a silently empty profile.
    x.z_max_low = z_max_given && !(sm.z_max > 2.0 * d.amplitude + 1.0);
    const bool z_max_low = x.z_max_low;
    if (z_max_low)
        errors.push_back(fmt::format("{}: sampling.z_max = {}: must be above the plate's highest point plus one grain "
                                     "diameter (2A + 1 = {}), or the profile holds no grain at the top of the stroke",
                                     where_of({"sampling.z_max"}), shown("sampling.z_max", sm.z_max), g6(2.0 * d.amplitude + 1.0)));
}

// The MD engine's settings, and its cell grid's size.
void read_md(SceneReading& r, Scene& s, Derived& x) {
    auto& kv = r.kv;
    auto& errors = r.errors;
    auto where_of = [&](std::initializer_list<const char*> keys) { return r.where_of(keys); };
    auto shown = [&](const std::string& key, double v) { return r.shown(key, v); };
    const Drive& d = s.drive;
    const Sampling& sm = s.sampling;
    const double H = x.H;
    const bool wall_x = x.wall_x, wall_y = x.wall_y;
    MdSettings& md = s.md;
    md.seed = static_cast<std::uint64_t>(get_int(kv, "md.seed", 1));
    // 64 blocks by default, so that the blocking analysis (md/blocking.hpp) can merge them three times
    // and still keep 8; fewer when the block sums would pass 512 MB (6 doubles per phase, bin and block).
    const double block_bytes = 48.0 * sm.phases * std::max(1.0, std::ceil(sm.z_max / sm.bin_width));
    const int blocks_by_memory = static_cast<int>(std::clamp(512e6 / block_bytes, 10.0, 64.0));
    md.blocks = static_cast<int>(get_int(kv, "md.blocks", std::min(blocks_by_memory, sm.cycles)));
    if (md.blocks > sm.cycles)
        errors.push_back(fmt::format("{}: md.blocks = {}: must be at most sampling.cycles = {} (each block holds whole cycles)",
                                     where_of({"md.blocks", "sampling.cycles"}), md.blocks, sm.cycles));
    md.tc = get_num(kv, "md.tc", default_num("md.tc"));
    md.check = default_bool("md.check");
    if (auto it = kv.find("md.check"); it != kv.end()) md.check = it->second.b;
    md.max_overlap = get_num(kv, "md.max_overlap", default_num("md.max_overlap"));

    // The MD cell grid (md/engine.cpp): it must not pass 4e8 cells.
    const double nx = md_cells_along(s.lx, !wall_x), ny = md_cells_along(s.ly, !wall_y);
    const double nz = std::max(2.0, std::ceil(std::max(2.0 * d.amplitude + 4.0 * H + 20.0, 8.0) / kMdMinCell));
    x.md_cells = nx * ny * nz;
    const double md_cells = x.md_cells;
    if (md_cells > kMdMaxCells)
        errors.push_back(fmt::format("{}: box.lx x box.ly = {} x {}: the MD cell grid would need {} cells ({:g} x {:g} x {:g}, "
                                     "up to the plate's top 2A = {} plus 4H + 20), more than {:g}; use a smaller box",
                                     where_of({"box.lx", "box.ly", "grains.count"}), shown("box.lx", s.lx), shown("box.ly", s.ly),
                                     g6(md_cells), nx, ny, nz,
                                     g6(2.0 * d.amplitude), kMdMaxCells));
}

// The continuum's settings, the lid, and the initial slab under it.
void read_continuum(SceneReading& r, Scene& s, const Derived& x) {
    auto& kv = r.kv;
    auto& errors = r.errors;
    auto where_of = [&](std::initializer_list<const char*> keys) { return r.where_of(keys); };
    auto shown = [&](const std::string& key, double v) { return r.shown(key, v); };
    const Sampling& sm = s.sampling;
    const double H = x.H;
    const bool too_many_bins = x.too_many_bins, z_max_low = x.z_max_low;
    ContinuumSettings& c = s.continuum;
    c.closure = get_str(kv, "continuum.closure", default_str("continuum.closure"));
    c.restitution = get_str(kv, "continuum.restitution", default_str("continuum.restitution"));
    c.friction = get_str(kv, "continuum.friction", s.grain_grain.frictionless() ? "none" : "effective-restitution");
    c.plate_bc = get_str(kv, "continuum.plate_bc", default_str("continuum.plate_bc"));
    c.integrator = get_str(kv, "continuum.integrator", default_str("continuum.integrator"));
    c.limiter = get_str(kv, "continuum.limiter", default_str("continuum.limiter"));
    c.cells = static_cast<int>(get_int(kv, "continuum.cells", default_int("continuum.cells")));
    const bool lid_given = kv.count("continuum.lid_height") > 0;
    c.lid_height = get_num(kv, "continuum.lid_height", std::max(60.0, sm.z_max));
    // The lid's default comes from z_max: a bad z_max is reported as such, not again as a bad lid.
    const bool lid_checks = lid_given || !(too_many_bins || z_max_low);
    const std::string lid_text = lid_given ? fmt::format("continuum.lid_height = {}", shown("continuum.lid_height", c.lid_height))
                                           : fmt::format("continuum.lid_height = {} (the default, max(60, sampling.z_max))",
                                                         g6(c.lid_height));
    c.grid = get_str(kv, "continuum.grid", default_str("continuum.grid"));
    c.fine_height = get_num(kv, "continuum.fine_height", default_num("continuum.fine_height"));
    c.stretch = get_num(kv, "continuum.stretch", default_num("continuum.stretch"));
    if (lid_checks && c.fine_height >= c.lid_height)
        errors.push_back(fmt::format("{}: continuum.fine_height = {}: must be below {}",
                                     where_of({"continuum.fine_height", "continuum.lid_height"}),
                                     shown("continuum.fine_height", c.fine_height), lid_text));
    c.rtol = get_num(kv, "continuum.rtol", default_num("continuum.rtol"));
    c.atol = get_num(kv, "continuum.atol", default_num("continuum.atol"));
    c.density_floor = get_num(kv, "continuum.density_floor", default_num("continuum.density_floor"));
    c.cfl = get_num(kv, "continuum.cfl", default_num("continuum.cfl"));
    c.max_order = static_cast<int>(get_int(kv, "continuum.max_order", default_int("continuum.max_order")));
    if (kv.count("continuum.max_order") && c.integrator != "sundials")
        errors.push_back(fmt::format("{}: continuum.max_order applies to the sundials integrator only (continuum.integrator "
                                     "= \"{}\")", where_of({"continuum.max_order", "continuum.integrator"}), c.integrator));
    c.explicit_scheme = get_str(kv, "continuum.explicit_scheme", default_str("continuum.explicit_scheme"));
    if (kv.count("continuum.explicit_scheme") && c.integrator != "explicit")
        errors.push_back(fmt::format("{}: continuum.explicit_scheme applies to the explicit integrator only "
                                     "(continuum.integrator = \"{}\")", where_of({"continuum.explicit_scheme",
                                     "continuum.integrator"}), c.integrator));
    // The settled slab (volume fraction at most nu_max = 0.65) must fit under the lid with room to fly.
    if (!lid_checks) {
    } else if (c.lid_height < 2.0 * H / 0.65) {
        errors.push_back(fmt::format("{}: {}: must be at least 2 H / 0.65 = {:.4g} so the layer fits below the lid with "
                                     "room to fly", where_of({"continuum.lid_height", "sampling.z_max"}), lid_text, 2.0 * H / 0.65));
    } else {
        // The initial slab (continuum/initial_state.cpp): nu = 0.5 up to the height h that holds the layer over
        // the density floor, which fills the whole column; the floor alone must hold less than the layer.
        const double n_slab = kSlabNu * 6.0 / std::numbers::pi, n_floor = c.density_floor * 6.0 / std::numbers::pi;
        const double h = (H - n_floor * c.lid_height) / (n_slab - n_floor);
        if (!(h > 0.0) || h > 0.9 * c.lid_height)
            errors.push_back(fmt::format("{}: {} with continuum.density_floor = {}: the floor alone holds {} grains per "
                                         "area below the lid, not less than the layer's H = {}; lower the lid or the floor",
                                         where_of({"continuum.lid_height", "continuum.density_floor", "sampling.z_max"}),
                                         lid_text, shown("continuum.density_floor", c.density_floor),
                                         g6(n_floor * c.lid_height), g6(H)));
    }
}

// Memory: refuse up front what could only end in std::bad_alloc or the OOM killer.
void check_memory(SceneReading& r, const Scene& s, const Derived& x) {
    auto& errors = r.errors;
    auto where_of = [&](std::initializer_list<const char*> keys) { return r.where_of(keys); };
    auto shown = [&](const std::string& key, double v) { return r.shown(key, v); };
    const Sampling& sm = s.sampling;
    const MdSettings& md = s.md;
    const ContinuumSettings& c = s.continuum;
    const bool too_many_bins = x.too_many_bins;
    const double md_cells = x.md_cells;
    // The estimates follow the engines' layouts:
    // - MD (md/sampler.hpp, md/simulation.cpp): per block of cycles, 7 doubles per phase and z bin plus
    //   5 per phase and one per fine phase; the merge holds up to five copies of those sums (the
    //   replica's, its result, the list passed to merge, the merge's copy, the concatenated sampler);
    //   the profile has up to 10 [phases x bins] fields; the engine 4 bytes per cell and a few hundred
    //   per grain.
    // - Continuum (continuum/profile_sampler.cpp, solver.cpp): 4 [phases x bins] sums (twice while the
    //   grid adapts), 4 profile fields and one more for the output, three quadrature instants per fine
    //   phase, and a few kB per cell for CVODE's vectors and band Jacobian.
    if (!too_many_bins && md.blocks <= sm.cycles && md_cells <= kMdMaxCells) {
        const double P = sm.phases, Z = sm.bins(), F = sm.fine_phases, B = std::max(1, std::min(md.blocks, sm.cycles));
        const double sums = B * (P * (56.0 * Z + 40.0) + 8.0 * F + 4.0);
        const double md_bytes = 5.0 * sums + 10.0 * 8.0 * P * Z + 32.0 * F + 4.0 * md_cells + 512.0 * s.grains;
        const double continuum_bytes = 13.0 * 8.0 * P * Z + 3.0 * 32.0 * F + 4096.0 * c.cells;
        const double need = std::max(md_bytes, continuum_bytes);
        const double phys = physical_memory();
        const double limit = phys > 0 ? std::min(kMemoryCap, phys) : kMemoryCap;
        if (!(need <= limit))
            errors.push_back(fmt::format(
                "{}: sampling.phases = {} x {} z bins (sampling.z_max = {} / sampling.bin_width = {}) x md.blocks = {} "
                "(grains.count = {}, continuum.cells = {}): {} run would need about {} GiB of memory, more "
                "than the {} GiB allowed (the smaller of {:g} GiB and this machine's {} GiB); use fewer phases, wider bins, "
                "a lower z_max or fewer blocks",
                where_of({"sampling.phases", "sampling.bin_width", "sampling.z_max", "md.blocks", "grains.count",
                          "sampling.fine_phases", "continuum.cells"}),
                sm.phases, sm.bins(), shown("sampling.z_max", sm.z_max), shown("sampling.bin_width", sm.bin_width), md.blocks,
                s.grains, c.cells,
                md_bytes >= continuum_bytes ? "an MD" : "a continuum", gib(need), gib(limit), kMemoryCap / kGiB,
                phys > 0 ? gib(phys) : std::string("unknown")));
    }
}

} // namespace

Scene parse_scene(const std::string& text, const std::string& origin,
                  const std::vector<std::pair<std::string, std::string>>& overrides) {
    SceneReading r{origin, overrides, read_toml(text, origin), {}, {}};
    for (const auto& [k, v] : overrides) apply_override(r.all, k, v, r.errors);
    check_values(r);
    Derived x;
    x.gamma_fstar = check_drive_pair(r);
    if (!r.errors.empty()) throw_errors(r.errors);

    Scene s;
    s.source = text;
    s.overrides = overrides;
    read_box_and_drive(r, s, x);
    if (!r.errors.empty()) throw_errors(r.errors); // everything below depends on the box and the drive
    read_collisions(r, s);
    read_sampling(r, s, x);
    read_md(r, s, x);
    read_continuum(r, s, x);
    check_memory(r, s, x);
    if (!r.errors.empty()) throw_errors(r.errors);
    return s;
}

Scene load_scene(const std::string& path_or_name, const std::vector<std::pair<std::string, std::string>>& overrides) {
    // Only a regular file of at most kSceneFileMax bytes is read, and never more than that: a device
    // (/dev/zero), a FIFO (opening it would block), a directory or a huge (sparse) file is refused by
    // its type and size before anything is read.
    struct stat st {};
    if (::stat(path_or_name.c_str(), &st) != 0) {
        const int err = errno;
        if (const std::string* text = embedded_scene_text(path_or_name))
            return parse_scene(*text, "embedded:" + path_or_name, overrides);
        if (err != ENOENT && err != ENOTDIR)
            throw SceneError(fmt::format("{}: cannot read the scene file: {}", path_or_name, std::strerror(err)));
        std::string names;
        for (const auto& n : embedded_scene_names()) names += (names.empty() ? "" : ", ") + n;
        throw SceneError(fmt::format("{}: no such scene file, and no embedded scene of that name (embedded: {})",
                                     path_or_name, names));
    }
    auto not_regular = [&](mode_t m) {
        return SceneError(fmt::format("{}: is {}, not a scene file (a scene is a regular file{})", path_or_name, file_kind(m),
                                      embedded_scene_text(path_or_name)
                                          ? ", or an embedded scene's name where no such path exists" : ""));
    };
    auto too_big = [&](double bytes, bool at_least) {
        return SceneError(fmt::format("{}: {}{} bytes ({} MiB): a scene file is at most 1 MiB (scenes are a few kB)",
                                      path_or_name, at_least ? "more than " : "", g6(bytes), g6(bytes / (1024.0 * 1024.0))));
    };
    if (!S_ISREG(st.st_mode)) throw not_regular(st.st_mode);
    if (static_cast<std::uintmax_t>(st.st_size) > kSceneFileMax) throw too_big(static_cast<double>(st.st_size), false);
    // O_NONBLOCK: should the path have become a FIFO since the stat, opening it does not block.
    const int fd = ::open(path_or_name.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) throw SceneError(fmt::format("{}: cannot open the scene file: {}", path_or_name, std::strerror(errno)));
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    if (::fstat(fd, &st) != 0) throw SceneError(fmt::format("{}: cannot read the scene file: {}", path_or_name, std::strerror(errno)));
    if (!S_ISREG(st.st_mode)) throw not_regular(st.st_mode);
    std::string text;
    char buf[65536];
    for (;;) {
        const ssize_t n = ::read(fd, buf, std::min(sizeof buf, kSceneFileMax + 1 - text.size()));
        if (n < 0) {
            if (errno == EINTR) continue;
            throw SceneError(fmt::format("{}: cannot read the scene file: {}", path_or_name, std::strerror(errno)));
        }
        if (n == 0) break;
        text.append(buf, static_cast<std::size_t>(n));
        // A file that grows, or whose size its metadata understates: never more than the limit + 1 bytes.
        if (text.size() > kSceneFileMax) throw too_big(static_cast<double>(kSceneFileMax), true);
    }
    return parse_scene(text, path_or_name, overrides);
}

std::vector<std::string> embedded_scene_names() {
    std::vector<std::string> out;
    for (const auto& [name, text] : embedded_scenes()) out.push_back(name);
    return out;
}

const std::string* embedded_scene_text(const std::string& name) {
    for (const auto& [n, text] : embedded_scenes())
        if (n == name) return &text;
    return nullptr;
}

std::string effective_toml(const Scene& s) {
    // Numbers in shortest round-trip form ({} in fmt), so parsing this text reproduces the scene exactly.
    auto num = [](double v) {
        std::string out = fmt::format("{}", v);
        if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
        return out;
    };
    auto q = [](const std::string& v) {
        std::string out = "\"";
        for (unsigned char c : v) {
            if (c == '"' || c == '\\') { out += '\\'; out += static_cast<char>(c); }
            else if (c < 0x20 || c == 0x7f) out += fmt::format("\\u{:04x}", c);
            else out += static_cast<char>(c);
        }
        return out + "\"";
    };
    const Drive& d = s.drive;
    std::string t;
    t += "# Effective scene: every default filled in (granshock " GRANSHOCK_VERSION ")\n";
    t += fmt::format("name = {}\n\n[grains]\ncount = {}\n\n", q(s.name), s.grains);
    t += fmt::format("[box]\nlx = {}\nly = {}\nsidewalls = \"{}\"\n# derived: depth H = N/(lx ly) = {}\n\n", num(s.lx),
                     num(s.ly), to_string(s.sidewalls), num(s.depth()));
    if (d.given_as_gamma_fstar)
        t += fmt::format("[drive]\ngamma = {}\nfstar = {}\n# derived: amplitude = {}, frequency = {}, period = {}\n\n",
                         num(d.gamma), num(d.fstar), num(d.amplitude), num(d.frequency), num(d.period()));
    else
        t += fmt::format("[drive]\namplitude = {}\nfrequency = {}\n# derived: gamma = {}, fstar = {}, period = {}\n\n",
                         num(d.amplitude), num(d.frequency), num(d.gamma), num(d.fstar), num(d.period()));
    for (auto [sec, p] : {std::pair{"grain_grain", &s.grain_grain}, std::pair{"grain_wall", &s.grain_wall}})
        t += fmt::format("[{}]\ne0 = {}\nmu = {}\nbeta0 = {}\n\n", sec, num(p->e0), num(p->mu), num(p->beta0));
    const Sampling& sm = s.sampling;
    t += fmt::format("[sampling]\nphases = {}\nbin_width = {}\ntransient_cycles = {}\ncycles = {}\nfine_phases = {}\n"
                     "z_max = {}\n\n", sm.phases, num(sm.bin_width), sm.transient_cycles, sm.cycles, sm.fine_phases,
                     num(sm.z_max));
    const MdSettings& m = s.md;
    t += fmt::format("[md]\nseed = {}\nblocks = {}\ntc = {}\ncheck = {}\nmax_overlap = {}\n\n", m.seed, m.blocks,
                     num(m.tc), m.check ? "true" : "false", num(m.max_overlap));
    const ContinuumSettings& c = s.continuum;
    t += fmt::format("[continuum]\nclosure = {}\nrestitution = {}\nfriction = {}\nplate_bc = {}\nintegrator = {}\n"
                     "limiter = {}\ncells = {}\nlid_height = {}\ngrid = {}\nfine_height = {}\nstretch = {}\nrtol = {}\n"
                     "atol = {}\ndensity_floor = {}\ncfl = {}\n",
                     q(c.closure), q(c.restitution), q(c.friction), q(c.plate_bc), q(c.integrator), q(c.limiter),
                     c.cells, num(c.lid_height), q(c.grid), num(c.fine_height), num(c.stretch), num(c.rtol), num(c.atol),
                     num(c.density_floor), num(c.cfl));
    if (c.integrator == "sundials") t += fmt::format("max_order = {}\n", c.max_order);
    if (c.integrator == "explicit") t += fmt::format("explicit_scheme = {}\n", q(c.explicit_scheme));
    if (s.sidewalls != Sidewalls::none)
        t += "# note: the 1D continuum ignores box.sidewalls (horizontally uniform model)\n";
    return t;
}

std::string scene_keys_markdown() {
    // Every key of the schema must be documented, and nothing else: a key added without its line here is a
    // bug the tests catch.
    std::map<std::string, const KeyDoc*> docs;
    for (const auto& d : key_docs()) docs[d.key] = &d;
    for (const auto& k : schema())
        if (!docs.count(k.key)) throw std::logic_error("scene schema: key " + k.key + " has no documentation line");
    if (docs.size() != schema().size()) throw std::logic_error("scene schema: a documented key is not in the schema");
    auto cell = [](std::string t) {
        std::string out;
        for (char c : t) out += c == '|' ? std::string("\\|") : std::string(1, c);
        return out;
    };
    std::string t =
        "# Scene keys\n\n"
        "<!-- Generated by `granshock scene --keys-markdown` from the scene schema (shock/scene.cpp); do not edit: a test "
        "compares this file with the schema. -->\n\n"
        "Every key a scene file may hold, in reduced units (sigma = m = g = 1). A required key has no default; an "
        "optional key's default is a value, or (starting with =) the rule by which the scene derives it from other "
        "keys. `granshock scene SCENE` prints the effective scene, every default filled in. Cross-key rules (one "
        "drive pair, md.blocks at most sampling.cycles, a box large enough for the grains, the memory a run needs, "
        "...) are checked too and named in the error when broken.\n";
    std::string table;
    for (const auto& k : schema()) {
        const std::string tab = k.key.find('.') == std::string::npos ? "(top level)" : k.key.substr(0, k.key.find('.'));
        if (tab != table) {
            table = tab;
            t += "\n## " + (tab == "(top level)" ? std::string("Top level") : "[" + tab + "]") + "\n\n";
            t += "| key | type | default | allowed | meaning |\n| --- | --- | --- | --- | --- |\n";
        }
        const KeyDoc& d = *docs[k.key];
        const std::string dflt = k.required ? "required" : (d.default_value ? "`" + std::string(d.default_value) + "`" : "");
        t += fmt::format("| `{}` | {} | {} | {} | {} |\n", k.key, kind_name(k.kind), cell(dflt), cell(k.allowed), cell(d.meaning));
    }
    return t;
}

} // namespace granshock
