#include "experiments/baselines.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace geo {

namespace {

constexpr std::string_view kKindNames[] = {"joint_linear", "quintic", "cartesian_line",
                                           "pose_line"};

/// Below this reciprocal condition number of J the line's velocity J⁻¹ Δp is not trusted.
constexpr double kJacobianRcond = 1e-12;

std::string row_text(const Eigen::VectorXd& q) {
  std::ostringstream out;
  out << "(" << q.transpose() << ")";
  return out.str();
}

/// The exact 1-norm reciprocal condition number of a square matrix and its LU.
double lu_rcond(const Eigen::MatrixXd& J, const Eigen::PartialPivLU<Eigen::MatrixXd>& lu) {
  const auto norm1 = [](const Eigen::MatrixXd& A) {
    return A.cwiseAbs().colwise().sum().maxCoeff();
  };
  const double rcond = 1.0 / (norm1(J) * norm1(lu.inverse()));
  return std::isfinite(rcond) ? rcond : 0.0;
}

CartesianLineResult failed(SolveStatus status, std::string message, bool started = false) {
  CartesianLineResult r;
  r.started = started;
  r.failure = status;
  r.message = std::move(message);
  return r;
}

}  // namespace

std::string_view ToString(BaselineKind kind) { return kKindNames[static_cast<int>(kind)]; }

std::optional<BaselineKind> BaselineKindFromString(std::string_view name) {
  for (int i = 0; i < 4; ++i)
    if (kKindNames[i] == name) return static_cast<BaselineKind>(i);
  return std::nullopt;
}

Trajectory interpolate_joints(BaselineKind kind, const Eigen::VectorXd& q0,
                              const Eigen::VectorXd& q1, const std::vector<double>& t) {
  const Eigen::Index m = static_cast<Eigen::Index>(t.size()), n = q0.size();
  const Eigen::RowVectorXd dq = (q1 - q0).transpose();
  Trajectory traj;
  traj.t = t;
  for (Eigen::MatrixXd* M : {&traj.q, &traj.qd, &traj.qdd, &traj.qddd}) M->setZero(m, n);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double s = t[static_cast<size_t>(i)];
    // The blend σ(s) and its derivatives: σ = s for joint_linear, 10s³ − 15s⁴ + 6s⁵ for quintic.
    double sigma = s, d1 = 1.0, d2 = 0.0, d3 = 0.0;
    if (kind == BaselineKind::kQuintic) {
      const double s2 = s * s, s3 = s2 * s;
      sigma = s3 * (10.0 - 15.0 * s + 6.0 * s2);
      d1 = 30.0 * s2 * (1.0 - 2.0 * s + s2);
      d2 = 60.0 * s * (1.0 - 3.0 * s + 2.0 * s2);
      d3 = 60.0 * (1.0 - 6.0 * s + 6.0 * s2);
    }
    traj.q.row(i) = q0.transpose() + sigma * dq;
    traj.qd.row(i) = d1 * dq;
    traj.qdd.row(i) = d2 * dq;
    traj.qddd.row(i) = d3 * dq;
  }
  // Exactly the goal at t = 1 (σ(1) = 1 in exact arithmetic; q0 + (q1 − q0) may round).
  if (m > 0 && t.back() == 1.0) traj.q.row(m - 1) = q1.transpose();
  return traj;
}

std::string branch_text(const std::map<std::string, std::string>& branch) {
  std::string out;
  for (const auto& [key, value] : branch) out += (out.empty() ? "" : ", ") + key + "=" + value;
  return out.empty() ? "the only branch" : out;
}

std::optional<std::map<std::string, std::string>> ik_branch_of(const RobotModel& robot,
                                                               const Eigen::VectorXd& q,
                                                               std::string* why) {
  IkTarget target;
  target.position = robot.frame_position(q, 0);
  if (robot.has_orientation() && robot.dof() == 6) target.rotation = robot.frame_rotation(q, 0);
  // Every combination of the selectors' values, the first value of each first.
  std::vector<std::map<std::string, std::string>> combos{{}};
  for (const auto& [key, values] : robot.ik_branches()) {
    std::vector<std::map<std::string, std::string>> next;
    for (const auto& combo : combos) {
      for (const std::string& value : values) {
        next.push_back(combo);
        next.back()[key] = value;
      }
    }
    combos.swap(next);
  }
  std::string tried;
  for (const auto& branch : combos) {
    target.branch = branch;
    const IkResult ik = robot.inverse_kinematics(target, q);
    tried += (tried.empty() ? "" : "; ") + branch_text(branch) + ": ";
    if (!ik.ok) {
      tried += ik.message;
      continue;
    }
    const Eigen::VectorXd back = robot.nearest_equivalent(ik.q, q);
    if ((back - q).cwiseAbs().maxCoeff() <= 1e-9) return branch;
    tried += "IK gives " + row_text(back);
  }
  if (why != nullptr) *why = "q_start = " + row_text(q) + " is on no IK branch (" + tried + ")";
  return std::nullopt;
}

