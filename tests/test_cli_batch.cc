// End-to-end tests of `geodesic batch` and of `geodesic report` on its files, run as a user
// would: bad input (exit 2, one error line, nothing written), the JSON Lines contract, a batch
// killed mid-way and resumed (nothing lost, nothing repeated), threads and MPI ranks giving the
// same lines as one thread.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli_test_support.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using geo::cli_test::CliRun;
using geo::cli_test::file_names;
using geo::cli_test::read_text;
using geo::cli_test::run_geodesic;
using geo::cli_test::shell_quote;
using geo::cli_test::TempDir;
using geo::cli_test::write_text;

/// A temporary folder: `work` holds configs and results, the captured streams go beside it.
class Box {
 public:
  Box() : dir_("geo_batch_test") { fs::create_directories(work()); }
  fs::path work() const { return dir_.path() / "work"; }
  fs::path write(const std::string& name, const std::string& text) const {
    write_text(work() / name, text);
    return work() / name;
  }
  /// `prefix` goes before the binary (mpirun ...).
  CliRun run(const std::vector<std::string>& args, const std::string& prefix = "") const {
    return run_geodesic(args, dir_.path(), prefix);
  }
  std::vector<std::string> files() const { return file_names(work()); }

 private:
  TempDir dir_;
};

/// A small batch of the paper arm: `count` random pairs, two runs.
json paper_batch(int count) {
  json c = json::parse(R"({
    "name": "paper_batch_test",
    "robot": {"model": "paper_mobile_3r", "d": 0.0, "h": 0.0},
    "metric": {"type": "arc_length"},
    "problems": {"random": {"count": 1, "seed": 3}},
    "samples": 11,
    "runs": [
      {"label": "rk4", "bvp": {"type": "shooting", "tol": 1e-10},
       "integrator": {"type": "rk4", "steps": 100}},
      {"label": "task-line", "bvp": {"type": "shooting", "tol": 1e-10, "initial_guess": "task_line"},
       "integrator": {"type": "rk4", "steps": 100}}
    ]})");
  c["problems"]["random"]["count"] = count;
  return c;
}

std::vector<json> read_lines(const fs::path& path) {
  std::vector<json> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  return lines;
}

/// The lines of a batch file without what differs between runs (times, the header's date),
/// keyed by problem and label.
std::map<std::pair<int, std::string>, json> comparable(const std::vector<json>& lines) {
  std::map<std::pair<int, std::string>, json> out;
  for (size_t i = 1; i < lines.size(); ++i) {
    json l = lines[i];
    l.erase("runtime_s");
    out[{l["problem"].get<int>(), l["label"].get<std::string>()}] = l;
  }
  return out;
}

void expect_one_error_line(const CliRun& r, const std::string& expected) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.err.starts_with("error: ")) << r.err;
  EXPECT_NE(r.err.find(expected), std::string::npos)
      << "expected \"" << expected << "\" in " << r.err;
}

struct BadBatch {
  std::string name;
  std::function<void(json&)> mutate;
  std::string expected;
  std::vector<std::string> extra_args = {};
  std::string problems_file = "";  // written as pairs.jsonl when set
};

void PrintTo(const BadBatch& c, std::ostream* os) { *os << c.name; }

class RejectsBadBatch : public ::testing::TestWithParam<BadBatch> {};

TEST_P(RejectsBadBatch, ExitsTwoWithOneErrorLineAndWritesNothing) {
  const BadBatch& c = GetParam();
  Box box;
  json config = paper_batch(3);
  c.mutate(config);
  const fs::path path = box.write("batch.json", config.dump(1));
  if (!c.problems_file.empty()) box.write("pairs.jsonl", c.problems_file);
  std::vector<std::string> args = {"batch", path.string(), "--out",
                                   (box.work() / "out.jsonl").string(), "--quiet"};
  args.insert(args.end(), c.extra_args.begin(), c.extra_args.end());
  const CliRun r = box.run(args);
  expect_one_error_line(r, c.expected);
  EXPECT_FALSE(fs::exists(box.work() / "out.jsonl"));
}

const std::string kPair = R"({"start": [0.1, 0.5, 0.8], "goal": [0.2, 0.6, 0.9]})";

