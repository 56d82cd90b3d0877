#include "experiments/batch.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "core/params.h"
#include "core/stopwatch.h"
#include "core/version.h"
#include "experiments/experiment.h"
#include "experiments/machine.h"

namespace geo {

namespace {

using nlohmann::json;

/// FNV-1a, 64 bits, as 16 hex digits: a digest of the config, stable across machines.
std::string digest_of(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

/// A uniform double in [0, 1) from the top 53 bits of the generator: the same on every
/// platform (std::uniform_real_distribution is not specified to the bit).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Draws `problems.random`'s pairs (Batch's doc).
std::vector<BatchProblem> draw_problems(Params& random, const Experiment& ex) {
  const int n = ex.robot->dof();
  const int count = random.integer("count", 0, 1, kMaxBatchProblems);
  const int seed = random.integer("seed", 1, 0, std::numeric_limits<int>::max());
  const double min_distance = random.number("min_distance", 0.0);
  if (!(min_distance >= 0.0)) throw ConfigError(random.field("min_distance"), "expected >= 0");
  // The box: the joints' own limits, one turn [−π, π] for an unbounded revolute joint.
  Eigen::VectorXd lower(n), upper(n);
  for (int j = 0; j < n; ++j) {
    const JointInfo& joint = ex.robot->joints()[static_cast<size_t>(j)];
    const bool turn = joint.type == JointType::kRevolute;
    lower[j] = std::isfinite(joint.lower) ? joint.lower : (turn ? -M_PI : joint.lower);
    upper[j] = std::isfinite(joint.upper) ? joint.upper : (turn ? M_PI : joint.upper);
  }
  if (random.has("within") && !random.raw("within").is_string()) {
    Params within = random.object("within");
    const Eigen::VectorXd lo = within.vector("lower", n), hi = within.vector("upper", n);
    within.finish();
    for (int j = 0; j < n; ++j) {
      if (!(lo[j] < hi[j])) {
        throw ConfigError(within.field("lower"),
                          "joint " + std::to_string(j) + ": expected lower < upper");
      }
      const JointInfo& joint = ex.robot->joints()[static_cast<size_t>(j)];
      if (lo[j] < joint.lower || hi[j] > joint.upper) {
        std::ostringstream msg;
        msg << "joint " << j << ": [" << lo[j] << ", " << hi[j]
            << "] is not inside the joint limits [" << joint.lower << ", " << joint.upper << "]";
        throw ConfigError(within.path(), msg.str());
      }
    }
    lower = lo;
    upper = hi;
  } else {
    random.choice("within", {"limits"}, "limits");
    for (int j = 0; j < n; ++j) {
      if (!std::isfinite(lower[j]) || !std::isfinite(upper[j])) {
        throw ConfigError(random.field("within"),
                          "joint " + std::to_string(j) + " (" +
                              ex.robot->joints()[static_cast<size_t>(j)].name +
                              ") is unbounded: give within.lower and within.upper");
      }
    }
  }
  random.finish();
  if (min_distance >= (upper - lower).maxCoeff()) {
    throw ConfigError(random.field("min_distance"),
                      "no pair in the box is that far apart (the widest joint range is " +
                          std::to_string((upper - lower).maxCoeff()) + ")");
  }
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
  auto draw = [&](Eigen::VectorXd& q) {
    // A point where the metric is singular cannot be an endpoint: draw again (a set of
    // measure zero, so this ends; bounded all the same).
    for (int attempt = 0; attempt < 1000; ++attempt) {
      for (int j = 0; j < n; ++j) q[j] = lower[j] + (upper[j] - lower[j]) * uniform01(rng);
      if (endpoint_problem(*ex.robot, *ex.metric, q).empty()) return;
    }
    throw ConfigError(random.path(),
                      "1000 draws in a row found no point where the metric is regular");
  };
  std::vector<BatchProblem> problems(static_cast<size_t>(count));
  for (BatchProblem& p : problems) {
    p.q_start.resize(n);
    p.q_goal.resize(n);
    for (int attempt = 0;; ++attempt) {
      draw(p.q_start);
      draw(p.q_goal);
      if ((p.q_goal - p.q_start).cwiseAbs().maxCoeff() >= min_distance) break;
      if (attempt == 100000) {
        throw ConfigError(random.field("min_distance"),
                          "100000 draws in a row found no pair that far apart");
      }
    }
  }
  return problems;
}

/// Reads `problems.file` (Batch's doc); errors name the file and the line.
std::vector<BatchProblem> read_problems(const std::string& field, const std::string& name,
                                        const std::string& base_dir, const Experiment& ex) {
  namespace fs = std::filesystem;
  fs::path path(name);
  if (path.is_relative() && !base_dir.empty()) path = fs::path(base_dir) / path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw ConfigError(field, path.string() + ": cannot open the problems file (not a file)");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec || size > kMaxProblemsFileBytes) {
    throw ConfigError(field, path.string() + ": larger than the limit of " +
                                 std::to_string(kMaxProblemsFileBytes >> 20) + " MB");
  }
  std::ifstream in(path);
  if (!in) throw ConfigError(field, path.string() + ": cannot open the problems file");
  const int n = ex.robot->dof();
  std::vector<BatchProblem> problems;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string at = field + ": " + path.string() + ":" + std::to_string(number);
    if (problems.size() == static_cast<size_t>(kMaxBatchProblems))
      throw ConfigError(at, "more than " + std::to_string(kMaxBatchProblems) + " problems");
    json node;
    try {
      node = parse_config(line, at);
    } catch (const ConfigError& e) {
      throw ConfigError(at, std::string("not JSON: ") + e.what());
    }
    BatchProblem p;
    try {
      Params params(node, "", nullptr);
      p.q_start = params.vector("start", n);
      p.q_goal = params.vector("goal", n);
      params.finish();
    } catch (const ConfigError& e) {
      throw ConfigError(at, e.what());
    }
    for (const auto& [q, which] : {std::pair{&p.q_start, "start"}, std::pair{&p.q_goal, "goal"}}) {
      const std::string why = endpoint_problem(*ex.robot, *ex.metric, *q);
      if (!why.empty()) throw ConfigError(at, std::string(which) + ": " + why);
    }
    problems.push_back(std::move(p));
  }
  if (problems.empty()) throw ConfigError(field, path.string() + ": no problems in the file");
  return problems;
}

/// The experiment config a worker loads: the batch's, read with the endpoints of problem 0.
Experiment load_worker(const Batch& batch) {
  const EndpointReader reader = [&batch](Experiment& ex, Params& top) {
    top.raw("problems");
    top.boolean("trajectories", false);
    ex.q_start = batch.problems.front().q_start;
    ex.q_goal = batch.problems.front().q_goal;
  };
  return load_experiment(batch.source, batch.base_dir, reader);
}

/// A blocking queue of finished blocks of lines, from the workers to the writing thread.
class BlockQueue {
 public:
  void push(std::string block) {
    std::lock_guard<std::mutex> lock(mutex_);
    blocks_.push_back(std::move(block));
    ready_.notify_one();
  }
  void worker_done() {
    std::lock_guard<std::mutex> lock(mutex_);
    --workers_;
    ready_.notify_one();
  }
  void set_workers(int n) { workers_ = n; }
  /// Waits up to `wait` for a block; false when there is none (yet, or any more: see done()).
  bool pop(std::string* block, std::chrono::milliseconds wait) {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait_for(lock, wait, [this] { return !blocks_.empty() || workers_ == 0; });
    if (blocks_.empty()) return false;
    *block = std::move(blocks_.front());
    blocks_.pop_front();
    return true;
  }
  bool done() {
    std::lock_guard<std::mutex> lock(mutex_);
    return workers_ == 0 && blocks_.empty();
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::string> blocks_;
  int workers_ = 0;
};

/// Adds a block of lines to the progress, counted by their statuses.
void account(const std::string& block, BatchProgress* progress) {
  std::istringstream lines(block);
  for (std::string line; std::getline(lines, line);) {
    ++progress->done;
    const std::string status = json::parse(line).value("status", "");
    if (status == ToString(SolveStatus::kNoGeodesic)) {
      ++progress->no_geodesic;
    } else if (status != ToString(SolveStatus::kConverged)) {
      ++progress->failed;
    }
  }
}

/// The lines of one problem: every run not yet done (done[run] false).
std::string solve_problem(Experiment& ex, const Batch& batch, size_t id,
                          const std::vector<char>& done) {
  std::string block;
  const BatchProblem& p = batch.problems[id];
  set_endpoints(ex, p.q_start, p.q_goal);
  const bool positions = ex.robot->position_dim() > 0;
  const double task_distance =
      positions
          ? (ex.robot->frame_position(p.q_goal, 0) - ex.robot->frame_position(p.q_start, 0)).norm()
          : std::numeric_limits<double>::quiet_NaN();
  for (size_t r = 0; r < ex.runs.size(); ++r) {
    if (done[r]) continue;
    const RunOutcome o = run_one(ex, r);
    const json full = run_json(o, batch.trajectories);
    json line;
    line["problem"] = id;
    line["label"] = o.label;
    line["q_start"] = vector_json(p.q_start);
    line["q_goal"] = vector_json(p.q_goal);
    line["status"] = full["status"];
    line["message"] = full["message"];
    line["iterations"] = o.bvp.iterations;
    line["rhs_evaluations"] = o.bvp.rhs_evaluations;
    line["runtime_s"] = o.bvp.solve_time_s;
    // Whether the closed form exists: true, false (then no smooth geodesic does), or null
    // (it does not apply, or the IK could not follow the line from q_start).
    line["closed_form"] = !ex.reference.empty() && ex.closed_form_applies ? json(true)
                          : !ex.no_geodesic.empty()                       ? json(false)
                                                                          : json(nullptr);
    line["closed_form_note"] = ex.reference_note;
    line["joint_distance"] = (p.q_goal - p.q_start).cwiseAbs().maxCoeff();
    line["task_distance"] = positions ? json(task_distance) : json(nullptr);
    line["measures"] = full["measures"];
    if (o.bvp.statistics.auto_attempt) line["auto_attempt"] = *o.bvp.statistics.auto_attempt;
    line["statistics"] = statistics_json(o.bvp.statistics);
    if (batch.trajectories && full.contains("trajectory")) line["trajectory"] = full["trajectory"];
    block += line.dump() + "\n";
  }
  return block;
}

/// The output file, opened and locked by rank 0.
class BatchFile {
 public:
  ~BatchFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  /// Opens `path` (creating its folder), locks it, and either starts it afresh (header) or, with
  /// `resume`, reads what it holds into `done` (problems × runs), cutting a partial last line.
  bool open(const Batch& batch, const std::string& path, bool resume, std::vector<char>* done,
            size_t* resumed, BatchError* error) {
    namespace fs = std::filesystem;
    path_ = path;
    std::error_code ec;
    const bool exists = fs::exists(path, ec);
    if (exists && !resume) {
      error->invalid = true;
      error->message = "--out: " + path + " exists: give --resume to continue it, or remove it";
      return false;
    }
    if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path(), ec);
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      error->message = "--out: cannot open " + path + ": " + std::strerror(errno);
      return false;
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      error->invalid = true;
      error->message = "--out: " + path + " is being written by another process";
      return false;
    }
    done->assign(batch.problems.size() * batch.labels.size(), 0);
    *resumed = 0;
    off_t end = 0;
    if (exists && !scan(batch, done, resumed, &end, error)) return false;
    if (end == 0) {
      if (::ftruncate(fd_, 0) != 0) return io_error("cannot truncate", error);
      if (!write(batch_header(batch).dump() + "\n", error)) return false;
    } else {
      if (::ftruncate(fd_, end) != 0) return io_error("cannot truncate", error);
      if (::lseek(fd_, end, SEEK_SET) < 0) return io_error("cannot seek in", error);
    }
    return true;
  }

