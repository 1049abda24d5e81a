#include "validation/sweep.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include <fmt/format.h>

#include "shock/errors.hpp"

namespace granshock::validation {

namespace {

// A number of a range option, the whole text or an InputError naming the option.
double range_number(const std::string& text, const std::string& what, const std::string& spec) {
    const char* b = text.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(b, &end);
    if (text.empty() || end != b + text.size() || errno == ERANGE || !std::isfinite(v))
        throw InputError(fmt::format("--vary {}: the range's {} '{}' is not a number", spec, what, text));
    return v;
}

// START:STOP:STEP, STOP included. The count is (STOP - START) / STEP, which must be a whole number to
// 1e-9 (floating steps such as 0.1 do not divide exactly in binary); values are printed to 12
// significant digits, which removes the binary residue (0.1 + 0.2 is 0.3 here) and keeps an integer
// range's values integers ("100", a valid value of an integer key).
std::vector<std::string> range_values(const std::string& body, const std::string& spec) {
    const std::size_t c1 = body.find(':'), c2 = body.find(':', c1 + 1);
    if (c2 == std::string::npos || body.find(':', c2 + 1) != std::string::npos)
        throw InputError(fmt::format("--vary {}: a range is START:STOP:STEP", spec));
    const double start = range_number(body.substr(0, c1), "start", spec);
    const double stop = range_number(body.substr(c1 + 1, c2 - c1 - 1), "stop", spec);
    const double step = range_number(body.substr(c2 + 1), "step", spec);
    if (!(step > 0)) throw InputError(fmt::format("--vary {}: the step must be positive", spec));
    if (!(stop > start))
        throw InputError(fmt::format("--vary {}: the range is {} (stop {} {} start {}); a range runs upwards from START to STOP",
                                     spec, stop == start ? "empty" : "inverted", body.substr(c1 + 1, c2 - c1 - 1),
                                     stop == start ? "=" : "<", body.substr(0, c1)));
    const double n = (stop - start) / step;
    const double whole = std::round(n);
    if (std::abs(n - whole) > 1e-9 * std::max(1.0, whole))
        throw InputError(fmt::format("--vary {}: the step {} does not divide STOP - START = {:.12g} ({:.6g} steps)", spec,
                                     body.substr(c2 + 1), stop - start, n));
    if (whole > 10000) throw InputError(fmt::format("--vary {}: {:.0f} values; a sweep takes at most 10001 per key", spec, whole + 1));
    std::vector<std::string> out;
    for (long i = 0; i <= static_cast<long>(whole); ++i) {
        const double v = i == static_cast<long>(whole) ? stop : start + static_cast<double>(i) * step;
        std::string t = fmt::format("{:.12g}", v);
        if (t == "-0") t = "0";
        out.push_back(t);
    }
    return out;
}

bool safe_label_char(unsigned char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-';
}

// A value keeps the safe characters and writes any other byte as +XX; a key or a scene name keeps '_'
// as well (keys are dotted words, scene names plain file names). A label is then one to one with its
// point: every label of a sweep has the same keys in the same order and the same number of '_' outside
// its scene's name, so two labels can only be equal with equal names and equal values.
std::string label_part(const std::string& s, bool keep_underscore) {
    std::string out;
    for (unsigned char c : s)
        out += safe_label_char(c) || (keep_underscore && c == '_') ? std::string(1, static_cast<char>(c)) : fmt::format("+{:02X}", c);
    return out;
}

void require_engines(const std::vector<std::string>& engines) {
    if (engines.empty()) throw InputError("--engines: give md, continuum or both");
    std::set<std::string> seen;
    for (const auto& e : engines) {
        if (e != "md" && e != "continuum")
            throw InputError(fmt::format("--engines: unknown engine '{}'; the engines are md and continuum", e));
        if (!seen.insert(e).second) throw InputError(fmt::format("--engines: '{}' given twice", e));
    }
}

// The values of each point, index by index: the product (the last axis varies fastest) or the pairs.
std::vector<std::vector<std::size_t>> point_indices(const std::vector<SweepAxis>& axes, bool zip) {
    std::vector<std::vector<std::size_t>> out;
    if (zip) {
        for (std::size_t i = 0; i < axes.front().values.size(); ++i) out.emplace_back(axes.size(), i);
        return out;
    }
    std::vector<std::size_t> idx(axes.size(), 0);
    for (;;) {
        out.push_back(idx);
        std::size_t a = axes.size();
        while (a > 0 && ++idx[a - 1] == axes[a - 1].values.size()) idx[--a] = 0;
        if (a == 0) return out;
        if (out.size() > 100000) throw InputError("--vary: the sweep has more than 100000 points");
    }
}

} // namespace

SweepAxis parse_vary(const std::string& spec) {
    const std::size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0)
        throw InputError(fmt::format("--vary {}: give KEY=V1,V2,... or KEY=START:STOP:STEP", spec));
    SweepAxis ax;
    ax.key = spec.substr(0, eq);
    const std::string body = spec.substr(eq + 1);
    if (body.empty()) throw InputError(fmt::format("--vary {}: no values", spec));
    // A range has colons and no comma; a value list may hold colons inside quoted strings only, which a
    // scene key's value never needs.
    if (body.find(':') != std::string::npos && body.find(',') == std::string::npos) {
        ax.values = range_values(body, spec);
        return ax;
    }
    std::size_t pos = 0;
    for (;;) {
        const std::size_t comma = body.find(',', pos);
        const std::string v = body.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
        if (v.empty()) throw InputError(fmt::format("--vary {}: an empty value in the list", spec));
        ax.values.push_back(v);
        if (comma == std::string::npos) break;
        pos = comma + 1;
    }
    return ax;
}

