#include "experiments/batch_report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace geo {

namespace {

using nlohmann::json;

/// The statuses of solvers/status in their documented order; any other status a batch carries
/// is listed after them, by name.
const std::vector<std::string> kStatusOrder = {
    "converged",       "max_iterations",    "integration_failed",
    "singular_metric", "singular_jacobian", "stalled",
    "invalid_input",   "inaccurate",        "joint_limits_violated",
    "misses_goal",     "no_geodesic"};

/// A converged run within this of the closed form is exact; beyond kFalseTolerance it is false.
constexpr double kExactTolerance = 1e-8;
constexpr double kFalseTolerance = 1e-6;
/// How many problem ids the summary lists (false converged, missing).
constexpr size_t kFirstIds = 5;
/// problems × runs beyond this is not a batch the report can hold a line number per pair of.
constexpr uint64_t kMaxPairs = 100'000'000;

/// Throws "SOURCE:LINE: why".
[[noreturn]] void fail(const std::string& source, size_t line, const std::string& why) {
  throw std::invalid_argument(source + ":" + std::to_string(line) + ": " + why);
}

/// What a JSON value is, for messages: "string", "number", "object", ...
std::string kind(const json& value) {
  if (value.is_number_integer()) return "integer";
  if (value.is_number()) return "number";
  return value.type_name();
}

/// Checks the fields of one object, naming `prefix` + key in its messages.
class Fields {
 public:
  Fields(const json& object, const std::string& source, size_t line, std::string prefix)
      : object_(object), source_(source), line_(line), prefix_(std::move(prefix)) {}

