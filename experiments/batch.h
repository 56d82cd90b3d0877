// `geodesic batch`: every run of an experiment on every problem of a list — seeded random
// start/goal pairs or a file of them — on all cores and, under mpirun, on every rank, into a JSON
// Lines file that is flushed as it goes and can be resumed (docs/batch.md).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace geo {

/// Bounds on what a batch config can ask for.
inline constexpr int kMaxBatchProblems = 1000000;
/// problems.file: at most this many bytes (the lines hold two joint vectors each).
inline constexpr std::uintmax_t kMaxProblemsFileBytes = 256u << 20;
/// --jobs: at most this many worker threads per process.
inline constexpr int kMaxBatchJobs = 256;

/// One problem: a start and a goal in joint coordinates.
struct BatchProblem {
  Eigen::VectorXd q_start, q_goal;
};

/// A validated batch config: an experiment whose `problems` replace `start` and `goal`.
struct Batch {
  std::string name;
  /// The config as used, defaults filled in (`problems` as given, not the list it makes).
  nlohmann::json config;
  nlohmann::json source;  ///< the config as read: what each worker loads
  /// A digest of `config`: a file is resumed only by a batch of the same digest.
  std::string digest;
  std::vector<BatchProblem> problems;
  std::vector<std::string> labels;  ///< the runs' labels, in order
  std::string metric;               ///< the experiment's metric
  /// Whether a missing closed form proves that no smooth geodesic exists (Experiment).
  bool closed_form_applies = false;
  bool trajectories = false;  ///< `trajectories`: write each run's trajectory too
  std::string base_dir;       ///< the config's folder, for relative file names
};

/// Reads and validates a batch config (throws ConfigError naming the field), draws or reads its
/// problems and checks every one (a regular point of the metric within the joint limits).
///  - `problems.random`: `count` (1 to kMaxBatchProblems), `seed` (default 1), `within`
///    ("limits", the default, or {"lower", "upper"} inside them) and `min_distance` (default 0:
///    the least max-norm joint distance of a pair). Pairs are drawn uniformly in the box by
///    a 64-bit Mersenne twister from the seed, redrawing an endpoint where the metric is
///    singular, so the list is the same on every machine and for any --jobs.
///  - `problems.file`: JSON Lines, one {"start": [...], "goal": [...]} (joint coordinates) per
///    line (blank lines skipped), relative to the config's folder; an error names the line.
Batch load_batch(const nlohmann::json& config, const std::string& base_dir);

/// The first line of a batch file: {"batch": {name, config, config_digest, code_version,
/// machine, created, problems, runs, metric, closed_form_applies}}.
nlohmann::json batch_header(const Batch& batch);

/// Progress of a batch, as seen by the process that writes the file.
struct BatchProgress {
  size_t done = 0;         ///< problem × run lines written by this invocation
  size_t total = 0;        ///< lines this invocation has to write
  size_t resumed = 0;      ///< lines found done in the file (--resume)
  size_t failed = 0;       ///< lines whose status is neither converged nor no_geodesic
  size_t no_geodesic = 0;  ///< lines whose status is no_geodesic
  double elapsed_s = 0.0;
  bool finished = false;
};

/// How the processes of one batch share the work (MPI ranks; one process by default). Rank 0
/// owns the file; the others send it their lines.
class BatchTransport {
 public:
  virtual ~BatchTransport() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  /// The ranks on this machine (they share its cores).
  virtual int local_size() const { return 1; }
  /// Rank 0's `text` to every rank.
  virtual void broadcast(std::string& text) { (void)text; }
  /// A rank other than 0: a block of finished lines for rank 0.
  virtual void send(const std::string& block) { (void)block; }
  /// A rank other than 0: it has sent all its lines.
  virtual void send_finished() {}
  /// Rank 0: a block another rank sent, if one is waiting (never blocks); `finished` is set
  /// instead when the message was a rank's send_finished().
  virtual bool receive(std::string* block, bool* finished) {
    (void)block;
    (void)finished;
    return false;
  }
  /// Every rank: true when `ok` is true on every rank (a collective: every rank must call it).
  virtual bool all(bool ok) { return ok; }
  /// Stops every rank after an error on this one.
  virtual void abort() {}
};

struct BatchOptions {
  std::string out_path;  ///< the JSON Lines file
  int jobs = 1;          ///< worker threads in this process
  bool resume = false;   ///< continue `out_path`: skip the lines it holds, rewrite nothing
  /// Called by the writing process about every `progress_interval_s` and once at the end.
  std::function<void(const BatchProgress&)> progress;
  double progress_interval_s = 1.0;
};

/// What went wrong before or while the batch ran: `invalid` (exit 2: bad arguments, such as a
/// file of another config to --resume) or an I/O failure (exit 1).
struct BatchError {
  bool invalid = false;
  std::string message;
};

/// Runs every run of `batch` on every problem not yet in the file. Every process of the
/// transport calls it; rank 0 opens (or resumes) `out_path`, locks it against other writers,
/// writes the header and then each problem's lines as one write, flushed, as they come. False
/// with `error` set on failure.
bool run_batch(const Batch& batch, const BatchOptions& options, BatchTransport& transport,
               BatchProgress* summary, BatchError* error);

}  // namespace geo
