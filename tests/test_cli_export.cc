// End-to-end tests of `geodesic export RESULT --run LABEL --csv FILE` (experiments/export.h): the
// CSV holds the run's t, q, q̇, q̈ as the result file has them, to the last bit; invalid input
// exits 2 with one stderr line `error: ...` and writes nothing.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli_test_support.h"

namespace {

namespace fs = std::filesystem;
using geo::cli_test::CliRun;
using geo::cli_test::file_names;
using geo::cli_test::read_text;
using geo::cli_test::run_geodesic;
using geo::cli_test::TempDir;
using geo::cli_test::write_text;
using nlohmann::json;

constexpr int kExitOk = 0;
constexpr int kExitInvalid = 2;

/// A temporary folder with a result of the paper's line (RK4 shooting and collocation, 21
/// samples), made once for the suite: `work` holds what the tests write, `io` the captured
/// streams.
class ExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    temp_ = new TempDir("geo_export_test");
    fs::create_directories(dir() / "io");
    json config =
        json::parse(read_text(fs::path(SOURCE_DIR) / "experiments/configs/paper_3r.json"));
    config["samples"] = 21;
    config["runs"] = json::array({config["runs"][0], config["runs"][3]});
    for (json& run : config["runs"]) run["repeat"] = 1;
    write_text(dir() / "config.json", config.dump());
    const CliRun r = run({"run", (dir() / "config.json").string(), "--out",
                          (dir() / "result.json").string(), "--quiet"});
    ASSERT_EQ(r.exit_code, kExitOk) << r.err;
    result_ = new json(json::parse(read_text(dir() / "result.json")));
  }
  static void TearDownTestSuite() {
    delete temp_;
    delete result_;
  }
  void SetUp() override {
    ASSERT_NE(result_, nullptr) << "geodesic run of the paper's line failed";
    work_ = dir() / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(work_);
  }

  static const fs::path& dir() { return temp_->path(); }
  static CliRun run(const std::vector<std::string>& args) {
    return run_geodesic(args, dir() / "io");
  }

  static std::string result_path() { return (dir() / "result.json").string(); }
  std::vector<std::string> work_files() const { return file_names(work_); }

  /// Exit 2, one line "error: ..." holding `expected`, nothing on stdout or in work.
  void expect_refused(const CliRun& r, const std::string& expected) const {
    EXPECT_EQ(r.exit_code, kExitInvalid) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.err.starts_with("error: ")) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_TRUE(work_files().empty());
  }

  static TempDir* temp_;
  static json* result_;
  fs::path work_;
};

TempDir* ExportTest::temp_ = nullptr;
json* ExportTest::result_ = nullptr;

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) fields.push_back(cell);
    rows.push_back(fields);
  }
  return rows;
}

TEST_F(ExportTest, CsvRoundTripsTheResultExactly) {
  for (size_t index = 0; index < 2; ++index) {
    const json& run_doc = (*result_)["runs"][index];
    const std::string label = run_doc["label"];
    const fs::path csv = work_ / (label + ".csv");
    const CliRun r = run({"export", result_path(), "--run", label, "--csv", csv.string()});
    ASSERT_EQ(r.exit_code, kExitOk) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    const std::string text = read_text(csv);
    ASSERT_TRUE(text.ends_with("\n"));
    const auto rows = parse_csv(text);
    const json& tr = run_doc["trajectory"];
    const size_t samples = tr["t"].size();
    ASSERT_EQ(samples, 21u);
    ASSERT_EQ(rows.size(), samples + 1);
    EXPECT_EQ(rows[0], (std::vector<std::string>{"t", "q_theta1", "q_theta2", "q_theta3",
                                                 "qd_theta1", "qd_theta2", "qd_theta3",
                                                 "qdd_theta1", "qdd_theta2", "qdd_theta3"}));
    for (size_t i = 0; i < samples; ++i) {
      const auto& row = rows[i + 1];
      ASSERT_EQ(row.size(), 10u) << "line " << i + 2;
      std::vector<double> expected = {tr["t"][i].get<double>()};
      for (const char* key : {"q", "qd", "qdd"}) {
        for (const json& v : tr[key][i]) expected.push_back(v.get<double>());
      }
      for (size_t c = 0; c < row.size(); ++c) {
        char* end = nullptr;
        const double value = std::strtod(row[c].c_str(), &end);
        EXPECT_EQ(*end, '\0') << row[c];
        // Bitwise: %.17g reads back as the same double.
        EXPECT_EQ(value, expected[c]) << "line " << i + 2 << ", column " << c;
      }
    }
    // The first sample is q_start itself; the last is q_goal to the boundary tolerance.
    EXPECT_EQ(std::strtod(rows[1][1].c_str(), nullptr), (*result_)["q_start"][0].get<double>());
    EXPECT_NEAR(std::strtod(rows[samples][3].c_str(), nullptr),
                (*result_)["q_goal"][2].get<double>(), 1e-12);
  }
  // No temporary file is left beside the two CSVs.
  EXPECT_EQ(work_files(), (std::vector<std::string>{"collocation-hs-50.csv", "rk4-shooting.csv"}));
}