INSTANTIATE_TEST_SUITE_P(
    Batch, RejectsBadBatch,
    ::testing::Values(
        BadBatch{"count_zero", [](json& c) { c["problems"]["random"]["count"] = 0; },
                 "problems.random.count: expected an integer in [1, 1000000], got 0"},
        BadBatch{"count_huge", [](json& c) { c["problems"]["random"]["count"] = 1e12; },
                 "problems.random.count: expected an integer"},
        BadBatch{"count_negative", [](json& c) { c["problems"]["random"]["count"] = -5; },
                 "problems.random.count: expected an integer in [1, 1000000], got -5"},
        BadBatch{"problems_and_start",
                 [](json& c) {
                   c["start"] = {{"joints", {0.1, 0.5, 0.8}}};
                 },
                 "start: a batch takes its endpoints from problems"},
        BadBatch{"no_problems", [](json& c) { c.erase("problems"); }, "problems: required"},
        BadBatch{"random_and_file", [](json& c) { c["problems"]["file"] = "pairs.jsonl"; },
                 "problems: expected one of random or file"},
        BadBatch{
            "box_outside_limits",
            [](json& c) {
              c["robot"]["lower"] = {-1, -1, -1};
              c["robot"]["upper"] = {1, 1, 1};
              c["problems"]["random"]["within"] = {{"lower", {-2, -1, -1}}, {"upper", {1, 1, 1}}};
            },
            "problems.random.within: joint 0: [-2, 1] is not inside the joint limits"},
        BadBatch{"min_distance_too_far",
                 [](json& c) { c["problems"]["random"]["min_distance"] = 7.0; },
                 "problems.random.min_distance: no pair in the box is that far apart"},
        BadBatch{"missing_problems_file",
                 [](json& c) {
                   c["problems"] = {{"file", "none.jsonl"}};
                 },
                 "problems.file: "},
        BadBatch{"problems_file_bad_json_names_the_line",
                 [](json& c) {
                   c["problems"] = {{"file", "pairs.jsonl"}};
                 },
                 "pairs.jsonl:3: not JSON",
                 {},
                 kPair + "\n" + kPair + "\n{\"start\": [0.1,\n"},
        BadBatch{"problems_file_short_vector_names_the_line",
                 [](json& c) {
                   c["problems"] = {{"file", "pairs.jsonl"}};
                 },
                 "pairs.jsonl:2: start: expected 3 values, got 2",
                 {},
                 kPair + "\n{\"start\": [0.1, 0.2], \"goal\": [0.2, 0.6, 0.9]}\n"},
        BadBatch{"problems_file_singular_endpoint_names_the_line",
                 [](json& c) {
                   c["problems"] = {{"file", "pairs.jsonl"}};
                 },
                 "pairs.jsonl:1: goal: the arc_length metric is singular",
                 {},
                 "{\"start\": [0.1, 0.5, 0.8], \"goal\": [0.2, 0.6, 0.0]}\n"},
        BadBatch{"via_points",
                 [](json& c) {
                   c["via"] = json::array({{{"joints", {0.1, 0.5, 0.8}}}});
                 },
                 "via: a batch plans point-to-point problems"},
        BadBatch{"jobs_zero",
                 [](json&) {},
                 "--jobs: expected a positive number of threads, got 0",
                 {"--jobs", "0"}},
        BadBatch{
            "jobs_negative", [](json&) {}, "--jobs: expected a positive number", {"--jobs", "-3"}},
        BadBatch{"jobs_huge", [](json&) {}, "--jobs: at most 256", {"--jobs", "100000"}},
        BadBatch{"unknown_field", [](json& c) { c["problems"]["random"]["sead"] = 1; },
                 "problems.random.sead: unknown field"}),
    [](const ::testing::TestParamInfo<BadBatch>& test) { return test.param.name; });

