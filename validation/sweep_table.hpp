#pragma once
// The table of a sweep: one row per point with its overrides, the shock diagnostics of each engine's
// profile (shock/diagnostics.hpp: impact phase, front speed, Mach number, peak T, plate-pressure peak),
// from its /stats the MD's collision rates and energy ratios, the continuum's mass drift and every run's
// wall time, and, where both engines ran, E_nu and E_T of the continuum against the MD
// (validation/metrics.hpp, as `granshock compare` computes them). The rows are computed from the
// profiles first; the CSV and JSON texts are made from them (nothing is written here).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shock/diagnostics.hpp"
#include "validation/sweep.hpp"

namespace granshock::validation {

// The table as JSON: {format, format_version, granshock_version, axes, columns, rows}; each row maps
// every column to its value (override values as the text given, numbers, null when unknown). Reads the
// profiles the plan names under `dir`; throws InputError naming a missing or unreadable one.
nlohmann::ordered_json sweep_table(const SweepPlan& plan, const std::string& dir, const shock::DiagnosticOptions& opt = {});

// The same rows as CSV: a header of the columns, one line per row, numbers to 10 significant digits,
// unknown values empty, text quoted where it holds a comma, a quote or a line break.
std::string sweep_table_csv(const nlohmann::ordered_json& table);

} // namespace granshock::validation
