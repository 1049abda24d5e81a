// Which files `granshock check` calls comparable: the same scene key by key, with the stored scenes
// read again by today's schema (a key added since takes its default in both), and nothing else.
#include <gtest/gtest.h>

#include <string>

#include "shock/errors.hpp"
#include "shock/profile.hpp"
#include "shock/scene.hpp"
#include "validation/regression_check.hpp"

using namespace granshock;

namespace {

Profile deterministic_profile() {
    const Scene s = load_scene("shock-frictionless", {{"sampling.phases", "4"}, {"sampling.z_max", "20.0"}});
    Profile p;
    p.engine = "continuum";
    p.scene = effective_toml(s);
    p.phase = phase_grid(s.sampling.phases);
    p.z = z_grid(s);
    p.nu = Field2(p.P(), p.Z(), 0.3);
    p.T = Field2(p.P(), p.Z(), 1.0);
    p.w = Field2(p.P(), p.Z(), 0.0);
    p.phase_fine = fine_phase_grid(s.sampling.fine_phases);
    p.plate_pressure.assign(p.phase_fine.size(), 1.0);
    p.z_cm.assign(p.P(), 3.0);
    return p;
}

// The stored scene text without the line that starts with `key =`.
std::string drop_line(const std::string& toml, const std::string& key) {
    const auto pos = toml.find("\n" + key + " = ");
    EXPECT_NE(pos, std::string::npos) << key;
    const auto end = toml.find('\n', pos + 1);
    return toml.substr(0, pos) + toml.substr(end);
}

} // namespace

TEST(RegressionCheck, AStoredSceneMissingADefaultedKeyIsTheSameScene) {
    const Profile a = deterministic_profile();
    Profile b = a;
    // As a file written before sampling.fine_phases existed would store it: the default applies.
    b.scene = drop_line(b.scene, "fine_phases");
    ASSERT_EQ(b.scene.find("fine_phases"), std::string::npos);
    const auto rep = validation::check_profiles(a, b, validation::CheckOptions{});
    EXPECT_TRUE(rep.passed());
    EXPECT_GT(rep.compared, 0u);
}

TEST(RegressionCheck, DifferentScenesAndUnreadableScenesAreNotComparable) {
    const Profile a = deterministic_profile();
    Profile b = a;
    const auto at = b.scene.find("\ntransient_cycles = ");
    ASSERT_NE(at, std::string::npos);
    b.scene = drop_line(b.scene, "transient_cycles");
    b.scene.insert(at, "\ntransient_cycles = 7"); // a real difference
    try {
        validation::check_profiles(a, b, validation::CheckOptions{});
        FAIL() << "different scenes were compared";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("different scenes"), std::string::npos) << e.what();
    }
    Profile c = a;
    c.scene += "\n[md]\nshell = 0.4\n"; // a key this schema does not know (md.shell was removed)
    try {
        validation::check_profiles(a, c, validation::CheckOptions{});
        FAIL() << "an unreadable scene was compared";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("does not parse"), std::string::npos) << e.what();
    }
}
