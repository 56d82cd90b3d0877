// The failure battery (issue 10) at the command line: resources beyond their bounds, results that
// cannot be written (a missing or read-only folder, /dev/full), a process killed before or during
// its write, two runs writing one --out, and reports of labels that would inject Markdown.
//
// Contract (README "Bounds", "Running"): invalid input exits 2 with one line `error: <field>: ...`
// and writes nothing; a result that cannot be written exits 1 with one line saying why; SIGTERM,
// SIGINT or SIGHUP ends `geodesic run` with exit code 128 + the signal and leaves neither the
// result nor its temporary file `<out>.tmp.<pid>`; a result file is always one complete JSON
// document, whoever writes it.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli_test_support.h"

namespace {

namespace fs = std::filesystem;
using geo::cli_test::file_names;
using geo::cli_test::lines_of;
using geo::cli_test::read_text;
using geo::cli_test::TempDir;
using geo::cli_test::write_text;
using nlohmann::json;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitInvalid = 2;

/// A fresh directory, removed with everything in it.
class Scratch {
 public:
  Scratch() : dir_("geo_cli_failures") { fs::create_directories(work()); }
  /// Where configs and results go (checked for stray files); logs go beside it.
  fs::path work() const { return dir_.path() / "work"; }
  fs::path log(const std::string& name) const { return dir_.path() / name; }

  /// Names of the files in work(), sorted.
  std::vector<std::string> files() const { return file_names(work()); }

