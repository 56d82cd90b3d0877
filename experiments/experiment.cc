#include "experiments/experiment.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include "core/version.h"
#include "experiments/baselines.h"
#include "experiments/drive_measures.h"
#include "experiments/machine.h"
#include "experiments/measures.h"
#include "experiments/paper_split.h"
#include "metrics/christoffel.h"
#include "metrics/penalty.h"

namespace geo {

namespace {

using nlohmann::json;

/// The rotation of a pose target: `rpy` (roll, pitch, yaw about fixed x, y, z: R = Rz Ry Rx, as
/// URDF) or a unit `quaternion` (x, y, z, w).
Eigen::Matrix3d target_rotation(Params& pose) {
  const bool rpy = pose.has("rpy"), quaternion = pose.has("quaternion");
  if (rpy == quaternion) {
    throw ConfigError(pose.path(), rpy ? "give either rpy or quaternion, not both"
                                       : "expected rpy (radians) or quaternion (x, y, z, w)");
  }
  if (rpy) {
    return rpy_rotation(pose.vector("rpy", 3));
  }
  const Eigen::VectorXd x = pose.vector("quaternion", 4);
  if (!(std::abs(x.norm() - 1.0) <= 1e-6)) {
    std::ostringstream msg;
    msg << "expected a unit quaternion (x, y, z, w), got norm " << x.norm();
    throw ConfigError(pose.field("quaternion"), msg.str());
  }
  return Eigen::Quaterniond(x[3], x[0], x[1], x[2]).normalized().toRotationMatrix();
}

/// Resolves `start` or `goal`: {"joints": [...]}, {"position": [...], "frame", "seed", <IK
/// branch keys>} or {"pose": {"position", "rpy" | "quaternion"}, "frame", "seed"}. Numerical IK
/// starts from `seed`, else from `default_seed`.
Eigen::VectorXd endpoint(Params& params, const RobotModel& robot,
                         const Eigen::VectorXd& default_seed) {
  const int given =
      int{params.has("joints")} + int{params.has("position")} + int{params.has("pose")};
  if (given != 1) {
    throw ConfigError(params.path(), given > 1 ? "give one of joints, position or pose"
                                               : "expected joints (radians), position or pose");
  }
  if (params.has("joints")) {
    Eigen::VectorXd q = params.vector("joints", robot.dof());
    params.finish();
    return q;
  }
  IkTarget target;
  target.frame = read_frame(params, robot);
  std::string at = "position";
  if (params.has("pose")) {
    at = "pose";
    if (!robot.has_orientation()) {
      throw ConfigError(params.field("pose"),
                        std::string(robot.name()) + " has no frame orientations: give a position");
    }
    Params pose = params.object("pose");
    target.position = pose.vector("position", 3);
    target.rotation = target_rotation(pose);
    pose.finish();
  } else {
    target.position = params.vector("position", robot.position_dim());
  }
  for (const auto& [key, values] : robot.ik_branches()) {
    const std::string value = params.string(key, values.front());
    if (std::find(values.begin(), values.end(), value) == values.end()) {
      throw ConfigError(params.field(key),
                        "unknown value \"" + value + "\"; expected " + join_alternatives(values));
    }
    target.branch[key] = value;
  }
  const Eigen::VectorXd seed =
      params.has("seed") ? params.vector("seed", robot.dof()) : default_seed;
  params.finish();
  const IkResult ik = robot.inverse_kinematics(target, seed);
  if (!ik.ok) throw ConfigError(params.field(at), ik.message);
  return ik.q;
}

/// The metric a config object names (`type` and its parameters), for `robot`.
std::unique_ptr<Metric> make_metric(Params& params, const RobotModel& robot) {
  std::unique_ptr<Metric> metric =
      metric_registry().find(params.string("type"), params.field("type")).make(params, robot);
  params.finish();
  return metric;
}

/// The metric of `type` with its default parameters, for `robot`.
std::unique_ptr<Metric> default_metric(const std::string& type, const RobotModel& robot) {
  const json node = {{"type", type}};
  Params params(node, "", nullptr);
  return make_metric(params, robot);
}

/// "" when G is regular at q; else "is singular at q = (...) (reciprocal condition r)", the
/// predicate of every message about a singular endpoint.
std::string singular_at(const Metric& metric, const Eigen::VectorXd& q) {
  const double rcond = metric_rcond(metric, q);
  if (rcond >= metric.singular_rcond()) return "";
  std::ostringstream msg;
  msg << "is singular at q = (" << q.transpose() << ") (reciprocal condition " << rcond << ")";
  return msg.str();
}

/// No geodesic starts or ends where G is singular: refuse such an endpoint at `params`.
void require_regular(const Metric& metric, const Params& params, const Eigen::VectorXd& q) {
  const std::string singular = singular_at(metric, q);
  if (!singular.empty()) {
    throw ConfigError(params.path(),
                      "the metric " + singular + ": no geodesic can start or end there");
  }
}

/// The largest excursion of the rows of `q` beyond the joint limits (0 inside), and where.
double limit_excursion(const RobotModel& robot, const Eigen::MatrixXd& q, Eigen::Index* joint,
                       Eigen::Index* sample) {
  const auto [lower, upper] = robot.joint_limits();
  double worst = 0.0;
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    for (Eigen::Index j = 0; j < lower.size(); ++j) {
      const double out = std::max(lower[j] - q(i, j), q(i, j) - upper[j]);
      if (out > worst) {
        worst = out;
        *joint = j;
        *sample = i;
      }
    }
  }
  return worst;
}

/// "" inside the joint limits; else which joint is outside them, and by how much.
std::string outside_limits(const RobotModel& robot, const Eigen::VectorXd& q) {
  Eigen::Index j = 0, row = 0;
  if (limit_excursion(robot, q.transpose(), &j, &row) > 0.0) {
    const JointInfo& joint = robot.joints()[static_cast<size_t>(j)];
    std::ostringstream msg;
    msg << "joint " << j << " (" << joint.name << ") = " << q[j]
        << " is outside the robot's limits [" << joint.lower << ", " << joint.upper << "]";
    return msg.str();
  }
  return "";
}

/// No plan starts or ends outside the robot's joint limits: refuse such an endpoint.
void require_within_limits(const RobotModel& robot, const Params& params,
                           const Eigen::VectorXd& q) {
  const std::string outside = outside_limits(robot, q);
  if (!outside.empty()) throw ConfigError(params.path(), outside);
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

/// JSON has no NaN: a non-finite value is written as null rather than silently as a number.
json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

/// One run of an entry's sweep: the run object with the swept values put in.
struct SweptRun {
  json node;
  std::string sweep_of;            ///< the entry's label; empty when it has no sweep
  json values;                     ///< swept values by short name
  std::vector<std::string> paths;  ///< the swept dotted paths
};

std::vector<std::string> split_path(const std::string& dotted) {
  std::vector<std::string> parts;
  size_t from = 0;
  for (;;) {
    const size_t dot = dotted.find('.', from);
    parts.push_back(dotted.substr(from, dot - from));
    if (dot == std::string::npos) return parts;
    from = dot + 1;
  }
}

/// "4", "1e-10", or a string value without its quotes: how a swept value reads in a label.
std::string value_text(const json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

/// Expands `"sweep": {"integrator.steps": [4, 8]}` into one run per value (lists zipped),
/// labelled "<label> steps=4"; an entry without a sweep is returned as it is.
std::vector<SweptRun> expand_sweep(const json& entry, const std::string& path) {
  if (!entry.is_object() || !entry.contains("sweep")) return {SweptRun{entry, "", nullptr, {}}};
  const std::string where = path + ".sweep";
  const json& sweep = entry.at("sweep");
  if (!sweep.is_object() || sweep.empty()) {
    throw ConfigError(where,
                      "expected an object of dotted paths to lists of values, e.g. "
                      "{\"integrator.steps\": [4, 8, 16]}");
  }
  if (entry.contains("baseline"))
    throw ConfigError(where, "a baseline run has no bvp or integrator to sweep");
  std::vector<std::string> paths, shorts;
  size_t count = 0;
  for (const auto& [key, values] : sweep.items()) {
    const std::vector<std::string> parts = split_path(key);
    const bool named = std::none_of(parts.begin(), parts.end(),
                                    [](const std::string& part) { return part.empty(); });
    if (parts.size() < 2 || !named || (parts[0] != "bvp" && parts[0] != "integrator")) {
      throw ConfigError(where + "." + key,
                        "expected a dotted path starting with bvp. or integrator. (e.g. "
                        "integrator.steps)");
    }
    if (!values.is_array() || values.empty())
      throw ConfigError(where + "." + key, "expected a non-empty array of values");
    if (values.size() > kMaxSweepValues) {
      throw ConfigError(where + "." + key, "expected at most " + std::to_string(kMaxSweepValues) +
                                               " values, got " + std::to_string(values.size()));
    }
    if (paths.empty()) count = values.size();
    if (values.size() != count) {
      throw ConfigError(where + "." + key, "expected as many values as " + paths.front() + " (" +
                                               std::to_string(count) + "), got " +
                                               std::to_string(values.size()));
    }
    paths.push_back(key);
    shorts.push_back(parts.back());
  }
  // Short names (the last path component) unless two paths share one.
  const bool ambiguous = std::set<std::string>(shorts.begin(), shorts.end()).size() < shorts.size();
  if (ambiguous) shorts = paths;
  const std::string label = entry.contains("label") && entry.at("label").is_string()
                                ? entry.at("label").get<std::string>()
                                : std::string();
  std::vector<SweptRun> runs;
  for (size_t k = 0; k < count; ++k) {
    SweptRun run{entry, label, json::object(), paths};
    run.node.erase("sweep");
    std::string suffix;
    for (size_t j = 0; j < paths.size(); ++j) {
      const json& value = sweep.at(paths[j]).at(k);
      const std::vector<std::string> parts = split_path(paths[j]);
      // The integrator is optional (rk4 by default): sweep into the default when absent.
      if (parts[0] == "integrator" && !run.node.contains("integrator"))
        run.node["integrator"] = {{"type", "rk4"}};
      json* at = &run.node;
      std::string walked = path;
      for (size_t c = 0; c + 1 < parts.size(); ++c) {
        walked += "." + parts[c];
        if (!at->contains(parts[c])) (*at)[parts[c]] = json::object();
        at = &(*at)[parts[c]];
        if (!at->is_object())
          throw ConfigError(
              walked, std::string("expected an object to sweep into, got ") + at->type_name());
      }
      (*at)[parts.back()] = value;
      run.values[shorts[j]] = value;
      suffix += (j == 0 ? "" : ", ") + shorts[j] + "=" + value_text(value);
    }
    if (run.node.contains("label") && run.node["label"].is_string())
      run.node["label"] = label + " " + suffix;
    runs.push_back(std::move(run));
  }
  return runs;
}

/// The task line as a first guess (`bvp.initial_guess: "task_line"`, docs/theory.md §11): the
/// tip's position p(t) = p0 + t Δp through IK at 101 times — the closed form's own branch
/// handling where the robot has as many position coordinates as joints (task_line()), numerical
/// IK from the previous sample otherwise — with q̇ = J⁺(q) Δp (the least-norm joint velocity
/// along the line), and the drift of a redundant robot's IK from q_goal at t = 1 spread linearly
/// over the line so that the guess ends at q_goal. A ConfigError at `field` when IK fails.
Trajectory task_line_guess(const RobotModel& robot, const Metric& metric, const Eigen::VectorXd& q0,
                           const Eigen::VectorXd& q1, const std::string& field) {
  const std::vector<double> t = sample_times(101);
  if (robot.position_dim() == robot.dof()) {
    const CartesianLineResult line = task_line(robot, metric, false, q0, q1, t);
    if (!line.ok) throw ConfigError(field, "no task-line guess: " + line.message);
    Trajectory g = line.trajectory;
    const Eigen::VectorXd miss = q1 - g.q.bottomRows(1).transpose();
    for (size_t i = 0; i < t.size(); ++i)
      g.q.row(static_cast<Eigen::Index>(i)) += t[i] * miss.transpose();
    return g;
  }
  const Eigen::VectorXd p0 = robot.frame_position(q0, 0), dp = robot.frame_position(q1, 0) - p0;
  Trajectory g;
  g.t = t;
  g.q.resize(static_cast<Eigen::Index>(t.size()), robot.dof());
  g.qd.resizeLike(g.q);
  Eigen::VectorXd q = q0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (i > 0) {
      IkTarget target;
      target.frame = 0;
      target.position = p0 + t[i] * dp;
      const IkResult ik = robot.inverse_kinematics(target, q);
      if (!ik.ok) {
        std::ostringstream msg;
        msg << "no task-line guess: IK fails at t = " << t[i] << ": " << ik.message;
        throw ConfigError(field, msg.str());
      }
      q = robot.nearest_equivalent(ik.q, q);
    }
    g.q.row(static_cast<Eigen::Index>(i)) = q.transpose();
    const Eigen::MatrixXd J = robot.frame_jacobian(q, 0);
    g.qd.row(static_cast<Eigen::Index>(i)) =
        J.completeOrthogonalDecomposition().solve(dp).transpose();
  }
  const Eigen::VectorXd miss = q1 - g.q.bottomRows(1).transpose();
  for (size_t i = 0; i < t.size(); ++i) {
    g.q.row(static_cast<Eigen::Index>(i)) += t[i] * miss.transpose();
    g.qd.row(static_cast<Eigen::Index>(i)) += miss.transpose();
  }
  return g;
}

/// The first guess of `"initial_guess": [v0]`: q̇(0) = v0, and the joint line elsewhere.
Trajectory velocity_guess(const Eigen::VectorXd& v0, const Eigen::VectorXd& q0,
                          const Eigen::VectorXd& q1) {
  Trajectory g;
  g.t = {0.0, 1.0};
  g.q.resize(2, q0.size());
  g.q.row(0) = q0.transpose();
  g.q.row(1) = q1.transpose();
  g.qd.resize(2, q0.size());
  g.qd.row(0) = v0.transpose();
  g.qd.row(1) = (q1 - q0).transpose();
  return g;
}

/// The paper's way (experiments/paper_split.h): only on paper_mobile_manipulator, whose
/// parameters it reads from the filled robot config; `wheel_metric` and `steps` from the
/// baseline object. The endpoints must have eq 14's wheel angles.
std::unique_ptr<BvpSolver> make_paper_split(const Experiment& ex, Params& baseline) {
  const json& robot = ex.config.at("robot");
  if (robot.value("model", "") != "paper_mobile_manipulator") {
    throw ConfigError(baseline.field("kind"),
                      "paper_split plans the paper's robot: robot.model must be "
                      "paper_mobile_manipulator");
  }
  PaperSplitSetup setup;
  setup.d = robot.value("d", setup.d);
  setup.h = robot.value("h", setup.h);
  setup.l2 = robot.value("l2", setup.l2);
  setup.l3 = robot.value("l3", setup.l3);
  setup.r = robot.value("r", setup.r);
  setup.b = robot.value("b", setup.b);
  setup.wheel_metric =
      baseline.choice("wheel_metric", {"paper_wheel", "wheel_arc_length"}, "paper_wheel");
  setup.steps = baseline.integer("steps", setup.steps, 1, 1000000);
  auto solver = std::make_unique<PaperSplit>(setup);
  Eigen::Vector2d theta;
  std::string error;
  for (const auto& [q, field] : {std::pair{&ex.q_start, "start"}, std::pair{&ex.q_goal, "goal"}}) {
    if (!solver->wheel_angles((*q)[0], (*q)[1], (*q)[2], &theta, &error))
      throw ConfigError(baseline.field("kind"), std::string(field) + ": " + error);
  }
  return solver;
}

/// A run's `label`, `repeat`, `trajectory` (not in a batch, whose own `trajectories` says what is
/// stored; a swept run stores none by default) and its own `metric`, regular at the endpoints.
void read_run_basics(Params& run, const Experiment& ex, bool check_endpoints, bool swept,
                     RunSpec& spec) {
  spec.label = run.string("label");
  spec.repeat = run.integer("repeat", 1, 1, kMaxRepeat);
  if (check_endpoints) spec.trajectory = run.boolean("trajectory", !swept);
  if (run.has("metric")) {
    Params metric = run.object("metric");
    spec.metric = make_metric(metric, *ex.robot);
    if (check_endpoints) {
      require_regular(*spec.metric, metric, ex.q_start);
      require_regular(*spec.metric, metric, ex.q_goal);
    }
  }
}

/// A run's `constraint`: no_slip by default on a drive base, for BVP strategies; baselines
/// interpolate, so they plan under none (their slip is measured). no_slip needs a drive base and
/// a metric with a forced acceleration other than the penalty metric.
void read_constraint(Params& run, const Experiment& ex, bool is_baseline, RunSpec& spec) {
  const DriveBase* drive = ex.robot->drive_base();
  const std::string constraint =
      run.choice("constraint", {"no_slip", "none"}, drive && !is_baseline ? "no_slip" : "none");
  spec.no_slip = constraint == "no_slip";
  if (!spec.no_slip) return;
  const Metric& metric = spec.metric ? *spec.metric : *ex.metric;
  if (drive == nullptr) {
    throw ConfigError(run.field("constraint"),
                      "no_slip needs a robot with a differential-drive base (a mobile model); " +
                          std::string(ex.robot->name()) + " has none");
  }
  if (is_baseline) {
    throw ConfigError(run.field("constraint"),
                      "a baseline interpolates and plans under no constraint: give \"none\"");
  }
  if (dynamic_cast<const PenaltyMetric*>(&metric) != nullptr) {
    throw ConfigError(run.field("constraint"),
                      "the penalty metric equals its base metric on the allowed velocities: "
                      "plan no_slip with the base metric, or the penalty metric with \"none\"");
  }
  if (!metric.has_forced_acceleration()) {
    throw ConfigError(run.field("constraint"), "metric " + std::string(metric.name()) +
                                                   " has no forced acceleration, which the "
                                                   "no-slip flow needs");
  }
}

/// The metric whose straight lines a baseline of `kind` follows (null for the joint-space
/// baselines): arc length for cartesian_line, the pose metric for pose_line, each on the robots
/// it can plan.
std::unique_ptr<Metric> baseline_line_metric(BaselineKind kind, const RobotModel& robot,
                                             const Params& baseline) {
  if (kind == BaselineKind::kCartesianLine) {
    if (robot.position_dim() != robot.dof()) {
      throw ConfigError(baseline.field("kind"),
                        "cartesian_line needs as many joints as position coordinates; " +
                            std::string(robot.name()) + " has " + std::to_string(robot.dof()) +
                            " joints and " + std::to_string(robot.position_dim()) + " coordinates");
    }
    return default_metric("arc_length", robot);
  }
  if (kind == BaselineKind::kPoseLine) {
    if (!robot.has_orientation() || robot.dof() != 6) {
      throw ConfigError(baseline.field("kind"),
                        "pose_line needs a 6-joint model with frame orientations; " +
                            std::string(robot.name()) + " has " + std::to_string(robot.dof()) +
                            " joints" + (robot.has_orientation() ? "" : " and no orientations"));
    }
    return default_metric("pose", robot);
  }
  return nullptr;
}

/// A baseline run (`baseline`, in place of `bvp` and `integrator`): its `kind` and options.
void build_baseline_run(Params& run, const Experiment& ex, const std::string& path,
                        bool has_integrator, RunSpec& spec) {
  if (run.has("bvp")) throw ConfigError(path, "give either bvp or baseline, not both");
  if (has_integrator)
    throw ConfigError(run.field("integrator"), "a baseline does not use an integrator");
  Params baseline = run.object("baseline");
  spec.baseline = baseline.string("kind");
  if (spec.baseline == "paper_split") {
    spec.solver = make_paper_split(ex, baseline);
    baseline.finish();
    return;
  }
  const std::optional<BaselineKind> kind = BaselineKindFromString(spec.baseline);
  if (!kind) {
    throw ConfigError(baseline.field("kind"), "unknown baseline \"" + spec.baseline +
                                                  "\"; expected \"joint_linear\", \"quintic\", "
                                                  "\"cartesian_line\", \"pose_line\" or "
                                                  "\"paper_split\"");
  }
  baseline.finish();
  std::unique_ptr<Metric> line_metric = baseline_line_metric(*kind, *ex.robot, baseline);
  spec.solver = std::make_unique<Baseline>(*kind, *ex.robot, std::move(line_metric));
}

/// A run's `integrator`, RK4 with its default steps when absent; the filled config records it.
std::unique_ptr<Integrator> read_integrator(Params& run, bool has_integrator, json& filled) {
  json default_integrator = {{"type", "rk4"}};
  const json& integrator_node = has_integrator ? run.raw("integrator") : default_integrator;
  json& filled_integrator = filled["integrator"];
  Params integrator(integrator_node, run.field("integrator"), &filled_integrator);
  const auto& integrator_entry =
      integrator_registry().find(integrator.string("type"), integrator.field("type"));
  std::unique_ptr<Integrator> made = integrator_entry.make(integrator);
  integrator.finish();
  return made;
}

/// `bvp.initial_guess` (present): "joint_line", "task_line" (built here, or by set_endpoints()
/// in a batch) or a vector q̇(0) with the joint line elsewhere. With via points every leg starts
/// from its own joint line.
void read_initial_guess(Params& bvp, const Experiment& ex, bool check_endpoints, RunSpec& spec) {
  const json& guess = bvp.raw("initial_guess");
  const std::string field = bvp.field("initial_guess");
  if (!ex.via.empty() && guess != "joint_line")
    throw ConfigError(field, "with via points every leg starts from its own joint line");
  if (guess.is_string()) {
    spec.guess_kind = bvp.choice("initial_guess", {"joint_line", "task_line"}, "joint_line");
    if (spec.guess_kind == "task_line" && check_endpoints) {
      const Metric& metric = spec.metric ? *spec.metric : *ex.metric;
      spec.guess = task_line_guess(*ex.robot, metric, ex.q_start, ex.q_goal, field);
    }
    return;
  }
  spec.guess_velocity = bvp.vector("initial_guess", ex.robot->dof());
  spec.guess_kind = "vector";
  spec.guess = velocity_guess(spec.guess_velocity, ex.q_start, ex.q_goal);
}

/// A BVP run: its integrator and its `bvp` strategy. A strategy that uses no integrator refuses
/// one given, and the filled config drops the default.
void build_bvp_run(Params& run, const Experiment& ex, bool has_integrator, bool check_endpoints,
                   json& filled, RunSpec& spec) {
  std::unique_ptr<Integrator> integrator = read_integrator(run, has_integrator, filled);
  Params bvp = run.object("bvp");
  if (bvp.has("initial_guess")) read_initial_guess(bvp, ex, check_endpoints, spec);
  const auto& bvp_entry = bvp_registry().find(bvp.string("type"), bvp.field("type"));
  spec.solver = bvp_entry.make(bvp, ex.robot->dof(), std::move(integrator));
  bvp.finish();
  if (!spec.solver->uses_integrator()) {
    if (has_integrator) {
      throw ConfigError(run.field("integrator"),
                        std::string(spec.solver->name()) + " does not use an integrator");
    }
    filled.erase("integrator");
  }
}

/// Builds one run from its (expanded) config object, recording it with defaults in `filled`.
/// `check_endpoints` false (a batch): what depends on the endpoints is left to set_endpoints(),
/// and the batch's own `trajectories` says what is stored. `swept`: the run is one value of a
/// sweep, whose trajectory is not stored by default.
RunSpec build_run(const Experiment& ex, const json& node, const std::string& path, json& filled,
                  bool check_endpoints, bool swept) {
  Params run(node, path, &filled);
  RunSpec spec;
  read_run_basics(run, ex, check_endpoints, swept, spec);
  const bool has_integrator = run.has("integrator");
  const bool is_baseline = run.has("baseline");
  read_constraint(run, ex, is_baseline, spec);
  if (is_baseline) {
    build_baseline_run(run, ex, path, has_integrator, spec);
  } else {
    build_bvp_run(run, ex, has_integrator, check_endpoints, filled, spec);
  }
  run.finish();
  return spec;
}

/// A task line that fails at fewer samples is tried again at about this many before its
/// verdict counts (docs/theory.md §13).
constexpr int kCertificateSamples = 2001;

/// The closed-form reference (docs/theory.md §2, §4): for metrics whose geodesics are straight
/// task lines, the cartesian line through IK; for the pose metric of a 6-joint arm, the pose
/// line; when it exists and ends at q_goal.
void find_reference(Experiment& ex) {
  if (!ex.via.empty()) {
    ex.reference_note = "none: the plan passes via points (its legs are separate geodesics)";
    return;
  }
  const bool straight = ex.metric->straight_line_geodesics();
  const bool pose = ex.metric->pose_line_geodesics();
  // A position line is the only Euclidean geodesic between its ends, and a smooth geodesic of a
  // pullback of it maps onto one: without the line's lift there is none (docs/theory.md §13).
  // Rotations have more than one geodesic, so a missing pose line proves nothing.
  ex.closed_form_applies =
      straight && ex.robot->position_dim() == ex.robot->dof() && !ex.robot->ik_branches().empty();
  ex.no_geodesic.clear();
  ex.reference = Trajectory{};
  if (!straight && !pose) {
    ex.reference_note = "none: the " + std::string(ex.metric->name()) +
                        " metric's geodesics are not straight task-space lines";
    return;
  }
  CartesianLineResult line =
      task_line(*ex.robot, *ex.metric, pose, ex.q_start, ex.q_goal, sample_times(ex.samples));
  // A failure at coarse samples may be the jump test misjudging a strongly curved lift (near
  // an endpoint close to the singular set): the verdict is the line's on a grid of about
  // kCertificateSamples times, then (for a jump) ten times finer, grids that contain the samples
  // and whose rows give the reference when it exists. Measured on 3000 random pairs of the paper
  // arm: at 21 samples the jump test misjudges 95 lifts, at 2001 times 3 (docs/theory.md §13).
  for (const int level : {kCertificateSamples, 10 * kCertificateSamples}) {
    if (line.ok || !line.started || ex.samples >= level) break;
    if (line.message.find("more than its velocity explains") == std::string::npos &&
        level > kCertificateSamples)
      break;  // IK failed or J was singular at a sample: no finer grid changes that
    const int k = (level - 2) / (ex.samples - 1) + 1;
    CartesianLineResult fine = task_line(*ex.robot, *ex.metric, pose, ex.q_start, ex.q_goal,
                                         sample_times((ex.samples - 1) * k + 1));
    if (fine.ok) {
      Trajectory& f = fine.trajectory;
      Trajectory coarse;
      coarse.t = sample_times(ex.samples);
      for (Eigen::MatrixXd* M : {&coarse.q, &coarse.qd, &coarse.qdd, &coarse.qddd})
        M->resize(ex.samples, f.q.cols());
      for (Eigen::Index i = 0; i < ex.samples; ++i) {
        coarse.q.row(i) = f.q.row(i * k);
        coarse.qd.row(i) = f.qd.row(i * k);
        coarse.qdd.row(i) = f.qdd.row(i * k);
        coarse.qddd.row(i) = f.qddd.row(i * k);
      }
      f = std::move(coarse);
    }
    line = std::move(fine);
  }
  if (!line.ok) {
    ex.reference_note = "none: " + line.message;
    if (ex.closed_form_applies && line.started) ex.no_geodesic = line.message;
    return;
  }
  const Eigen::VectorXd end = line.trajectory.q.bottomRows(1).transpose();
  const double miss = (end - ex.q_goal).cwiseAbs().maxCoeff();
  if (!(miss < kPlanEndTol)) {
    // The same tip position, whole turns of some revolute joints away?
    const Eigen::VectorXd turns = (ex.q_goal - end) / (2.0 * M_PI);
    const bool whole_turns = ((turns.array() - turns.array().round()).abs() < 1e-9).all() &&
                             turns.cwiseAbs().maxCoeff() > 0.5;
    std::ostringstream msg;
    msg << "none: the " << (pose ? "pose" : "cartesian") << " line on IK branch "
        << branch_text(line.branch) << " ends at q = (" << end.transpose() << "), " << miss
        << " from q_goal ("
        << (whole_turns ? "the goal's tip position, but whole turns of a joint away"
                        : "the goal is on another IK branch")
        << ")";
    ex.reference_note = msg.str();
    if (ex.closed_form_applies) ex.no_geodesic = msg.str().substr(6);
    return;
  }
  ex.reference = line.trajectory;
  ex.reference_note = pose ? "pose_line (closed form IK along the position segment and the "
                             "constant-axis rotation)"
                           : "cartesian_line (closed form IK along the task segment)";
}

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const size_t mid = x.size() / 2;
  return x.size() % 2 == 1 ? x[mid] : 0.5 * (x[mid - 1] + x[mid]);
}

/// Bit-identical matrices, NaN equal to NaN.
bool identical(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.array() == b.array() || (a.array().isNaN() && b.array().isNaN())).all();
}

