#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/measures.h"
#include "experiments/timing.h"
#include "metrics/metric.h"
#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"

namespace geo {

/// One run: an entry of a config's `runs`, or one value of an entry's `sweep`.
struct RunSpec {
  std::string label;
  std::unique_ptr<BvpSolver> solver;  ///< a BVP strategy, or a Baseline planner
  /// The run's own metric (`runs[i].metric`), or null for the experiment's.
  std::unique_ptr<Metric> metric;
  std::string baseline;  ///< the baseline's kind; empty for a BVP strategy
  /// The first guess `bvp.initial_guess` asks for ("task_line": built at load), or empty for
  /// the joint line (BvpProblem::initial_guess).
  Trajectory guess;
  std::string guess_kind = "joint_line";
  /// The given q̇(0) of `"initial_guess": [..]` (guess_kind "vector").
  Eigen::VectorXd guess_velocity;
  /// Why the run cannot be tried on the current endpoints (set_endpoints), or "".
  std::string unusable;
  /// Plan under the no-slip constraint of the robot's drive base (`"constraint": "no_slip"`, the
  /// default on a robot with one), or without (`"none"`: a base that may slide).
  bool no_slip = false;
  int repeat = 1;  ///< times the solve is timed (runtime_s is their median)
  /// `trajectory`: the result stores the run's trajectory (true by default, false by default on
  /// the runs a sweep expands into); its measures are recorded either way.
  bool trajectory = true;
  std::string sweep_of;  ///< the swept entry's label; empty when not swept
  nlohmann::json sweep;  ///< this run's swept values, by short name
};

/// What a config may ask for, at most (README "Bounds"): each bound keeps the memory of an accepted
/// `geodesic run` well below 1 GB.
inline constexpr int kMaxSamples = 100001;       ///< `samples`
inline constexpr int kMaxRepeat = 1000;          ///< `runs[i].repeat`
inline constexpr size_t kMaxSweepValues = 1000;  ///< values of one `runs[i].sweep` list
inline constexpr size_t kMaxRuns = 10000;        ///< runs once the sweeps are expanded
/// Values of the stored trajectories, over all runs: samples × runs storing a trajectory ×
/// stored_values_per_sample(). A stored value costs about 90 bytes at the peak of a run (the
/// matrices, the result document and its text): 3·10⁶ values take ~0.3 GB (measured: the paper
/// arm, 100001 samples, one run, 169 MB peak and a 49 MB file).
inline constexpr long long kMaxStoredValues = 3000000;

/// The numbers a stored trajectory holds per sample: q, q̇, q̈, q⃛ (n each), the task point (at
/// most 3), the wheel angles on a drive base (2), the timed q̇, q̈, q⃛ and time with `timing`.
int stored_values_per_sample(const RobotModel& robot, bool timing);

/// A validated experiment: every part built, every endpoint resolved to joint coordinates.
struct Experiment {
  std::string name;
  nlohmann::json config;  ///< the config as read, defaults filled in
  std::unique_ptr<RobotModel> robot;
  std::unique_ptr<Metric> metric;  ///< refers to *robot; the default of every run
  /// `measure_metrics`: every run's length, energy and speed variation are also measured under
  /// each of these (result keys "<type>.length", ...), so runs planned with different metrics
  /// can be compared on common scales.
  std::vector<std::unique_ptr<Metric>> measure_metrics;
  Eigen::VectorXd q_start, q_goal;
  int samples = 201;
  /// `via`: the points (joint coordinates) every run passes, in order, between q_start and
  /// q_goal; each leg is its own BVP (`"join": "C0"`), timed in proportion to its length.
  std::vector<Eigen::VectorXd> via;
  /// `timing`: every plan also executed in seconds (experiments/timing.h); disabled by default.
  TimingSpec timing;
  std::vector<RunSpec> runs;
  /// The closed-form geodesic (cartesian_line) at the sample times, when the metric has
  /// straight-line geodesics, the robot has IK and the line ends at q_goal; otherwise empty.
  Trajectory reference;
  /// "cartesian_line (...)", or "none: <why there is no reference>": the result's `reference`.
  std::string reference_note;
  /// True when the experiment's metric has straight task-line geodesics and the robot as many
  /// position coordinates as joints, with IK: the geodesic, if there is one, is the closed form,
  /// so its absence proves that no smooth geodesic joins the endpoints (docs/theory.md §13).
  bool closed_form_applies = false;
  /// Set when closed_form_applies and the closed form does not exist: why no smooth geodesic
  /// joins the endpoints (the straight task segment leaves the workspace, crosses the singular
  /// set or ends on another IK branch). Runs that plan with the experiment's metric then end
  /// `no_geodesic` (see no_geodesic_policy).
  std::string no_geodesic;
  /// `on_no_geodesic`: "skip" (default: such runs are not solved) or "solve" (they are solved
  /// and their outcome reported, but their status is no_geodesic whatever the solver says).
  std::string no_geodesic_policy = "skip";
};

/// Moves an experiment to other endpoints (a batch's problems): the parts that depend on them
/// are rebuilt — every run's first guess and the closed-form reference. The endpoints must be
/// regular points of the experiment's metric within the joint limits (the caller checks). A run
/// that cannot be tried there (its own metric is singular at an endpoint, its task-line guess
/// fails) has RunSpec::unusable set: run_one() then reports invalid_input without solving.
void set_endpoints(Experiment& experiment, const Eigen::VectorXd& q_start,
                   const Eigen::VectorXd& q_goal);

/// Why `q` cannot be an endpoint of `metric`'s geodesics on `robot` ("" when it can): the metric
/// is singular there, or a joint is outside its limits.
std::string endpoint_problem(const RobotModel& robot, const Metric& metric,
                             const Eigen::VectorXd& q);

/// The metric run `index` plans with: its own, or the experiment's.
const Metric& run_metric(const Experiment& experiment, size_t index);

/// A joint vector as a JSON array of numbers.
nlohmann::json vector_json(const Eigen::VectorXd& v);

/// The `samples` evenly spaced times of [0, 1], both ends included.
std::vector<double> sample_times(int samples);

/// Validates a config and builds its parts; throws ConfigError naming the field at fault
/// (unknown names, missing or unknown fields, wrong sizes, non-finite numbers, out-of-reach
/// positions...). Nothing is run.
/// Relative file names in the config (a URDF's `file`) are resolved against `base_dir` (the
/// config's folder), then robots/.
Experiment load_experiment(const nlohmann::json& config, const std::string& base_dir = "");

/// Reads the endpoints in place of `start`/`goal` (a batch's `problems`): called by
/// load_experiment with the experiment's robot and metric built and the config's reader, it must
/// set q_start and q_goal (or throw ConfigError).
using EndpointReader = std::function<void(Experiment&, Params& top)>;
/// load_experiment with the endpoints from `read_endpoints`; `via` is refused.
Experiment load_experiment(const nlohmann::json& config, const std::string& base_dir,
                           const EndpointReader& read_endpoints);

/// One leg of a run through via points: its own BVP between consecutive points.
struct LegOutcome {
  SolveStatus status = SolveStatus::kNotRun;
  std::string message;
  int iterations = 0;
  double boundary_error = 0.0;
  double length = 0.0;                ///< ∫ √(q̇ᵀGq̇) over the leg
  double t_start = 0.0, t_end = 0.0;  ///< the leg's time span in the whole plan
  /// max |q̇(t_end⁺) − q̇(t_end⁻)| at the via point ending this leg (0 for the last leg).
  double velocity_jump = 0.0;
};

/// What one run produced, in the result file's terms.
struct RunOutcome {
  std::string label;
  BvpResult bvp;
  bool has_measures = false;
  Measures measures;
  Eigen::MatrixXd task;                  ///< task point at each sample
  std::map<std::string, double> report;  ///< RobotModel::trajectory_report, added to measures
  /// On a robot with a drive base: the run's constraint, its drive measures (added to measures)
  /// and its wheel angles (θr, θl) per sample, written with the trajectory.
  std::string constraint;
  Eigen::MatrixXd wheels;
  /// The legs, when the experiment has via points.
  std::vector<LegOutcome> legs;
  /// The plan in seconds, when the experiment has `timing`.
  std::optional<TimedPlan> timed;
  std::string metric;  ///< the name of the metric the run planned with
  /// "<metric>.length", "<metric>.energy", "<metric>.speed_variation" under each of
  /// Experiment::measure_metrics, added to measures.
  std::map<std::string, double> under_metrics;
  /// max over samples and joints of |q − q_ref| and |q̇ − q̇_ref| against Experiment::reference.
  std::optional<double> reference_error, reference_qd_error;
  /// False when the run planned with another metric than the experiment's (whose geodesic the
  /// reference is): its reference errors are then distances from that geodesic, written as
  /// `reference_distance` and `reference_qd_distance`.
  bool reference_is_own = true;
  /// Whether the result stores the trajectory (RunSpec::trajectory); run_experiment() drops the
  /// samples of a run that does not once its measures are computed.
  bool trajectory = true;
  std::vector<double> runtime_samples_s;  ///< solve time of each repeat; bvp.solve_time_s is
                                          ///< their median
  bool repeats_identical = true;          ///< every repeat gave bit-identical results
  std::string baseline, sweep_of;         ///< as in the RunSpec
  nlohmann::json sweep;
};

/// Reports progress: after each solver iteration of a run (of its first repeat), after each
/// repeat of a run that has several, and after each run.
struct Progress {
  std::function<void(size_t run, int iteration, double boundary_error)> iteration;
  std::function<void(size_t run, int repeat, int repeats, double runtime_s)> repeat;
  std::function<void(size_t run, const RunOutcome&)> run_done;
};

/// Runs one entry of experiment.runs and computes its measures.
RunOutcome run_one(Experiment& experiment, size_t index, const Progress& progress = {});

/// A run's entry of the result document: label, status, message, runtime, iterations, statistics,
/// measures, the legs, the timing's summary and, with `with_trajectory`, the trajectory (with the
/// timed samples).
nlohmann::json run_json(const RunOutcome& outcome, bool with_trajectory);

/// The result document (config, code version, machine, time, runs); each run's trajectory when
/// its RunOutcome::trajectory is set.
nlohmann::json result_document(const Experiment& experiment,
                               const std::vector<RunOutcome>& outcomes);

/// Runs every entry in order; returns the result document.
nlohmann::json run_experiment(Experiment& experiment, const Progress& progress,
                              bool* all_converged);

}  // namespace geo