  bool write(const std::string& text, BatchError* error) {
    size_t written = 0;
    while (written < text.size()) {
      const ssize_t w = ::write(fd_, text.data() + written, text.size() - written);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) return io_error("cannot write", error);
      written += static_cast<size_t>(w);
    }
    return true;
  }

 private:
  bool io_error(const char* what, BatchError* error) {
    error->invalid = false;
    error->message = std::string(what) + " " + path_ + ": " + std::strerror(errno);
    return false;
  }

  /// Reads a file to resume: the header must be this batch's; every complete line is marked
  /// done; a last line without its newline (a write cut short) is dropped. `end` is the offset
  /// after the last complete line (0: start afresh — an empty file or a bare partial header).
  bool scan(const Batch& batch, std::vector<char>* done, size_t* resumed, off_t* end,
            BatchError* error) {
    std::ifstream in(path_, std::ios::binary);
    std::string line;
    off_t offset = 0;
    *end = 0;
    auto fail = [&](size_t number, const std::string& what) {
      error->invalid = true;
      error->message = "--resume: " + path_ + ":" + std::to_string(number) + ": " + what;
      return false;
    };
    for (size_t number = 1; std::getline(in, line); ++number) {
      const bool complete = !in.eof();  // getline stopped at a newline
      if (!complete) break;             // a write cut short: dropped, redone
      json node = json::parse(line, nullptr, false);
      if (node.is_discarded()) return fail(number, "not JSON (the file is damaged)");
      if (number == 1) {
        if (!node.contains("batch") || !node["batch"].is_object())
          return fail(number, "not a batch file (no header line)");
        const json& header = node["batch"];
        const std::string digest = header.value("config_digest", std::string());
        if (digest != batch.digest) {
          return fail(number, "written for another config (digest " + digest + ", this one " +
                                  batch.digest + "): write to another --out");
        }
      } else {
        if (!node.contains("problem") || !node["problem"].is_number_unsigned() ||
            !node.contains("label") || !node["label"].is_string())
          return fail(number, "not a batch line (problem, label)");
        const size_t id = node["problem"].get<size_t>();
        const auto it =
            std::find(batch.labels.begin(), batch.labels.end(), node["label"].get<std::string>());
        if (id >= batch.problems.size() || it == batch.labels.end())
          return fail(number, "problem or label not in this batch");
        char& slot =
            (*done)[id * batch.labels.size() + static_cast<size_t>(it - batch.labels.begin())];
        if (slot) return fail(number, "a second line for the same problem and label");
        slot = 1;
        ++*resumed;
      }
      offset += static_cast<off_t>(line.size() + 1);
      *end = offset;
    }
    return true;
  }

  std::string path_;
  int fd_ = -1;
};

}  // namespace