/// Whether two solves of the same problem gave the same result (all but the time).
bool same_result(const BvpResult& a, const BvpResult& b) {
  const auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  const Trajectory &ta = a.trajectory, &tb = b.trajectory;
  return a.status == b.status && a.message == b.message && a.iterations == b.iterations &&
         a.rhs_evaluations == b.rhs_evaluations && same(a.boundary_error, b.boundary_error) &&
         identical(a.initial_velocity, b.initial_velocity) && a.statistics == b.statistics &&
         ta.t == tb.t && identical(ta.q, tb.q) && identical(ta.qd, tb.qd) &&
         identical(ta.qdd, tb.qdd) && identical(ta.qddd, tb.qddd);
}

/// The plan through the experiment's via points (docs/theory.md §10): each leg its own BVP
/// between consecutive points, solved once to measure its length L_k (sampled, Simpson), the
/// legs then timed in proportion to their lengths, τ_k = Σ_{j<k} L_j / Σ L_j — the least total
/// energy of any timing of the same legs, (Σ L_k)², at a speed continuous across the joins —
/// and solved again (the same deterministic solve) for the samples of the whole plan that fall
/// in each. The result's counters are the first pass's, its statistics their sum
/// (BvpStatistics::operator+=); its status is the first failing leg's.
BvpResult solve_through(const Experiment& ex, BvpSolver& solver, const Metric& metric,
                        const BvpProblem& whole, std::vector<LegOutcome>* legs) {
  std::vector<Eigen::VectorXd> points{ex.q_start};
  points.insert(points.end(), ex.via.begin(), ex.via.end());
  points.push_back(ex.q_goal);
  const size_t L = points.size() - 1;
  legs->assign(L, LegOutcome{});
  BvpResult out;
  out.status = SolveStatus::kConverged;
  out.message = "";
  std::vector<double> lengths(L);
  std::vector<double> coarse = sample_times(101);
  for (size_t k = 0; k < L; ++k) {
    BvpProblem p = whole;
    p.q_start = points[k];
    p.q_goal = points[k + 1];
    p.initial_guess = nullptr;
    p.t_samples = coarse;
    BvpResult r = solver.solve(p);
    LegOutcome& leg = (*legs)[k];
    leg.status = r.status;
    leg.message = r.message;
    leg.iterations = r.iterations;
    leg.boundary_error = r.boundary_error;
    out.iterations += r.iterations;
    out.rhs_evaluations += r.rhs_evaluations;
    out.solve_time_s += r.solve_time_s;
    out.boundary_error = std::max(out.boundary_error, r.boundary_error);
    out.statistics += r.statistics;
    if (r.status != SolveStatus::kConverged || r.trajectory.empty()) {
      out.status = r.status;
      out.message = "leg " + std::to_string(k) + ": " + r.message;
      out.trajectory = Trajectory{};
      return out;
    }
    Eigen::VectorXd speed(r.trajectory.q.rows());
    const auto data = metric.make_data();
    for (Eigen::Index i = 0; i < speed.size(); ++i) {
      speed[i] = std::sqrt(std::max(0.0, metric.speed(r.trajectory.q.row(i).transpose(),
                                                      r.trajectory.qd.row(i).transpose(), *data)));
    }
    lengths[k] = leg.length = integrate_samples(speed, 0.0, 1.0);
  }
  double total = 0.0;
  for (double l : lengths) total += l;
  std::vector<double> tau(L + 1, 0.0);
  for (size_t k = 0; k < L; ++k)
    tau[k + 1] = total > 0.0 ? tau[k] + lengths[k] / total
                             : static_cast<double>(k + 1) / static_cast<double>(L);
  tau[L] = 1.0;
  // The whole plan at the run's samples, leg by leg.
  const std::vector<double>& t = whole.t_samples;
  const auto m = static_cast<Eigen::Index>(t.size());
  const int n = metric.dimension();
  Trajectory& traj = out.trajectory;
  traj.t = t;
  for (Eigen::MatrixXd* M : {&traj.q, &traj.qd, &traj.qdd, &traj.qddd}) M->resize(m, n);
  Eigen::VectorXd previous_end_velocity;
  size_t i = 0;
  for (size_t k = 0; k < L; ++k) {
    const double span = tau[k + 1] - tau[k];
    const bool last = k + 1 == L;
    std::vector<double> local{0.0};
    std::vector<Eigen::Index> rows;
    for (; i < t.size() && (t[i] < tau[k + 1] || last); ++i) {
      const double s = std::clamp((t[i] - tau[k]) / span, 0.0, 1.0);
      if (s > local.back() || (rows.empty() && s == 0.0)) {
        if (!(rows.empty() && s == 0.0)) local.push_back(s);
      }
      rows.push_back(static_cast<Eigen::Index>(i));
    }
    if (local.back() != 1.0) local.push_back(1.0);
    BvpProblem p = whole;
    p.q_start = points[k];
    p.q_goal = points[k + 1];
    p.initial_guess = nullptr;
    p.t_samples = local;
    p.on_iteration = nullptr;
    const BvpResult r = solver.solve(p);
    LegOutcome& leg = (*legs)[k];
    leg.t_start = tau[k];
    leg.t_end = tau[k + 1];
    if (r.status != SolveStatus::kConverged || r.trajectory.empty()) {
      out.status = r.status;
      out.message = "leg " + std::to_string(k) + " (sampling pass): " + r.message;
      out.trajectory = Trajectory{};
      return out;
    }
    const Trajectory& lt = r.trajectory;
    // Row j of the leg's samples is local[j]; each whole-plan sample maps to its local time.
    for (const Eigen::Index row : rows) {
      const double s = std::clamp((t[static_cast<size_t>(row)] - tau[k]) / span, 0.0, 1.0);
      const auto it = std::lower_bound(local.begin(), local.end(), s);
      const auto j = static_cast<Eigen::Index>(it - local.begin());
      traj.q.row(row) = lt.q.row(j);
      traj.qd.row(row) = lt.qd.row(j) / span;
      traj.qdd.row(row) = lt.qdd.row(j) / (span * span);
      traj.qddd.row(row) = lt.qddd.row(j) / (span * span * span);
    }
    const Eigen::VectorXd start_velocity = lt.qd.row(0).transpose() / span;
    if (k == 0) out.initial_velocity = start_velocity;
    if (k > 0)
      (*legs)[k - 1].velocity_jump = (start_velocity - previous_end_velocity).cwiseAbs().maxCoeff();
    previous_end_velocity = lt.qd.bottomRows(1).transpose() / span;
  }
  std::ostringstream msg;
  msg << "converged through " << ex.via.size() << " via point" << (ex.via.size() == 1 ? "" : "s")
      << " (" << L << " legs, C0, timed by length)";
  out.message = msg.str();
  return out;
}

}  // namespace

