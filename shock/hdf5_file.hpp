#pragma once
// The HDF5 plumbing every granshock file shares (profiles, pattern files). The C API is wrapped in a tiny
// RAII handle so that every early exit (an exception on a failed call) closes what was opened; HDF5's own
// error printing is silenced and each failure becomes one exception naming the file and the object: a
// failure of ours is std::runtime_error, a damaged or foreign file InputError.
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <hdf5.h>
#include <hdf5_hl.h>

namespace granshock::hdf5 {

class Handle {
public:
    Handle() = default;
    Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
    Handle& operator=(Handle&& o) noexcept { std::swap(id_, o.id_); std::swap(close_, o.close_); return *this; }
    Handle(const Handle&) = delete;
    ~Handle();
    hid_t get() const { return id_; }
    bool valid() const { return id_ >= 0; }
private:
    hid_t id_ = -1;
    herr_t (*close_)(hid_t) = nullptr;
};

void silence();
void check(herr_t status, const std::string& what);
Handle checked(hid_t id, herr_t (*close)(hid_t), const std::string& what);

// ---- writing: variable-length UTF-8 string attributes (h5py and xarray read them as str), doubles,
// little-endian float64 datasets with `units` and `long_name`.
void put_string_attr(hid_t obj, const std::string& name, const std::string& value);
void put_double_attr(hid_t obj, const std::string& name, double value);
Handle put_dataset(hid_t file, const std::string& name, const std::vector<double>& data, const std::vector<hsize_t>& dims,
                   const std::string& units, const std::string& long_name);
// The group /stats with one attribute per value.
void write_stats(hid_t file, const std::map<std::string, double>& values, const std::map<std::string, std::string>& text);

// Builds the whole file in memory (HDF5's core driver, no backing store) by calling `contents` on it, then
// writes the image through AtomicOutput (shock/output_file.hpp). HDF5 never touches the disk: a full disk
// or an I/O error is met by our own write, which reports it, instead of by HDF5's cache, which on a failed
// flush keeps the file open and crashes in its exit handlers. Throws InputError if `path` exists and !force.
void write_file_atomically(const std::string& path, bool force, const std::function<void(hid_t)>& contents);

// ---- reading. `kind` names the file in messages ("profile": "not a granshock profile file").
// Opens `path` read-only; InputError unless it is a regular HDF5 file.
Handle open_for_reading(const std::string& path, const char* kind);
void require_single_value(hid_t attr, const std::string& name, const std::string& where);
// Whether the file has an object /name, which must then be of `kind` (H5I_DATASET or H5I_GROUP): a link
// to nothing, or an object of another kind, is a damaged file, InputError "/name <not_kind>" (e.g. "is not
// a group").
bool has_object(hid_t file, const char* name, H5I_type_t kind, const std::string& where, const char* not_kind);
std::string get_string_attr(hid_t obj, const char* name, const std::string& where, const char* kind = "profile");
// Reads a dataset of doubles if present (false if absent), of rank 1 to max_rank, into out and its dims.
bool get_dataset(hid_t file, const char* name, std::vector<double>& out, std::vector<hsize_t>& dims, const std::string& where,
                 int max_rank = 2);
// A dimension scale a reader relies on: every value finite, in [lo, hi), strictly increasing; InputError
// naming /name and the index otherwise.
void require_increasing(const std::vector<double>& v, const char* name, double lo, double hi, const std::string& path);
// The attributes of /stats, if the group is there: numbers into values, strings into text.
void read_stats(hid_t file, const std::string& path, std::map<std::string, double>& values,
                std::map<std::string, std::string>& text);

} // namespace granshock::hdf5
