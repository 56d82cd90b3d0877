// The fuzzers' findings, kept (docs/hardening.md): every input under fuzz/regressions/ that once
// crashed a fuzz target (or tripped a sanitizer) is replayed through the same entry point
// (fuzz/harness.h), in every build, and must end as the documented outcome: loaded, or refused
// with the documented exception. The sanitizer build (scripts/sanitize.sh) replays them under
// ASan and UBSan as well.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz/harness.h"

namespace geo {
namespace {

namespace fs = std::filesystem;

/// The files of fuzz/regressions/<kind>/, sorted.
std::vector<fs::path> regression_inputs(const std::string& kind) {
  std::vector<fs::path> out;
  const fs::path dir = fs::path(GEO_FUZZ_DIR) / "regressions" / kind;
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::uint8_t> bytes_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(FuzzRegressions, EveryConfigInputIsLoadedOrRefusedWithAConfigError) {
  for (const fs::path& path : regression_inputs("config")) {
    const std::vector<std::uint8_t> data = bytes_of(path);
    EXPECT_NO_THROW(fuzz::load_config_bytes(data.data(), data.size())) << path;
  }
}

TEST(FuzzRegressions, EveryReportInputIsReportedOrRefusedWithInvalidArgument) {
  for (const fs::path& path : regression_inputs("report")) {
    const std::vector<std::uint8_t> data = bytes_of(path);
    EXPECT_NO_THROW(fuzz::report_bytes(data.data(), data.size())) << path;
  }
}

// fuzz/regressions/report/header_pairs_overflow.jsonl: the cap on problems × runs was checked by
// multiplying, which wraps: 2^62 problems × 4 runs passed as 0 pairs, and the reader then asked
// for 2^62 bytes (std::bad_alloc out of `geodesic report`, or an ASan abort), where the contract
// is std::invalid_argument naming the line.
TEST(FuzzRegressions, AHeaderWhoseProblemsTimesRunsOverflowsIsRefused) {
  for (const char* problems : {"4611686018427387904", "4611686018427387903", "25000001"}) {
    std::istringstream in(std::string(R"({"batch":{"name":"x","problems":)") + problems +
                          R"(,"runs":["a","b","c","d"],"closed_form_applies":true}})" + "\n");
    try {
      (void)batch_summary(in, "f.jsonl");
      ADD_FAILURE() << problems << " problems × 4 runs accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("f.jsonl:1: batch.problems × runs exceeds 100000000"),
                std::string::npos)
          << e.what();
    }
  }
  // Under the cap: read (every pair missing).
  std::istringstream in(R"({"batch":{"name":"x","problems":3,"runs":["a","b","c","d"],)"
                        R"("closed_form_applies":false}})"
                        "\n");
  const nlohmann::json summary = batch_summary(in, "f.jsonl");
  EXPECT_EQ(summary["pairs_expected"].get<int64_t>(), 12);
  EXPECT_EQ(summary["pairs_found"].get<int64_t>(), 0);
}

// fuzz/regressions/report/line_number_overflow.jsonl: a line holding a number no double holds
// (1e999) made nlohmann's parser throw out_of_range, which the reader did not catch: `geodesic
// report` ended in std::terminate instead of one error line naming the line.
TEST(FuzzRegressions, ALineWithANumberNoDoubleHoldsIsRefusedNamingTheLine) {
  std::istringstream in(R"({"batch":{"name":"x","problems":1,"runs":["a"],)"
                        R"("closed_form_applies":false}})"
                        "\n"
                        R"({"problem":0,"label":"a","status":"converged","runtime_s":1e999})"
                        "\n");
  try {
    (void)batch_summary(in, "f.jsonl");
    ADD_FAILURE() << "1e999 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("f.jsonl:2: a number overflows a double", 0), 0u)
        << e.what();
  }
}

/// The harness itself: the shipped configs load (all but the one refused on purpose), and a
/// seed result is reported, so that a replay that passes is not a harness that accepts nothing.
TEST(FuzzRegressions, TheHarnessLoadsTheShippedConfigsAndReportsASeedResult) {
  const fs::path configs = fs::path(GEO_FUZZ_DIR).parent_path() / "experiments" / "configs";
  int loaded = 0, refused = 0;
  for (const auto& entry : fs::directory_iterator(configs)) {
    if (entry.path().extension() != ".json") continue;
    const std::vector<std::uint8_t> data = bytes_of(entry.path());
    const std::string name = entry.path().stem().string();
    // Batch configs have `problems` in place of `start`/`goal`: load_experiment refuses them.
    const bool batch = name.ends_with("_batch");
    const fuzz::Outcome outcome = fuzz::load_config_bytes(data.data(), data.size());
    if (name == "paper_3r_as_written" || batch) {
      EXPECT_EQ(outcome, fuzz::Outcome::kRefused) << name;
      ++refused;
    } else {
      EXPECT_EQ(outcome, fuzz::Outcome::kAccepted) << name;
      ++loaded;
    }
  }
  EXPECT_GE(loaded, 10);
  EXPECT_GE(refused, 1);
  const std::vector<std::uint8_t> seed =
      bytes_of(fs::path(GEO_FUZZ_DIR) / "corpus" / "report" / "paper_3r.json");
  ASSERT_FALSE(seed.empty());
  EXPECT_EQ(fuzz::report_bytes(seed.data(), seed.size()), fuzz::Outcome::kAccepted);
  const std::string garbage = "{\"name\": 1}";
  EXPECT_EQ(
      fuzz::report_bytes(reinterpret_cast<const std::uint8_t*>(garbage.data()), garbage.size()),
      fuzz::Outcome::kRefused);
}

}  // namespace
}  // namespace geo
