#include "experiments/baselines.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/LU>

namespace geo {

namespace {

constexpr std::string_view kKindNames[] = {"joint_linear", "quintic", "cartesian_line"};

/// Below this reciprocal condition number of J the line's velocity J⁻¹ Δp is not trusted.
constexpr double kJacobianRcond = 1e-12;

std::string row_text(const Eigen::VectorXd& q) {
  std::ostringstream out;
  out << "(" << q.transpose() << ")";
  return out.str();
}

/// H(u, w) = Σ_kj ∂²f/∂q_k∂q_j u_k w_j; column j of dJ[k] is ∂²f/∂q_k∂q_j.
TaskVec hessian_uw(const TaskJet& jet, const Vec& u, const Vec& w) {
  TaskVec h = TaskVec::Zero(jet.J.rows());
  for (Eigen::Index k = 0; k < u.size(); ++k) h += u[k] * (jet.dJ[static_cast<size_t>(k)] * w);
  return h;
}

CartesianLineResult failed(SolveStatus status, std::string message) {
  CartesianLineResult r;
  r.failure = status;
  r.message = std::move(message);
  return r;
}

}  // namespace

std::string_view ToString(BaselineKind kind) { return kKindNames[static_cast<int>(kind)]; }

std::optional<BaselineKind> BaselineKindFromString(std::string_view name) {
  for (int i = 0; i < 3; ++i)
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
  TaskJet jet;
  robot.task_map().evaluate(q, jet);
  const Eigen::VectorXd p = jet.p;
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
    const IkResult ik = robot.inverse_kinematics(p, branch);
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

CartesianLineResult cartesian_line(const RobotModel& robot, const Eigen::VectorXd& q_start,
                                   const Eigen::VectorXd& q_goal, const std::vector<double>& t) {
  const TaskMap& task = robot.task_map();
  const int n = robot.dof();
  if (task.task_dim() != n) {
    std::ostringstream msg;
    msg << "cartesian_line needs a square task map with IK; " << robot.name() << " maps " << n
        << " joints to " << task.task_dim() << " task coordinates";
    return failed(SolveStatus::kInvalidInput, msg.str());
  }
  std::string why;
  const auto branch = ik_branch_of(robot, q_start, &why);
  if (!branch) return failed(SolveStatus::kInvalidInput, why);

  TaskJet jet;
  task.evaluate(q_start, jet);
  const TaskVec p0 = jet.p;
  task.evaluate(q_goal, jet);
  const TaskVec dp = jet.p - p0;

  CartesianLineResult out;
  out.branch = *branch;
  Trajectory& traj = out.trajectory;
  const Eigen::Index m = static_cast<Eigen::Index>(t.size());
  traj.t = t;
  for (Eigen::MatrixXd* M : {&traj.q, &traj.qd, &traj.qdd, &traj.qddd}) M->resize(m, n);
  Vec q_prev = q_start, qd_prev(n);
  TaskMat T;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double ti = t[static_cast<size_t>(i)];
    std::ostringstream at;
    at << "cartesian line at t = " << ti << ": ";
    const TaskVec p = p0 + ti * dp;
    const IkResult ik = robot.inverse_kinematics(p, *branch);
    if (!ik.ok) return failed(SolveStatus::kInvalidInput, at.str() + "IK fails: " + ik.message);
    const Vec q = robot.nearest_equivalent(ik.q, q_prev);
    task.evaluate(q, jet);
    const double miss = (jet.p - p).cwiseAbs().maxCoeff();
    if (!(miss <= 1e-9 * (1.0 + p.cwiseAbs().maxCoeff()))) {
      std::ostringstream msg;
      msg << at.str() << "IK misses the line point by " << miss;
      return failed(SolveStatus::kInvalidInput, msg.str());
    }
    const Mat J = jet.J;
    const Eigen::PartialPivLU<Mat> lu(J);
    if (!(lu.rcond() >= kJacobianRcond)) {
      std::ostringstream msg;
      msg << at.str() << "the task Jacobian is singular at q = " << row_text(q) << " (rcond "
          << lu.rcond() << ")";
      return failed(SolveStatus::kSingularJacobian, msg.str());
    }
    // Differentiating f(q(t)) = p0 + t Δp: J q̇ = Δp, J q̈ + H(q̇, q̇) = 0,
    // J q⃛ + 3 H(q̇, q̈) + T(q̇, q̇, q̇) = 0.
    const Vec qd = lu.solve(Vec(dp));
    const Vec qdd = -lu.solve(Vec(hessian_uw(jet, qd, qd)));
    task.third_derivative_vv(q, qd, T);  // column k: ∂_k Σ_ij f_ij q̇_i q̇_j
    const Vec qddd = -lu.solve(Vec(3.0 * hessian_uw(jet, qd, qdd) + T * qd));
    if (!qd.allFinite() || !qdd.allFinite() || !qddd.allFinite())
      return failed(SolveStatus::kSingularJacobian, at.str() + "non-finite derivatives");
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
        return failed(SolveStatus::kInvalidInput, msg.str());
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
  const auto started = std::chrono::steady_clock::now();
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
  if (kind_ == BaselineKind::kCartesianLine) {
    CartesianLineResult line = cartesian_line(robot_, problem.q_start, problem.q_goal, t);
    if (!line.ok) {
      result.status = line.failure;
      result.message = line.message;
      result.boundary_error = std::numeric_limits<double>::infinity();
      result.solve_time_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      return result;
    }
    result.trajectory = std::move(line.trajectory);
    what = "the cartesian line on IK branch " + branch_text(line.branch);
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
  result.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace geo