Batch load_batch(const json& config, const std::string& base_dir) {
  Batch batch;
  batch.base_dir = base_dir;
  std::vector<BatchProblem> problems;
  bool trajectories = false;
  const EndpointReader reader = [&](Experiment& ex, Params& top) {
    for (const char* key : {"start", "goal"}) {
      if (top.has(key)) {
        throw ConfigError(key,
                          "a batch takes its endpoints from problems: give problems or "
                          "start and goal, not both");
      }
    }
    trajectories = top.boolean("trajectories", false);
    Params spec = top.object("problems");
    const bool random = spec.has("random"), file = spec.has("file");
    if (random == file) throw ConfigError("problems", "expected one of random or file");
    if (random) {
      Params r = spec.object("random");
      problems = draw_problems(r, ex);
    } else {
      problems = read_problems(spec.field("file"), spec.string("file"), base_dir, ex);
    }
    spec.finish();
    ex.q_start = problems.front().q_start;
    ex.q_goal = problems.front().q_goal;
  };
  if (!config.is_object()) throw ConfigError("", "expected a JSON object");
  if (!config.contains("problems"))
    throw ConfigError("problems", "required: a batch needs problems (random or file)");
  Experiment ex = load_experiment(config, base_dir, reader);
  batch.name = ex.name;
  batch.source = config;
  batch.config = ex.config;
  batch.config["trajectories"] = trajectories;
  batch.trajectories = trajectories;
  batch.digest = digest_of(batch.config.dump());
  batch.problems = std::move(problems);
  for (const RunSpec& spec : ex.runs) batch.labels.push_back(spec.label);
  batch.metric = std::string(ex.metric->name());
  batch.closed_form_applies = ex.closed_form_applies;
  return batch;
}

