#pragma once
// A number for the benchmark and report JSON files: non-finite values (a run that failed, a fit that
// does not exist) become null, which every JSON reader accepts, instead of the invalid NaN/Infinity.
#include <cmath>

#include <nlohmann/json.hpp>

namespace granshock::validation {

inline nlohmann::ordered_json json_number(double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nullptr; }

} // namespace granshock::validation