 private:
  TempDir dir_;
};

/// Starts the geodesic binary with `args`, its stdout and stderr into `log`.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv_text = {GEODESIC_BIN};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

/// The exit code of `pid`, or 128 + the signal that ended it.
int wait_for(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

struct Ran {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

Ran run(const Scratch& s, const std::vector<std::string>& args) {
  const fs::path log = s.log("run.log");
  Ran r;
  r.exit_code = wait_for(spawn(args, log));
  r.output = read_text(log);
  return r;
}

/// The paper case (d = h = 0, arc length, the IK of P1 and P2) with one RK4 shooting run of
/// `steps` steps, repeated `repeat` times, at `samples` samples.
json paper_config(int steps = 200, int repeat = 1, int samples = 21) {
  return {{"name", "failures"},
          {"robot", {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}}},
          {"metric", {{"type", "arc_length"}}},
          {"start", {{"joints", {0.036230, 0.509484, 0.787968}}}},
          {"goal", {{"joints", {0.207950, 0.566151, 0.895163}}}},
          {"samples", samples},
          {"runs", json::array({{{"label", "rk4"},
                                 {"repeat", repeat},
                                 {"bvp", {{"type", "shooting"}, {"tol", 1e-10}}},
                                 {"integrator", {{"type", "rk4"}, {"steps", steps}}}}})}};
}

fs::path write_config(const Scratch& s, const json& config, const std::string& name = "c.json") {
  const fs::path path = s.work() / name;
  write_text(path, config.dump(1));
  return path;
}

/// One line, starting "error: ", containing each of `says`.
void expect_one_error_line(const Ran& r, const std::vector<std::string>& says) {
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_TRUE(r.output.starts_with("error: ")) << r.output;
  for (const std::string& s : says) EXPECT_NE(r.output.find(s), std::string::npos) << r.output;
}

/// A written result: one JSON document (nlohmann::json::parse reads all of it or throws), with
/// neither NaN nor infinity spelled in it (JSON has neither; a writer that leaked one would make
/// the file unreadable to strict parsers).
json parse_result(const fs::path& path) {
  const std::string text = read_text(path);
  for (const char* word : {"NaN", "nan", "Infinity", "inf,"})
    EXPECT_EQ(text.find(word), std::string::npos) << word << " in " << path;
  return json::parse(text);
}

// ---------------------------------------------------------------------------------------------
// Bounds: the hostile fuzz's accepted runs of more than 20 s, now refused before anything runs.

struct Bounded {
  std::string name;
  std::string pointer;
  json value;
  std::string says;
};

void PrintTo(const Bounded& b, std::ostream* os) { *os << b.name; }

class RefusesBeyondTheBounds : public ::testing::TestWithParam<Bounded> {};

TEST_P(RefusesBeyondTheBounds, ExitsTwoNamingTheFieldAndWritesNothing) {
  const Scratch s;
  json config = paper_config();
  config[json::json_pointer(GetParam().pointer)] = GetParam().value;
  const fs::path path = write_config(s, config);
  const Ran r = run(s, {"run", path.string(), "--out", (s.work() / "out.json").string()});
  EXPECT_EQ(r.exit_code, kExitInvalid) << r.output;
  expect_one_error_line(r, {GetParam().says});
  EXPECT_EQ(s.files(), std::vector<std::string>{"c.json"});
}

std::vector<int> counting(int n) {
  std::vector<int> values(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) values[static_cast<size_t>(i)] = i + 1;
  return values;
}

INSTANTIATE_TEST_SUITE_P(
    Fuzz, RefusesBeyondTheBounds,
    ::testing::Values(
        Bounded{"steps_1e8", "/runs/0/integrator/steps", 100000000,
                "error: runs[0].integrator.steps: expected an integer in [1, 10000000], got "
                "100000000"},
        Bounded{"repeat_1e5", "/runs/0/repeat", 100000,
                "error: runs[0].repeat: expected an integer in [1, 1000], got 100000"},
        Bounded{"samples_1e6", "/samples", 1000000,
                "error: samples: expected an integer in [2, 100001], got 1000000"},
        Bounded{"sweep_of_2000", "/runs/0/sweep", json{{"integrator.steps", counting(2000)}},
                "error: runs[0].sweep.integrator.steps: expected at most 1000 values, got 2000"},
        Bounded{"cvode_max_steps_1e9", "/runs/0/integrator",
                json{{"type", "cvode"}, {"max_steps", 1000000000}},
                "error: runs[0].integrator.max_steps: expected an integer in [1, 10000000]"},
        Bounded{"rtol_1e_minus_300", "/runs/0/integrator",
                json{{"type", "cvode"}, {"rtol", 1e-300}},
                "error: runs[0].integrator.rtol: expected a number in [1e-15, 0.01], got 1e-300"},
        Bounded{"tol_1", "/runs/0/bvp/tol", 1.0,
                "error: runs[0].bvp.tol: expected a number in [1e-15, 0.01], got 1"}),
    [](const ::testing::TestParamInfo<Bounded>& param) { return param.param.name; });

TEST(CliBounds, CollocationNodesOfTheFuzzAreRefused) {
  // The fuzz's nodes 2·10⁴–10⁵: nodes are bounded by 20000 (the error estimate also solves a
  // grid of 2N − 1 nodes, and max_nodes is at most 40000).
  for (const int nodes : {20001, 100000}) {
    const Scratch s;
    json config = paper_config();
    config["runs"][0] = {{"label", "c"}, {"bvp", {{"type", "collocation"}, {"nodes", nodes}}}};
    const fs::path path = write_config(s, config);
    const Ran r = run(s, {"run", path.string(), "--out", (s.work() / "out.json").string()});
    EXPECT_EQ(r.exit_code, kExitInvalid) << r.output;
    expect_one_error_line(r, {"error: runs[0].bvp.nodes: expected an integer in [3, 20000]"});
    EXPECT_EQ(s.files(), std::vector<std::string>{"c.json"});
  }
}

// ---------------------------------------------------------------------------------------------
// Where the result cannot go.

TEST(CliWrite, DevFullExitsOneSayingTheDiskIsFull) {
  const Scratch s;
  const fs::path path = write_config(s, paper_config());
  const Ran r = run(s, {"run", path.string(), "--quiet", "--out", "/dev/full"});
  EXPECT_EQ(r.exit_code, kExitFailure) << r.output;
  expect_one_error_line(r, {"error: cannot write /dev/full: No space left on device"});
}

TEST(CliWrite, MissingFolderIsCreated) {
  const Scratch s;
  const fs::path path = write_config(s, paper_config());
  const fs::path out = s.work() / "new" / "deeper" / "out.json";
  const Ran r = run(s, {"run", path.string(), "--quiet", "--out", out.string()});
  EXPECT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_EQ(parse_result(out)["runs"][0]["status"], "converged");
  EXPECT_EQ(std::distance(fs::directory_iterator(out.parent_path()), fs::directory_iterator()), 1);
}

TEST(CliWrite, FolderNoOneCanWriteExitsOne) {
  const Scratch s;
  const fs::path path = write_config(s, paper_config());
  // /proc takes no new files, whoever asks (root included): a folder no one can write.
  const Ran r =
      run(s, {"run", path.string(), "--quiet", "--out", "/proc/geodesic_no_such/out.json"});
  EXPECT_EQ(r.exit_code, kExitFailure) << r.output;
  expect_one_error_line(r, {"error: cannot write /proc/geodesic_no_such/out.json.tmp."});
}

TEST(CliWrite, ReadOnlyFolderExitsOneAndLeavesNothing) {
  if (::geteuid() == 0) GTEST_SKIP() << "as root, a folder's mode does not stop a write";
  const Scratch s;
  const fs::path path = write_config(s, paper_config());
  const fs::path locked = s.work() / "locked";
  fs::create_directories(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  const Ran ro = run(s, {"run", path.string(), "--quiet", "--out", (locked / "out.json").string()});
  fs::permissions(locked, fs::perms::owner_all);
  EXPECT_EQ(ro.exit_code, kExitFailure) << ro.output;
  expect_one_error_line(ro, {"Permission denied"});
  EXPECT_TRUE(fs::is_empty(locked));
}

// ---------------------------------------------------------------------------------------------
// Interrupted writes.

/// Waits until `log` holds `text` (the run has started its work), at most `seconds`.
bool wait_for_text(const fs::path& log, const std::string& text, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (read_text(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(CliInterrupt, SigtermMidRunLeavesNeitherResultNorTemporaryFile) {
  const Scratch s;
  // 50 repeats of a 100 000-step RK4 shooting: seconds of work.
  const fs::path path = write_config(s, paper_config(100000, 50));
  for (const int sig : {SIGTERM, SIGINT}) {
    SCOPED_TRACE(sig);
    const fs::path log = s.log("interrupted.log");
    const pid_t pid = spawn({"run", path.string(), "--out", (s.work() / "out.json").string()}, log);
    ASSERT_TRUE(wait_for_text(log, "experiment failures: 1 run(s)", 30.0)) << read_text(log);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ::kill(pid, sig);
    EXPECT_EQ(wait_for(pid), 128 + sig) << read_text(log);
    EXPECT_EQ(s.files(), std::vector<std::string>{"c.json"});
  }
}

TEST(CliInterrupt, SigtermDuringTheWriteRemovesTheTemporaryFile) {
  // A result of ~40 MB (100001 samples), whose write takes tens of milliseconds: the signal is
  // sent the moment its temporary file appears (inotify). A run that finished its write first
  // must have left the whole result and nothing else; at least one of the tries must be caught
  // writing, and leave nothing.
  const Scratch s;
  const fs::path path = write_config(s, paper_config(200, 1, 100001));
  const fs::path out = s.work() / "out.json";
  int caught = 0;
  for (int attempt = 0; attempt < 4 && caught == 0; ++attempt) {
    fs::remove(out);
    const int watch = ::inotify_init1(IN_CLOEXEC);
    ASSERT_GE(watch, 0);
    ASSERT_GE(::inotify_add_watch(watch, s.work().c_str(), IN_CREATE), 0);
    const pid_t pid =
        spawn({"run", path.string(), "--quiet", "--out", out.string()}, s.log("write.log"));
    const std::string tmp = "out.json.tmp." + std::to_string(pid);
    alignas(inotify_event) char buffer[4096];
    bool seen = false;
    int exited = -1;  // the wait status, should the run end before its temporary file is seen
    while (!seen && exited < 0) {
      pollfd ready = {watch, POLLIN, 0};
      if (::poll(&ready, 1, 100) <= 0) {
        int status = 0;
        if (::waitpid(pid, &status, WNOHANG) == pid) exited = status;
        continue;
      }
      const ssize_t n = ::read(watch, buffer, sizeof buffer);
      if (n <= 0) break;
      for (ssize_t at = 0; at < n;) {
        const auto* event = reinterpret_cast<const inotify_event*>(buffer + at);
        if (event->len > 0 && tmp == event->name) seen = true;
        at += static_cast<ssize_t>(sizeof(inotify_event) + event->len);
      }
    }
    ::close(watch);
    ASSERT_TRUE(seen) << "the run ended (wait status " << exited
                      << ") without a temporary file: " << read_text(s.log("write.log"));
    ::kill(pid, SIGTERM);
    const int code = wait_for(pid);
    if (code == 128 + SIGTERM && !fs::exists(out)) {
      ++caught;  // killed writing: nothing left
      EXPECT_EQ(s.files(), std::vector<std::string>{"c.json"});
    } else {
      // The write (and the rename) came first: the whole result, and no temporary file, whether
      // the signal then found the process still ending (143) or gone.
      EXPECT_TRUE(code == kExitOk || code == 128 + SIGTERM) << read_text(s.log("write.log"));
      EXPECT_EQ(s.files(), (std::vector<std::string>{"c.json", "out.json"}));
      EXPECT_EQ(parse_result(out)["runs"][0]["trajectory"]["q"].size(), 100001u);
    }
  }
  EXPECT_EQ(caught, 1) << "the write was never caught in 4 tries";
}

TEST(CliInterrupt, StaleTemporaryFilesOfDeadProcessesAreRemoved) {
  const Scratch s;
  const fs::path path = write_config(s, paper_config());
  // A pid that is no live process: a child that has ended and been reaped.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ASSERT_EQ(wait_for(dead), 0);
  const fs::path stale = s.work() / ("out.json.tmp." + std::to_string(dead));
  const fs::path live = s.work() / ("out.json.tmp." + std::to_string(::getpid()));
  const fs::path other = s.work() / "out.json.tmp.notes";
  for (const fs::path& p : {stale, live, other}) write_text(p, "{\"partial\": ");
  const Ran r =
      run(s, {"run", path.string(), "--quiet", "--out", (s.work() / "out.json").string()});
  EXPECT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));   // a live writer's temporary file is left alone
  EXPECT_TRUE(fs::exists(other));  // not a temporary file of ours
  parse_result(s.work() / "out.json");
}

TEST(CliInterrupt, TwoRunsWritingOneOutLeaveOneCompleteResult) {
  // Two runs of different configs into one file: while they run, and after, the file is absent or
  // one complete result; at the end, one of the two, and no temporary file.
  const Scratch s;
  json a = paper_config(200, 20, 2001), b = paper_config(100, 20, 2001);
  a["description"] = "first";
  b["description"] = "second";
  const fs::path pa = write_config(s, a, "a.json"), pb = write_config(s, b, "b.json");
  const fs::path out = s.work() / "out.json";
  for (int round = 0; round < 2; ++round) {
    const pid_t first =
        spawn({"run", pa.string(), "--quiet", "--out", out.string()}, s.log("a.log"));
    const pid_t second =
        spawn({"run", pb.string(), "--quiet", "--out", out.string()}, s.log("b.log"));
    int reads = 0, status_a = -1, status_b = -1;
    for (;;) {
      int status = 0;
      if (status_a < 0 && ::waitpid(first, &status, WNOHANG) == first) status_a = status;
      if (status_b < 0 && ::waitpid(second, &status, WNOHANG) == second) status_b = status;
      if (fs::exists(out)) {
        EXPECT_NO_THROW(json::parse(read_text(out))) << "a partial result was seen";
        ++reads;
      }
      if (status_a >= 0 && status_b >= 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    EXPECT_TRUE(WIFEXITED(status_a) && WEXITSTATUS(status_a) == kExitOk)
        << read_text(s.log("a.log"));
    EXPECT_TRUE(WIFEXITED(status_b) && WEXITSTATUS(status_b) == kExitOk)
        << read_text(s.log("b.log"));
    const json doc = parse_result(out);
    const std::string description = doc["config"]["description"];
    EXPECT_TRUE(description == "first" || description == "second") << description;
    EXPECT_EQ(doc["runs"][0]["trajectory"]["q"].size(), 2001u);
    EXPECT_EQ(s.files(), (std::vector<std::string>{"a.json", "b.json", "out.json"}));
    EXPECT_GT(reads, 0);
  }
}

// ---------------------------------------------------------------------------------------------
// Reports: labels and names cannot inject rows or headings.

TEST(CliReport, NewlinesInLabelsAndNamesInjectNoRowsOrHeadings) {
  const Scratch s;
  // A real result whose run label carries a newline, a cell separator and a heading.
  json config = paper_config();
  config["runs"][0]["label"] = "rk4\n| x |\n# h";
  const fs::path path = write_config(s, config);
  const fs::path out = s.work() / "out.json";
  ASSERT_EQ(run(s, {"run", path.string(), "--quiet", "--out", out.string()}).exit_code, kExitOk);
  // And the same document with a name, a status, a metric and a reference that would do the same
  // (a result file is any JSON: `report` cannot trust it).
  json doc = parse_result(out);
  doc["name"] = "failures\n# injected heading";
  doc["reference"] = "line\n| y |";
  doc["runs"].push_back(doc["runs"][0]);
  doc["runs"][1]["label"] = "second\r\n|---|";
  doc["runs"][1]["metric"] = "arc\n# m";
  const fs::path edited = s.work() / "edited.json";
  write_text(edited, doc.dump());
  const fs::path md = s.work() / "report.md";
  const Ran r = run(s, {"report", out.string(), edited.string(), "--out", md.string()});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  const std::vector<std::string> lines = lines_of(read_text(md));
  int headings = 0, rows = 0;
  for (const std::string& line : lines) {
    EXPECT_FALSE(line.starts_with("# ")) << line;
    EXPECT_FALSE(line.starts_with("| x |")) << line;
    EXPECT_FALSE(line.starts_with("| y |")) << line;
    if (line.starts_with("## ")) ++headings;
    if (line.starts_with("| ") && !line.starts_with("| label |")) ++rows;
  }
  EXPECT_EQ(headings, 2);  // one per file
  EXPECT_EQ(rows, 3);      // one run, then two
  const std::string text = read_text(md);
  EXPECT_NE(text.find("| rk4\\n\\| x \\|\\n# h |"), std::string::npos) << text;
  EXPECT_NE(text.find("## failures\\n# injected heading — code "), std::string::npos) << text;
}

}  // namespace
