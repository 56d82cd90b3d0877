#include "experiments/export.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace geo {

namespace {

using nlohmann::json;

/// A CSV field: quoted, with its quotes doubled, when it holds a separator, quote or line break.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

/// Appends a value of the result as %.17g, null (a non-finite value) as "nan"; false when it is
/// not a number.
bool append_number(const json& value, std::string* out) {
  if (value.is_null()) {
    *out += "nan";
    return true;
  }
  if (!value.is_number()) return false;
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value.get<double>());
  *out += text;
  return true;
}

/// The matrix `key` of `trajectory`: `rows` arrays of `cols` values each (cols < 0: any, the
/// same for every row). Returns the number of columns.
long check_matrix(const json& trajectory, const char* key, size_t rows, long cols,
                  const std::string& where) {
  const std::string field = where + "." + key;
  if (!trajectory.contains(key) || !trajectory[key].is_array())
    throw std::invalid_argument(field + ": missing");
  const json& m = trajectory[key];
  if (m.size() != rows) {
    throw std::invalid_argument(field + ": expected " + std::to_string(rows) +
                                " rows (one per t), got " + std::to_string(m.size()));
  }
  for (size_t i = 0; i < rows; ++i) {
    if (!m[i].is_array())
      throw std::invalid_argument(field + "[" + std::to_string(i) + "]: expected an array");
    if (cols < 0) cols = static_cast<long>(m[i].size());
    if (static_cast<long>(m[i].size()) != cols) {
      throw std::invalid_argument(field + "[" + std::to_string(i) + "]: expected " +
                                  std::to_string(cols) + " values, got " +
                                  std::to_string(m[i].size()));
    }
  }
  return cols;
}

}  // namespace

std::string trajectory_csv(const json& result, const std::string& label) {
  if (!result.is_object() || !result.contains("runs") || !result["runs"].is_array())
    throw std::invalid_argument("not a geodesic result: no runs");
  const json* run = nullptr;
  std::vector<std::string> labels;
  size_t index = 0;
  for (size_t i = 0; i < result["runs"].size(); ++i) {
    const json& r = result["runs"][i];
    if (!r.is_object() || !r.contains("label") || !r["label"].is_string())
      throw std::invalid_argument("not a geodesic result: runs[" + std::to_string(i) +
                                  "] has no label");
    labels.push_back(r["label"].get<std::string>());
    if (run == nullptr && labels.back() == label) {
      run = &r;
      index = i;
    }
  }
  if (run == nullptr) {
    std::string list;
    for (const std::string& l : labels) {
      list += list.empty() ? "\"" : ", \"";
      list += l;
      list += '"';
    }
    throw std::invalid_argument("--run: no run \"" + label + "\"; the runs are " + list);
  }
  const std::string where = "runs[" + std::to_string(index) + "].trajectory";
  if (!run->contains("trajectory") || !(*run)["trajectory"].is_object()) {
    const std::string status = run->contains("status") && (*run)["status"].is_string()
                                   ? (*run)["status"].get<std::string>()
                                   : "?";
    throw std::invalid_argument("--run: run \"" + label + "\" has no trajectory (status " + status +
                                ")");
  }
  const json& trajectory = (*run)["trajectory"];
  if (!trajectory.contains("t") || !trajectory["t"].is_array() || trajectory["t"].empty())
    throw std::invalid_argument(where + ".t: missing");
  const size_t samples = trajectory["t"].size();
  const long n = check_matrix(trajectory, "q", samples, -1, where);
  check_matrix(trajectory, "qd", samples, n, where);
  check_matrix(trajectory, "qdd", samples, n, where);

  std::vector<std::string> names;
  const json* joint_names = result.contains("joint_names") ? &result["joint_names"] : nullptr;
  for (long j = 0; j < n; ++j) {
    const bool named = joint_names != nullptr && joint_names->is_array() &&
                       static_cast<long>(joint_names->size()) == n &&
                       (*joint_names)[static_cast<size_t>(j)].is_string();
    names.push_back(named ? (*joint_names)[static_cast<size_t>(j)].get<std::string>()
                          : std::to_string(j));
  }
  std::string out = "t";
  for (const char* prefix : {"q_", "qd_", "qdd_"}) {
    for (const std::string& name : names) {
      out += ',';
      out += csv_field(prefix + name);
    }
  }
  out += "\n";
  const auto not_a_number = [&](const char* key, size_t i) {
    return std::invalid_argument(where + "." + key + "[" + std::to_string(i) +
                                 "]: expected numbers");
  };
  for (size_t i = 0; i < samples; ++i) {
    if (!append_number(trajectory["t"][i], &out)) throw not_a_number("t", i);
    for (const char* key : {"q", "qd", "qdd"}) {
      for (const json& value : trajectory[key][i]) {
        out += ',';
        if (!append_number(value, &out)) throw not_a_number(key, i);
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace geo
