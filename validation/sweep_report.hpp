#pragma once
// The page of a sweep: DIR/report/index.html, each diagnostic of the table against each varied key, drawn
// by validation/report/plot_sweep.py (found beside make_report.py: validation/report.hpp). The page is
// built whole in a staging directory inside DIR and moved into place only when the script has
// succeeded, replacing an earlier DIR/report; a failure leaves DIR/report as it was.
#include <string>

#include <nlohmann/json.hpp>

#include "validation/report.hpp"

namespace granshock::validation {

// Writes DIR/report/ from the sweep's table (validation/sweep_table.hpp) and returns its index.html.
std::string write_sweep_report(const nlohmann::ordered_json& table, const std::string& dir, const ReportOptions& opt = {});

// The page's script, after the rules of report_script_path; throws InputError if it is missing.
std::string sweep_report_script(const ReportOptions& opt = {});

} // namespace granshock::validation
