// The HDF5 plumbing every granshock file shares (shock/hdf5_file.hpp).
#include "shock/hdf5_file.hpp"

#include <cmath>
#include <filesystem>
#include <system_error>

#include <fmt/format.h>

#include "shock/errors.hpp"
#include "shock/output_file.hpp"

namespace granshock::hdf5 {

Handle::~Handle() {
    if (id_ >= 0 && close_) close_(id_);
}

void silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

void check(herr_t status, const std::string& what) {
    if (status < 0) throw std::runtime_error("HDF5: " + what + " failed");
}
Handle checked(hid_t id, herr_t (*close)(hid_t), const std::string& what) {
    if (id < 0) throw std::runtime_error("HDF5: " + what + " failed");
    return Handle(id, close);
}

// ---- writing ------------------------------------------------------------------------------------

// Variable-length UTF-8 strings: h5py and xarray read them as str (fixed-length ones come back as bytes).
void put_string_attr(hid_t obj, const std::string& name, const std::string& value) {
    Handle type = checked(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
    check(H5Tset_size(type.get(), H5T_VARIABLE), "string size");
    check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "string charset");
    Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, "scalar space");
    Handle attr = checked(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                          "attribute " + name);
    const char* data = value.c_str();
    check(H5Awrite(attr.get(), type.get(), &data), "write attribute " + name);
}

void put_double_attr(hid_t obj, const std::string& name, double value) {
    Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, "scalar space");
    Handle attr = checked(H5Acreate2(obj, name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                          H5Aclose, "attribute " + name);
    check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value), "write attribute " + name);
}

