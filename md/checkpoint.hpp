#pragma once
// MD restart files (`granshock md --checkpoint-every N`, `--resume FILE`). One file holds the state
// of every replica of a run at one cycle boundary, the effective scene text it was written for, and
// a checksum. Layout (all integers little-endian, as on every machine this runs on):
//   bytes 0-7    magic "GSHKCKPT"
//   u32          format version (3)
//   u32          byte-order mark 0x01020304
//   u64          payload length L
//   u64          FNV-1a 64 of the payload
//   L bytes      payload: u64 length + effective scene TOML; u32 replica count K;
//                K times: u32 replica index, u64 length + that replica's state (see simulation.cpp)
// Files are written to a temporary name next to the target and renamed into place, so a run killed
// at any moment leaves either the previous complete checkpoint or the new one, never a torn file.
#include <cstdint>
#include <string>
#include <vector>

namespace granshock::md {

struct ReplicaState {
    std::uint32_t replica = 0; // replica index (the MPI rank that ran it)
    std::string state;         // opaque, bit-exact (written by the replica driver)
};

// Throws std::runtime_error naming the path when the file cannot be written.
void write_checkpoint(const std::string& path, const std::string& scene_toml, const std::vector<ReplicaState>& replicas);

// Reads and validates a restart file: throws InputError naming the problem when the file is missing,
// is not a granshock checkpoint, has another format version, is truncated or fails its checksum, or
// was written for a scene other than `scene_toml` (the first differing line is quoted).
std::vector<ReplicaState> read_checkpoint(const std::string& path, const std::string& scene_toml);

} // namespace granshock::md
