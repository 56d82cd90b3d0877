// The reader and summary of `geodesic batch` JSON Lines files (experiments/batch_report.h):
// percentiles against hand-computed values, success rates and failure counts, the closed-form
// split and false-converged detection, the reasons of closed-form notes without their numbers,
// a missing or truncated tail, Markdown escaping of hostile labels, and every validation error
// naming its source and line.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/batch_report.h"

namespace geo {
namespace {

using nlohmann::json;

json header(int problems, const std::vector<std::string>& runs, bool closed_form_applies) {
  return {{"batch",
           {{"name", "sweep"},
            {"config", {{"metric", {{"type", "arc_length"}}}}},
            {"config_digest", "abc123"},
            {"code_version", "v1.2-3-gdeadbee"},
            {"machine", {{"os", "Linux"}, {"cores", 2}}},
            {"created", "2026-01-02T03:04:05Z"},
            {"problems", problems},
            {"runs", runs},
            {"metric", "arc_length"},
            {"closed_form_applies", closed_form_applies}}}};
}

/// One problem × run line; closed_form null unless given, measures as given.
json line(int problem, const std::string& label, const std::string& status, double runtime_s,
          json closed_form = nullptr, json measures = json::object(),
          const std::string& note = "") {
  return {{"problem", problem},
          {"label", label},
          {"q_start", {0.0, 0.1, 0.2}},
          {"q_goal", {0.3, 0.4, 0.5}},
          {"status", status},
          {"message", status == "converged" ? "ok" : "failed"},
          {"iterations", 4},
          {"runtime_s", runtime_s},
          {"closed_form", closed_form},
          {"closed_form_note", note},
          {"joint_distance", 0.3},
          {"task_distance", nullptr},
          {"measures", measures}};
}

std::string jsonl(const std::vector<json>& lines) {
  std::string out;
  for (const json& l : lines) out += l.dump() + "\n";
  return out;
}

json summarise(const std::string& text) {
  std::istringstream in(text);
  return batch_summary(in, "t.jsonl");
}

std::string markdown(const std::string& text) {
  std::istringstream in(text);
  return batch_report_markdown(in, "t.jsonl");
}

/// The message batch_summary throws on `text`, or "" when it does not throw.
std::string error_of(const std::string& text) {
  std::istringstream in(text);
  try {
    batch_summary(in, "src.jsonl");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(BatchReport, PercentilesInterpolateBetweenClosestRanks) {
  std::vector<double> v = {7, 3, 10, 1, 5, 9, 2, 8, 6, 4};
  // Positions p/100 · 9 in 1..10: 4.5 → 5.5, 8.1 → 9.1, 8.91 → 9.91.
  EXPECT_DOUBLE_EQ(batch_percentile(v, 50), 5.5);
  EXPECT_DOUBLE_EQ(batch_percentile(v, 90), 9.1);
  EXPECT_DOUBLE_EQ(batch_percentile(v, 99), 9.91);
  EXPECT_DOUBLE_EQ(batch_percentile(v, 100), 10.0);
  EXPECT_DOUBLE_EQ(batch_percentile(v, 0), 1.0);
  std::vector<double> one = {0.25};
  EXPECT_DOUBLE_EQ(batch_percentile(one, 50), 0.25);
  EXPECT_DOUBLE_EQ(batch_percentile(one, 99), 0.25);
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(batch_percentile(none, 50)));
}

TEST(BatchReport, SummaryCountsRatesRuntimesAndMissingPairs) {
  std::vector<json> lines = {header(10, {"a", "b"}, false)};
  // Label a: runtimes 1..10 ms, problems 0..6 converged (reference errors 1e-k), 7 and 8
  // max_iterations, 9 stalled (their errors must not count). Label b: problems 0, 2, 4, 6, 8,
  // interleaved with a's lines, two converged.
  const std::vector<std::string> status_a = {
      "converged", "converged", "converged",      "converged",      "converged",
      "converged", "converged", "max_iterations", "max_iterations", "stalled"};
  for (int p = 0; p < 10; ++p) {
    lines.push_back(
        line(9 - p, "a", status_a[9 - p], (10 - p) * 1e-3, nullptr,
             {{"reference_error", p < 3 ? 1.0 : std::pow(10.0, -(9 - p))}, {"length", 1.5}}));
    if (p % 2 == 0)
      lines.push_back(
          line(p, "b", p < 4 ? "converged" : "integration_failed", 0.5, nullptr, json::object()));
    if (p == 2) lines.back()["auto_attempt"] = "collocation";
    if (p == 4) lines.back()["auto_attempt"] = 2;
  }
  const json s = summarise(jsonl(lines));

  EXPECT_EQ(s["name"], "sweep");
  EXPECT_EQ(s["problems"], 10);
  EXPECT_EQ(s["pairs_expected"], 20);
  EXPECT_EQ(s["pairs_found"], 15);
  EXPECT_TRUE(s["truncated_last_line"].is_null());
  EXPECT_TRUE(s["closed_form"].is_null());
  ASSERT_EQ(s["labels"].size(), 2u);

  const json& a = s["labels"][0];
  EXPECT_EQ(a["label"], "a");
  EXPECT_EQ(a["found"], 10);
  EXPECT_EQ(a["missing"], 0);
  EXPECT_EQ(a["converged"], 7);
  EXPECT_DOUBLE_EQ(a["success_rate"].get<double>(), 0.7);
  EXPECT_EQ(a["failures"], json({{"max_iterations", 2}, {"stalled", 1}}));
  EXPECT_NEAR(a["runtime_ms"]["p50"].get<double>(), 5.5, 1e-12);
  EXPECT_NEAR(a["runtime_ms"]["p90"].get<double>(), 9.1, 1e-12);
  EXPECT_NEAR(a["runtime_ms"]["p99"].get<double>(), 9.91, 1e-12);
  EXPECT_NEAR(a["runtime_ms"]["max"].get<double>(), 10.0, 1e-12);
  EXPECT_NEAR(a["runtime_total_s"].get<double>(), 0.055, 1e-15);
  EXPECT_NEAR(a["throughput_per_s"].get<double>(), 10 / 0.055, 1e-9);
  // The converged problems 0..6 carry 1e-0 .. 1e-6: sorted 1e-6 .. 1, p50 = 1e-3.
  EXPECT_EQ(a["reference_error"]["count"], 7);
  EXPECT_NEAR(a["reference_error"]["p50"].get<double>(), 1e-3, 1e-18);
  EXPECT_NEAR(a["reference_error"]["p90"].get<double>(), 0.1 + 0.4 * 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(a["reference_error"]["max"].get<double>(), 1.0);

  const json& b = s["labels"][1];
  EXPECT_EQ(b["found"], 5);
  EXPECT_EQ(b["missing"], 5);
  EXPECT_EQ(b["missing_first"], json({1, 3, 5, 7, 9}));
  EXPECT_EQ(b["converged"], 2);
  EXPECT_DOUBLE_EQ(b["success_rate"].get<double>(), 0.4);
  EXPECT_EQ(b["failures"], json({{"integration_failed", 3}}));
  EXPECT_EQ(b["auto_attempts"], json({{"collocation", 1}, {"2", 1}}));
  const std::string md = markdown(jsonl(lines));
  EXPECT_NE(md.find("| label | attempts |\n|---|---|\n| b | attempt 2: 1, collocation: 1 |\n"),
            std::string::npos)
      << md;
  EXPECT_DOUBLE_EQ(b["runtime_ms"]["p50"].get<double>(), 500.0);
  EXPECT_DOUBLE_EQ(b["throughput_per_s"].get<double>(), 2.0);
  EXPECT_EQ(b["reference_error"]["count"], 0);
  EXPECT_TRUE(b["reference_error"]["p50"].is_null());
}

/// Six problems, 0..3 with a closed form; label a: an exact match, one within 1e-6, one off by
/// 1e-3, a failure, and converged runs on the two problems without a closed form, one of them
/// without a reference error; label b converges on problem 1 but says it has no closed form, and
/// answers no_geodesic on problem 5.
std::vector<json> closed_form_batch() {
  std::vector<json> lines = {header(6, {"a", "b"}, true)};
  const std::string ok = "straight task line within the joint limits";
  lines.push_back(line(0, "a", "converged", 0.01, true, {{"reference_error", 1e-10}}, ok));
  lines.push_back(line(1, "a", "converged", 0.01, true, {{"reference_error", 5e-7}}, ok));
  lines.push_back(line(2, "a", "converged", 0.01, true, {{"reference_error", 1e-3}}, ok));
  lines.push_back(line(3, "a", "max_iterations", 0.01, true, json::object(), ok));
  lines.push_back(line(4, "a", "converged", 0.01, false, {{"reference_error", nullptr}},
                       "IK has no solution at t = 0.25 (residual 3.1e-2)"));
  lines.push_back(line(5, "a", "converged", 0.01, false, json::object(),
                       "IK has no solution at t = 0.75 (residual 1e-1)"));
  lines.push_back(line(1, "b", "converged", 0.02, false, json::object(), "joint 2 at its limit"));
  lines.push_back(line(0, "b", "converged", 0.02, true, json::object(), ok));
  lines.push_back(line(5, "b", "no_geodesic", 0.02, false, json::object(), "IK fails at t = 1"));
  lines.push_back(line(2, "b", "converged", 0.02, true, {{"reference_error", nullptr}}, ok));
  return lines;
}

TEST(BatchReport, ClosedFormSplitAndFalseConverged) {
  const json s = summarise(jsonl(closed_form_batch()));
  const json& cf = s["closed_form"];
  EXPECT_EQ(cf["problems_with"], 3);  // 0, 2, 3 (b disagrees on 1)
  EXPECT_EQ(cf["problems_without"], 2);
  EXPECT_EQ(cf["problems_mixed"], 1);
  EXPECT_EQ(cf["problems_unseen"], 0);

  const json& a = s["labels"][0]["closed_form"];
  EXPECT_EQ(a["pairs"], 4);
  EXPECT_EQ(a["converged"], 3);
  EXPECT_DOUBLE_EQ(a["success_rate"].get<double>(), 0.75);
  EXPECT_EQ(a["within_1e-8"], 1);
  EXPECT_EQ(a["false_converged"], 3);  // 2 (1e-3), 4 and 5 (no closed form)
  EXPECT_EQ(a["false_converged_first"], json({2, 4, 5}));
  EXPECT_EQ(a["unverified"], 0);
  EXPECT_DOUBLE_EQ(s["labels"][0]["success_rate"].get<double>(), 5.0 / 6.0);

  const json& b = s["labels"][1]["closed_form"];
  EXPECT_EQ(b["pairs"], 2);
  EXPECT_EQ(b["converged"], 2);
  EXPECT_EQ(b["within_1e-8"], 0);
  EXPECT_EQ(b["false_converged"], 2);  // 1 (no closed form), 2 (a non-finite error)
  EXPECT_EQ(b["false_converged_first"], json({1, 2}));
  EXPECT_EQ(b["unverified"], 1);  // 0: converged, closed form, no reference_error
  EXPECT_EQ(b["pairs_without"], 2);
  EXPECT_EQ(b["no_geodesic_without"], 1);
  EXPECT_EQ(a["pairs_without"], 2);
  EXPECT_EQ(a["no_geodesic_without"], 0);
  EXPECT_EQ(s["labels"][1]["failures"], json({{"no_geodesic", 1}}));

  // Notes by problem (the first line seen of each), numbers stripped: the two IK notes group.
  ASSERT_EQ(cf["notes"].size(), 2u);
  EXPECT_EQ(cf["notes"][0]["reason"], "straight task line within the joint limits");
  EXPECT_EQ(cf["notes"][0]["closed_form"], true);
  EXPECT_EQ(cf["notes"][0]["problems"], 4);
  EXPECT_EQ(cf["notes"][1]["reason"], "IK has no solution");
  EXPECT_EQ(cf["notes"][1]["closed_form"], false);
  EXPECT_EQ(cf["notes"][1]["problems"], 2);
  EXPECT_EQ(cf["notes"][1]["example_problem"], 4);
  EXPECT_EQ(cf["notes"][1]["example"], "IK has no solution at t = 0.25 (residual 3.1e-2)");
}

TEST(BatchReport, FalseConvergedListsTheSmallestFewIds) {
  std::vector<json> lines = {header(20, {"a"}, true)};
  for (int p = 19; p >= 0; --p) lines.push_back(line(p, "a", "converged", 0.01, false));
  const json a = summarise(jsonl(lines))["labels"][0]["closed_form"];
  EXPECT_EQ(a["false_converged"], 20);
  EXPECT_EQ(a["false_converged_first"], json({0, 1, 2, 3, 4}));
  EXPECT_TRUE(a["success_rate"].is_null());  // no pair has a closed form
}

TEST(BatchReport, ClosedFormReasonStripsNumbers) {
  EXPECT_EQ(closed_form_reason("IK fails at t = 0.35"), "IK fails");
  EXPECT_EQ(closed_form_reason("joint 2 leaves its limits by 0.1 at t = 0.35"),
            "joint # leaves its limits by #");
  EXPECT_EQ(closed_form_reason("singular Jacobian (sigma_min 1.5e-09) near q3 = -2.5"),
            "singular Jacobian (sigma_min #) near q3 = #");
  EXPECT_EQ(closed_form_reason("residual .5,  then 7."), "residual #, then #.");
  EXPECT_EQ(closed_form_reason("link_2 ok"), "link_2 ok");
  EXPECT_EQ(closed_form_reason("ends at q = (  2.1763  -3.5173 0.871461), 3.89301 from q_goal"),
            "ends at q = (#), # from q_goal");
  EXPECT_EQ(closed_form_reason("ends at q = (0.1 4.4  -1.8), 5.8 from q_goal"),
            "ends at q = (#), # from q_goal");
  EXPECT_EQ(closed_form_reason("q in [ -1, 2 ]"), "q in [#]");
  EXPECT_EQ(closed_form_reason(""), "(none)");
  EXPECT_EQ(closed_form_reason("12"), "#");
}

TEST(BatchReport, MarkdownHasHeaderTablesAndNumbers) {
  std::vector<json> lines = closed_form_batch();
  lines.pop_back();  // problem 2 × b missing
  const std::string md = markdown(jsonl(lines));
  EXPECT_EQ(md.rfind("## Batch sweep — code v1.2-3-gdeadbee, cores: 2, os: Linux, created "
                     "2026-01-02T03:04:05Z\n",
                     0),
            0u)
      << md;
  EXPECT_NE(md.find("metric: arc_length; 6 problems × 2 runs; 9 of 12 problem × run lines found "
                    "(3 missing"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| a | 6 | 5 | 83.3% | 10 | 10 | 10 | 10 | 100 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| b | 3 | 2 | 66.7% | 20 | 20 | 20 | 20 | 50 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| label | max_iterations | no_geodesic | missing | first missing |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| b | 0 | 1 | 3 | 2, 3, 4 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| a | 3 | 5e-07 | 0.0008 | 0.00098 | 0.001 |"), std::string::npos) << md;
  EXPECT_NE(md.find("closed form: 3 problems with one, 2 without, 1 on which runs disagree. "),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| a | 4 | 3 | 75.0% | 1 | 3 | 2, 4, 5 | 0 | 2 | 0 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| IK has no solution | no | 2 | problem 4: IK has no solution at t = 0.25 "
                    "(residual 3.1e-2) |"),
            std::string::npos)
      << md;
}

TEST(BatchReport, MarkdownEscapesLabelsNamesAndNotes) {
  const std::string evil = "x|\n# y";
  json head = header(2, {evil, "<b>"}, true);
  head["batch"]["name"] = "n|\r\n## z";
  std::vector<json> lines = {head};
  lines.push_back(line(0, evil, "converged", 0.01, false, json::object(), "bad|\n# note 1"));
  lines.push_back(line(0, "<b>", "converged", 0.01, false));
  lines.push_back(line(1, evil, "weird|\nstatus", 0.01, true));
  const std::string md = markdown(jsonl(lines));
  EXPECT_NE(md.find("## Batch n\\|\\r\\n## z — code"), std::string::npos) << md;
  EXPECT_NE(md.find("| x\\|\\n# y | 2 | 1 | 50.0% |"), std::string::npos) << md;
  EXPECT_NE(md.find("| &lt;b> | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| weird\\|\\nstatus |"), std::string::npos) << md;
  EXPECT_NE(md.find("| bad\\| # note # | no | 1 | problem 0: bad\\|\\n# note 1 |"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("<b>"), std::string::npos) << md;
  // Only the report's own heading starts a line with '#', and every table row has as many
  // unescaped '|' as its table's header row.
  std::istringstream rows(md);
  std::string row;
  size_t headings = 0, columns = 0;
  while (std::getline(rows, row)) {
    if (!row.empty() && row[0] == '#') ++headings;
    size_t pipes = 0;
    for (size_t i = 0; i < row.size(); ++i)
      pipes += row[i] == '|' && (i == 0 || row[i - 1] != '\\');
    if (row.empty() || row[0] != '|') {
      columns = 0;
      continue;
    }
    if (columns == 0) columns = pipes;
    EXPECT_EQ(pipes, columns) << row;
  }
  EXPECT_EQ(headings, 1u) << md;
}

TEST(BatchReport, MarkdownWithoutClosedFormSaysSo) {
  const std::string md = markdown(jsonl({header(1, {"a"}, false), line(0, "a", "stalled", 0.002)}));
  EXPECT_NE(md.find("| a | 1 | 0 | 0.0% | 2 | 2 | 2 | 2 | 500 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| label | stalled |\n|---|--:|\n| a | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("no closed form applies"), std::string::npos) << md;
  EXPECT_EQ(md.find("reference_error of the converged runs"), std::string::npos) << md;
}

TEST(BatchReport, UnsolvedNoGeodesicLinesAreLeftOutOfTheRuntimes) {
  const std::string text = jsonl(
      {header(3, {"a"}, true), line(0, "a", "converged", 0.004, true, {{"reference_error", 1e-12}}),
       line(1, "a", "no_geodesic", 0.0, false), line(2, "a", "no_geodesic", 0.002, false)});
  const json a = summarise(text)["labels"][0];
  EXPECT_EQ(a["not_solved"], 1);
  EXPECT_DOUBLE_EQ(a["runtime_ms"]["p50"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(a["runtime_ms"]["max"].get<double>(), 4.0);
  EXPECT_NEAR(a["throughput_per_s"].get<double>(), 2 / 0.006, 1e-9);
  EXPECT_EQ(a["closed_form"]["no_geodesic_without"], 2);
  EXPECT_EQ(a["closed_form"]["within_1e-8"], 1);
  EXPECT_EQ(a["closed_form"]["false_converged"], 0);
  EXPECT_NE(markdown(text).find("| a | 3 | 1 | 33.3% | 3 | 3.8 | 3.98 | 4 | 333 |\n\nruntimes are "
                                "of the lines solved: no_geodesic lines of runtime 0 (not solved, "
                                "by label: a 1) are left out."),
            std::string::npos)
      << markdown(text);
}

TEST(BatchReport, UnterminatedPartialLastLineIsSkipped) {
  const std::string good = jsonl({header(2, {"a"}, false), line(0, "a", "converged", 0.01)});
  const std::string partial = line(1, "a", "converged", 0.01).dump().substr(0, 30);
  const json s = summarise(good + "\r\n" + partial);
  EXPECT_EQ(s["truncated_last_line"], 4);
  EXPECT_EQ(s["pairs_found"], 1);
  EXPECT_NE(
      markdown(good + partial).find("the unterminated last line 3 is not JSON and was skipped"),
      std::string::npos);
  // Terminated, the same line is an error.
  EXPECT_EQ(error_of(good + partial + "\n").rfind("src.jsonl:3: not JSON", 0), 0u);
}

TEST(BatchReport, EveryValidationErrorNamesTheLine) {
  const json head = header(3, {"a", "b"}, true);
  const json ok = line(0, "a", "converged", 0.01, true);
  const auto with = [&ok](const char* key, json value) {
    json l = ok;
    l[key] = std::move(value);
    return l;
  };
  const auto without = [&ok](const char* key) {
    json l = ok;
    l.erase(key);
    return l;
  };
  const auto header_with = [&head](const char* key, json value) {
    json h = head;
    h["batch"][key] = std::move(value);
    return h;
  };
  const auto header_without = [&head](const char* key) {
    json h = head;
    h["batch"].erase(key);
    return h;
  };
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"", "src.jsonl:1: missing header: the file is empty"},
      {"\n\n", "src.jsonl:2: missing header"},
      {jsonl({ok}), "src.jsonl:1: missing header: the first line must be {\"batch\": {...}}"},
      {"[1, 2]\n", "src.jsonl:1: missing header"},
      {"{\"batch\": \n", "src.jsonl:1: not JSON"},
      {jsonl({head, ok}) + "{\"problem\": 1,,}\n", "src.jsonl:3: not JSON"},
      {jsonl({head, ok, json::array({1, 2})}), "src.jsonl:3: wrong type: expected a JSON object"},
      {jsonl({head, ok, head}), "src.jsonl:3: a second header"},
      {jsonl({head, without("label")}), "src.jsonl:2: missing field \"label\""},
      {jsonl({head, without("problem")}), "src.jsonl:2: missing field \"problem\""},
      {jsonl({head, without("status")}), "src.jsonl:2: missing field \"status\""},
      {jsonl({head, without("runtime_s")}), "src.jsonl:2: missing field \"runtime_s\""},
      {jsonl({head, without("closed_form")}), "src.jsonl:2: missing field \"closed_form\""},
      {jsonl({head, with("problem", "0")}),
       "src.jsonl:2: field \"problem\" has the wrong type: expected an integer, got string"},
      {jsonl({head, with("problem", 0.5)}), "src.jsonl:2: field \"problem\" has the wrong type"},
      {jsonl({head, with("label", 7)}), "src.jsonl:2: field \"label\" has the wrong type"},
      {jsonl({head, with("runtime_s", "fast")}), "src.jsonl:2: field \"runtime_s\" has the wrong"},
      {jsonl({head, with("auto_attempt", 1.5)}), "src.jsonl:2: field \"auto_attempt\" has the"},
      {jsonl({head, with("iterations", 1.5)}), "src.jsonl:2: field \"iterations\" has the wrong"},
      {jsonl({head, with("q_start", {1, "x"})}), "src.jsonl:2: field \"q_start\" has the wrong"},
      {jsonl({head, with("measures", {{"length", "long"}})}),
       "src.jsonl:2: field \"measures.length\" has the wrong type"},
      {jsonl({head, with("measures", json::array())}), "src.jsonl:2: field \"measures\" has"},
      {jsonl({head, with("closed_form", nullptr)}),
       "src.jsonl:2: field \"closed_form\" has the wrong type: expected a boolean"},
      {jsonl({header_with("closed_form_applies", false), with("closed_form", false)}),
       "src.jsonl:2: field \"closed_form\" has the wrong type: expected null"},
      {jsonl({head, ok, with("label", "c|\n")}), "src.jsonl:3: unknown label \"c\\|\\n\""},
      {jsonl({head, ok, with("problem", 3)}), "src.jsonl:3: problem id 3 out of range 0..2"},
      {jsonl({head, ok, with("problem", -1)}), "src.jsonl:3: problem id -1 out of range 0..2"},
      {jsonl({head, ok, with("label", "b"), ok}),
       "src.jsonl:4: duplicate problem 0 × label \"a\" (first on line 2)"},
      {jsonl({header_without("problems")}), "src.jsonl:1: missing field \"batch.problems\""},
      {jsonl({header_without("runs")}), "src.jsonl:1: missing field \"batch.runs\""},
      {jsonl({header_without("name")}), "src.jsonl:1: missing field \"batch.name\""},
      {jsonl({header_without("closed_form_applies")}),
       "src.jsonl:1: missing field \"batch.closed_form_applies\""},
      {jsonl({header_with("problems", "3")}),
       "src.jsonl:1: field \"batch.problems\" has the wrong"},
      {jsonl({header_with("problems", -2)}), "src.jsonl:1: field \"batch.problems\" is negative"},
      {jsonl({header_with("runs", {"a", 1})}), "src.jsonl:1: field \"batch.runs\" has the wrong"},
      {jsonl({header_with("runs", {"a", "a"})}), "src.jsonl:1: field \"batch.runs\" names \"a\""},
      {jsonl({header_with("closed_form_applies", 1)}),
       "src.jsonl:1: field \"batch.closed_form_applies\" has the wrong type"},
      {jsonl({header_with("code_version", 3)}), "src.jsonl:1: field \"batch.code_version\" has"},
      {jsonl({header_with("machine", 3)}), "src.jsonl:1: field \"batch.machine\" has the wrong"},
      {jsonl({json({{"batch", 1}})}), "src.jsonl:1: field \"batch\" has the wrong type"},
      // Blank lines count: the error is on the file's fifth line.
      {jsonl({head}) + "\n  \n" + jsonl({ok}) + jsonl({ok}), "src.jsonl:5: duplicate"},
  };
  for (const Case& c : cases) {
    const std::string message = error_of(c.text);
    EXPECT_EQ(message.rfind(c.expected, 0), 0u) << "input:\n" << c.text << "\nmessage: " << message;
  }
  // The valid lines these were made from are accepted.
  EXPECT_EQ(error_of(jsonl({head, ok, with("label", "b"), with("problem", 2)})), "");
}

}  // namespace
}  // namespace geo
