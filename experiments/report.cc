#include "experiments/report.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/batch_report.h"

namespace geo {

namespace {

using nlohmann::json;

std::string number(const json& value, const char* format) {
  if (value.is_null()) return "n/a";
  char text[64];
  std::snprintf(text, sizeof text, format, value.get<double>());
  return text;
}

/// A table cell or heading text: markdown_escape, so that no label, name or message ends a cell,
/// starts a row or a heading, or opens a tag.
std::string cell(const std::string& text) { return markdown_escape(text); }

/// The string at `key`, escaped, or `fallback`.
std::string text_or(const json& doc, const char* key, const char* fallback) {
  return doc.contains(key) && doc[key].is_string() ? cell(doc[key].get<std::string>()) : fallback;
}

/// Throws unless `doc` has what a result document has: a name and runs with labels and
/// statuses, and numeric measures.
void check_result(const json& doc) {
  const auto fail = [](const std::string& why) {
    throw std::invalid_argument("not a geodesic result: " + why);
  };
  if (!doc.is_object()) fail(std::string("expected an object, got ") + doc.type_name());
  if (!doc.contains("name") || !doc["name"].is_string()) fail("no name");
  if (!doc.contains("runs") || !doc["runs"].is_array()) fail("no runs array");
  for (size_t i = 0; i < doc["runs"].size(); ++i) {
    const json& run = doc["runs"][i];
    const std::string at = "runs[" + std::to_string(i) + "]";
    if (!run.is_object()) fail(at + " is not an object");
    for (const char* key : {"label", "status"}) {
      if (!run.contains(key) || !run[key].is_string()) fail(at + " has no " + key);
    }
    if (!run.contains("measures") || run["measures"].is_null()) continue;
    if (!run["measures"].is_object()) fail(at + ".measures is not an object");
    for (const auto& [key, value] : run["measures"].items()) {
      if (!value.is_number() && !value.is_null())
        fail(at + ".measures." + key + " is not a number");
    }
  }
}

}  // namespace

std::string report_markdown(const json& doc) {
  check_result(doc);
  const json& runs = doc["runs"];
  // Measure columns: the standard ones in docs/theory.md §8's order, the reference errors where any
  // run has them, then every other measure present, by name.
  const std::vector<std::string> standard = {
      "boundary_error", "reference_error", "reference_qd_error", "straightness",
      "length",         "energy",          "speed_variation",    "max_jerk"};
  std::vector<std::string> columns, extras;
  const auto present = [&runs](const std::string& key) {
    return std::any_of(runs.begin(), runs.end(), [&key](const json& run) {
      return run.contains("measures") && run["measures"].is_object() &&
             run["measures"].contains(key);
    });
  };
  for (const std::string& key : standard) {
    const bool optional = key.starts_with("reference_");
    if (!optional || present(key)) columns.push_back(key);
  }
  for (const json& run : runs) {
    if (!run.contains("measures") || !run["measures"].is_object()) continue;
    for (const auto& [key, value] : run["measures"].items()) {
      if (std::find(standard.begin(), standard.end(), key) == standard.end() &&
          std::find(extras.begin(), extras.end(), key) == extras.end())
        extras.push_back(key);
    }
  }
  std::sort(extras.begin(), extras.end());
  columns.insert(columns.end(), extras.begin(), extras.end());

  std::string out = "## " + cell(doc["name"].get<std::string>()) + " — code " +
                    text_or(doc, "code_version", "unknown") + ", " +
                    text_or(doc, "machine", "unknown machine") + ", created " +
                    text_or(doc, "created", "unknown") + "\n\n";
  if (doc.contains("reference") && doc["reference"].is_string())
    out += "reference: " + cell(doc["reference"].get<std::string>()) + "\n\n";
  out += "| label | status | metric | iterations | runtime (ms) |";
  for (const std::string& c : columns) out.append(" ").append(cell(c)).append(" |");
  out += "\n|---|---|---|--:|--:|";
  for (size_t i = 0; i < columns.size(); ++i) out += "--:|";
  out += "\n";
  for (const json& run : runs) {
    std::string row = "| " + cell(run["label"].get<std::string>()) + " | " +
                      cell(run["status"].get<std::string>()) + " | ";
    row += (run.contains("metric") && run["metric"].is_string()
                ? cell(run["metric"].get<std::string>())
                : std::string("—")) +
           " | ";
    row += run.contains("iterations") && run["iterations"].is_number()
               ? number(run["iterations"], "%.0f")
               : std::string("—");
    row += " | ";
    if (run.contains("runtime_s") && run["runtime_s"].is_number()) {
      row += number(run["runtime_s"].get<double>() * 1e3, "%.3g");
      const size_t repeats =
          run.contains("runtime_samples_s") && run["runtime_samples_s"].is_array()
              ? run["runtime_samples_s"].size()
              : 1;
      if (repeats > 1) row += " (median of " + std::to_string(repeats) + ")";
    } else {
      row += "—";
    }
    row += " |";
    const bool has = run.contains("measures") && run["measures"].is_object();
    for (const std::string& c : columns) {
      const bool precise =
          c == "length" || c == "energy" || c.ends_with(".length") || c.ends_with(".energy");
      const char* format = precise ? "%.6g" : "%.3g";
      row += ' ';
      row += has && run["measures"].contains(c) ? number(run["measures"][c], format) : "—";
      row += " |";
    }
    out += row + "\n";
  }
  return out;
}

}  // namespace geo
