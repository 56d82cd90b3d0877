#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace geo {

/// A Markdown comparison of a result document's runs (`geodesic report`): a header line with
/// the experiment's name, code version, machine and creation time, the closed-form reference
/// used (if the result names one), and a table with one row per run: label, status,
/// iterations, runtime (ms, the median over repeats), then the measures — boundary_error,
/// reference_error(s) when present, straightness, length, energy, speed_variation, max_jerk and
/// any other measure a run carries. Numbers are %.3g (length and energy %.6g); "—" marks a
/// measure a run does not have, "n/a" one that was not finite (written as null).
/// Throws std::invalid_argument, saying what is missing, when `result` is not a result document.
std::string report_markdown(const nlohmann::json& result);

}  // namespace geo
