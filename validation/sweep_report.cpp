#include "validation/sweep_report.hpp"

#include <filesystem>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

#include "shock/errors.hpp"
#include "shock/output_file.hpp"

namespace granshock::validation {

namespace fs = std::filesystem;

std::string sweep_report_script(const ReportOptions& opt) {
    const fs::path p = fs::path(report_script_path(opt)).parent_path() / "plot_sweep.py";
    if (!fs::is_regular_file(p)) throw InputError(fmt::format("the sweep's report script {} does not exist", p.string()));
    return p.string();
}

std::string write_sweep_report(const nlohmann::ordered_json& table, const std::string& dir, const ReportOptions& opt) {
    const std::string script = sweep_report_script(opt);
    const fs::path d(dir), target = d / "report";
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(target, ec);
    if (fs::exists(st) && (fs::is_symlink(st) || !fs::is_directory(st)))
        throw InputError(fmt::format("{}: is not a sweep's report directory; refusing to replace it", target.string()));
    const fs::path stage = d / fmt::format(".sweep-report-staging-{}", static_cast<long>(::getpid()));
    const fs::path old = d / fmt::format(".sweep-report-old-{}", static_cast<long>(::getpid()));
    fs::remove_all(stage, ec);
    fs::remove_all(old, ec);
    try {
        if (!fs::create_directory(stage, ec) || ec)
            throw std::runtime_error(fmt::format("cannot create {}: {}", stage.string(), ec.message()));
        const std::string text = table.dump(1) + "\n";
        AtomicOutput out((stage / "sweep.json").string(), false);
        write_durably(out, text.data(), text.size());
        out.commit();
        run_page_script(opt, script, stage.string());
        // The old page goes aside and the new one comes in by renames (one filesystem).
        if (fs::exists(st)) {
            fs::rename(target, old, ec);
            if (ec) throw std::runtime_error(fmt::format("cannot move the old {} aside: {}", target.string(), ec.message()));
        }
        fs::rename(stage, target, ec);
        if (ec) throw std::runtime_error(fmt::format("cannot move {} into place: {}", target.string(), ec.message()));
    } catch (...) {
        std::error_code e2;
        fs::remove_all(stage, e2);
        if (fs::exists(old, e2) && !fs::exists(target, e2)) fs::rename(old, target, e2);
        throw;
    }
    fs::remove_all(old, ec);
    return (target / "index.html").string();
}

} // namespace granshock::validation
