#pragma once
// HDF5 profile files: the contract shared by both engines, readable by h5py and xarray. /phase, /z and
// /phase_fine are dimension scales; every dataset has `units` and `long_name`; root attributes `engine`,
// `scene` (effective TOML), `scene_source` (verbatim) and `granshock_version`; run scalars are attributes of
// the group /stats. Writes are atomic (see output_file.hpp).
#include <string>

#include "shock/profile.hpp"

namespace granshock {

// Throws InputError if `path` exists and !force; std::runtime_error on an HDF5 failure (no file is left).
void write_profile(const Profile& p, const std::string& path, bool force);

// Throws InputError if the file is missing, not HDF5, or not a granshock profile file (names what is wrong).
Profile read_profile(const std::string& path);

} // namespace granshock