int stored_values_per_sample(const RobotModel& robot, bool timing) {
  const int n = robot.dof();
  return 4 * n + 3 + (robot.drive_base() != nullptr ? 2 : 0) + (timing ? 3 * n + 1 : 0);
}

json vector_json(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

std::vector<double> sample_times(int samples) {
  std::vector<double> t(static_cast<size_t>(samples));
  for (int i = 0; i < samples; ++i)
    t[static_cast<size_t>(i)] = static_cast<double>(i) / (samples - 1);
  return t;
}

namespace {

// The steps of load_experiment, in the order it takes them. Each reads its own keys of the
// config, so a config with several mistakes is refused at the first in this order.

/// `name`, the default result file name (so one plain path component), and `description`.
void read_header(Params& top, Experiment& ex) {
  ex.name = top.string("name");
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
}

/// `robot` (its files resolved against `base_dir`) and the experiment's `metric` on it.
void load_robot_and_metric(Params& top, const std::string& base_dir, Experiment& ex) {
  Params robot = top.object("robot");
  const auto& robot_entry = robot_registry().find(robot.string("model"), robot.field("model"));
  ex.robot = robot_entry.make(robot, base_dir);
  robot.finish();

  Params metric = top.object("metric");
  ex.metric = make_metric(metric, *ex.robot);
}

/// `start` and `goal`, resolved to joints: both regular points of the metric, within the joint
/// limits.
void load_start_and_goal(Params& top, Experiment& ex) {
  Params start = top.object("start");
  ex.q_start = endpoint(start, *ex.robot, ex.robot->neutral());
  Params goal = top.object("goal");
  ex.q_goal = endpoint(goal, *ex.robot, ex.q_start);
  // An IK goal is the same pose for every 2π shift of its revolute angles: take the one nearest
  // the start. Joint goals are used exactly as given.
  if (!goal.has("joints")) ex.q_goal = ex.robot->nearest_equivalent(ex.q_goal, ex.q_start);
  require_regular(*ex.metric, start, ex.q_start);
  require_regular(*ex.metric, goal, ex.q_goal);
  require_within_limits(*ex.robot, start, ex.q_start);
  require_within_limits(*ex.robot, goal, ex.q_goal);
}

/// A batch's endpoints, from `read_endpoints` in place of start and goal; a batch plans
/// point-to-point problems, so `via` is refused.
void load_batch_endpoints(Params& top, const EndpointReader& read_endpoints, Experiment& ex) {
  read_endpoints(ex, top);
  if (top.has("via")) throw ConfigError("via", "a batch plans point-to-point problems");
}

/// `via` (present): the points between start and goal, joined C0, each resolved like an
/// endpoint from the previous one, regular, within the limits and apart from its neighbours.
void load_via_points(Params& top, Experiment& ex) {
  const std::string join = top.choice("join", {"C0", "C1"}, "C0");
  if (join == "C1") {
    throw ConfigError(
        "join",
        "C1 joins of geodesic legs are over-determined: a geodesic leg is fixed by its two end "
        "points, so a continuous velocity at a via point adds n conditions with at most one "
        "free unknown (the time of passage); no strategy can join geodesic legs C1 unless the "
        "via point lies on the geodesic through its neighbours (docs/theory.md §10). Use C0");
  }
  std::vector<Params> points = top.objects("via", 100);
  Eigen::VectorXd previous = ex.q_start;
  for (size_t i = 0; i < points.size(); ++i) {
    Params& point = points[i];
    const bool ik = !point.has("joints");
    Eigen::VectorXd q = endpoint(point, *ex.robot, previous);
    if (ik) q = ex.robot->nearest_equivalent(q, previous);
    require_regular(*ex.metric, point, q);
    require_within_limits(*ex.robot, point, q);
    if ((q - previous).cwiseAbs().maxCoeff() < 1e-9) {
      throw ConfigError(point.path(), i == 0 ? "repeats the start point"
                                             : "repeats via[" + std::to_string(i - 1) + "]");
    }
    ex.via.push_back(q);
    previous = q;
  }
  if ((ex.q_goal - previous).cwiseAbs().maxCoeff() < 1e-9)
    throw ConfigError(points.back().path(), "repeats the goal");
}

/// `measure_metrics` (present): an array of metric objects, no type twice.
void load_measure_metrics(Params& top, Experiment& ex) {
  const json& list = top.raw("measure_metrics");
  if (!list.is_array())
    throw ConfigError("measure_metrics",
                      std::string("expected an array of metric objects, got ") + list.type_name());
  json& filled_list = ex.config["measure_metrics"] = json::array();
  std::set<std::string> types;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = "measure_metrics[" + std::to_string(i) + "]";
    json& filled = filled_list.emplace_back(json::object());
    Params m(list[i], path, &filled);
    const std::string type = m.string("type");
    if (!types.insert(type).second)
      throw ConfigError(m.field("type"), "duplicate metric \"" + type + "\"");
    ex.measure_metrics.push_back(make_metric(m, *ex.robot));
  }
}

/// `timing` (present), recorded as used: the limits resolved (null for none), the model's
/// defaults included.
void load_timing(Params& top, Experiment& ex) {
  Params timing = top.object("timing");
  ex.timing = read_timing(timing, *ex.robot);
  json& filled = ex.config["timing"] = json::object();
  if (ex.timing.duration > 0.0) {
    filled["duration"] = ex.timing.duration;
    return;
  }
  for (const auto& [key, limits] : {std::pair{"max_velocity", &ex.timing.max_velocity},
                                    std::pair{"max_acceleration", &ex.timing.max_acceleration}}) {
    json& list = filled[key] = json::array();
    for (Eigen::Index j = 0; j < limits->size(); ++j) list.push_back(finite_or_null((*limits)[j]));
  }
}

/// Run `k` of entry `path`'s expansion, built by build_run(); a swept value at fault is named
/// where it was written, runs[i].sweep.<dotted path>[k], rather than where the sweep put it.
RunSpec build_swept_run(const Experiment& ex, const SweptRun& swept, size_t k,
                        const std::string& path, json& filled, bool check_endpoints) {
  try {
    return build_run(ex, swept.node, path, filled, check_endpoints, !swept.paths.empty());
  } catch (const ConfigError& e) {
    for (const std::string& key : swept.paths) {
      if (e.path() != path + "." + key) continue;
      const std::string message = std::string(e.what()).substr(e.path().size() + 2);
      throw ConfigError(path + ".sweep." + key + "[" + std::to_string(k) + "]", message);
    }
    throw;
  }
}

/// `runs`: a non-empty array whose entries' sweeps expand to at most kMaxRuns runs, each built
/// by build_run() and labelled uniquely.
void load_runs(Params& top, bool check_endpoints, Experiment& ex) {
  const json& runs = top.raw("runs");
  if (!runs.is_array())
    throw ConfigError("runs", std::string("expected an array, got ") + runs.type_name());
  if (runs.empty()) throw ConfigError("runs", "expected at least one run");
  json& filled_runs = ex.config["runs"] = json::array();
  std::set<std::string> labels;
  for (size_t i = 0; i < runs.size(); ++i) {
    const std::string path = "runs[" + std::to_string(i) + "]";
    const std::vector<SweptRun> expanded = expand_sweep(runs[i], path);
    if (ex.runs.size() + expanded.size() > kMaxRuns) {
      throw ConfigError(path + (expanded.size() > 1 ? ".sweep" : ""),
                        "expected at most " + std::to_string(kMaxRuns) +
                            " runs once the sweeps are expanded; with this entry, " +
                            std::to_string(ex.runs.size() + expanded.size()));
    }
    for (size_t k = 0; k < expanded.size(); ++k) {
      const SweptRun& swept = expanded[k];
      json& filled = filled_runs.emplace_back(json::object());
      RunSpec spec = build_swept_run(ex, swept, k, path, filled, check_endpoints);
      if (!labels.insert(spec.label).second) {
        throw ConfigError(path + ".label", "duplicate label \"" + spec.label + "\"");
      }
      spec.sweep_of = swept.sweep_of;
      spec.sweep = swept.values;
      ex.runs.push_back(std::move(spec));
    }
  }
}

/// The trajectories the result will hold stay within kMaxStoredValues: samples × the runs that
/// store theirs × the values of one sample. (A batch writes each line as it is solved and keeps
/// none.)
void check_stored_values(const Experiment& ex) {
  const auto storing = std::count_if(ex.runs.begin(), ex.runs.end(),
                                     [](const RunSpec& spec) { return spec.trajectory; });
  const int per_sample = stored_values_per_sample(*ex.robot, ex.timing.enabled);
  const long long stored = static_cast<long long>(storing) * ex.samples * per_sample;
  if (stored > kMaxStoredValues) {
    throw ConfigError("samples", "expected at most " + std::to_string(kMaxStoredValues) +
                                     " stored trajectory values (samples × runs storing a "
                                     "trajectory × values per sample), got " +
                                     std::to_string(ex.samples) + " × " + std::to_string(storing) +
                                     " × " + std::to_string(per_sample) +
                                     ": fewer samples, or \"trajectory\": false on some runs");
  }
}

/// No batch run is a paper_split baseline: it needs endpoints with eq 14's wheel angles, which a
/// batch's problems need not have.
void refuse_paper_split_in_batch(const Experiment& ex) {
  for (size_t i = 0; i < ex.runs.size(); ++i) {
    if (ex.runs[i].baseline == "paper_split") {
      throw ConfigError("runs[" + std::to_string(i) + "].baseline",
                        "paper_split needs endpoints with eq 14's wheel angles: not in a batch");
    }
  }
}

}  // namespace

