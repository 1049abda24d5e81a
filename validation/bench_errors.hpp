#pragma once
// The check of the MD's error bars (`granshock bench errors`): two independent K-replica ensembles of
// one scene (other seeds, otherwise the same) must agree within their errors. Per field, over the values
// both ensembles measure, z = (a - b) / sqrt(err_a^2 + err_b^2); if the error bars are right, z has unit
// variance and the RMS of z is 1 (docs/md-method.md, "Error bars"). The target band is 0.7-1.3: with a
// few hundred correlated values the RMS itself is uncertain by ~0.1, and error bars off by 30 % are what
// a user would call wrong. 2-D fields (nu, nu_vol, w, T, Theta) count the bins where the two ensembles'
// mean nu exceeds nu_min (0.01: where T and w are defined by enough grains); the plate pressure and z_cm
// count every (fine) phase with a nonzero error.
//
// One pair of ensembles is a noisy test: the values of a field are correlated (a replica whose bed packs
// higher shifts every dense bin and every phase of z_cm together), so the RMS over a thousand bins has
// far fewer effective degrees of freedom, and z_cm's 40 phases about one. So the 2K replicas of the two
// ensembles are also split into two ensembles of K in every balanced way (replicas are independent, so
// each split is as valid a pair as the given one): 35 splits for K = 4, at most max_splits (spread evenly
// over the enumeration) for more. The verdict is on the splits' RMS, sqrt(mean over splits of RMS^2);
// the given pair's RMS is reported beside it.
//
// The MD ensembles are the expensive part: with md_dir set they are kept there as raw per-block
// accumulators (md::simulate_replicas_raw) and reused when the file holds the same effective scene and
// replica count, so a changed estimator is measured again in seconds, without the MD.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "shock/profile.hpp"

namespace granshock::validation {

struct ErrorsOptions {
    std::vector<std::string> scenes = {"shock-frictional", "shock-frictionless"};
    std::vector<std::pair<std::string, std::string>> overrides; // applied to both ensembles
    int replicas = 4;
    int cycles = -1;    // averaged cycles per replica; -1: the scene's cycles / replicas (the main job's)
    int transient = -1; // -1: the scene's
    int seed_offset = 7919; // ensemble B: md.seed + seed_offset (every replica's seed derives from md.seed)
    std::string md_dir; // cache of the raw ensembles (empty: none)
    double nu_min = 0.01, low = 0.7, high = 1.3;
    int max_splits = 35;
    std::function<void(const std::string&)> log;
};

// One field's agreement between the two ensembles.
struct FieldAgreement {
    std::string field;
    int values = 0;  // the bins (or phases) counted
    double rms = 0;  // RMS of the z-scores (NaN when no value counts)
    double max_abs = 0;
    bool pass = false;   // rms within the band
    // Over the splits of the 2K replicas: sqrt(mean of RMS^2), the smallest and the largest RMS.
    double split_rms = 0, split_min = 0, split_max = 0;
    bool split_pass = false;
};

struct ErrorsScene {
    std::string label;
    unsigned long long seed_a = 0, seed_b = 0;
    std::string path_a, path_b; // cache files (empty without md_dir)
    std::vector<FieldAgreement> fields;
    int splits = 0;
    double wall_seconds = 0;    // MD time of both ensembles (0 when both came from the cache)
    Profile a, b;               // the two ensembles' profiles (not in the JSON)
    bool pass() const; // every field's split_pass
};

struct ErrorsResult {
    std::vector<ErrorsScene> scenes;
    bool pass() const;
};

// The z-score RMS of every field between two profiles of the same scene (the definition above).
std::vector<FieldAgreement> error_agreement(const Profile& a, const Profile& b, double nu_min, double low, double high);

ErrorsResult bench_errors(const ErrorsOptions& opt);
std::string format_bench_errors(const ErrorsResult& r, const ErrorsOptions& opt);
nlohmann::ordered_json errors_json(const ErrorsResult& r, const ErrorsOptions& opt);

} // namespace granshock::validation
