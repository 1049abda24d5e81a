#pragma once
// The side-by-side report of `granshock run` and `granshock compare`: every shock diagnostic of every
// input, every comparison metric (MD against continuum within each friction group; between friction
// groups for each engine), written to DIR/metrics.json (every number of the report; NaN as null), then
// DIR/index.html by validation/report/make_report.py (matplotlib figures embedded as base64 PNG, opens
// from disk; the figures are also left in DIR/figures/).
//
// Atomicity: every input is read and checked and every number computed before anything is written; the
// report is then built whole in a staging directory inside DIR and moved into place only when the script
// has succeeded (the old page removed first, the new page moved in last). A failed run leaves DIR as it
// was (a DIR it created is removed again), and never an index.html beside another report's parts.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shock/diagnostics.hpp"

namespace granshock::validation {

struct ReportInput {
    std::string path;           // profile file (HDF5, shock/profile_io.hpp)
    std::string label;          // e.g. "MD, frictionless"; empty: "<role>, <group>"
    std::string role;           // "md" or "continuum"; empty: the file's engine attribute
    std::string friction_group; // e.g. "frictionless"; empty: "frictionless" or "frictional" from its scene
};

struct ReportOptions {
    bool force = false;                   // replace a report already in DIR
    std::string title = "granshock: granular shocks, MD and continuum";
    std::string python = "/usr/bin/python3"; // Debian's python, which has matplotlib, numpy and h5py
    std::string script;                   // empty: $GRANSHOCK_REPORT_SCRIPT, else the source tree's copy
    std::vector<double> profile_phases;   // phases of the nu(z), T(z) panels; empty: chosen around the impact
    shock::DiagnosticOptions diagnostics;
    // Optional: the run-time-against-error points, an array of {label, wall_seconds, E_nu, E_T} with, for
    // curves, {series, engine, friction_group, kind: "run" | "law" | "reference", cycles | cells}
    // (validation/bench_accuracy.hpp: main_job_benchmark). Entries must be objects with a string label.
    nlohmann::json benchmark;
    // Where T, Theta and w are drawn (volume fraction at least this); below, an MD bin holds too few grain
    // samples, a continuum cell is near-vacuum. Stored in metrics.json as plot_masks and named in captions.
    double mask_nu_md = 0.01, mask_nu_continuum = 1e-3;
    // The command lines that made the inputs and the report, for the page's "Reproduce" block (with the
    // version, the date and the host); empty: the block says they were not recorded.
    std::vector<std::string> commands;
};

// One command line from its words, each quoted for a POSIX shell where it needs it (so that it can be
// pasted back as it is).
std::string shell_command_line(const std::vector<std::string>& words);

struct ReportResult {
    std::string index_html, metrics_json;
    std::size_t comparisons = 0;
    std::vector<std::string> warnings;    // comparisons skipped, and why (also in metrics.json and the page)
};

// Builds the metrics document alone (no files written; used by write_report, and testable without python).
// Throws InputError for unreadable inputs, an unknown role, duplicate labels or an empty input list.
nlohmann::ordered_json report_metrics(const std::vector<ReportInput>& inputs, const ReportOptions& opt);

// Writes DIR/metrics.json and DIR/index.html. Throws InputError for bad inputs or a DIR that already holds
// a report without opt.force; std::runtime_error (with the script's stderr) if the script fails.
ReportResult write_report(const std::vector<ReportInput>& inputs, const std::string& dir, const ReportOptions& opt);

// Runs `opt.python SCRIPT DIR` (matplotlib's Agg backend) and throws std::runtime_error with the script's
// stderr unless it succeeds and leaves DIR/index.html: how every page of granshock is drawn.
void run_page_script(const ReportOptions& opt, const std::string& script, const std::string& dir);

// The script that write_report runs (after the override rules above); throws InputError if it is missing.
std::string report_script_path(const ReportOptions& opt);

} // namespace granshock::validation