Experiment load_experiment(const json& config, const std::string& base_dir) {
  return load_experiment(config, base_dir, nullptr);
}

Experiment load_experiment(const json& config, const std::string& base_dir,
                           const EndpointReader& read_endpoints) {
  // A batch (read_endpoints given) moves the experiment from problem to problem: what depends
  // on the endpoints is left to set_endpoints(), and it keeps no trajectories (each line is
  // written as it is solved).
  const bool batch = read_endpoints != nullptr;
  Experiment ex;
  Params top(config, "", &ex.config);
  read_header(top, ex);
  load_robot_and_metric(top, base_dir, ex);
  if (batch) {
    load_batch_endpoints(top, read_endpoints, ex);
  } else {
    load_start_and_goal(top, ex);
  }
  ex.no_geodesic_policy = top.choice("on_no_geodesic", {"skip", "solve"}, "skip");
  if (top.has("via")) load_via_points(top, ex);
  if (top.has("measure_metrics")) load_measure_metrics(top, ex);
  ex.samples = top.integer("samples", ex.samples, 2, kMaxSamples);
  if (top.has("timing")) load_timing(top, ex);
  load_runs(top, !batch, ex);
  if (!batch) check_stored_values(ex);
  find_reference(ex);
  top.finish();
  if (batch) {
    refuse_paper_split_in_batch(ex);
    set_endpoints(ex, ex.q_start, ex.q_goal);
  }
  return ex;
}

