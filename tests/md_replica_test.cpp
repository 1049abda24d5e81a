// Independent replicas and their exact merge (simulate_replicas, the in-process twin of the MPI
// path): one replica is the plain run bitwise; K replicas become K * md.blocks blocks; linear
// estimators of the merge are the replica average; seeds are distinct and documented.
#include <gtest/gtest.h>

#include "tests/profile_expect.hpp"

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "md/simulation.hpp"
#include "shock/scene.hpp"

using namespace granshock;

namespace {

using Overrides = std::vector<std::pair<std::string, std::string>>;

Scene tiny(const std::string& name) {
    const Overrides o{{"grains.count", "300"}, {"box.lx", "6"}, {"box.ly", "6"}, {"sampling.cycles", "2"},
                      {"sampling.transient_cycles", "1"}, {"md.blocks", "2"}, {"sampling.phases", "8"}, {"md.seed", "11"}};
    return load_scene(name, o);
}

} // namespace

TEST(MdReplicas, SeedsAreDistinctAndReplicaZeroKeepsTheSceneSeed) {
    EXPECT_EQ(md::replica_seed(42, 0), 42u);
    std::set<std::uint64_t> seen;
    for (int r = 0; r < 64; ++r) seen.insert(md::replica_seed(42, r));
    EXPECT_EQ(seen.size(), 64u);
    EXPECT_NE(md::replica_seed(42, 1), md::replica_seed(43, 1));
}

TEST(MdReplicas, OneReplicaIsThePlainRunBitwise) {
    const Scene s = tiny("shock-frictional");
    const Profile a = md::simulate(s, RunControl{});
    const Profile b = md::simulate_replicas(s, RunControl{}, 0, 1);
    expect_same_profile(a, b);
    EXPECT_EQ(a.stats.at("replicas"), 1);
}

TEST(MdReplicas, MergeIsExactAndCountsReplicasAsBlocks) {
    const Scene s = tiny("shock-frictionless");
    const Profile r0 = md::simulate_replicas(s, RunControl{}, 0, 1);
    const Profile r1 = md::simulate_replicas(s, RunControl{}, 1, 1);
    const Profile both = md::simulate_replicas(s, RunControl{}, 0, 2);
    // Different seeds: different runs.
    EXPECT_NE(r0.nu.v, r1.nu.v);
    EXPECT_EQ(both.stats.at("replicas"), 2);
    EXPECT_EQ(both.stats.at("blocks"), 2 * r0.stats.at("blocks"));
    // Counts add up exactly.
    EXPECT_EQ(both.stats.at("events"), r0.stats.at("events") + r1.stats.at("events"));
    EXPECT_EQ(both.stats.at("collisions"), r0.stats.at("collisions") + r1.stats.at("collisions"));
    EXPECT_EQ(both.stats.at("energy_balance_residual"),
              std::max(r0.stats.at("energy_balance_residual"), r1.stats.at("energy_balance_residual")));
    // Per-grain rates and linear estimators (nu, plate pressure, energies) are the replica average,
    // to round-off: each replica has the same number of cycles.
    EXPECT_NEAR(both.stats.at("collisions_per_grain_per_cycle_gg"),
                0.5 * (r0.stats.at("collisions_per_grain_per_cycle_gg") + r1.stats.at("collisions_per_grain_per_cycle_gg")), 1e-12);
    for (std::size_t i = 0; i < both.nu.v.size(); ++i)
        ASSERT_NEAR(both.nu.v[i], 0.5 * (r0.nu.v[i] + r1.nu.v[i]), 1e-13) << i;
    for (std::size_t f = 0; f < both.plate_pressure.size(); ++f)
        ASSERT_NEAR(both.plate_pressure[f], 0.5 * (r0.plate_pressure[f] + r1.plate_pressure[f]),
                    1e-12 * (1 + std::abs(both.plate_pressure[f])));
    for (std::size_t k = 0; k < both.kinetic_energy.size(); ++k)
        ASSERT_NEAR(both.kinetic_energy[k], 0.5 * (r0.kinetic_energy[k] + r1.kinetic_energy[k]), 1e-12 * (1 + both.kinetic_energy[k]));
    // The merge is deterministic: running it again gives the same bits.
    const Profile again = md::simulate_replicas(s, RunControl{}, 0, 2);
    expect_same_profile(both, again);
}

TEST(MdReplicas, BadArgumentsAreClearErrors) {
    const Scene s = tiny("shock-frictionless");
    EXPECT_THROW(md::simulate_replicas(s, RunControl{}, -1, 1), std::invalid_argument);
    EXPECT_THROW(md::simulate_replicas(s, RunControl{}, 0, 0), std::invalid_argument);
    RunControl rc;
    rc.checkpoint_every = 1;
    rc.checkpoint_path = "/tmp/x.ckpt";
    EXPECT_THROW(md::simulate_replicas(s, rc, 0, 2), std::invalid_argument);
}