  /// The field `key`, which must be there.
  const json& required(const std::string& key) const {
    const auto it = object_.find(key);
    if (it == object_.end()) fail(source_, line_, "missing field \"" + prefix_ + key + "\"");
    return *it;
  }
  /// The field `key`, or nullptr when it is absent.
  const json* optional(const std::string& key) const {
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  [[noreturn]] void wrong_type(const std::string& key, const json& value,
                               const char* expected) const {
    fail(source_, line_,
         "field \"" + prefix_ + key + "\" has the wrong type: expected " + expected + ", got " +
             kind(value));
  }
  std::string string(const std::string& key) const {
    const json& value = required(key);
    if (!value.is_string()) wrong_type(key, value, "a string");
    return value.get<std::string>();
  }
  /// An optional field of the given type (null allowed when `nullable`).
  void check(const std::string& key, bool (json::*is)() const noexcept, const char* expected,
             bool nullable = false) const {
    const json* value = optional(key);
    if (value == nullptr || (nullable && value->is_null())) return;
    if (!((*value).*is)()) wrong_type(key, *value, expected);
  }
  /// An optional array of numbers (null entries allowed: non-finite values).
  void check_numbers(const std::string& key) const {
    const json* value = optional(key);
    if (value == nullptr) return;
    if (!value->is_array()) wrong_type(key, *value, "an array of numbers");
    for (const json& x : *value)
      if (!x.is_number() && !x.is_null()) wrong_type(key, *value, "an array of numbers");
  }

 private:
  const json& object_;
  const std::string& source_;
  size_t line_;
  std::string prefix_;
};

/// The accumulated numbers of one run label.
struct LabelStats {
  size_t found = 0;
  size_t converged = 0;
  size_t not_solved = 0;  ///< no_geodesic lines of runtime 0: not solved, not in the runtimes
  double runtime_total_s = 0.0;
  std::vector<double> runtime_ms;
  std::vector<double> reference_error;  ///< finite errors of the converged runs
  std::map<std::string, size_t> statuses;
  std::map<std::string, size_t> auto_attempts;
  size_t cf_pairs = 0, cf_converged = 0, cf_exact = 0, false_converged = 0, unverified = 0;
  size_t no_cf_pairs = 0, no_cf_no_geodesic = 0;  ///< pairs without a closed form; no_geodesic
  std::vector<int64_t> false_first;  ///< the smallest kFirstIds false-converged problem ids
};

/// One closed-form reason: how many problems, and the first note and problem giving it.
struct Reason {
  size_t problems = 0;
  std::string example;
  int64_t example_problem = 0;
};

/// Keeps the `limit` smallest ids in `ids`, sorted.
void keep_smallest(std::vector<int64_t>& ids, int64_t id, size_t limit) {
  ids.insert(std::upper_bound(ids.begin(), ids.end(), id), id);
  if (ids.size() > limit) ids.pop_back();
}

json percentiles(std::vector<double>& values) {
  if (values.empty())
    return {{"p50", nullptr}, {"p90", nullptr}, {"p99", nullptr}, {"max", nullptr}};
  return {{"p50", batch_percentile(values, 50)},
          {"p90", batch_percentile(values, 90)},
          {"p99", batch_percentile(values, 99)},
          {"max", batch_percentile(values, 100)}};
}

json rate(size_t part, size_t whole) {
  return whole == 0 ? json(nullptr) : json(static_cast<double>(part) / static_cast<double>(whole));
}

/// The header's fields, checked.
struct Header {
  json summary;  ///< the header's part of the summary
  std::vector<std::string> labels;
  int64_t problems = 0;
  bool closed_form_applies = false;
};

Header read_header(const json& doc, const std::string& source, size_t line) {
  if (!doc.is_object() || !doc.contains("batch"))
    fail(source, line,
         "missing header: the first line must be {\"batch\": {...}}, got " +
             std::string(doc.is_object() ? "an object without \"batch\"" : kind(doc)));
  const json& batch = doc["batch"];
  if (!batch.is_object())
    fail(source, line,
         "field \"batch\" has the wrong type: expected an object, got " + kind(batch));
  const Fields f(batch, source, line, "batch.");
  Header h;
  h.summary["source"] = source;
  h.summary["name"] = f.string("name");
  const json& problems = f.required("problems");
  if (!problems.is_number_integer()) f.wrong_type("problems", problems, "an integer");
  h.problems = problems.get<int64_t>();
  if (h.problems < 0)
    fail(source, line, "field \"batch.problems\" is negative (" + std::to_string(h.problems) + ")");
  const json& runs = f.required("runs");
  if (!runs.is_array()) f.wrong_type("runs", runs, "an array of labels");
  for (const json& label : runs) {
    if (!label.is_string()) f.wrong_type("runs", runs, "an array of labels");
    const std::string text = label.get<std::string>();
    if (std::find(h.labels.begin(), h.labels.end(), text) != h.labels.end())
      fail(source, line, "field \"batch.runs\" names \"" + markdown_escape(text) + "\" twice");
    h.labels.push_back(text);
  }
  // Divided, not multiplied: problems × runs may overflow (2^62 problems × 4 runs wraps to 0).
  if (static_cast<uint64_t>(h.problems) > kMaxPairs / std::max<uint64_t>(h.labels.size(), 1))
    fail(source, line, "batch.problems × runs exceeds " + std::to_string(kMaxPairs) + " pairs");
  const json& applies = f.required("closed_form_applies");
  if (!applies.is_boolean()) f.wrong_type("closed_form_applies", applies, "a boolean");
  h.closed_form_applies = applies.get<bool>();
  for (const char* key : {"code_version", "created", "metric", "config_digest"}) {
    f.check(key, &json::is_string, "a string");
    h.summary[key] = batch.contains(key) ? batch[key] : json(nullptr);
  }
  f.check("config", &json::is_object, "an object");
  if (const json* machine = f.optional("machine")) {
    if (!machine->is_string() && !machine->is_object())
      f.wrong_type("machine", *machine, "a string or an object");
    h.summary["machine"] = *machine;
  } else {
    h.summary["machine"] = nullptr;
  }
  h.summary["closed_form_applies"] = h.closed_form_applies;
  h.summary["problems"] = h.problems;
  h.summary["runs"] = h.labels;
  return h;
}

/// True when the line holds nothing but blanks.
bool blank(const std::string& line) {
  return std::all_of(line.begin(), line.end(),
                     [](unsigned char c) { return std::isspace(c) != 0; });
}

}  // namespace

double batch_percentile(std::vector<double>& values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double position =
      std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return values[below] + fraction * (values[above] - values[below]);
}

std::string closed_form_reason(const std::string& note) {
  std::string text = note.substr(0, note.find(" at t = "));
  std::string out;
  const auto digit = [&text](size_t i) {
    return i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])) != 0;
  };
  const auto word = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
  };
  // A number: [sign] digits [. digits] [e [sign] digits], or [sign] . digits ...
  const auto number_end = [&](size_t i) -> size_t {
    if (i > 0 && word(text[i - 1])) return i;  // part of a name (q3, link_2)
    size_t j = i;
    if (j < text.size() && (text[j] == '-' || text[j] == '+')) ++j;
    const size_t integer = j;
    while (digit(j)) ++j;
    if (j < text.size() && text[j] == '.' && digit(j + 1)) {
      ++j;
      while (digit(j)) ++j;
    }
    if (j == integer) return i;  // no digits
    if (j < text.size() && (text[j] == 'e' || text[j] == 'E')) {
      size_t e = j + 1;
      if (e < text.size() && (text[e] == '-' || text[e] == '+')) ++e;
      if (digit(e)) {
        while (digit(e)) ++e;
        j = e;
      }
    }
    return j;
  };
  for (size_t i = 0; i < text.size();) {
    if (const size_t end = number_end(i); end > i) {
      out += '#';
      i = end;
      continue;
    }
    const char c = std::isspace(static_cast<unsigned char>(text[i])) != 0 ? ' ' : text[i];
    if (c != ' ' || (!out.empty() && out.back() != ' ')) out += c;
    ++i;
  }
  // A list of numbers, "(# # #)" or "#, #", is one '#'; no blank inside brackets.
  std::string tidy;
  for (char c : out) {
    if (c == ' ' && !tidy.empty() && (tidy.back() == '(' || tidy.back() == '[')) continue;
    if ((c == ')' || c == ']') && !tidy.empty() && tidy.back() == ' ') tidy.pop_back();
    if (c == '#') {
      size_t j = tidy.size();
      while (j > 0 && (tidy[j - 1] == ' ' || tidy[j - 1] == ',')) --j;
      if (j > 0 && j < tidy.size() && tidy[j - 1] == '#') {
        tidy.resize(j);
        continue;
      }
    }
    tidy += c;
  }
  while (!tidy.empty() && tidy.back() == ' ') tidy.pop_back();
  return tidy.empty() ? "(none)" : tidy;
}