json batch_header(const Batch& batch) {
  return {{"batch",
           {{"name", batch.name},
            {"config", batch.config},
            {"config_digest", batch.digest},
            {"code_version", code_version()},
            {"machine", machine_description()},
            {"created", utc_timestamp()},
            {"problems", batch.problems.size()},
            {"runs", batch.labels},
            {"metric", batch.metric},
            {"closed_form_applies", batch.closed_form_applies}}}};
}

bool run_batch(const Batch& batch, const BatchOptions& options, BatchTransport& transport,
               BatchProgress* summary, BatchError* error) {
  const Stopwatch clock;
  const size_t runs = batch.labels.size();
  const bool root = transport.rank() == 0;
  // Rank 0 opens the file and tells every rank what is done: "!" on an error, else one '0'
  // or '1' per problem × run.
  BatchFile file;
  std::vector<char> done;
  BatchProgress progress;
  std::string shared;
  if (root) {
    if (file.open(batch, options.out_path, options.resume, &done, &progress.resumed, error)) {
      shared.resize(done.size());
      for (size_t i = 0; i < done.size(); ++i) shared[i] = done[i] ? '1' : '0';
    } else {
      shared = "!";
    }
  }
  transport.broadcast(shared);
  if (shared == "!") {
    if (!root) error->message.clear();  // rank 0 says what went wrong
    return false;
  }
  done.resize(shared.size());
  for (size_t i = 0; i < shared.size(); ++i) done[i] = shared[i] == '1';

  // The problems with a run left to do, dealt round-robin to the ranks.
  std::vector<size_t> todo;
  size_t total = 0;
  for (size_t id = 0; id < batch.problems.size(); ++id) {
    const size_t left = static_cast<size_t>(
        std::count(done.begin() + static_cast<std::ptrdiff_t>(id * runs),
                   done.begin() + static_cast<std::ptrdiff_t>((id + 1) * runs), 0));
    if (left == 0) continue;
    total += left;
    todo.push_back(id);
  }
  std::vector<size_t> mine;
  for (size_t k = static_cast<size_t>(transport.rank()); k < todo.size();
       k += static_cast<size_t>(transport.size()))
    mine.push_back(todo[k]);
  progress.total = total;

  BlockQueue queue;
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(mine.size())));
  queue.set_workers(jobs);
  std::mutex load_error_mutex;
  std::string load_error;
  std::vector<std::thread> workers;
  for (int w = 0; w < jobs; ++w) {
    workers.emplace_back([&] {
      try {
        Experiment ex = load_worker(batch);
        std::vector<char> done_runs(runs);
        for (size_t k = next++; k < mine.size() && !stop; k = next++) {
          const size_t id = mine[k];
          for (size_t r = 0; r < runs; ++r) done_runs[r] = done[id * runs + r];
          queue.push(solve_problem(ex, batch, id, done_runs));
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(load_error_mutex);
        load_error = e.what();
        stop = true;
      }
      queue.worker_done();
    });
  }

  bool ok = true;
  int ranks_running = transport.size() - 1;
  double last_report_s = 0.0;  // clock's elapsed_s() at the last progress report
  // Rank 0 writes every block, its own and the other ranks', and counts it.
  auto write = [&](const std::string& block) {
    if (ok && !file.write(block, error)) {
      ok = false;
      stop = true;
    }
    account(block, &progress);
  };
  while (true) {
    std::string block;
    const bool local_done = queue.done();
    if (queue.pop(&block, std::chrono::milliseconds(root && ranks_running > 0 ? 2 : 50))) {
      if (root) {
        write(block);
      } else {
        transport.send(block);
      }
    }
    if (root) {
      bool finished = false;
      while (transport.receive(&block, &finished)) {
        if (finished) {
          --ranks_running;
        } else {
          write(block);
        }
      }
      progress.elapsed_s = clock.elapsed_s();
      if (options.progress && progress.elapsed_s - last_report_s >= options.progress_interval_s) {
        options.progress(progress);
        last_report_s = progress.elapsed_s;
      }
    }
    if (local_done && queue.done() && (!root || ranks_running == 0)) break;
  }
  for (std::thread& t : workers) t.join();
  if (!root) transport.send_finished();
  if (!load_error.empty() && ok) {
    error->message = "batch worker: " + load_error;
    ok = false;
  }
  progress.elapsed_s = clock.elapsed_s();
  progress.finished = true;
  if (root && options.progress) options.progress(progress);
  if (summary != nullptr) *summary = progress;
  if (!ok) transport.abort();
  return ok;
}

}  // namespace geo