CartesianLineResult task_line(const RobotModel& robot, const Metric& metric, bool pose,
                              const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_goal,
                              const std::vector<double>& t) {
  const int n = robot.dof();
  const char* kind = pose ? "pose_line" : "cartesian_line";
  if (pose ? !(robot.has_orientation() && n == 6) : robot.position_dim() != n) {
    std::ostringstream msg;
    msg << kind << " needs "
        << (pose ? "a 6-joint model with frame orientations"
                 : "as many joints as position "
                   "coordinates")
        << "; " << robot.name() << " has " << n << " joints"
        << (pose ? "" : " and " + std::to_string(robot.position_dim()) + " coordinates");
    return failed(SolveStatus::kInvalidInput, msg.str());
  }
  std::string why;
  const auto branch = ik_branch_of(robot, q_start, &why);
  if (!branch) return failed(SolveStatus::kInvalidInput, why);

  const int frame = std::max(metric.frame(), 0);  // the frame whose line this is
  const Eigen::VectorXd p0 = robot.frame_position(q_start, frame);
  const Eigen::VectorXd dp = robot.frame_position(q_goal, frame) - p0;
  // The rotation R(t) = R0 exp(t [θ]×) about the fixed axis θ / |θ|, and its world rate R0 θ.
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  Eigen::AngleAxisd turn(0.0, Eigen::Vector3d::UnitZ());
  Eigen::VectorXd xi = dp;  // the line's constant task velocity
  if (pose) {
    R0 = robot.frame_rotation(q_start, frame);
    turn = Eigen::AngleAxisd(R0.transpose() * robot.frame_rotation(q_goal, frame));
    xi.resize(6);
    xi << dp, R0 * (turn.angle() * turn.axis());
  }

  CartesianLineResult out;
  out.started = true;
  out.branch = *branch;
  Trajectory& traj = out.trajectory;
  const Eigen::Index m = static_cast<Eigen::Index>(t.size());
  traj.t = t;
  for (Eigen::MatrixXd* M : {&traj.q, &traj.qd, &traj.qdd, &traj.qddd}) M->resize(m, n);
  Eigen::VectorXd q_prev = q_start, qd_prev(n), qdd(n), qddd(n);
  const auto data = metric.make_data();
  IkTarget target;
  target.frame = frame;
  target.branch = *branch;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double ti = t[static_cast<size_t>(i)];
    std::ostringstream at;
    at << (pose ? "pose line" : "cartesian line") << " at t = " << ti << ": ";
    target.position = p0 + ti * dp;
    if (pose) target.rotation = R0 * Eigen::AngleAxisd(ti * turn.angle(), turn.axis());
    const IkResult ik = robot.inverse_kinematics(target, q_prev);
    if (!ik.ok)
      return failed(SolveStatus::kInvalidInput, at.str() + "IK fails: " + ik.message, true);
    const Eigen::VectorXd q = robot.nearest_equivalent(ik.q, q_prev);
    const double miss = (robot.frame_position(q, frame) - target.position).cwiseAbs().maxCoeff();
    if (!(miss <= 1e-9 * (1.0 + target.position.cwiseAbs().maxCoeff()))) {
      std::ostringstream msg;
      msg << at.str() << "IK misses the line point by " << miss;
      return failed(SolveStatus::kInvalidInput, msg.str(), true);
    }
    const Eigen::MatrixXd J =
        pose ? robot.frame_twist_jacobian(q, frame) : robot.frame_jacobian(q, frame);
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(J);
    const double rcond = lu_rcond(J, lu);
    if (!(rcond >= kJacobianRcond)) {
      std::ostringstream msg;
      msg << at.str() << "the task Jacobian is singular at q = " << row_text(q) << " (rcond "
          << rcond << ")";
      return failed(SolveStatus::kSingularJacobian, msg.str(), true);
    }
    // Differentiating the line: J q̇ = ξ; then the geodesic equation q̈ = a(q, q̇) and its
    // derivative along the flow, q⃛ = ∂a/∂q q̇ + ∂a/∂q̇ q̈.
    const Eigen::VectorXd qd = lu.solve(xi);
    const bool regular = metric.acceleration(q, qd, qdd, *data) &&
                         metric.acceleration_tangent(q, qd, qd, qdd, qdd, qddd, *data);
    if (!regular || !qd.allFinite() || !qdd.allFinite() || !qddd.allFinite())
      return failed(SolveStatus::kSingularJacobian, at.str() + "non-finite derivatives", true);
    // A switch of IK solution between samples, or a singularity that the samples straddle,
    // shows as a step that the trapezoid rule on the velocities does not explain.
    if (i > 0) {
      const double h = ti - t[static_cast<size_t>(i - 1)];
      const double jump = (q - q_prev - 0.5 * h * (qd + qd_prev)).cwiseAbs().maxCoeff();
      const double scale = h * (qd.cwiseAbs().maxCoeff() + qd_prev.cwiseAbs().maxCoeff());
      if (jump > 0.1 * scale + 1e-9) {
        std::ostringstream msg;
        msg << at.str() << "the IK solution moves " << jump
            << " more than its velocity explains since t = " << t[static_cast<size_t>(i - 1)]
            << " (a switch of IK solution, or a singularity of J between the samples)";
        return failed(SolveStatus::kInvalidInput, msg.str(), true);
      }
    }
    traj.q.row(i) = q.transpose();
    traj.qd.row(i) = qd.transpose();
    traj.qdd.row(i) = qdd.transpose();
    traj.qddd.row(i) = qddd.transpose();
    q_prev = q;
    qd_prev = qd;
  }
  out.ok = true;
  return out;
}