TEST(CliBatch, WritesOneLinePerProblemAndRunAndClassifiesEveryPair) {
  Box box;
  // Seed 3's first pairs with a closed form are problems 44, 47, 50 and 52.
  const fs::path config = box.write("batch.json", paper_batch(60).dump());
  const fs::path out = box.work() / "out.jsonl";
  const CliRun r = box.run({"batch", config.string(), "--out", out.string(), "--jobs", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("120/120 done"), std::string::npos) << r.err;
  const std::vector<json> lines = read_lines(out);
  ASSERT_EQ(lines.size(), 121u);
  const json& header = lines[0]["batch"];
  EXPECT_EQ(header["problems"], 60);
  EXPECT_EQ(header["runs"], json::array({"rk4", "task-line"}));
  EXPECT_TRUE(header["closed_form_applies"].get<bool>());
  EXPECT_FALSE(header["code_version"].get<std::string>().empty());
  EXPECT_FALSE(header["machine"].get<std::string>().empty());
  EXPECT_EQ(comparable(lines).size(), 120u);  // every problem × run once
  int with = 0, without = 0;
  for (size_t i = 1; i < lines.size(); ++i) {
    const json& l = lines[i];
    ASSERT_TRUE(l["closed_form"].is_boolean()) << l.dump();
    if (!l["closed_form"].get<bool>()) {
      // No smooth geodesic: never "converged", and the reason is given.
      ++without;
      EXPECT_EQ(l["status"], "no_geodesic") << l.dump();
      EXPECT_NE(l["message"].get<std::string>().find("no smooth geodesic"), std::string::npos);
      continue;
    }
    ++with;
    ASSERT_NE(l["status"], "no_geodesic");
    if (l["status"] == "converged") {
      // Converged means the closed form, to the integrator's accuracy.
      EXPECT_LT(l["measures"]["reference_error"].get<double>(), 1e-5) << l.dump();
    }
    EXPECT_NEAR(
        l["joint_distance"].get<double>(),
        [&] {
          double d = 0;
          for (int j = 0; j < 3; ++j)
            d = std::max(d, std::abs(l["q_goal"][j].get<double>() - l["q_start"][j].get<double>()));
          return d;
        }(),
        1e-15);
  }
  EXPECT_GT(with, 0);
  EXPECT_GT(without, 0);
  // The same config again into the same file is refused: --resume or another file.
  const CliRun again = box.run({"batch", config.string(), "--out", out.string()});
  expect_one_error_line(again, "exists: give --resume");
}

TEST(CliBatch, ThreadsGiveTheSameLinesAsOneThread) {
  Box box;
  const fs::path config = box.write("batch.json", paper_batch(30).dump());
  ASSERT_EQ(box.run({"batch", config.string(), "--out", (box.work() / "one.jsonl").string(), "-q",
                     "--jobs", "1"})
                .exit_code,
            0);
  ASSERT_EQ(box.run({"batch", config.string(), "--out", (box.work() / "two.jsonl").string(), "-q",
                     "--jobs", "2"})
                .exit_code,
            0);
  EXPECT_EQ(comparable(read_lines(box.work() / "one.jsonl")),
            comparable(read_lines(box.work() / "two.jsonl")));
}

TEST(CliBatch, KilledAndResumedLosesAndRepeatsNothing) {
  Box box;
  json c = paper_batch(400);
  c["runs"][0]["integrator"]["steps"] = 2000;  // slow enough to be killed mid-way
  const fs::path config = box.write("batch.json", c.dump());
  const fs::path out = box.work() / "out.jsonl";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl(GEODESIC_BIN, GEODESIC_BIN, "batch", config.c_str(), "--out", out.c_str(), "-q",
            "--jobs", "2", static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  // Kill it once some lines are written.
  for (int i = 0; i < 600; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!fs::exists(out)) continue;
    const std::string text = read_text(out);
    if (std::count(text.begin(), text.end(), '\n') > 20) break;
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the batch finished before it was killed";
  // A write cut short: a partial last line.
  { std::ofstream(out, std::ios::app) << R"({"problem": 7, "label": "rk)"; }
  const std::vector<json> before = [&] {
    std::vector<json> lines;
    std::ifstream in(out);
    for (std::string line; std::getline(in, line);) {
      if (!in.eof()) lines.push_back(json::parse(line));
    }
    return lines;
  }();
  ASSERT_GT(before.size(), 1u);
  ASSERT_LT(before.size(), 801u);
  const CliRun r = box.run({"batch", config.string(), "--out", out.string(), "--resume", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<json> after = read_lines(out);
  ASSERT_EQ(after.size(), 801u);
  const auto all = comparable(after);
  EXPECT_EQ(all.size(), 800u);  // each problem × run exactly once
  // The lines written before the kill are kept as they were.
  for (size_t i = 0; i < before.size(); ++i) EXPECT_EQ(after[i], before[i]);
  // Resumed against another config: refused.
  c["problems"]["random"]["seed"] = 4;
  const fs::path other = box.write("other.json", c.dump());
  const CliRun refused =
      box.run({"batch", other.string(), "--out", out.string(), "--resume", "-q"});
  expect_one_error_line(refused, "written for another config");
  EXPECT_EQ(read_lines(out).size(), 801u);
}

TEST(CliBatch, ReportSummarisesTheFile) {
  Box box;
  const fs::path config = box.write("batch.json", paper_batch(20).dump());
  const fs::path out = box.work() / "out.jsonl";
  ASSERT_EQ(box.run({"batch", config.string(), "--out", out.string(), "-q"}).exit_code, 0);
  const fs::path md = box.work() / "report.md";
  const CliRun r = box.run({"report", out.string(), "--out", md.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = read_text(md);
  EXPECT_NE(text.find("paper_batch_test"), std::string::npos) << text;
  EXPECT_NE(text.find("task-line"), std::string::npos) << text;
  // A damaged line is named.
  std::string damaged = read_text(out);
  damaged.insert(damaged.find('\n') + 1, "{not json\n");
  const fs::path bad = box.write("bad.jsonl", damaged);
  const CliRun refused = box.run({"report", bad.string()});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("bad.jsonl:2"), std::string::npos) << refused.err;
}

#ifdef GEO_TEST_MPIRUN
/// mpiexec under a time limit: a hang fails the test (timeout's exit status 124) instead of
/// stalling CI. Under the sanitizers (ASAN_OPTIONS set, scripts/hardening_env.sh) the ranks unwind
/// every allocation in full: OpenMPI keeps what MPI_Init allocated past MPI_Finalize, partly
/// through plug-ins it has unloaded by exit, and only a full stack names the OpenMPI library that
/// fuzz/lsan.supp suppresses (the fast unwinder stops at the unloaded plug-in's frame).
std::string mpiexec() {
  const char* options = std::getenv("ASAN_OPTIONS");
  const std::string asan =
      options == nullptr
          ? ""
          : "env ASAN_OPTIONS=" + shell_quote(std::string(options) + ":fast_unwind_on_malloc=0") +
                " ";
  return "timeout --kill-after=10 600 " + asan + std::string(GEO_TEST_MPIRUN) +
         " --oversubscribe --allow-run-as-root ";
}

/// The command before the binary for rank 1 of a two-rank job (OpenMPI's MPMD form, `A : B`):
/// rank 0 runs `rank0_args` in `rank0_dir`, rank 1 what run_geodesic appends, in `rank1_dir`.
std::string two_programs(const std::vector<std::string>& rank0_args, const fs::path& rank0_dir,
                         const fs::path& rank1_dir) {
  std::string command =
      mpiexec() + "-n 1 -wdir " + shell_quote(rank0_dir.string()) + " " + shell_quote(GEODESIC_BIN);
  for (const std::string& a : rank0_args) command.append(" ").append(shell_quote(a));
  return command + " : -n 1 -wdir " + shell_quote(rank1_dir.string()) + " ";
}

TEST(CliBatch, MpiRanksGiveTheSameLinesAsOneProcess) {
  Box box;
  const fs::path config = box.write("batch.json", paper_batch(24).dump());
  ASSERT_EQ(box.run({"batch", config.string(), "--out", (box.work() / "one.jsonl").string(), "-q",
                     "--jobs", "1"})
                .exit_code,
            0);
  const CliRun r = box.run(
      {"batch", config.string(), "--out", (box.work() / "mpi.jsonl").string(), "--jobs", "1"},
      mpiexec() + "-n 2 ");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("on 2 process(es)"), std::string::npos) << r.err;
  EXPECT_EQ(comparable(read_lines(box.work() / "one.jsonl")),
            comparable(read_lines(box.work() / "mpi.jsonl")));
}

// A rank slower to start than rank 0 once found rank 0's new output file already there, stopped
// with "--out: ... exists" before the run, and left rank 0 waiting for its lines for ever. Rank 1
// is given an --out that exists here, as it would have seen: rank 0 alone decides about the file.
TEST(CliBatch, MpiOnlyRankZeroDecidesAboutTheOutputFile) {
  Box box;
  const fs::path config = box.write("batch.json", paper_batch(6).dump());
  const fs::path taken = box.write("taken.jsonl", "{}\n");
  const fs::path out = box.work() / "mpi.jsonl";
  const std::vector<std::string> args = {"batch", config.string(), "--jobs", "1", "--out"};
  std::vector<std::string> rank0 = args, rank1 = args;
  rank0.push_back(out.string());
  rank1.push_back(taken.string());
  const CliRun r = box.run(rank1, two_programs(rank0, box.work(), box.work()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(comparable(read_lines(out)).size(), 12u);  // 6 problems x 2 runs
  EXPECT_EQ(read_text(taken), "{}\n");
}

// A config whose problem file rank 1 cannot read (its working folder holds none): every rank
// stops before the run, rank 1 says why, and no output is written.
TEST(CliBatch, MpiAConfigOnlyRankZeroCanLoadStopsEveryRank) {
  Box box;
  json c = paper_batch(1);
  c["problems"] = {{"file", "pairs.jsonl"}};
  box.write("batch.json", c.dump());
  box.write("pairs.jsonl", "{\"start\": [0.1, 0.5, 0.8], \"goal\": [0.2, 0.6, 0.9]}\n");
  const fs::path elsewhere = box.work() / "elsewhere";
  fs::create_directories(elsewhere);
  const std::vector<std::string> args = {"batch", "batch.json", "--out", "mpi.jsonl"};
  const CliRun r = box.run(args, two_programs(args, box.work(), elsewhere));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("error: rank 1: problems.file: "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(box.work() / "mpi.jsonl"));
  EXPECT_FALSE(fs::exists(elsewhere / "mpi.jsonl"));
}
#endif

}  // namespace
