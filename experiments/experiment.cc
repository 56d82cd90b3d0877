#include "experiments/experiment.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "core/version.h"
#include "experiments/machine.h"
#include "experiments/measures.h"
#include "metrics/christoffel.h"

namespace geo {

namespace {

using nlohmann::json;

/// Resolves `start` or `goal`: {"joints": [...]} or {"position": [...], <IK branch keys>}.
Eigen::VectorXd endpoint(Params& params, const RobotModel& robot) {
  const bool joints = params.has("joints"), position = params.has("position");
  if (joints == position) {
    throw ConfigError(params.path(), joints ? "give either joints or position, not both"
                                            : "expected joints (radians) or position");
  }
  if (joints) {
    Eigen::VectorXd q = params.vector("joints", robot.dof());
    params.finish();
    return q;
  }
  const Eigen::VectorXd p = params.vector("position", robot.task_map().task_dim());
  std::map<std::string, std::string> branch;
  for (const auto& [key, values] : robot.ik_branches()) {
    const std::string value = params.string(key, values.front());
    if (std::find(values.begin(), values.end(), value) == values.end()) {
      throw ConfigError(params.field(key),
                        "unknown value \"" + value + "\"; expected " + join_alternatives(values));
    }
    branch[key] = value;
  }
  params.finish();
  const IkResult ik = robot.inverse_kinematics(p, branch);
  if (!ik.ok) throw ConfigError(params.field("position"), ik.message);
  return ik.q;
}

/// No geodesic starts or ends where G is singular: refuse such an endpoint at `params`.
void require_regular(const Metric& metric, const Params& params, const Eigen::VectorXd& q) {
  const double rcond = metric_rcond(metric, q);
  if (!(rcond >= metric.singular_rcond())) {
    std::ostringstream msg;
    msg << "the metric is singular at q = (" << q.transpose() << ") (reciprocal condition " << rcond
        << "): no geodesic can start or end there";
    throw ConfigError(params.path(), msg.str());
  }
}

json matrix_rows(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

json vector_json(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

/// JSON has no NaN: a non-finite value is written as null rather than silently as a number.
json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

}  // namespace

Experiment load_experiment(const json& config) {
  Experiment ex;
  Params top(config, "", &ex.config);
  ex.name = top.string("name");
  // The name is the default result file name: keep it one plain path component.
  const bool plain =
      !ex.name.empty() && ex.name.front() != '.' &&
      std::all_of(ex.name.begin(), ex.name.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.';
      });
  if (!plain) {
    throw ConfigError(
        "name", "expected letters, digits, '_', '-' or '.' (not first), got \"" + ex.name + "\"");
  }
  top.string("description", "");

  Params robot = top.object("robot");
  const auto& robot_entry = robot_registry().find(robot.string("model"), robot.field("model"));
  ex.robot = robot_entry.make(robot);
  robot.finish();

  Params metric = top.object("metric");
  const auto& metric_entry = metric_registry().find(metric.string("type"), metric.field("type"));
  ex.metric = metric_entry.make(metric, *ex.robot);
  metric.finish();

  Params start = top.object("start");
  ex.q_start = endpoint(start, *ex.robot);
  Params goal = top.object("goal");
  ex.q_goal = endpoint(goal, *ex.robot);
  // An IK goal is the same pose for every 2π shift of its revolute angles: take the one nearest
  // the start. Joint goals are used exactly as given.
  if (goal.has("position")) ex.q_goal = ex.robot->nearest_equivalent(ex.q_goal, ex.q_start);
  require_regular(*ex.metric, start, ex.q_start);
  require_regular(*ex.metric, goal, ex.q_goal);
  ex.samples = top.integer("samples", ex.samples, 2, 1000001);

  const json& runs = top.raw("runs");
  if (!runs.is_array())
    throw ConfigError("runs", std::string("expected an array, got ") + runs.type_name());
  if (runs.empty()) throw ConfigError("runs", "expected at least one run");
  json& filled_runs = ex.config["runs"] = json::array();
  std::set<std::string> labels;
  for (size_t i = 0; i < runs.size(); ++i) {
    const std::string path = "runs[" + std::to_string(i) + "]";
    json& filled = filled_runs.emplace_back(json::object());
    Params run(runs[i], path, &filled);
    RunSpec spec;
    spec.label = run.string("label");
    if (!labels.insert(spec.label).second) {
      throw ConfigError(run.field("label"), "duplicate label \"" + spec.label + "\"");
    }
    // The integrator defaults to RK4 with its default steps; the filled config records it.
    json default_integrator = {{"type", "rk4"}};
    const json& integrator_node =
        run.has("integrator") ? run.raw("integrator") : default_integrator;
    json& filled_integrator = filled["integrator"];
    Params integrator(integrator_node, run.field("integrator"), &filled_integrator);
    const auto& integrator_entry =
        integrator_registry().find(integrator.string("type"), integrator.field("type"));
    std::unique_ptr<Integrator> made = integrator_entry.make(integrator);
    integrator.finish();

    Params bvp = run.object("bvp");
    const auto& bvp_entry = bvp_registry().find(bvp.string("type"), bvp.field("type"));
    spec.solver = bvp_entry.make(bvp, ex.robot->dof(), std::move(made));
    bvp.finish();
    run.finish();
    ex.runs.push_back(std::move(spec));
  }
  top.finish();
  return ex;
}

RunOutcome run_one(Experiment& ex, size_t index, const Progress& progress) {
  RunOutcome out;
  RunSpec& spec = ex.runs.at(index);
  out.label = spec.label;
  BvpProblem problem;
  problem.metric = ex.metric.get();
  problem.q_start = ex.q_start;
  problem.q_goal = ex.q_goal;
  std::tie(problem.lower, problem.upper) = ex.robot->joint_limits();
  problem.t_samples.resize(static_cast<size_t>(ex.samples));
  for (int i = 0; i < ex.samples; ++i) {
    problem.t_samples[static_cast<size_t>(i)] = static_cast<double>(i) / (ex.samples - 1);
  }
  if (progress.iteration) {
    problem.on_iteration = [&progress, index](int iteration, double error) {
      progress.iteration(index, iteration, error);
    };
  }
  out.bvp = spec.solver->solve(problem);
  if (!out.bvp.trajectory.empty()) {
    out.task = task_points(ex.robot->task_map(), out.bvp.trajectory.q);
    out.measures = compute_measures(*ex.metric, out.bvp.trajectory, out.task, ex.q_goal);
    out.has_measures = true;
    out.report = ex.robot->trajectory_report(out.bvp.trajectory.q, out.bvp.trajectory.qd);
  }
  return out;
}

json result_document(const Experiment& ex, const std::vector<RunOutcome>& outcomes) {
  json doc;
  doc["name"] = ex.name;
  doc["config"] = ex.config;
  doc["code_version"] = code_version();
  doc["machine"] = machine_description();
  doc["created"] = utc_timestamp();
  doc["q_start"] = vector_json(ex.q_start);
  doc["q_goal"] = vector_json(ex.q_goal);
  json& runs = doc["runs"] = json::array();
  for (const RunOutcome& o : outcomes) {
    json run;
    run["label"] = o.label;
    run["status"] = std::string(ToString(o.bvp.status));
    run["message"] = o.bvp.message;
    run["runtime_s"] = o.bvp.solve_time_s;
    run["iterations"] = o.bvp.iterations;
    run["rhs_evaluations"] = o.bvp.rhs_evaluations;
    run["initial_velocity"] = vector_json(o.bvp.initial_velocity);
    run["statistics"] = o.bvp.statistics;
    if (o.has_measures) {
      const Measures& m = o.measures;
      run["measures"] = {{"boundary_error", finite_or_null(m.boundary_error)},
                         {"straightness", finite_or_null(m.straightness)},
                         {"length", finite_or_null(m.length)},
                         {"energy", finite_or_null(m.energy)},
                         {"speed_variation", finite_or_null(m.speed_variation)},
                         {"max_jerk", finite_or_null(m.max_jerk)}};
      for (const auto& [key, value] : o.report) run["measures"][key] = finite_or_null(value);
      const Trajectory& t = o.bvp.trajectory;
      run["trajectory"] = {{"t", t.t},
                           {"q", matrix_rows(t.q)},
                           {"qd", matrix_rows(t.qd)},
                           {"qdd", matrix_rows(t.qdd)},
                           {"qddd", matrix_rows(t.qddd)},
                           {"task", matrix_rows(o.task)}};
    } else {
      run["measures"] = nullptr;
      run["trajectory"] = nullptr;
    }
    runs.push_back(std::move(run));
  }
  return doc;
}

json run_experiment(Experiment& ex, const Progress& progress, bool* all_converged) {
  std::vector<RunOutcome> outcomes;
  bool converged = true;
  for (size_t i = 0; i < ex.runs.size(); ++i) {
    outcomes.push_back(run_one(ex, i, progress));
    converged = converged && outcomes.back().bvp.status == SolveStatus::kConverged;
    if (progress.run_done) progress.run_done(i, outcomes.back());
  }
  if (all_converged != nullptr) *all_converged = converged;
  return result_document(ex, outcomes);
}

}  // namespace geo