std::string markdown_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '|':
        out += "\\|";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '<':
        out += "&lt;";
        break;
      default:
        out += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c;
    }
  }
  return out;
}

json batch_summary(std::istream& in, const std::string& source) {
  Header header;
  bool have_header = false;
  std::vector<LabelStats> stats;
  std::vector<size_t> line_of;      // per problem × label: its line, 0 when not seen
  std::vector<int8_t> closed_form;  // per problem: -1 unseen, 0 / 1, 2 mixed
  std::map<std::pair<std::string, bool>, Reason> reasons;
  size_t pairs_found = 0;
  json truncated = nullptr;

  std::string text;
  size_t line = 0;
  while (std::getline(in, text)) {
    ++line;
    const bool terminated = !in.eof();
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (blank(text)) continue;
    json doc;
    try {
      doc = json::parse(text);
    } catch (const json::parse_error& e) {
      if (!terminated && have_header) {  // an interrupted batch's last, partial line
        truncated = line;
        break;
      }
      fail(source, line, std::string("not JSON: ") + e.what());
    } catch (const json::out_of_range& e) {  // 1e999: JSON's grammar, but no double holds it
      fail(source, line, std::string("a number overflows a double: ") + e.what());
    }
    if (!have_header) {
      header = read_header(doc, source, line);
      have_header = true;
      stats.resize(header.labels.size());
      line_of.assign(static_cast<size_t>(header.problems) * header.labels.size(), 0);
      closed_form.assign(static_cast<size_t>(header.problems), -1);
      continue;
    }
    if (!doc.is_object())
      fail(source, line, "wrong type: expected a JSON object, got " + kind(doc));
    if (doc.contains("batch"))
      fail(source, line, "a second header (\"batch\") after the first line");
    const Fields f(doc, source, line, "");

    const json& problem_field = f.required("problem");
    if (!problem_field.is_number_integer()) f.wrong_type("problem", problem_field, "an integer");
    const int64_t problem = problem_field.get<int64_t>();
    if (problem < 0 || problem >= header.problems)
      fail(source, line,
           "problem id " + std::to_string(problem) + " out of range 0.." +
               std::to_string(header.problems - 1));
    const std::string label = f.string("label");
    const auto label_at = std::find(header.labels.begin(), header.labels.end(), label);
    if (label_at == header.labels.end())
      fail(source, line, "unknown label \"" + markdown_escape(label) + "\" (not in batch.runs)");
    const size_t k = static_cast<size_t>(label_at - header.labels.begin());
    const std::string status = f.string("status");
    const json& runtime = f.required("runtime_s");
    if (!runtime.is_number()) f.wrong_type("runtime_s", runtime, "a number");
    f.check("message", &json::is_string, "a string");
    f.check("closed_form_note", &json::is_string, "a string");
    if (const json* attempt = f.optional("auto_attempt");
        attempt != nullptr && !attempt->is_string() && !attempt->is_number_integer())
      f.wrong_type("auto_attempt", *attempt, "a string or an integer");
    f.check("iterations", &json::is_number_integer, "an integer", true);
    f.check("joint_distance", &json::is_number, "a number", true);
    f.check("task_distance", &json::is_number, "a number", true);
    f.check_numbers("q_start");
    f.check_numbers("q_goal");
    json::const_pointer reference = nullptr;
    if (const json* measures = f.optional("measures");
        measures != nullptr && !measures->is_null()) {
      if (!measures->is_object()) f.wrong_type("measures", *measures, "an object");
      for (const auto& [key, value] : measures->items())
        if (!value.is_number() && !value.is_null())
          f.wrong_type("measures." + key, value, "a number");
      if (measures->contains("reference_error")) reference = &(*measures)["reference_error"];
    }
    int8_t has_closed_form = 0;
    if (header.closed_form_applies) {
      const json& cf = f.required("closed_form");
      if (!cf.is_boolean())
        f.wrong_type("closed_form", cf, "a boolean (closed_form_applies is true)");
      has_closed_form = cf.get<bool>() ? 1 : 0;
    } else if (const json* cf = f.optional("closed_form"); cf != nullptr && !cf->is_null()) {
      f.wrong_type("closed_form", *cf, "null (closed_form_applies is false)");
    }

    size_t& seen = line_of[static_cast<size_t>(problem) * header.labels.size() + k];
    if (seen != 0)
      fail(source, line,
           "duplicate problem " + std::to_string(problem) + " × label \"" + markdown_escape(label) +
               "\" (first on line " + std::to_string(seen) + ")");
    seen = line;
    ++pairs_found;

    LabelStats& s = stats[k];
    ++s.found;
    ++s.statuses[status];
    const double runtime_s = runtime.get<double>();
    if (status == "no_geodesic" && runtime_s == 0.0) {
      ++s.not_solved;  // refused by the closed form's absence, not timed
    } else {
      s.runtime_total_s += runtime_s;
      s.runtime_ms.push_back(runtime_s * 1e3);
    }
    if (const json* attempt = f.optional("auto_attempt"))
      ++s.auto_attempts[attempt->is_string() ? attempt->get<std::string>() : attempt->dump()];
    const bool converged = status == "converged";
    if (converged) {
      ++s.converged;
      if (reference != nullptr && reference->is_number())
        s.reference_error.push_back(reference->get<double>());
    }
    if (!header.closed_form_applies) continue;

    int8_t& state = closed_form[static_cast<size_t>(problem)];
    if (state == -1) {
      const json* note = f.optional("closed_form_note");
      const std::string note_text = note != nullptr ? note->get<std::string>() : "";
      Reason& r = reasons[{closed_form_reason(note_text), has_closed_form == 1}];
      if (r.problems++ == 0) {
        r.example = note_text;
        r.example_problem = problem;
      }
      state = has_closed_form;
    } else if (state != has_closed_form) {
      state = 2;
    }
    if (has_closed_form == 1) {
      ++s.cf_pairs;
    } else {
      ++s.no_cf_pairs;
      s.no_cf_no_geodesic += status == "no_geodesic";
    }
    if (!converged) continue;
    bool false_converged = has_closed_form == 0;
    if (has_closed_form == 1) {
      ++s.cf_converged;
      if (reference == nullptr) {
        ++s.unverified;
      } else if (reference->is_null() || reference->get<double>() > kFalseTolerance) {
        false_converged = true;
      } else if (reference->get<double>() <= kExactTolerance) {
        ++s.cf_exact;
      }
    }
    if (false_converged) {
      ++s.false_converged;
      keep_smallest(s.false_first, problem, kFirstIds);
    }
  }
  if (!have_header) fail(source, line == 0 ? 1 : line, "missing header: the file is empty");

  json summary = header.summary;
  summary["pairs_expected"] = header.problems * static_cast<int64_t>(header.labels.size());
  summary["pairs_found"] = pairs_found;
  summary["truncated_last_line"] = truncated;
  summary["labels"] = json::array();
  for (size_t k = 0; k < header.labels.size(); ++k) {
    LabelStats& s = stats[k];
    json out = {{"label", header.labels[k]}, {"found", s.found}};
    out["missing"] = static_cast<size_t>(header.problems) - s.found;
    std::vector<int64_t> missing;
    for (int64_t p = 0; p < header.problems && missing.size() < kFirstIds; ++p)
      if (line_of[static_cast<size_t>(p) * header.labels.size() + k] == 0) missing.push_back(p);
    out["missing_first"] = missing;
    out["converged"] = s.converged;
    out["success_rate"] = rate(s.converged, s.found);
    json failures = json::object();
    for (const auto& [status, count] : s.statuses)
      if (status != "converged") failures[status] = count;
    out["failures"] = failures;
    out["auto_attempts"] = s.auto_attempts;
    out["runtime_ms"] = percentiles(s.runtime_ms);
    out["not_solved"] = s.not_solved;
    out["runtime_total_s"] = s.runtime_total_s;
    out["throughput_per_s"] =
        s.runtime_total_s > 0.0 ? json(static_cast<double>(s.runtime_ms.size()) / s.runtime_total_s)
                                : json(nullptr);
    out["reference_error"] = percentiles(s.reference_error);
    out["reference_error"]["count"] = s.reference_error.size();
    if (header.closed_form_applies) {
      out["closed_form"] = {{"pairs", s.cf_pairs},
                            {"converged", s.cf_converged},
                            {"success_rate", rate(s.cf_converged, s.cf_pairs)},
                            {"within_1e-8", s.cf_exact},
                            {"false_converged", s.false_converged},
                            {"false_converged_first", s.false_first},
                            {"unverified", s.unverified},
                            {"pairs_without", s.no_cf_pairs},
                            {"no_geodesic_without", s.no_cf_no_geodesic}};
    }
    summary["labels"].push_back(out);
  }
  if (!header.closed_form_applies) {
    summary["closed_form"] = nullptr;
    return summary;
  }
  size_t with = 0, without = 0, mixed = 0, unseen = 0;
  for (int8_t state : closed_form) {
    with += state == 1;
    without += state == 0;
    mixed += state == 2;
    unseen += state == -1;
  }
  std::vector<std::pair<std::pair<std::string, bool>, Reason>> sorted(reasons.begin(),
                                                                      reasons.end());
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return a.second.problems > b.second.problems;
  });
  json notes = json::array();
  for (const auto& [key, r] : sorted) {
    notes.push_back({{"reason", key.first},
                     {"closed_form", key.second},
                     {"problems", r.problems},
                     {"example", r.example},
                     {"example_problem", r.example_problem}});
  }
  summary["closed_form"] = {{"problems_with", with},
                            {"problems_without", without},
                            {"problems_mixed", mixed},
                            {"problems_unseen", unseen},
                            {"notes", notes}};
  return summary;
}