std::string point_label(const std::string& scene_name, const SceneOverrides& overrides) {
    std::string label = label_part(scene_name, true);
    for (const auto& [k, v] : overrides) label += "_" + label_part(k, true) + "-" + label_part(v, false);
    return label;
}

SweepPlan plan_sweep(const SweepSpec& spec, const SceneCheck& check) {
    SweepPlan plan;
    plan.spec = spec;
    if (spec.scenes.empty()) throw InputError("sweep: no scene given");
    if (spec.vary.empty()) throw InputError("sweep: nothing varied; give at least one --vary KEY=VALUES");
    require_engines(spec.engines);
    if (spec.replicas < 1) throw InputError(fmt::format("--replicas {}: must be at least 1", spec.replicas));
    for (const auto& v : spec.vary) plan.axes.push_back(parse_vary(v));

    SceneOverrides common;
    for (const auto& s : spec.sets) common.push_back(parse_override(s));
    for (std::size_t a = 0; a < plan.axes.size(); ++a) {
        const std::string& key = plan.axes[a].key;
        for (std::size_t b = 0; b < a; ++b)
            if (plan.axes[b].key == key) throw InputError(fmt::format("--vary: the key {} is varied twice", key));
        for (const auto& [k, v] : common)
            if (k == key)
                throw InputError(fmt::format("{} is both varied (--vary) and set (--set {}={}); give it one way", key, k, v));
    }
    if (spec.zip)
        for (const auto& ax : plan.axes)
            if (ax.values.size() != plan.axes.front().values.size())
                throw InputError(fmt::format("--zip pairs the values of every --vary: {} has {} values, {} has {}",
                                             plan.axes.front().key, plan.axes.front().values.size(), ax.key, ax.values.size()));

    // Every point's scene is checked, and every problem said, before anything runs.
    const auto indices = point_indices(plan.axes, spec.zip);
    std::string problems;
    std::map<std::string, std::string> by_effective, by_label; // -> the first point's label / scene
    std::map<std::string, std::string> scene_of_name;
    for (const auto& scene : spec.scenes) {
        for (const auto& idx : indices) {
            SceneOverrides own;
            for (std::size_t a = 0; a < plan.axes.size(); ++a) own.emplace_back(plan.axes[a].key, plan.axes[a].values[idx[a]]);
            std::string described;
            for (const auto& [k, v] : own) described += fmt::format("{}{}={}", described.empty() ? "" : ", ", k, v);
            Scene s;
            try {
                s = check(scene, concat_overrides(common, own));
            } catch (const std::exception& e) {
                problems += fmt::format("{}{} with {}: {}", problems.empty() ? "" : "\n", scene, described, e.what());
                continue;
            }
            SweepPoint p;
            p.scene = scene;
            p.scene_name = s.name;
            p.overrides = own;
            p.label = point_label(s.name, own);
            p.effective_scene = effective_toml(s);
            if (auto it = scene_of_name.find(s.name); it != scene_of_name.end() && it->second != scene)
                throw InputError(fmt::format("{} and {}: both scenes are named \"{}\"; the sweep labels its points by scene, "
                                             "so give them different names",
                                             it->second, scene, s.name));
            scene_of_name[s.name] = scene;
            if (auto it = by_effective.find(p.effective_scene); it != by_effective.end())
                throw InputError(fmt::format("the points {} and {} are the same scene: a sweep runs each point once", it->second,
                                             p.label));
            by_effective[p.effective_scene] = p.label;
            if (!by_label.emplace(p.label, scene).second)
                throw InputError(fmt::format("two points have the label {}", p.label)); // unreachable: labels are injective
            if (p.label.size() > 200)
                throw InputError(fmt::format("the label of {} with {} is {} characters long; a file name takes at most 255 "
                                             "with its engine's suffix, so vary fewer keys or shorter values",
                                             scene, described, p.label.size()));
            plan.points.push_back(std::move(p));
        }
    }
    if (!problems.empty()) throw InputError(problems);

    for (const char* engine : {"md", "continuum"}) {
        if (std::find(spec.engines.begin(), spec.engines.end(), engine) == spec.engines.end()) continue;
        for (std::size_t i = 0; i < plan.points.size(); ++i) {
            SweepRun r;
            r.point = i;
            r.engine = engine;
            r.path = plan.points[i].label + "/" + engine + ".h5";
            r.log = plan.points[i].label + "/" + engine + ".log";
            r.sets = spec.sets;
            for (const auto& [k, v] : plan.points[i].overrides) r.sets.push_back(k + "=" + v);
            plan.runs.push_back(std::move(r));
        }
    }
    plan.identity = sweep_identity(plan);
    return plan;
}

