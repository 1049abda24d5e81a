// A checkpoint whose checksum is valid but whose engine state was edited into one no run can be in
// (a value not finite, a grain outside the box, through a sidewall or the plate, outside its bookkept
// cell, or overlapping another) is refused at load with an InputError naming the checkpoint, the
// replica, the particle and the value, instead of failing later in the run (a sidewall overlap, a
// stall after a million events, a non-finite plate time). The edits go through the in-memory replica
// state and md::write_checkpoint, which writes a correct header and checksum.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "md/bytes.hpp"
#include "md/checkpoint.hpp"
#include "md/engine.hpp"
#include "md/simulation.hpp"
#include "shock/errors.hpp"
#include "shock/scene.hpp"
#include "md_checkpoint_helpers.hpp"
#include "scratch_dir.hpp"

using namespace granshock;
namespace fs = std::filesystem;

using namespace granshock::testing;

namespace {

using Overrides = std::vector<std::pair<std::string, std::string>>;

std::string scratch(const std::string& name) { return granshock::testing::scratch_path("granshock_md_ckpt_state", name); }

// The replica state after cycle 1 (a run checkpointing every cycle, stopped there).
md::ReplicaState state_after_one_cycle(const Scene& s, const std::string& ckpt) {
    run_and_stop(s, ckpt, 1);
    const std::vector<md::ReplicaState> reps = md::read_checkpoint(ckpt, effective_toml(s));
    EXPECT_EQ(reps.size(), 1u);
    return reps.at(0);
}


// Where the engine's fields sit in a replica state (md/simulation.cpp Replica::save, md/engine.cpp
// Engine::save_state): i32 cycle, f64 residual, counters, f64 wall seconds, then the engine: i32 n,
// u8 friction, u8 TC, f64 clock, i64 same-time run, then per particle r.x r.y r.z t v.x v.y v.z (f64),
// i32 cell, u32 count, i32 partner, u32 partner count, u8 type, u8 after-plate, [3 f64 spin], [f64 TC time].
struct Layout {
    std::size_t engine = 0, clock = 0, particles = 0, record = 0;
    bool friction = false;
    explicit Layout(const std::string& st) {
        md::ByteWriter w;
        md::save_counters(w, md::Counters{});
        engine = 4 + 8 + w.bytes().size() + 8;
        clock = engine + 6;
        particles = engine + 22;
        friction = st.at(engine + 4) != 0;
        const bool tc = st.at(engine + 5) != 0;
        record = 7 * 8 + 4 * 4 + 2 + (friction ? 24 : 0) + (tc ? 8 : 0);
    }
    // Field k of particle i: 0-2 position, 3 own time, 4-6 velocity; cell_field: the i32 cell; spin k.
    std::size_t field(int i, int k) const { return particles + record * static_cast<std::size_t>(i) + 8 * static_cast<std::size_t>(k); }
    std::size_t cell_field(int i) const { return field(i, 7); }
    std::size_t spin(int i, int k) const { return field(i, 7) + 18 + 8 * static_cast<std::size_t>(k); }
};

template <class T>
T get_at(const std::string& s, std::size_t off) {
    T x;
    std::memcpy(&x, s.data() + off, sizeof x);
    return x;
}
template <class T>
void put_at(std::string& s, std::size_t off, T x) {
    std::memcpy(s.data() + off, &x, sizeof x);
}

// Writes `st` as the checkpoint `path` of scene `s`, resumes from it and returns the error.
std::string resume_edited(const Scene& s, const std::string& path, const md::ReplicaState& st) {
    md::write_checkpoint(path, effective_toml(s), {st});
    return resume_error(s, path);
}

void expect_has(const std::string& msg, const std::vector<std::string>& parts) {
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "missing \"" << p << "\" in: " << msg;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

} // namespace

TEST(MdCheckpointState, EditedPhysicsIsRefusedAtLoadNamingTheCheckpoint) {
    const Scene s = load_scene("shock-frictionless", tiny_checkpoint_overrides());
    const md::ReplicaState good = state_after_one_cycle(s, scratch("good.ckpt"));
    const Layout L(good.state);
    ASSERT_FALSE(L.friction);
    ASSERT_GT(good.state.size(), L.field(299, 7));
    const std::string bad = scratch("bad.ckpt");
    const std::string head = "checkpoint " + bad + ": replica 0: md engine: saved state: ";

    auto edited = [&](auto edit) {
        md::ReplicaState st = good;
        edit(st.state);
        return resume_edited(s, bad, st);
    };
    // x of 100 in a box of 6 (periodic): outside the box.
    expect_has(edited([&](std::string& b) { put_at(b, L.field(1, 0), 100.0); }),
               {head + "particle 1 ", "x = 100", "outside the periodic box [0, 6)"});
    // Non-finite position, velocity, own time, clock.
    expect_has(edited([&](std::string& b) { put_at(b, L.field(1, 1), std::numeric_limits<double>::infinity()); }),
               {head + "particle 1 has a non-finite position (y = inf)"});
    expect_has(edited([&](std::string& b) { put_at(b, L.field(1, 2), kNaN); }),
               {head + "particle 1 has a non-finite position (z = nan)"});
    expect_has(edited([&](std::string& b) { put_at(b, L.field(1, 4), kNaN); }),
               {head + "particle 1 has a non-finite velocity (x = nan)"});
    expect_has(edited([&](std::string& b) { put_at(b, L.field(1, 3), kNaN); }),
               {head + "particle 1 has a non-finite own time (nan)"});
    expect_has(edited([&](std::string& b) { put_at(b, L.clock, kNaN); }), {head + "the clock is not finite (nan)"});
    // An own time after the clock; one so far before it that the position at the clock is not finite.
    expect_has(edited([&](std::string& b) { put_at(b, L.field(1, 3), get_at<double>(b, L.clock) + 1.0); }),
               {head + "particle 1 has its own time", "after the clock"});
    expect_has(edited([&](std::string& b) { put_at(b, L.field(1, 3), -1e300); }),
               {head + "particle 1 has a non-finite position at the clock time"});
    // Far below the plate.
    expect_has(edited([&](std::string& b) { put_at(b, L.field(1, 2), -6e302); }),
               {head + "particle 1 at z = -5.9999999999999997e+302", "overlaps the plate (at height 0)"});
    // Moved out of its bookkept cell (two layers of cells down; the box of 6 has 5 x 5 cells a layer).
    int high = -1;
    for (int i = 0; i < 300 && high < 0; ++i)
        if (get_at<std::int32_t>(good.state, L.cell_field(i)) >= 50) high = i;
    ASSERT_GE(high, 0);
    expect_has(edited([&](std::string& b) { put_at<std::int32_t>(b, L.cell_field(high), get_at<std::int32_t>(b, L.cell_field(high)) % 25); }),
               {head + "particle " + std::to_string(high) + " at z = ", "lies outside its cell (z index 0 of"});
    // Sphere 1 on top of sphere 0 (the same motion and cell): an overlap of 1.
    expect_has(edited([&](std::string& b) {
                   for (int k = 0; k < 7; ++k) put_at(b, L.field(1, k), get_at<double>(b, L.field(0, k)));
                   put_at(b, L.cell_field(1), get_at<std::int32_t>(b, L.cell_field(0)));
               }),
               {head + "spheres 0 and 1 overlap by 1 "});

    // The state unedited, written again: resumes.
    EXPECT_EQ(resume_edited(s, bad, good), "(no error)");
}

TEST(MdCheckpointState, FrictionalStateWithSidewallsIsCheckedToo) {
    Overrides o = tiny_checkpoint_overrides();
    o.push_back({"box.sidewalls", "xy"});
    const Scene s = load_scene("shock-frictional", o);
    const md::ReplicaState good = state_after_one_cycle(s, scratch("good_walls.ckpt"));
    const Layout L(good.state);
    ASSERT_TRUE(L.friction);
    const std::string bad = scratch("bad_walls.ckpt");
    const std::string head = "checkpoint " + bad + ": replica 0: md engine: saved state: particle 1 ";
    auto edited = [&](auto edit) {
        md::ReplicaState st = good;
        edit(st.state);
        return resume_edited(s, bad, st);
    };
    expect_has(edited([&](std::string& b) { put_at(b, L.field(1, 0), 0.25); }),
               {head + "at x = ", "(saved x = 0.25 at its own time", "overlaps a sidewall (the centres' range is [0.5, 5.5])"});
    expect_has(edited([&](std::string& b) { put_at(b, L.field(1, 1), 100.0); }), {head + "at y = 100", "(saved y = 100 at its own time", "overlaps a sidewall"});
    expect_has(edited([&](std::string& b) { put_at(b, L.spin(1, 2), kNaN); }), {head + "has a non-finite spin (z = nan)"});
    EXPECT_EQ(resume_edited(s, bad, good), "(no error)");
}