std::string endpoint_problem(const RobotModel& robot, const Metric& metric,
                             const Eigen::VectorXd& q) {
  const std::string singular = singular_at(metric, q);
  if (!singular.empty()) return "the " + std::string(metric.name()) + " metric " + singular;
  return outside_limits(robot, q);
}

void set_endpoints(Experiment& ex, const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_goal) {
  ex.q_start = q_start;
  ex.q_goal = q_goal;
  for (RunSpec& spec : ex.runs) {
    spec.unusable.clear();
    if (spec.metric) {
      for (const Eigen::VectorXd* q : {&q_start, &q_goal}) {
        const std::string singular = singular_at(*spec.metric, *q);
        if (spec.unusable.empty() && !singular.empty())
          spec.unusable = "the run's " + std::string(spec.metric->name()) + " metric " + singular;
      }
    }
    if (spec.unusable.empty() && spec.guess_kind == "task_line") {
      try {
        spec.guess = task_line_guess(*ex.robot, spec.metric ? *spec.metric : *ex.metric, q_start,
                                     q_goal, "bvp.initial_guess");
      } catch (const ConfigError& e) {
        spec.unusable = e.what();
      }
    } else if (spec.guess_kind == "vector") {
      spec.guess = velocity_guess(spec.guess_velocity, q_start, q_goal);
    }
  }
  find_reference(ex);
}

