// The check of the MD's error bars: two independent ensembles against each other (bench_errors.hpp).
#include "validation/bench_errors.hpp"
#include "validation/bench_files.hpp"
#include "validation/json_number.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include <fmt/format.h>

#include "md/bytes.hpp"
#include "md/simulation.hpp"
#include "shock/errors.hpp"
#include "shock/output_file.hpp"
#include "shock/scene.hpp"
#include "validation/run_timer.hpp"

namespace granshock::validation {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr char cache_magic[] = "granshock-md-raw-ensemble 2"; // 2: the results hold the per-cycle series

// Accumulates the z-scores of one field.
struct ZScores {
    double sum2 = 0, max_abs = 0;
    int n = 0;
    void add(double a, double ea, double b, double eb) {
        const double e2 = ea * ea + eb * eb;
        if (!(e2 > 0)) return;
        const double z = (a - b) / std::sqrt(e2);
        sum2 += z * z;
        max_abs = std::max(max_abs, std::abs(z));
        ++n;
    }
};

// The cache file: magic line, u32 replicas, the effective scene, the raw results (all through md::ByteWriter).
std::string read_cached(const fs::path& path, const std::string& scene, int K) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return {};
    std::ifstream f(path, std::ios::binary);
    const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    try {
        md::ByteReader r(data);
        if (r.get_string("magic") != cache_magic) return {};
        if (r.get<std::uint32_t>("replicas") != static_cast<std::uint32_t>(K)) return {};
        if (r.get_string("scene") != scene) return {};
        std::string raw = r.get_string("raw results");
        if (r.left() != 0) return {};
        return raw;
    } catch (const std::runtime_error&) {
        return {}; // a damaged or foreign file in the cache: computed again and replaced
    }
}

void write_cached(const fs::path& path, const std::string& scene, int K, const std::string& raw) {
    md::ByteWriter w;
    w.put_string(cache_magic);
    w.put(static_cast<std::uint32_t>(K));
    w.put_string(scene);
    w.put_string(raw);
    AtomicOutput out(path.string(), true); // the cache is this benchmark's own directory
    write_durably(out, w.bytes().data(), w.bytes().size());
    out.commit();
}

// One ensemble's raw results, its MD run taken from the cache when there.
std::string ensemble(const Scene& s, const ErrorsOptions& opt, const std::string& path, double& wall) {
    const std::string want = effective_toml(s);
    std::string raw = path.empty() ? std::string() : read_cached(path, want, opt.replicas);
    if (!raw.empty()) {
        if (opt.log) opt.log(fmt::format("bench errors: MD {} from the cache", path));
    } else {
        if (opt.log) opt.log(fmt::format("bench errors: MD {} seed {} ({} replicas x ({} + {}) cycles)", s.name, s.md.seed,
                                         opt.replicas, s.sampling.transient_cycles, s.sampling.cycles));
        const RunTimer timer;
        raw = md::simulate_replicas_raw(s, RunControl{}, 0, opt.replicas);
        wall += timer.wall();
        if (!path.empty()) write_cached(path, want, opt.replicas, raw);
    }
    return raw;
}

// The balanced splits of 2K replicas into two sets of K, as bit masks of the first set (which always
// holds replica 0, so that a split and its mirror count once): all of them, or `most` spread evenly over
// the enumeration. The given pair (the first K replicas against the others) is always the first.
std::vector<std::uint64_t> balanced_splits(int K, int most) {
    std::vector<std::uint64_t> all;
    const int n = 2 * K;
    for (std::uint64_t m = 1; m < (std::uint64_t{1} << n); m += 2)
        if (__builtin_popcountll(m) == K) all.push_back(m);
    const std::uint64_t given = (std::uint64_t{1} << K) - 1;
    std::vector<std::uint64_t> out{given};
    const double step = all.size() > static_cast<std::size_t>(most) ? static_cast<double>(all.size()) / most : 1.0;
    for (double x = 0; out.size() < static_cast<std::size_t>(most) && x < static_cast<double>(all.size()); x += step) {
        const std::uint64_t m = all[static_cast<std::size_t>(x)];
        if (m != given) out.push_back(m);
    }
    return out;
}

