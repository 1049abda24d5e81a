#pragma once
// The plan of a parameter sweep (`granshock sweep`): the points of the study (the cartesian product of
// the varied values, or the values paired by --zip), each point's label and overrides, the engine runs
// that make it, and which of them an existing sweep directory already holds. The plan is data and its
// making reads no file: the scenes are checked through the caller's `SceneCheck` (the command passes
// load_scene), and what a directory holds is described to decide_resume by the caller.
//
// A point's label is its scene's name and its overrides, "<scene>_<key>-<value>_<key>-<value>...", in
// the order of the --vary options. A value keeps its letters, digits, '.' and '-' and writes any other
// byte as "+XX" (hex); keys and scene names keep their '_' too. Labels are safe as file names and in
// shells, and two points of a sweep never share one.
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "shock/scene.hpp"

namespace granshock::validation {

// One --vary option: a scene key and its values as TOML text, in the order given.
struct SweepAxis {
    std::string key;
    std::vector<std::string> values;
};

// Parses "KEY=V1,V2,..." or "KEY=START:STOP:STEP" (STOP included; START < STOP, STEP > 0 and dividing
// STOP - START to 1e-9 of a step). Range values are START + i STEP printed to 12 significant digits, so
// 0:0.3:0.1 gives 0, 0.1, 0.2, 0.3. Throws InputError naming the option.
SweepAxis parse_vary(const std::string& spec);

struct SweepSpec {
    std::vector<std::string> scenes;    // files or embedded names, as the runs will be given them
    std::vector<std::string> vary;      // --vary options as given
    bool zip = false;                   // pair the i-th values of every axis instead of the product
    std::vector<std::string> engines = {"md", "continuum"};
    std::vector<std::string> sets;      // --set KEY=VALUE, the same for every point
    int replicas = 1;                   // MD replicas per point (--replicas)
};

struct SweepPoint {
    std::string scene;                  // as in SweepSpec::scenes
    std::string scene_name;             // the scene's name key
    std::string label;
    SceneOverrides overrides;           // the varied keys and this point's values, in axis order
    std::string effective_scene;        // effective_toml of the scene with every override: what a run records
};

// One engine run of a point: `granshock ENGINE SCENE --quiet --force -o PATH [--set ...]... [--replicas K]`.
struct SweepRun {
    std::size_t point = 0;
    std::string engine;
    std::string path, log;              // relative to the sweep directory: LABEL/ENGINE.h5, LABEL/ENGINE.log
    std::vector<std::string> sets;      // the common --set first, then the point's own
};

struct SweepPlan {
    SweepSpec spec;
    std::vector<SweepAxis> axes;
    std::vector<SweepPoint> points;
    std::vector<SweepRun> runs;         // MD runs first (the long ones), then the continuum's
    std::string identity;               // what makes two invocations the same sweep (see sweep_identity)
};

// Checks one point's scene with its overrides and returns it (throws InputError / SceneError).
using SceneCheck = std::function<Scene(const std::string& scene, const SceneOverrides& overrides)>;

// Expands and checks everything before anything runs: every --vary option, the engines, --zip lengths,
// a key both varied and --set or varied twice, every point's scene (through `check`), and two points
// that are the same scene (same effective TOML: "2.5" and "2.50" are one point). Throws InputError with
// one message; every problem of the scenes' points is named, with its label.
SweepPlan plan_sweep(const SweepSpec& spec, const SceneCheck& check);

// The arguments of a run after the executable, with `dir` the sweep directory the run writes into.
std::vector<std::string> sweep_run_args(const SweepPlan& plan, const SweepRun& r, const std::string& dir);

// What a sweep directory holds for one run, as the caller found it.
struct ExistingProfile {
    bool readable = false;              // the profile was read by read_profile without an error
    std::string engine;                 // its engine attribute
    std::string effective_scene;        // its /scene text
};

enum class ResumeAction { run, keep };
struct ResumeDecision {
    ResumeAction action = ResumeAction::run;
    std::string reason;                 // why it is (re)run or kept, for the progress lines
};

// A finished run is kept when its profile is readable, of the run's engine and of the point's exact
// effective scene; anything else is run (again).
ResumeDecision decide_resume(const SweepPlan& plan, const SweepRun& r, const std::optional<ExistingProfile>& found);

// The sweep's identity: its scenes, varied keys (not their values: more values extend a sweep), the
// common --set, engines, --zip and replicas, as one line of text. A directory holding another sweep's
// identity is refused unless --force.
std::string sweep_identity(const SweepPlan& plan);

// The command line that makes this sweep in `dir` ("granshock" first; -j and the output options left out).
std::vector<std::string> sweep_command(const SweepSpec& spec, const std::string& dir);

// The spec as the sweep directory records it (sweep-plan.json), and back; `granshock sweep --collect`
// plans the recorded sweep again from it. Throws InputError for a document that is not such a spec.
nlohmann::ordered_json sweep_spec_json(const SweepSpec& spec);
SweepSpec sweep_spec_from_json(const nlohmann::json& j);

// The label of a point (see the header comment); exposed for the tests.
std::string point_label(const std::string& scene_name, const SceneOverrides& overrides);

} // namespace granshock::validation
