// Restart files in-process: a run stopped at a cycle boundary (the progress callback throws right
// after the checkpoint of that cycle is on disk, as a kill would leave it) and resumed gives the
// uninterrupted run's profile bitwise; checkpointing itself does not change the run; damaged files,
// files for another scene and files that are not checkpoints are clear errors naming the problem.
// (The SIGKILL of a real `granshock md` process is tests/cli_md_checkpoint_test.cpp.)
#include <gtest/gtest.h>

#include "tests/profile_expect.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "md/checkpoint.hpp"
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

std::string scratch(const std::string& name) { return granshock::testing::scratch_path("granshock_md_ckpt", name); }

std::string slurp(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
void spit(const std::string& p, const std::string& s) {
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f.write(s.data(), static_cast<std::streamsize>(s.size()));
}


} // namespace

class MdCheckpoint : public ::testing::TestWithParam<std::string> {};

TEST_P(MdCheckpoint, StoppedAndResumedRunIsBitwiseTheUninterruptedOne) {
    const Scene s = load_scene(GetParam(), tiny_checkpoint_overrides());
    const Profile a = md::simulate(s, RunControl{});

    // Checkpointing every cycle does not change the run.
    const std::string every = scratch(GetParam() + "_every.ckpt");
    RunControl rc;
    rc.checkpoint_every = 1;
    rc.checkpoint_path = every;
    expect_same_profile(a, md::simulate(s, rc));
    EXPECT_TRUE(fs::exists(every)); // the last one, after cycle 3 of 4
    // No temporary is left next to it.
    int files = 0;
    for (const auto& e : fs::directory_iterator(fs::path(every).parent_path()))
        files += e.path().filename().string().rfind(GetParam() + "_every.ckpt", 0) == 0;
    EXPECT_EQ(files, 1);

    // Stopped after cycle 2 (one transient, one averaged), resumed: the same profile.
    const std::string ckpt = scratch(GetParam() + "_stop.ckpt");
    run_and_stop(s, ckpt, 2);
    RunControl resume;
    resume.resume_path = ckpt;
    resume.checkpoint_every = 1;
    resume.checkpoint_path = scratch(GetParam() + "_resumed.ckpt");
    int reports = 0;
    resume.progress = [&](double f) {
        EXPECT_GT(f, 0.5);
        ++reports;
    };
    const Profile resumed = md::simulate(s, resume);
    expect_same_profile(a, resumed);
    EXPECT_EQ(reports, 2); // cycles 3 and 4 only
    // The series (compared bitwise above) spans every cycle, those before the stop included.
    EXPECT_EQ(resumed.series.at("z_cm").v.Z, static_cast<std::size_t>(s.sampling.transient_cycles + s.sampling.cycles));

    // Stopped during the transient (after cycle 1) and resumed: the same again.
    run_and_stop(s, ckpt, 1);
    RunControl resume1;
    resume1.resume_path = ckpt;
    expect_same_profile(a, md::simulate(s, resume1));
}

INSTANTIATE_TEST_SUITE_P(Paths, MdCheckpoint, ::testing::Values("shock-frictionless", "shock-frictional"));

TEST(MdCheckpointFile, DamagedForeignAndMismatchedFilesAreClearErrors) {
    const Scene s = load_scene("shock-frictionless", tiny_checkpoint_overrides());
    const std::string good = scratch("good.ckpt");
    run_and_stop(s, good, 1);
    const std::string bytes = slurp(good);
    ASSERT_GT(bytes.size(), 100u);

    const std::string bad = scratch("bad.ckpt");
    std::string flipped = bytes;
    flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x10);
    spit(bad, flipped);
    EXPECT_NE(resume_error(s, bad).find("checksum"), std::string::npos) << resume_error(s, bad);

    spit(bad, bytes.substr(0, bytes.size() - 7));
    EXPECT_NE(resume_error(s, bad).find("truncated"), std::string::npos) << resume_error(s, bad);
    spit(bad, bytes.substr(0, 12));
    EXPECT_NE(resume_error(s, bad).find("truncated"), std::string::npos) << resume_error(s, bad);

    spit(bad, "[scene]\nname = \"not a checkpoint\"\n");
    EXPECT_NE(resume_error(s, bad).find("not a granshock MD checkpoint"), std::string::npos) << resume_error(s, bad);

    std::string newer = bytes;
    newer[8] = 9; // format version
    spit(bad, newer);
    EXPECT_NE(resume_error(s, bad).find("format version 9"), std::string::npos) << resume_error(s, bad);
    // A file of the previous format (no per-cycle series): refused, saying so.
    std::string older = bytes;
    older[8] = 2;
    spit(bad, older);
    EXPECT_NE(resume_error(s, bad).find("format version 2, this granshock reads version 3 (written by an older granshock"),
              std::string::npos)
        << resume_error(s, bad);

    EXPECT_NE(resume_error(s, scratch("missing.ckpt")).find("cannot open"), std::string::npos);

    // Another scene (here only the seed differs): refused, naming the differing line.
    Overrides o = tiny_checkpoint_overrides();
    o.back().second = "6";
    const Scene other = load_scene("shock-frictionless", o);
    const std::string msg = resume_error(other, good);
    EXPECT_NE(msg.find("different scene"), std::string::npos) << msg;
    EXPECT_NE(msg.find("seed"), std::string::npos) << msg;

    // A well-formed file whose replica state is damaged (valid checksum): still a clear error.
    const std::vector<md::ReplicaState> reps = md::read_checkpoint(good, effective_toml(s));
    ASSERT_EQ(reps.size(), 1u);
    md::ReplicaState cut = reps[0];
    cut.state.resize(cut.state.size() / 2);
    md::write_checkpoint(bad, effective_toml(s), {cut});
    const std::string m2 = resume_error(s, bad);
    EXPECT_NE(m2.find("replica 0"), std::string::npos) << m2;
    EXPECT_NE(m2.find("ends early"), std::string::npos) << m2;

    // A file with two replicas cannot resume a single-process run.
    md::write_checkpoint(bad, effective_toml(s), {reps[0], md::ReplicaState{1, reps[0].state}});
    EXPECT_NE(resume_error(s, bad).find("holds 2 replica"), std::string::npos) << resume_error(s, bad);
}