TEST_F(ExportTest, DashWritesToStandardOutput) {
  const fs::path csv = work_ / "file.csv";
  ASSERT_EQ(
      run({"export", result_path(), "--run", "rk4-shooting", "--csv", csv.string()}).exit_code,
      kExitOk);
  const CliRun r = run({"export", result_path(), "--run", "rk4-shooting", "--csv", "-"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.err;
  EXPECT_EQ(r.out, read_text(csv));
}

TEST_F(ExportTest, UnknownRunListsTheLabels) {
  const CliRun r =
      run({"export", result_path(), "--run", "nope", "--csv", (work_ / "x.csv").string()});
  expect_refused(r, "--run: no run \"nope\"; the runs are \"rk4-shooting\", \"collocation-hs-50\"");
}

TEST_F(ExportTest, RunWithoutTrajectoryIsRefused) {
  json doc = *result_;
  doc["runs"][1]["trajectory"] = nullptr;
  doc["runs"][1]["status"] = "max_iterations";
  const fs::path bad = dir() / "no_trajectory.json";
  write_text(bad, doc.dump());
  const CliRun r = run(
      {"export", bad.string(), "--run", "collocation-hs-50", "--csv", (work_ / "x.csv").string()});
  expect_refused(r, "run \"collocation-hs-50\" has no trajectory (status max_iterations)");
}

TEST_F(ExportTest, MalformedTrajectoryIsRefused) {
  json doc = *result_;
  doc["runs"][0]["trajectory"]["qd"].erase(3);
  const fs::path bad = dir() / "short_qd.json";
  write_text(bad, doc.dump());
  const CliRun r =
      run({"export", bad.string(), "--run", "rk4-shooting", "--csv", (work_ / "x.csv").string()});
  expect_refused(r, "runs[0].trajectory.qd: expected 21 rows (one per t), got 20");
}

TEST_F(ExportTest, BadFilesAreRefused) {
  const fs::path csv = work_ / "x.csv";
  expect_refused(
      run({"export", (dir() / "missing.json").string(), "--run", "a", "--csv", csv.string()}),
      "missing.json: cannot open the result file");
  const fs::path text = dir() / "not_json.json";
  write_text(text, "{\"runs\": [");
  expect_refused(run({"export", text.string(), "--run", "a", "--csv", csv.string()}),
                 "not_json.json: not JSON");
  const fs::path other = dir() / "not_result.json";
  write_text(other, "{\"name\": \"x\"}");
  expect_refused(run({"export", other.string(), "--run", "a", "--csv", csv.string()}),
                 "not_result.json: not a geodesic result: no runs");
  const CliRun r = run({"export", result_path(), "--run", "rk4-shooting"});
  expect_refused(r, "--csv is required");
}

TEST_F(ExportTest, AFailedExportLeavesAnExistingFileAlone) {
  const fs::path csv = work_ / "keep.csv";
  write_text(csv, "old\n");
  const CliRun r = run({"export", result_path(), "--run", "nope", "--csv", csv.string()});
  EXPECT_EQ(r.exit_code, kExitInvalid);
  EXPECT_EQ(read_text(csv), "old\n");
  EXPECT_EQ(work_files(), std::vector<std::string>{"keep.csv"});
}

}  // namespace