BvpResult Baseline::solve(const BvpProblem& problem) {
  const Stopwatch clock;
  BvpResult result;
  const int n = robot_.dof();
  if (problem.q_start.size() != n || problem.q_goal.size() != n) {
    result.status = SolveStatus::kInvalidInput;
    std::ostringstream msg;
    msg << "q_start, q_goal: expected " << n << " values each";
    result.message = msg.str();
    return result;
  }
  const std::vector<double> t =
      problem.t_samples.empty() ? std::vector<double>{0.0, 1.0} : problem.t_samples;
  std::string what;
  if (kind_ == BaselineKind::kCartesianLine || kind_ == BaselineKind::kPoseLine) {
    const bool pose = kind_ == BaselineKind::kPoseLine;
    CartesianLineResult line =
        task_line(robot_, *line_metric_, pose, problem.q_start, problem.q_goal, t);
    if (!line.ok) {
      result.status = line.failure;
      result.message = line.message;
      result.boundary_error = std::numeric_limits<double>::infinity();
      result.solve_time_s = clock.elapsed_s();
      return result;
    }
    result.trajectory = std::move(line.trajectory);
    what = std::string(pose ? "the pose line" : "the cartesian line") + " on IK branch " +
           branch_text(line.branch);
  } else {
    result.trajectory = interpolate_joints(kind_, problem.q_start, problem.q_goal, t);
    what = std::string(ToString(kind_)) + " interpolation";
  }
  const Trajectory& traj = result.trajectory;
  const Eigen::VectorXd q_end = traj.q.row(traj.q.rows() - 1).transpose();
  result.boundary_error = (q_end - problem.q_goal).cwiseAbs().maxCoeff();
  result.initial_velocity = traj.qd.row(0).transpose();
  std::ostringstream msg;
  if (traj.t.back() == 1.0 && result.boundary_error <= kPlanEndTol) {
    result.status = SolveStatus::kConverged;
    msg << "closed-form plan: " << what << ", boundary error " << result.boundary_error;
  } else {
    result.status = SolveStatus::kInvalidInput;
    msg << what << " ends at q = " << row_text(q_end) << ", " << result.boundary_error
        << " from q_goal: the goal is on another IK branch";
  }
  result.message = msg.str();
  if (problem.t_samples.empty()) result.trajectory = Trajectory{};
  result.solve_time_s = clock.elapsed_s();
  return result;
}

}  // namespace geo
