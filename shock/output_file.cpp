#include "shock/output_file.hpp"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

#include "shock/errors.hpp"

namespace granshock {

namespace fs = std::filesystem;

void check_output_path(const std::string& path, bool force) {
    if (path.empty()) throw InputError("output path is empty");
    std::error_code ec;
    if (fs::exists(path, ec) && !force)
        throw InputError(fmt::format("{}: exists; refusing to overwrite it (use --force)", path));
    if (fs::is_directory(path, ec)) throw InputError(fmt::format("{}: is a directory", path));
    fs::path dir = fs::path(path).parent_path();
    if (!dir.empty() && !fs::is_directory(dir, ec))
        throw InputError(fmt::format("{}: directory {} does not exist", path, dir.string()));
}

AtomicOutput::AtomicOutput(std::string path, bool force) : path_(std::move(path)), force_(force) {
    check_output_path(path_, force_);
    // The temporary sits in the same directory (same filesystem, so the rename is atomic) and carries the
    // pid, so two runs never share one.
    fs::path p(path_);
    temp_ = (p.parent_path() / fmt::format(".{}.tmp-{}", p.filename().string(), ::getpid())).string();
}

AtomicOutput::~AtomicOutput() {
    if (!committed_) std::remove(temp_.c_str());
}

void AtomicOutput::commit() {
    // Checked again at the end: the target may have appeared during a long run.
    std::error_code ec;
    if (fs::exists(path_, ec) && !force_) {
        committed_ = true; // keep the complete temporary: it is the only copy of the result
        throw InputError(fmt::format("{}: appeared while the run was going; refusing to overwrite it (use --force); "
                                     "the result is kept as {}", path_, temp_));
    }
    fs::rename(temp_, path_, ec);
    if (ec) throw std::runtime_error(fmt::format("{}: cannot rename {} into place: {}", path_, temp_, ec.message()));
    committed_ = true;
}

} // namespace granshock