std::vector<std::string> sweep_run_args(const SweepPlan& plan, const SweepRun& r, const std::string& dir) {
    const std::string sep = dir.empty() || dir.back() == '/' ? "" : "/";
    std::vector<std::string> a = {r.engine, plan.points[r.point].scene, "--quiet", "--force", "-o", dir + sep + r.path};
    for (const auto& s : r.sets) {
        a.push_back("--set");
        a.push_back(s);
    }
    if (r.engine == "md" && plan.spec.replicas > 1) {
        a.push_back("--replicas");
        a.push_back(std::to_string(plan.spec.replicas));
    }
    return a;
}

ResumeDecision decide_resume(const SweepPlan& plan, const SweepRun& r, const std::optional<ExistingProfile>& found) {
    if (!found) return {ResumeAction::run, "not run yet"};
    if (!found->readable) return {ResumeAction::run, "its profile is unreadable: run again"};
    if (found->engine != r.engine)
        return {ResumeAction::run, fmt::format("its profile is of the {} engine: run again", found->engine)};
    if (found->effective_scene != plan.points[r.point].effective_scene)
        return {ResumeAction::run, "its profile is of another scene or overrides: run again"};
    return {ResumeAction::keep, "done earlier"};
}

std::string sweep_identity(const SweepPlan& plan) {
    nlohmann::ordered_json j;
    j["scenes"] = plan.spec.scenes;
    std::vector<std::string> keys;
    for (const auto& a : plan.axes) keys.push_back(a.key);
    j["keys"] = keys;
    j["sets"] = plan.spec.sets;
    j["engines"] = plan.spec.engines;
    j["zip"] = plan.spec.zip;
    j["replicas"] = plan.spec.replicas;
    return j.dump();
}

std::vector<std::string> sweep_command(const SweepSpec& spec, const std::string& dir) {
    std::vector<std::string> c = {"granshock", "sweep"};
    c.insert(c.end(), spec.scenes.begin(), spec.scenes.end());
    for (const auto& v : spec.vary) c.insert(c.end(), {"--vary", v});
    if (spec.zip) c.push_back("--zip");
    std::string engines;
    for (const auto& e : spec.engines) engines += (engines.empty() ? "" : ",") + e;
    c.insert(c.end(), {"--engines", engines});
    if (spec.replicas > 1) c.insert(c.end(), {"--replicas", std::to_string(spec.replicas)});
    for (const auto& x : spec.sets) c.insert(c.end(), {"--set", x});
    c.insert(c.end(), {"-o", dir});
    return c;
}

nlohmann::ordered_json sweep_spec_json(const SweepSpec& spec) {
    nlohmann::ordered_json j;
    j["scenes"] = spec.scenes;
    j["vary"] = spec.vary;
    j["zip"] = spec.zip;
    j["engines"] = spec.engines;
    j["sets"] = spec.sets;
    j["replicas"] = spec.replicas;
    return j;
}

SweepSpec sweep_spec_from_json(const nlohmann::json& j) {
    SweepSpec s;
    try {
        s.scenes = j.at("scenes").get<std::vector<std::string>>();
        s.vary = j.at("vary").get<std::vector<std::string>>();
        s.zip = j.at("zip").get<bool>();
        s.engines = j.at("engines").get<std::vector<std::string>>();
        s.sets = j.at("sets").get<std::vector<std::string>>();
        s.replicas = j.at("replicas").get<int>();
    } catch (const nlohmann::json::exception& e) {
        throw InputError(fmt::format("not a sweep's recorded plan: {}", e.what()));
    }
    return s;
}

} // namespace granshock::validation
