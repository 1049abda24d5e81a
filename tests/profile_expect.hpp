#pragma once
// Shared by the MD tests that demand bitwise-identical runs (replica merge, checkpoint/resume): every
// field, curve and statistic equal, except timing and memory, which are not part of the run.
#include <gtest/gtest.h>

#include "shock/profile.hpp"

inline void expect_same_profile(const granshock::Profile& a, const granshock::Profile& b) {
    EXPECT_EQ(a.nu.v, b.nu.v);
    EXPECT_EQ(a.nu_err.v, b.nu_err.v);
    EXPECT_EQ(a.T.v, b.T.v);
    EXPECT_EQ(a.T_err.v, b.T_err.v);
    EXPECT_EQ(a.w.v, b.w.v);
    EXPECT_EQ(a.w_err.v, b.w_err.v);
    EXPECT_EQ(a.Theta.v, b.Theta.v);
    EXPECT_EQ(a.Theta_err.v, b.Theta_err.v);
    EXPECT_EQ(a.plate_pressure, b.plate_pressure);
    EXPECT_EQ(a.plate_pressure_err, b.plate_pressure_err);
    EXPECT_EQ(a.z_cm, b.z_cm);
    EXPECT_EQ(a.z_cm_err, b.z_cm_err);
    EXPECT_EQ(a.kinetic_energy, b.kinetic_energy);
    EXPECT_EQ(a.rotational_energy, b.rotational_energy);
    // The per-cycle series, every value of every replica and cycle.
    EXPECT_EQ(a.series_first_averaged_cycle, b.series_first_averaged_cycle);
    ASSERT_EQ(a.series.size(), b.series.size());
    for (const auto& [name, sa] : a.series) {
        ASSERT_EQ(b.series.count(name), 1u) << name;
        const granshock::CycleSeries& sb = b.series.at(name);
        EXPECT_EQ(sa.v.P, sb.v.P) << name;
        EXPECT_EQ(sa.v.Z, sb.v.Z) << name;
        EXPECT_EQ(sa.v.v, sb.v.v) << name;
    }
    ASSERT_EQ(a.stats.size(), b.stats.size());
    for (const auto& [k, v] : a.stats) {
        // Memory counts capacities, which depend on allocation history (a resumed run grew less).
        if (k == "wall_seconds" || k == "collisions_per_second" || k == "bytes_per_particle") continue;
        EXPECT_EQ(v, b.stats.at(k)) << k;
    }
}