const Metric& run_metric(const Experiment& ex, size_t index) {
  const RunSpec& spec = ex.runs.at(index);
  return spec.metric ? *spec.metric : *ex.metric;
}

RunOutcome run_one(Experiment& ex, size_t index, const Progress& progress) {
  RunOutcome out;
  RunSpec& spec = ex.runs.at(index);
  const Metric& metric = run_metric(ex, index);
  out.label = spec.label;
  out.metric = std::string(metric.name());
  out.baseline = spec.baseline;
  out.trajectory = spec.trajectory;
  out.sweep_of = spec.sweep_of;
  out.sweep = spec.sweep;
  BvpProblem problem;
  problem.metric = &metric;
  problem.q_start = ex.q_start;
  problem.q_goal = ex.q_goal;
  std::tie(problem.lower, problem.upper) = ex.robot->joint_limits();
  problem.t_samples = sample_times(ex.samples);
  if (spec.no_slip) problem.no_slip = ex.robot->drive_base();
  if (!spec.guess.empty()) problem.initial_guess = &spec.guess;
  out.constraint = ex.robot->drive_base() ? (spec.no_slip ? "no_slip" : "none") : "";
  // No smooth geodesic of the experiment's metric joins the endpoints (docs/theory.md §13): a
  // BVP strategy's answer cannot be one, whatever it reports.
  const bool no_geodesic =
      !ex.no_geodesic.empty() && spec.baseline.empty() && metric.name() == ex.metric->name();
  if (no_geodesic && (ex.no_geodesic_policy == "skip" || !spec.unusable.empty())) {
    out.bvp.status = SolveStatus::kNoGeodesic;
    out.bvp.message = "no smooth geodesic joins the endpoints: " + ex.no_geodesic + " (not solved)";
    return out;
  }
  if (!spec.unusable.empty()) {
    out.bvp.status = SolveStatus::kInvalidInput;
    out.bvp.message = spec.unusable;
    return out;
  }
  // The same inputs `repeat` times: the first result is kept, the others must equal it.
  for (int r = 0; r < spec.repeat; ++r) {
    if (progress.iteration && r == 0) {
      problem.on_iteration = [&progress, index](int iteration, double error) {
        progress.iteration(index, iteration, error);
      };
    } else {
      problem.on_iteration = nullptr;
    }
    BvpResult result = ex.via.empty() ? spec.solver->solve(problem)
                                      : solve_through(ex, *spec.solver, metric, problem, &out.legs);
    out.runtime_samples_s.push_back(result.solve_time_s);
    if (spec.repeat > 1 && progress.repeat)
      progress.repeat(index, r + 1, spec.repeat, result.solve_time_s);
    if (r == 0) {
      out.bvp = std::move(result);
    } else if (!same_result(out.bvp, result)) {
      out.repeats_identical = false;
    }
  }
  out.bvp.solve_time_s = median(out.runtime_samples_s);
  if (!out.repeats_identical)
    out.bvp.message += "; the repeats differ: the solve is not deterministic";
  if (no_geodesic) {
    out.bvp.message = "no smooth geodesic joins the endpoints: " + ex.no_geodesic +
                      "; the solver ended " + std::string(ToString(out.bvp.status)) + ": " +
                      out.bvp.message;
    out.bvp.status = SolveStatus::kNoGeodesic;
  }
  const Trajectory& traj = out.bvp.trajectory;
  // Strategies that cannot impose the joint limits (shooting, the baselines) are checked here:
  // a plan that leaves them is no plan for this robot. 1e-9 rad of slack for round-off.
  if (!traj.empty() && out.bvp.status == SolveStatus::kConverged) {
    Eigen::Index joint = 0, sample = 0;
    const double excursion = limit_excursion(*ex.robot, traj.q, &joint, &sample);
    if (excursion > 1e-9) {
      std::ostringstream msg;
      msg << "; but joint " << joint << " (" << ex.robot->joints()[static_cast<size_t>(joint)].name
          << ") leaves its limits by " << excursion
          << " at t = " << traj.t[static_cast<size_t>(sample)];
      out.bvp.status = SolveStatus::kLimitsViolated;
      out.bvp.message += msg.str();
    }
  }
  if (!traj.empty()) {
    out.task = task_points(*ex.robot, 0, traj.q);
    out.measures = compute_measures(metric, traj, out.task, ex.q_goal);
    for (const auto& other : ex.measure_metrics) {
      const Measures m = compute_measures(*other, traj, out.task, ex.q_goal);
      const std::string name(other->name());
      out.under_metrics[name + ".length"] = m.length;
      out.under_metrics[name + ".energy"] = m.energy;
      out.under_metrics[name + ".speed_variation"] = m.speed_variation;
    }
    out.has_measures = true;
    out.report = ex.robot->trajectory_report(traj.q, traj.qd);
    if (const DriveBase* drive = ex.robot->drive_base()) {
      const DriveMeasures dm = compute_drive_measures(*drive, metric, traj.t, traj.q, traj.qd);
      for (const auto& [key, value] : dm.scalars()) out.report[key] = value;
      out.wheels.resize(traj.q.rows(), 2);
      out.wheels.col(0) = dm.wheel_right;
      out.wheels.col(1) = dm.wheel_left;
    }
    if (ex.timing.enabled) out.timed = time_scale(ex.timing, *ex.robot, traj);
    const Trajectory& ref = ex.reference;
    if (!ref.empty() && ref.t == traj.t && ref.q.cols() == traj.q.cols()) {
      out.reference_error = (traj.q - ref.q).cwiseAbs().maxCoeff();
      out.reference_qd_error = (traj.qd - ref.qd).cwiseAbs().maxCoeff();
      out.reference_is_own = metric.name() == ex.metric->name();
    }
  }
  return out;
}

