// The Gamma ramp of a pattern scene: the steps up and back down in order, each continuing from the last
// state (deterministic: the same ramp twice gives the same envelopes' analyses, bit for bit), and its
// refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scratch_dir.hpp"
#include "shock/errors.hpp"
#include "validation/pattern_ramp.hpp"

namespace gv = granshock::validation;

namespace {

// A small quasi-2D layer as a scene file: 600 grains in 60 x 5, 1 transient cycle.
std::string small_scene() {
    const std::string path = granshock::testing::scratch_path("granshock_ramp", "small.toml");
    std::ofstream(path) << "name = \"small-ramp\"\n[grains]\ncount = 600\n[box]\nlx = 60.0\nly = 5.0\n[drive]\ngamma = 3.0\n"
                           "fstar = 0.3\n[grain_grain]\ne0 = 0.7\nmu = 0.0\nbeta0 = -1.0\n[grain_wall]\ne0 = 0.7\nmu = 0.0\nbeta0 = -1.0\n"
                           "[sampling]\nphases = 4\nbin_width = 0.5\ntransient_cycles = 1\ncycles = 2\n[md]\nseed = 7\n";
    return path;
}

TEST(PatternRamp, StepsUpAndBackDownFromTheLastState) {
    gv::PatternRampOptions o;
    o.scene = small_scene();
    o.gamma_low = 2.6;
    o.gamma_high = 3.0;
    o.step = 0.2;
    o.wait = 1;
    o.average = 2;
    const gv::PatternRampResult a = gv::pattern_ramp(o), b = gv::pattern_ramp(o);
    ASSERT_EQ(a.points.size(), 5u);
    const double want[] = {2.6, 2.8, 3.0, 2.8, 2.6};
    for (std::size_t i = 0; i < 5; ++i) {
        EXPECT_NEAR(a.points[i].gamma, want[i], 1e-12);
        EXPECT_EQ(a.points[i].up, i < 3);
        EXPECT_GE(a.points[i].amplitude, 0.0);
        EXPECT_EQ(a.points[i].amplitude, b.points[i].amplitude) << i;
        EXPECT_EQ(a.points[i].kind, b.points[i].kind);
    }
    EXPECT_FALSE(a.friction);
    // Each step continues the last: the way down at 2.8 is another state than the way up, so the
    // envelopes (and their amplitudes) differ.
    EXPECT_NE(a.points[1].amplitude, a.points[3].amplitude);
    EXPECT_NE(gv::format_pattern_ramp(a).find("down"), std::string::npos);
}

TEST(PatternRamp, RefusesABadRange) {
    gv::PatternRampOptions o;
    o.scene = small_scene();
    o.gamma_low = 3.0;
    o.gamma_high = 2.0;
    EXPECT_THROW(gv::pattern_ramp(o), granshock::InputError);
    o.gamma_low = 2.0;
    o.step = 0;
    EXPECT_THROW(gv::pattern_ramp(o), granshock::InputError);
    o.step = 0.1;
    o.average = 0;
    EXPECT_THROW(gv::pattern_ramp(o), granshock::InputError);
    o.average = 2;
    o.scene = "no-such-scene";
    EXPECT_THROW(gv::pattern_ramp(o), granshock::InputError);
}

} // namespace