// Every field's agreement over the splits of the two ensembles' replicas, into the given pair's rows.
int add_splits(const Scene& s, const std::string& raw_a, const std::string& raw_b, const ErrorsOptions& opt,
               std::vector<FieldAgreement>& fields) {
    std::vector<std::string> reps = md::split_replicas(s, raw_a);
    for (auto& r : md::split_replicas(s, raw_b)) reps.push_back(std::move(r));
    const int K = opt.replicas;
    const std::vector<std::uint64_t> splits = balanced_splits(K, std::max(1, opt.max_splits));
    std::vector<double> sum2(fields.size(), 0.0);
    std::vector<int> n(fields.size(), 0);
    for (std::size_t f = 0; f < fields.size(); ++f) fields[f].split_min = fields[f].split_max = nan;
    for (const std::uint64_t m : splits) {
        std::vector<std::string> one, two;
        for (int i = 0; i < 2 * K; ++i) ((m >> i) & 1 ? one : two).push_back(reps[static_cast<std::size_t>(i)]);
        const auto f = error_agreement(md::merge_replicas(s, md::join_replicas(one)), md::merge_replicas(s, md::join_replicas(two)),
                                       opt.nu_min, opt.low, opt.high);
        for (std::size_t i = 0; i < fields.size(); ++i) {
            const double r = f[i].rms;
            if (!std::isfinite(r)) continue;
            sum2[i] += r * r;
            ++n[i];
            fields[i].split_min = n[i] == 1 ? r : std::min(fields[i].split_min, r);
            fields[i].split_max = n[i] == 1 ? r : std::max(fields[i].split_max, r);
        }
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
        FieldAgreement& a = fields[i];
        a.split_rms = n[i] > 0 ? std::sqrt(sum2[i] / n[i]) : nan;
        a.split_pass = n[i] > 0 && a.split_rms >= opt.low && a.split_rms <= opt.high;
    }
    return static_cast<int>(splits.size());
}

} // namespace

bool ErrorsScene::pass() const {
    for (const auto& f : fields)
        if (!f.split_pass) return false;
    return !fields.empty();
}

bool ErrorsResult::pass() const {
    for (const auto& s : scenes)
        if (!s.pass()) return false;
    return !scenes.empty();
}

std::vector<FieldAgreement> error_agreement(const Profile& a, const Profile& b, double nu_min, double low, double high) {
    if (a.nu.P != b.nu.P || a.nu.Z != b.nu.Z || a.plate_pressure.size() != b.plate_pressure.size() ||
        a.z_cm.size() != b.z_cm.size() || a.Theta.empty() != b.Theta.empty())
        throw InputError("bench errors: the two ensembles have different grids");
    struct Two {
        const char* name;
        const Field2 *va, *ea, *vb, *eb;
    };
    std::vector<Two> two = {{"nu", &a.nu, &a.nu_err, &b.nu, &b.nu_err},
                            {"nu_vol", &a.nu_vol, &a.nu_vol_err, &b.nu_vol, &b.nu_vol_err},
                            {"T", &a.T, &a.T_err, &b.T, &b.T_err},
                            {"w", &a.w, &a.w_err, &b.w, &b.w_err}};
    if (!a.Theta.empty()) two.push_back({"Theta", &a.Theta, &a.Theta_err, &b.Theta, &b.Theta_err});
    std::vector<FieldAgreement> out;
    auto finish = [&](const std::string& name, const ZScores& z) {
        FieldAgreement f;
        f.field = name;
        f.values = z.n;
        f.rms = z.n > 0 ? std::sqrt(z.sum2 / z.n) : nan;
        f.max_abs = z.max_abs;
        f.pass = z.n > 0 && f.rms >= low && f.rms <= high;
        out.push_back(f);
    };
    for (const Two& t : two) {
        if (t.va->empty() || t.ea->empty() || t.vb->empty() || t.eb->empty())
            throw InputError(fmt::format("bench errors: field {} or its error is missing", t.name));
        ZScores z;
        for (std::size_t i = 0; i < a.nu.v.size(); ++i)
            if (0.5 * (a.nu.v[i] + b.nu.v[i]) > nu_min) z.add(t.va->v[i], t.ea->v[i], t.vb->v[i], t.eb->v[i]);
        finish(t.name, z);
    }
    auto one = [&](const char* name, const std::vector<double>& va, const std::vector<double>& ea, const std::vector<double>& vb,
                   const std::vector<double>& eb) {
        if (ea.size() != va.size() || eb.size() != vb.size())
            throw InputError(fmt::format("bench errors: field {} has no error", name));
        ZScores z;
        for (std::size_t i = 0; i < va.size(); ++i) z.add(va[i], ea[i], vb[i], eb[i]);
        finish(name, z);
    };
    one("plate_pressure", a.plate_pressure, a.plate_pressure_err, b.plate_pressure, b.plate_pressure_err);
    one("z_cm", a.z_cm, a.z_cm_err, b.z_cm, b.z_cm_err);
    return out;
}

