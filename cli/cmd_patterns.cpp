// granshock patterns: an MD run that records the layer's envelope once a cycle (md/envelope.hpp), analyses
// its pattern (shock/pattern_analysis.hpp) and writes both to a pattern file (shock/pattern_file.hpp).
#include <memory>
#include <optional>

#include "cli/commands.hpp"
#include "cli/engine_run.hpp"
#include "md/envelope.hpp"
#include "md/simulation.hpp"
#include "shock/errors.hpp"
#include "shock/pattern_file.hpp"

namespace granshock::cli {

namespace {

// What the envelope needs of a scene beyond what the MD checks.
void check_pattern_scene(const Scene& s) {
    if (s.sidewalls != Sidewalls::none)
        throw InputError("patterns: box.sidewalls must be \"none\": the envelope's spectrum assumes a periodic box");
    if (s.sampling.cycles < 1) throw InputError("patterns: sampling.cycles must be at least 1 (the envelope is recorded in those cycles)");
}

// The run: the MD with the envelope, then the analysis of the recorded cycles into the profile's stats.
Profile run_patterns(const Scene& s, const RunControl& rc, std::optional<md::EnvelopeRecorder>& rec) {
    check_pattern_scene(s);
    rec.emplace(md::envelope_grid(s), s.grains, s.sampling.transient_cycles, s.sampling.cycles);
    Profile p = md::simulate_with_envelope(s, rc, *rec);
    put_pattern_stats(analyse_pattern(rec->series()), p.stats, p.stats_text);
    p.stats["envelope_columns_x"] = rec->grid().nx;
    p.stats["envelope_columns_y"] = rec->grid().ny;
    p.stats["envelope_empty_columns"] = rec->empty_columns();
    p.stats["envelope_seconds"] = rec->seconds();
    p.stats["envelope_bytes_per_particle"] = rec->work_bytes_per_particle();
    p.stats["envelope_record_bytes"] = rec->record_bytes();
    return p;
}

PatternFile pattern_file(const Profile& p, const md::EnvelopeRecorder& rec) {
    PatternFile f;
    f.scene = p.scene;
    f.scene_source = p.scene_source;
    f.granshock_version = p.granshock_version;
    f.envelope_phase = rec.phase();
    f.envelope = rec.series();
    for (int c = 0; c < rec.recorded(); ++c) f.cycle.push_back(rec.first_cycle() + c);
    f.stats = p.stats;
    f.stats_text = p.stats_text;
    return f;
}

} // namespace

Runner add_patterns_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("patterns", "Simulate a scene with the MD engine, recording the layer's envelope once a cycle, "
                                               "and write it with its pattern (amplitude, wavelength, kind, period)");
    auto a = std::make_shared<SceneArgs>();
    auto o = std::make_shared<CommonOutput>();
    auto ck = std::make_shared<CheckpointArgs>();
    add_scene_options(cmd, *a, true);
    cmd->add_option("-o,--output", o->output, "Pattern file to write (HDF5)")->required();
    add_output_options(cmd, *o);
    add_checkpoint_options(cmd, *ck, "Continue from a restart file of `granshock patterns`");
    return [a, o, ck]() -> int {
        auto rec = std::make_shared<std::optional<md::EnvelopeRecorder>>();
        OutputFormat format;
        format.expected_bytes = [](const Scene& s) {
            const md::EnvelopeGrid g = md::envelope_grid(s);
            return expected_pattern_file_bytes(g.nx, g.ny, s.sampling.cycles, s.source.size());
        };
        format.write = [rec](const Profile& p, const std::string& path, bool force) { write_pattern_file(pattern_file(p, **rec), path, force); };
        return run_engine("patterns", *a, *o, [rec](const Scene& s, const RunControl& rc) { return run_patterns(s, rc, *rec); },
                          [&](RunControl& rc) { configure_checkpoints(*ck, o->output, rc); }, format);
    };
}

} // namespace granshock::cli