json run_json(const RunOutcome& o, bool with_trajectory) {
  json run;
  run["label"] = o.label;
  if (!o.baseline.empty()) run["baseline"] = o.baseline;
  if (!o.sweep_of.empty()) {
    run["sweep_of"] = o.sweep_of;
    run["sweep"] = o.sweep;
  }
  run["metric"] = o.metric;
  if (!o.constraint.empty()) run["constraint"] = o.constraint;
  run["status"] = std::string(ToString(o.bvp.status));
  run["message"] = o.bvp.message;
  run["runtime_s"] = o.bvp.solve_time_s;
  run["runtime_samples_s"] = o.runtime_samples_s;
  run["iterations"] = o.bvp.iterations;
  run["rhs_evaluations"] = o.bvp.rhs_evaluations;
  run["initial_velocity"] = vector_json(o.bvp.initial_velocity);
  if (o.bvp.initial_costate.size() > 0) run["initial_costate"] = vector_json(o.bvp.initial_costate);
  // A strategy's counters and residuals; a residual that overflowed is written as null.
  run["statistics"] = statistics_json(o.bvp.statistics);
  if (!o.legs.empty()) {
    json& legs = run["legs"] = json::array();
    for (const LegOutcome& leg : o.legs) {
      legs.push_back({{"status", std::string(ToString(leg.status))},
                      {"message", leg.message},
                      {"iterations", leg.iterations},
                      {"boundary_error", finite_or_null(leg.boundary_error)},
                      {"length", finite_or_null(leg.length)},
                      {"t_start", leg.t_start},
                      {"t_end", leg.t_end},
                      {"velocity_jump", finite_or_null(leg.velocity_jump)}});
    }
  }
  if (o.has_measures) {
    const Measures& m = o.measures;
    run["measures"] = {{"boundary_error", finite_or_null(m.boundary_error)},
                       {"straightness", finite_or_null(m.straightness)},
                       {"length", finite_or_null(m.length)},
                       {"energy", finite_or_null(m.energy)},
                       {"speed_variation", finite_or_null(m.speed_variation)},
                       {"max_jerk", finite_or_null(m.max_jerk)}};
    if (o.reference_error) {
      const bool own = o.reference_is_own;
      run["measures"][own ? "reference_error" : "reference_distance"] =
          finite_or_null(*o.reference_error);
      run["measures"][own ? "reference_qd_error" : "reference_qd_distance"] =
          finite_or_null(*o.reference_qd_error);
    }
    for (const auto& [key, value] : o.report) run["measures"][key] = finite_or_null(value);
    for (const auto& [key, value] : o.under_metrics) run["measures"][key] = finite_or_null(value);
    if (o.timed) {
      run["timing"] = {{"duration_s", o.timed->duration},
                       {"limiting", o.timed->limiting},
                       {"max_velocity_ratio", o.timed->max_velocity_ratio},
                       {"max_acceleration_ratio", o.timed->max_acceleration_ratio}};
    }
    const Trajectory& t = o.bvp.trajectory;
    if (!with_trajectory) return run;
    run["trajectory"] = {{"t", t.t},
                         {"q", matrix_rows(t.q)},
                         {"qd", matrix_rows(t.qd)},
                         {"qdd", matrix_rows(t.qdd)},
                         {"qddd", matrix_rows(t.qddd)},
                         {"task", matrix_rows(o.task)}};
    if (o.wheels.size() > 0) run["trajectory"]["wheels"] = matrix_rows(o.wheels);
    if (o.timed) {
      run["trajectory"]["timed"] = {{"time_s", vector_json(o.timed->time)},
                                    {"qd", matrix_rows(o.timed->qd)},
                                    {"qdd", matrix_rows(o.timed->qdd)},
                                    {"qddd", matrix_rows(o.timed->qddd)}};
    }
  } else {
    run["measures"] = nullptr;
    if (with_trajectory) run["trajectory"] = nullptr;
  }
  return run;
}