Handle put_dataset(hid_t file, const std::string& name, const std::vector<double>& data, const std::vector<hsize_t>& dims,
                   const std::string& units, const std::string& long_name) {
    Handle space = checked(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, "space " + name);
    Handle ds = checked(H5Dcreate2(file, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                        H5Dclose, "dataset " + name);
    if (!data.empty()) check(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "write " + name);
    put_string_attr(ds.get(), "units", units);
    put_string_attr(ds.get(), "long_name", long_name);
    return ds;
}


namespace {

// Builds the whole file in memory (HDF5's core driver, no backing store) and returns its image. HDF5 never
// touches the disk: a full disk or an I/O error is met by our own write (write_durably), which reports it,
// instead of by HDF5's cache, which on a failed flush keeps the file open and crashes in its exit handlers.
std::vector<unsigned char> file_image(const std::function<void(hid_t)>& contents) {
    Handle fapl = checked(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access list");
    check(H5Pset_fapl_core(fapl.get(), 1 << 20, 0), "core driver");
    std::vector<unsigned char> image;
    {
        Handle file = checked(H5Fcreate("granshock-profile-in-memory.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose,
                              "create the in-memory file");
        contents(file.get());
        check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flush");
        const ssize_t n = H5Fget_file_image(file.get(), nullptr, 0);
        if (n <= 0) throw std::runtime_error("HDF5: the file image is empty");
        image.resize(static_cast<std::size_t>(n));
        if (H5Fget_file_image(file.get(), image.data(), image.size()) != n) throw std::runtime_error("HDF5: get the file image failed");
    }
    return image;
}


herr_t collect_attr(hid_t loc, const char* name, const H5A_info_t*, void* op) {
    (*static_cast<std::vector<std::string>*>(op)).emplace_back(name);
    return 0;
}

} // namespace

void write_file_atomically(const std::string& path, bool force, const std::function<void(hid_t)>& contents) {
    silence();
    AtomicOutput out(path, force);
    const std::vector<unsigned char> image = file_image(contents);
    write_durably(out, image.data(), image.size()); // complete and on disk before the rename publishes it
    out.commit();
}

void write_stats(hid_t file, const std::map<std::string, double>& values, const std::map<std::string, std::string>& text) {
    Handle stats = checked(H5Gcreate2(file, "stats", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "group stats");
    for (const auto& [k, v] : values) put_double_attr(stats.get(), k, v);
    for (const auto& [k, v] : text) put_string_attr(stats.get(), k, v);
}

// An attribute read into one value must hold exactly one: H5Aread writes every element it has.
void require_single_value(hid_t attr, const std::string& name, const std::string& where) {
    Handle space = checked(H5Aget_space(attr), H5Sclose, "attribute space");
    if (H5Sget_simple_extent_npoints(space.get()) != 1)
        throw InputError(fmt::format("{}: attribute '{}' holds {} values, expected one", where, name,
                                     static_cast<long long>(H5Sget_simple_extent_npoints(space.get()))));
}

std::string get_string_attr(hid_t obj, const char* name, const std::string& where, const char* kind) {
    if (H5Aexists(obj, name) <= 0) throw InputError(fmt::format("{}: not a granshock {} file (no attribute '{}')", where, kind, name));
    Handle attr = checked(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose, std::string("open attribute ") + name);
    Handle type = checked(H5Aget_type(attr.get()), H5Tclose, "attribute type");
    if (H5Tget_class(type.get()) != H5T_STRING)
        throw InputError(fmt::format("{}: attribute '{}' is not a string", where, name));
    require_single_value(attr.get(), name, where);
    if (H5Tis_variable_str(type.get()) > 0) {
        Handle mem = checked(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
        check(H5Tset_size(mem.get(), H5T_VARIABLE), "vlen size");
        check(H5Tset_cset(mem.get(), H5Tget_cset(type.get())), "vlen charset");
        char* buf = nullptr;
        check(H5Aread(attr.get(), mem.get(), &buf), std::string("read attribute ") + name);
        std::string out = buf ? buf : "";
        H5free_memory(buf);
        return out;
    }
    // Fixed-length: read with the file's own string type (same size, padding and character set).
    const std::size_t n = H5Tget_size(type.get());
    std::string out(n, '\0');
    check(H5Aread(attr.get(), type.get(), out.data()), std::string("read attribute ") + name);
    while (!out.empty() && out.back() == '\0') out.pop_back();
    return out;
}

bool has_object(hid_t file, const char* name, H5I_type_t kind, const std::string& where, const char* not_kind) {
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0) return false;
    // A link may dangle or name an object of another kind: both are a damaged file, not a failure of ours.
    if (H5Oexists_by_name(file, name, H5P_DEFAULT) <= 0)
        throw InputError(fmt::format("{}: /{} is a link to nothing (a damaged or hand-edited file)", where, name));
    Handle obj = checked(H5Oopen(file, name, H5P_DEFAULT), H5Oclose, std::string("open ") + name);
    if (H5Iget_type(obj.get()) != kind) throw InputError(fmt::format("{}: /{} {}", where, name, not_kind));
    return true;
}

bool get_dataset(hid_t file, const char* name, std::vector<double>& out, std::vector<hsize_t>& dims, const std::string& where,
                 int max_rank) {
    if (!has_object(file, name, H5I_DATASET, where, "is not a dataset (a group or a named type)")) return false;
    Handle ds = checked(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose, std::string("open ") + name);
    Handle space = checked(H5Dget_space(ds.get()), H5Sclose, "space");
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1 || rank > max_rank)
        throw InputError(fmt::format("{}: dataset /{} has rank {}, expected 1 to {}", where, name, rank, max_rank));
    dims.assign(static_cast<std::size_t>(rank), 0);
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    hsize_t n = 1;
    for (auto d : dims) n *= d;
    // A sparse chunked dataset can claim far more values than its file holds: the values must fit the
    // file (at most 1 GiB of doubles, and at most 100 times the file's bytes, room for compression).
    std::error_code ec;
    const auto file_bytes = static_cast<double>(std::filesystem::file_size(where, ec));
    if (n > (hsize_t(1) << 27) || (!ec && 8.0 * static_cast<double>(n) > 100.0 * file_bytes + (1 << 24)))
        throw InputError(fmt::format("{}: dataset /{} claims {} values, implausibly many for a file of {} bytes", where, name,
                                     static_cast<unsigned long long>(n), static_cast<long long>(file_bytes)));
    Handle type = checked(H5Dget_type(ds.get()), H5Tclose, "type");
    if (H5Tget_class(type.get()) != H5T_FLOAT) throw InputError(fmt::format("{}: dataset /{} is not floating point", where, name));
    out.assign(n, 0.0);
    if (n && H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
        throw InputError(fmt::format("{}: dataset /{} cannot be read (damaged data, a failed checksum or a missing external "
                                     "file)", where, name));
    return true;
}

void require_increasing(const std::vector<double>& v, const char* name, double lo, double hi, const std::string& path) {
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (!std::isfinite(v[i]) || v[i] < lo || v[i] >= hi)
            throw InputError(fmt::format("{}: /{}[{}] = {:g} is outside [{:g}, {:g})", path, name, i, v[i], lo, hi));
        if (i > 0 && !(v[i] > v[i - 1]))
            throw InputError(fmt::format("{}: /{} is not increasing at index {} ({:g} after {:g})", path, name, i, v[i], v[i - 1]));
    }
}

Handle open_for_reading(const std::string& path, const char* kind) {
    silence();
    std::error_code ec;
    const auto st = std::filesystem::status(path, ec);
    if (!std::filesystem::is_regular_file(st)) {
        if (st.type() == std::filesystem::file_type::not_found) throw InputError(fmt::format("{}: no such file", path));
        if (std::filesystem::is_directory(st)) throw InputError(fmt::format("{}: is a directory, not a {} file", path, kind));
        if (ec) throw InputError(fmt::format("{}: cannot be read: {}", path, ec.message()));
        throw InputError(fmt::format("{}: is not a regular file", path));
    }
    if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(fmt::format("{}: not an HDF5 file", path));
    Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.valid()) throw InputError(fmt::format("{}: cannot open the HDF5 file", path));
    return file;
}

void read_stats(hid_t file, const std::string& path, std::map<std::string, double>& values,
                std::map<std::string, std::string>& text) {
    if (has_object(file, "stats", H5I_GROUP, path, "is not a group (the run's scalars are attributes of a group)")) {
        Handle g = checked(H5Gopen2(file, "stats", H5P_DEFAULT), H5Gclose, "open /stats");
        std::vector<std::string> names;
        H5Aiterate2(g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attr, &names);
        for (const auto& n : names) {
            Handle attr = checked(H5Aopen(g.get(), n.c_str(), H5P_DEFAULT), H5Aclose, "open stats attribute");
            Handle type = checked(H5Aget_type(attr.get()), H5Tclose, "type");
            if (H5Tget_class(type.get()) == H5T_STRING) {
                text[n] = get_string_attr(g.get(), n.c_str(), path);
            } else {
                const H5T_class_t cls = H5Tget_class(type.get());
                if (cls != H5T_FLOAT && cls != H5T_INTEGER)
                    throw InputError(fmt::format("{}: /stats attribute '{}' is neither a number nor a string", path, n));
                require_single_value(attr.get(), "/stats " + n, path);
                double v = 0;
                if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0)
                    throw InputError(fmt::format("{}: /stats attribute '{}' cannot be read as a number", path, n));
                values[n] = v;
            }
        }
    }
}

} // namespace granshock::hdf5