namespace {

std::string number(const json& value, const char* format = "%.3g") {
  if (!value.is_number()) return "—";
  char text[64];
  std::snprintf(text, sizeof text, format, value.get<double>());
  return text;
}

std::string percent(const json& value) {
  if (!value.is_number()) return "—";
  char text[32];
  std::snprintf(text, sizeof text, "%.1f%%", 100.0 * value.get<double>());
  return text;
}

std::string text_or(const json& value, const char* fallback) {
  return value.is_string() ? markdown_escape(value.get<std::string>()) : fallback;
}

/// "1, 4, 7" (and "…" when there are more than listed).
std::string ids(const json& list, size_t total) {
  std::string out;
  for (const json& id : list) out += (out.empty() ? "" : ", ") + std::to_string(id.get<int64_t>());
  if (total > list.size()) out += out.empty() ? "…" : ", …";
  return out.empty() ? "—" : out;
}

/// The machine: its description, or an object's fields as "key: value, ...".
std::string machine_text(const json& machine) {
  if (machine.is_string()) return markdown_escape(machine.get<std::string>());
  if (!machine.is_object()) return "unknown machine";
  std::string out;
  for (const auto& [key, value] : machine.items()) {
    out += (out.empty() ? "" : ", ") + markdown_escape(key) + ": " +
           markdown_escape(value.is_string() ? value.get<std::string>() : value.dump());
  }
  return out.empty() ? "unknown machine" : out;
}

}  // namespace

