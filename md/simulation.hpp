#pragma once
// The MD run the command line calls: `granshock md SCENE -o OUT.h5`. Builds the engine from the
// scene (frictional or frictionless path, chosen at compile time by the scene), places the grains,
// runs sampling.transient_cycles cycles, then averages sampling.cycles cycles and returns the profile
// (engine = "md"). Deterministic: the same scene and seed give bitwise-identical fields and counters
// (only the timing stats wall_seconds and collisions_per_second vary).
//
// Replicas. Under `mpiexec -n K` (MPI initialised already, or the process was started by an MPI
// launcher) each rank r runs replica r of the whole scene with seed replica_seed(md.seed, r); their
// accumulators are gathered onto rank 0 in rank order and merged exactly: each replica's md.blocks
// blocks become further independent blocks (K * md.blocks in all), so error bars shrink ~ 1/sqrt(K).
// Rank 0 returns the merged profile, other ranks their own replica's. simulate_replicas() runs the
// same replicas one after another in one process and calls the same merge, so both give bitwise the
// same profile (timing stats aside). Stats: "replicas" = K; counts are summed over replicas,
// energy_balance_residual and deepest_overlap are maxima, wall_seconds is the largest replica's.
//
// Per-cycle series. Every cycle of every replica, transient ones included, adds one row to the
// replica's series (md/series.hpp): collisions and plate impulse of the cycle, a snapshot at phase 0.
// The merge stacks the replicas' series in replica order (the profile's `series`, [replica, cycle]).
//
// Checkpoints. With control.checkpoint_every = N > 0 the state of every replica (engine state,
// sampler accumulators, cycle index, loop bookkeeping; see md/checkpoint.hpp for the file) is written
// atomically to control.checkpoint_path after every N-th cycle; control.resume_path continues such a
// run. The checkpoint is taken at the cycle boundary where the driver renumbers the particles and
// re-predicts every event anyway (Engine::reorder), and the calendar is rebuilt from the state on
// load, so a resumed run is bitwise identical to the uninterrupted one (timing stats aside).
//
// MPI: MPI_Init is called only if MPI is not initialised and the process was started by a launcher
// (OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_SIZE in the environment); it is then finalised at exit,
// or the job is aborted if this process failed (so that no rank waits forever on a failed partner).
#include <cstdint>
#include <string>
#include <vector>

#include "shock/profile.hpp"
#include "shock/run_control.hpp"
#include "shock/scene.hpp"

namespace granshock::md {

// Throws std::invalid_argument for a scene the engine cannot hold, std::runtime_error (naming
// particles and simulated time) when the run stalls, overlaps past md.max_overlap or fails a check,
// and InputError for a restart file that is corrupt or for another scene (or replica count).
Profile simulate(const Scene& scene, const RunControl& control);

// The same run of one replica, recording the layer's envelope (md/envelope.hpp) in the cycles `envelope`
// asks for; its record is part of the checkpoint. Throws InputError under mpiexec with more than one rank.
class EnvelopeRecorder;
Profile simulate_with_envelope(const Scene& scene, const RunControl& control, EnvelopeRecorder& envelope);

// Replicas first, ..., first + count - 1 run one after another in this process, merged as under
// MPI. Checkpointing is not offered here (control's checkpoint and resume fields must be empty).
Profile simulate_replicas(const Scene& scene, const RunControl& control, int first, int count);

// The same replicas' raw results, as bit-exact bytes: every replica's per-block accumulators and
// counters (u32 K, then each replica's result as simulation.cpp ships it between ranks). For studies
// of the error bars (granshock bench errors keeps them, and derives the profile again from them when
// the estimator changes, without running the MD). merge_replicas(scene, raw) is the profile
// simulate_replicas returns, bitwise (timing stats aside); it throws std::runtime_error when `raw` is
// truncated or was made with another sampling grid.
std::string simulate_replicas_raw(const Scene& scene, const RunControl& control, int first, int count);
Profile merge_replicas(const Scene& scene, const std::string& raw);
// The raw results of each replica alone (in order), and an ensemble's raw results from such parts: any
// replicas of one scene (other seeds included) make an ensemble, e.g. to split 2K independent replicas
// into two ensembles of K in every way. Throws std::runtime_error like merge_replicas.
std::vector<std::string> split_replicas(const Scene& scene, const std::string& raw);
std::string join_replicas(const std::vector<std::string>& replicas);

// The seed of replica r: md.seed itself for r = 0 (a single run is the plain run), and for r > 0 the
// splitmix64 output from the state md.seed XOR (r * 0xd1b54a32d192ed03).
std::uint64_t replica_seed(std::uint64_t seed, int replica);

} // namespace granshock::md
