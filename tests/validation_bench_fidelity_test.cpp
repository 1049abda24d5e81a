// The fidelity map (validation/bench_fidelity.hpp) on a small layer: every requested model is a cell,
// the MD floor is measured by the same rules, the MD ensembles are reused from their directory, and
// names that are not registered are refused before any run.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "scratch_dir.hpp"
#include "small_layer_scene.hpp"
#include "shock/errors.hpp"
#include "validation/bench_fidelity.hpp"

using namespace granshock;
using namespace granshock::validation;
namespace fs = std::filesystem;

namespace {

FidelityOptions options(const fs::path& dir) {
    FidelityOptions o;
    o.scenes = {granshock::testing::small_layer_scene(dir, false)};
    o.variants = {{}, {{"drive.gamma", "2.5"}}};
    o.md_dir = (dir / "md").string();
    o.md_replicas = 2;
    o.md_cycles = 4;
    o.md_transient = 3;
    o.continuum_transient = 2;
    o.continuum_cycles = 1;
    o.closures = {"bougie"};
    o.restitutions = {"temperature", "constant"};
    o.continuum_overrides = {{"continuum.cells", "60"}};
    return o;
}

} // namespace

TEST(ValidationBenchFidelity, EveryModelIsACellBesideTheMdFloor) {
    const fs::path dir = granshock::testing::scratch_dir("bench_fidelity");
    const FidelityResult r = bench_fidelity(options(dir));
    ASSERT_EQ(r.scenes.size(), 2u);
    EXPECT_EQ(r.scenes[0].label, "small");
    EXPECT_EQ(r.scenes[1].label, "small drive.gamma=2.5");
    // 2 scenes x 1 closure x 2 restitution laws x 2 plate conditions x friction "none" (frictionless).
    ASSERT_EQ(r.cells.size(), 8u);
    for (const auto& c : r.cells) {
        EXPECT_TRUE(c.ok) << c.model() << ": " << c.error;
        EXPECT_EQ(c.friction, "none");
        EXPECT_TRUE(std::isfinite(c.E_nu) && c.E_nu > 0 && c.E_nu < 2) << c.model();
        EXPECT_TRUE(std::isfinite(c.E_T)) << c.model();
        EXPECT_GT(c.steps, 0);
        EXPECT_TRUE(std::abs(c.impact_diff) <= 0.5) << c.model();
        EXPECT_GT(c.peak_ratio, 0);
    }
    for (const auto& s : r.scenes) {
        EXPECT_TRUE(fs::exists(s.md_path));
        EXPECT_TRUE(fs::exists(s.md_floor_path));
        EXPECT_NE(s.md_path, s.md_floor_path);
        // Two ensembles of independent seeds differ, but by noise: a floor far below 1.
        EXPECT_GT(s.floor_E_nu, 0);
        EXPECT_LT(s.floor_E_nu, 0.5);
        EXPECT_GT(s.md_wall_seconds, 0);
    }
    const auto doc = fidelity_json(r);
    EXPECT_EQ(doc["cells"].size(), 8u);
    EXPECT_EQ(doc["scenes"][0]["label"], "small");
    EXPECT_NE(format_bench_fidelity(r).find("MD floor"), std::string::npos);

    // Run again: the MD ensembles come from their directory, bitwise the same map.
    const FidelityResult again = bench_fidelity(options(dir));
    for (std::size_t i = 0; i < r.scenes.size(); ++i) {
        EXPECT_EQ(again.scenes[i].md_wall_seconds, 0.0);
        EXPECT_EQ(again.scenes[i].floor_E_nu, r.scenes[i].floor_E_nu);
    }
    for (std::size_t i = 0; i < r.cells.size(); ++i) EXPECT_EQ(again.cells[i].E_nu, r.cells[i].E_nu);
}

TEST(ValidationBenchFidelity, NamesAndSettingsAreCheckedBeforeAnyRun) {
    const fs::path dir = granshock::testing::scratch_dir("bench_fidelity_names");
    FidelityOptions o = options(dir);
    o.closures = {"no-such-closure"};
    EXPECT_THROW(bench_fidelity(o), InputError);
    o = options(dir);
    o.frictions = {"sticky"};
    EXPECT_THROW(bench_fidelity(o), InputError);
    o = options(dir);
    o.variants.push_back({{"drive.gamma", "-1"}});
    EXPECT_THROW(bench_fidelity(o), InputError);
    o = options(dir);
    o.md_dir.clear();
    EXPECT_THROW(bench_fidelity(o), InputError);
    EXPECT_FALSE(fs::exists(dir / "md")); // nothing was run
}