json result_document(const Experiment& ex, const std::vector<RunOutcome>& outcomes) {
  json doc;
  doc["name"] = ex.name;
  doc["config"] = ex.config;
  doc["code_version"] = code_version();
  doc["machine"] = machine_description();
  doc["created"] = utc_timestamp();
  json names = json::array();
  for (const JointInfo& joint : ex.robot->joints()) names.push_back(joint.name);
  doc["joint_names"] = names;
  doc["q_start"] = vector_json(ex.q_start);
  doc["q_goal"] = vector_json(ex.q_goal);
  doc["reference"] = ex.reference_note;
  json& runs = doc["runs"] = json::array();
  for (const RunOutcome& o : outcomes) runs.push_back(run_json(o, o.trajectory));
  return doc;
}

json run_experiment(Experiment& ex, const Progress& progress, bool* all_converged) {
  std::vector<RunOutcome> outcomes;
  bool converged = true;
  for (size_t i = 0; i < ex.runs.size(); ++i) {
    outcomes.push_back(run_one(ex, i, progress));
    RunOutcome& o = outcomes.back();
    converged = converged && o.bvp.status == SolveStatus::kConverged;
    if (progress.run_done) progress.run_done(i, o);
    if (!o.trajectory) {
      // Not stored: free the samples now, so that a sweep's memory does not grow with them.
      o.bvp.trajectory = Trajectory{};
      o.task.resize(0, 0);
      o.wheels.resize(0, 0);
      if (o.timed) {
        o.timed->time.resize(0);
        for (Eigen::MatrixXd* m : {&o.timed->qd, &o.timed->qdd, &o.timed->qddd}) m->resize(0, 0);
      }
    }
  }
  if (all_converged != nullptr) *all_converged = converged;
  return result_document(ex, outcomes);
}

}  // namespace geo