std::string batch_report_markdown(const json& summary) {
  const json& labels = summary["labels"];
  std::string out = "## Batch " + markdown_escape(summary["name"].get<std::string>()) + " — code " +
                    text_or(summary["code_version"], "unknown") + ", " +
                    machine_text(summary["machine"]) + ", created " +
                    text_or(summary["created"], "unknown") + "\n\n";
  out += "source: " + markdown_escape(summary["source"].get<std::string>()) +
         "; metric: " + text_or(summary["metric"], "unknown") + "; " +
         std::to_string(summary["problems"].get<int64_t>()) + " problems × " +
         std::to_string(labels.size()) + " runs; " +
         std::to_string(summary["pairs_found"].get<size_t>()) + " of " +
         std::to_string(summary["pairs_expected"].get<int64_t>()) + " problem × run lines found";
  const int64_t missing = summary["pairs_expected"].get<int64_t>() -
                          static_cast<int64_t>(summary["pairs_found"].get<size_t>());
  out += missing > 0 ? " (" + std::to_string(missing) + " missing: an interrupted batch?)" : "";
  if (summary["truncated_last_line"].is_number())
    out += "; the unterminated last line " +
           std::to_string(summary["truncated_last_line"].get<size_t>()) +
           " is not JSON and was skipped";
  out += "\n\n";

  out +=
      "| label | found | converged | success | runtime p50 (ms) | p90 | p99 | max | problems/s |\n";
  out += "|---|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const json& l : labels) {
    const json& t = l["runtime_ms"];
    out += "| " + markdown_escape(l["label"].get<std::string>()) + " | " +
           std::to_string(l["found"].get<size_t>()) + " | " +
           std::to_string(l["converged"].get<size_t>()) + " | " + percent(l["success_rate"]) +
           " | " + number(t["p50"]) + " | " + number(t["p90"]) + " | " + number(t["p99"]) + " | " +
           number(t["max"]) + " | " + number(l["throughput_per_s"]) + " |\n";
  }
  std::string unsolved;
  for (const json& l : labels) {
    if (l["not_solved"].get<size_t>() == 0) continue;
    unsolved += (unsolved.empty() ? "" : ", ") + markdown_escape(l["label"].get<std::string>()) +
                " " + std::to_string(l["not_solved"].get<size_t>());
  }
  if (!unsolved.empty())
    out +=
        "\nruntimes are of the lines solved: no_geodesic lines of runtime 0 (not solved, by "
        "label: " +
        unsolved + ") are left out.\n";

  // Failures: one column per status any label has, in the documented order, then others by name.
  std::vector<std::string> statuses;
  for (const json& l : labels)
    for (const auto& [status, count] : l["failures"].items())
      if (std::find(statuses.begin(), statuses.end(), status) == statuses.end())
        statuses.push_back(status);
  const auto rank = [](const std::string& s) {
    return std::find(kStatusOrder.begin(), kStatusOrder.end(), s) - kStatusOrder.begin();
  };
  std::sort(statuses.begin(), statuses.end(), [&rank](const std::string& a, const std::string& b) {
    return std::make_pair(rank(a), a) < std::make_pair(rank(b), b);
  });
  bool any_missing = false;
  for (const json& l : labels) any_missing = any_missing || l["missing"].get<size_t>() > 0;
  if (!statuses.empty() || any_missing) {
    out += "\nfailures by status:\n\n| label |";
    std::string rule = "|---|";
    for (const std::string& s : statuses) {
      out += " " + markdown_escape(s) + " |";
      rule += "--:|";
    }
    if (any_missing) {
      out += " missing | first missing |";
      rule += "--:|---|";
    }
    out += "\n" + rule + "\n";
    for (const json& l : labels) {
      out += "| " + markdown_escape(l["label"].get<std::string>()) + " |";
      for (const std::string& s : statuses) {
        out += ' ';  // (out += " " + std::to_string(...) trips GCC 12's -Wrestrict)
        out += std::to_string(l["failures"].value(s, size_t{0}));
        out += " |";
      }
      if (any_missing)
        out += " " + std::to_string(l["missing"].get<size_t>()) + " | " +
               ids(l["missing_first"], l["missing"].get<size_t>()) + " |";
      out += "\n";
    }
  }

  bool any_auto = false;
  for (const json& l : labels) any_auto = any_auto || !l["auto_attempts"].empty();
  if (any_auto) {
    out +=
        "\nbvp.type auto, the attempt that converged (its strategy, or its number in the "
        "order of solvers/auto_strategy.h) and how often:\n\n| label | attempts |\n|---|---|\n";
    for (const json& l : labels) {
      if (l["auto_attempts"].empty()) continue;
      std::string cell;
      for (const auto& [attempt, count] : l["auto_attempts"].items()) {
        const bool numbered =
            !attempt.empty() && std::all_of(attempt.begin(), attempt.end(),
                                            [](unsigned char c) { return std::isdigit(c) != 0; });
        cell += (cell.empty() ? "" : ", ") + std::string(numbered ? "attempt " : "") +
                markdown_escape(attempt) + ": " + std::to_string(count.get<size_t>());
      }
      out += "| " + markdown_escape(l["label"].get<std::string>()) + " | " + cell + " |\n";
    }
  }

  bool any_reference = false;
  for (const json& l : labels)
    any_reference = any_reference || l["reference_error"]["count"].get<size_t>() > 0;
  if (any_reference) {
    out += "\nreference_error of the converged runs:\n\n";
    out += "| label | runs with one | p50 | p90 | p99 | max |\n|---|--:|--:|--:|--:|--:|\n";
    for (const json& l : labels) {
      const json& e = l["reference_error"];
      out += "| " + markdown_escape(l["label"].get<std::string>()) + " | " +
             std::to_string(e["count"].get<size_t>()) + " | " + number(e["p50"]) + " | " +
             number(e["p90"]) + " | " + number(e["p99"]) + " | " + number(e["max"]) + " |\n";
    }
  }

  const json& cf = summary["closed_form"];
  if (!cf.is_object()) {
    out +=
        "\nno closed form applies (the metric's geodesics are not straight task lines, or the "
        "robot has no IK).\n";
    return out;
  }
  out += "\nclosed form: " + std::to_string(cf["problems_with"].get<size_t>()) +
         " problems with one, " + std::to_string(cf["problems_without"].get<size_t>()) + " without";
  if (cf["problems_mixed"].get<size_t>() > 0)
    out += ", " + std::to_string(cf["problems_mixed"].get<size_t>()) + " on which runs disagree";
  if (cf["problems_unseen"].get<size_t>() > 0)
    out += ", " + std::to_string(cf["problems_unseen"].get<size_t>()) + " without any line";
  out +=
      ". False converged: converged where there is no closed form, or with reference_error "
      "above 1e-6 or not finite; unverified: converged with a closed form but no "
      "reference_error; no_geodesic is the right answer on a pair without a closed form.\n\n";
  out +=
      "| label | pairs with a closed form | converged | success | within 1e-8 | false converged "
      "| first false converged | unverified | pairs without | no_geodesic there |\n"
      "|---|--:|--:|--:|--:|--:|---|--:|--:|--:|\n";
  for (const json& l : labels) {
    const json& c = l["closed_form"];
    out += "| " + markdown_escape(l["label"].get<std::string>()) + " | " +
           std::to_string(c["pairs"].get<size_t>()) + " | " +
           std::to_string(c["converged"].get<size_t>()) + " | " + percent(c["success_rate"]) +
           " | " + std::to_string(c["within_1e-8"].get<size_t>()) + " | " +
           std::to_string(c["false_converged"].get<size_t>()) + " | " +
           ids(c["false_converged_first"], c["false_converged"].get<size_t>()) + " | " +
           std::to_string(c["unverified"].get<size_t>()) + " | " +
           std::to_string(c["pairs_without"].get<size_t>()) + " | " +
           std::to_string(c["no_geodesic_without"].get<size_t>()) + " |\n";
  }
  if (!cf["notes"].empty()) {
    out += "\nclosed-form notes by reason (one per problem, numbers as #):\n\n";
    out += "| reason | closed form | problems | example |\n|---|---|--:|---|\n";
    for (const json& n : cf["notes"]) {
      out += "| " + markdown_escape(n["reason"].get<std::string>()) + " | " +
             (n["closed_form"].get<bool>() ? "yes" : "no") + " | " +
             std::to_string(n["problems"].get<size_t>()) + " | problem " +
             std::to_string(n["example_problem"].get<int64_t>()) + ": " +
             markdown_escape(n["example"].get<std::string>()) + " |\n";
    }
  }
  return out;
}

std::string batch_report_markdown(std::istream& in, const std::string& source) {
  return batch_report_markdown(batch_summary(in, source));
}

}  // namespace geo
