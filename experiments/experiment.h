#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/measures.h"
#include "metrics/metric.h"
#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"

namespace geo {

/// One entry of a config's `runs`.
struct RunSpec {
  std::string label;
  std::unique_ptr<BvpSolver> solver;
};

/// A validated experiment: every part built, every endpoint resolved to joint coordinates.
struct Experiment {
  std::string name;
  nlohmann::json config;  ///< the config as read, defaults filled in
  std::unique_ptr<RobotModel> robot;
  std::unique_ptr<Metric> metric;  ///< refers to *robot
  Eigen::VectorXd q_start, q_goal;
  int samples = 201;
  std::vector<RunSpec> runs;
};

/// Validates a config and builds its parts; throws ConfigError naming the field at fault
/// (unknown names, missing or unknown fields, wrong sizes, non-finite numbers, out-of-reach
/// positions...). Nothing is run.
Experiment load_experiment(const nlohmann::json& config);

/// What one run produced, in the result file's terms.
struct RunOutcome {
  std::string label;
  BvpResult bvp;
  bool has_measures = false;
  Measures measures;
  Eigen::MatrixXd task;                  ///< task point at each sample
  std::map<std::string, double> report;  ///< RobotModel::trajectory_report, added to measures
};

/// Reports progress: after each solver iteration of a run, and after each run.
struct Progress {
  std::function<void(size_t run, int iteration, double boundary_error)> iteration;
  std::function<void(size_t run, const RunOutcome&)> run_done;
};

/// Runs one entry of experiment.runs and computes its measures.
RunOutcome run_one(Experiment& experiment, size_t index, const Progress& progress = {});

/// The result document (config, code version, machine, time, runs).
nlohmann::json result_document(const Experiment& experiment,
                               const std::vector<RunOutcome>& outcomes);

/// Runs every entry in order; returns the result document.
nlohmann::json run_experiment(Experiment& experiment, const Progress& progress,
                              bool* all_converged);

}  // namespace geo