ErrorsResult bench_errors(const ErrorsOptions& opt) {
    if (opt.replicas < 2 || opt.replicas > 31) throw InputError("bench errors: the ensembles need 2 to 31 replicas");
    // Every scene is loaded before the first run: a typo in the last one must not cost the MD runs.
    std::vector<std::pair<Scene, Scene>> plan;
    for (const auto& name : opt.scenes) {
        auto o = opt.overrides;
        const Scene base = load_scene(name, o);
        const int K = opt.replicas;
        o.push_back({"sampling.cycles", std::to_string(opt.cycles > 0 ? opt.cycles : std::max(1, (base.sampling.cycles + K - 1) / K))});
        if (opt.transient >= 0) o.push_back({"sampling.transient_cycles", std::to_string(opt.transient)});
        Scene a = load_scene(name, o);
        o.push_back({"md.seed", std::to_string(a.md.seed + static_cast<unsigned long long>(opt.seed_offset))});
        Scene b = load_scene(name, o);
        plan.emplace_back(std::move(a), std::move(b));
    }
    if (!opt.md_dir.empty()) {
        std::error_code ec;
        fs::create_directories(opt.md_dir, ec);
        if (!fs::is_directory(opt.md_dir)) throw InputError(fmt::format("bench errors: cannot create {}", opt.md_dir));
    }
    ErrorsResult r;
    for (const auto& [sa, sb] : plan) {
        ErrorsScene e;
        e.label = sa.name;
        e.seed_a = sa.md.seed;
        e.seed_b = sb.md.seed;
        if (!opt.md_dir.empty()) {
            const std::string stem = file_stem(e.label) + fmt::format("-K{}-C{}+{}", opt.replicas, sa.sampling.transient_cycles,
                                                                      sa.sampling.cycles);
            e.path_a = (fs::path(opt.md_dir) / fmt::format("{}-seed{}.raw", stem, e.seed_a)).string();
            e.path_b = (fs::path(opt.md_dir) / fmt::format("{}-seed{}.raw", stem, e.seed_b)).string();
        }
        const std::string raw_a = ensemble(sa, opt, e.path_a, e.wall_seconds);
        const std::string raw_b = ensemble(sb, opt, e.path_b, e.wall_seconds);
        e.a = md::merge_replicas(sa, raw_a);
        e.b = md::merge_replicas(sb, raw_b);
        e.fields = error_agreement(e.a, e.b, opt.nu_min, opt.low, opt.high);
        if (opt.log) opt.log(fmt::format("bench errors: {}: the splits of the {} replicas", e.label, 2 * opt.replicas));
        e.splits = add_splits(sa, raw_a, raw_b, opt, e.fields);
        r.scenes.push_back(std::move(e));
    }
    return r;
}

std::string format_bench_errors(const ErrorsResult& r, const ErrorsOptions& opt) {
    std::string s = fmt::format("MD error bars: z-score RMS between two independent {}-replica ensembles (target {}-{}; 2-D "
                                "fields over bins with nu > {}); the verdict is on the RMS over the splits of both "
                                "ensembles' replicas into two of {}\n",
                                opt.replicas, opt.low, opt.high, opt.nu_min, opt.replicas);
    for (const auto& sc : r.scenes) {
        s += fmt::format("\n{} (seeds {} and {}; {} splits of their {} replicas)\n  {:<16} {:>7} {:>8} {:>8} {:>6} {:>10} "
                         "{:>13}  verdict\n",
                         sc.label, sc.seed_a, sc.seed_b, sc.splits, 2 * opt.replicas, "field", "values", "pair RMS", "max |z|", "",
                         "splits RMS", "range");
        for (const auto& f : sc.fields)
            s += fmt::format("  {:<16} {:>7} {:>8.2f} {:>8.2f} {:>6} {:>10.2f} {:>6.2f}-{:<6.2f}  {}\n", f.field, f.values, f.rms,
                             f.max_abs, f.pass ? "(in)" : "(out)", f.split_rms, f.split_min, f.split_max,
                             f.split_pass ? "pass" : "FAIL");
    }
    s += fmt::format("\n{}\n", r.pass() ? "every field within the band" : "some fields outside the band");
    return s;
}

json errors_json(const ErrorsResult& r, const ErrorsOptions& opt) {
    json doc = bench_document("granshock-bench-errors", json{
        {"rms", "root mean square over the counted values of (a - b) / sqrt(err_a^2 + err_b^2), a and b the two ensembles"},
        {"values", "2-D fields: bins where the ensembles' mean nu exceeds nu_min; plate_pressure, z_cm: phases with a nonzero "
                   "error"},
        {"split_rms", "sqrt of the mean of rms^2 over the balanced splits of both ensembles' 2K replicas into two ensembles "
                      "of K (split_min, split_max: the range of rms); the verdict"}});
    doc["replicas"] = opt.replicas;
    doc["nu_min"] = opt.nu_min;
    doc["band"] = json::array({opt.low, opt.high});
    json sc = json::array();
    for (const auto& s : r.scenes) {
        json fields = json::array();
        for (const auto& f : s.fields)
            fields.push_back(json{{"field", f.field},
                                  {"values", f.values},
                                  {"rms", json_number(f.rms)},
                                  {"max_abs", json_number(f.max_abs)},
                                  {"in_band", f.pass},
                                  {"split_rms", json_number(f.split_rms)},
                                  {"split_min", json_number(f.split_min)},
                                  {"split_max", json_number(f.split_max)},
                                  {"pass", f.split_pass}});
        sc.push_back(json{{"label", s.label},
                          {"seed_a", s.seed_a},
                          {"seed_b", s.seed_b},
                          {"cache_a", s.path_a},
                          {"cache_b", s.path_b},
                          {"md_wall_seconds", json_number(s.wall_seconds)},
                          {"splits", s.splits},
                          {"pass", s.pass()},
                          {"fields", fields}});
    }
    doc["scenes"] = sc;
    doc["pass"] = r.pass();
    return doc;
}

} // namespace granshock::validation
