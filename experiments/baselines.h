#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "metrics/metric.h"
#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"

namespace geo {

/// Planners the geodesic is compared against (docs/theory.md §7: the paper's claim that the
/// geodesic beats polynomial and heuristic planners). Each gives exact, analytic derivatives.
enum class BaselineKind {
  kJointLinear,  ///< "joint_linear": q0 + t (q1 − q0)
  kQuintic,  ///< "quintic": q0 + (q1 − q0) s(t), s = 10t³ − 15t⁴ + 6t⁵ (s', s'' = 0 at ends)
  kCartesianLine,  ///< "cartesian_line": IK along p(t) = p0 + t (p1 − p0) on the start's branch
  kPoseLine,  ///< "pose_line": IK along p(t) with the rotation R(t) = R0 exp(t log(R0ᵀ R1)) (slerp)
};

std::string_view ToString(BaselineKind kind);
std::optional<BaselineKind> BaselineKindFromString(std::string_view name);

/// joint_linear or quintic between q0 and q1, sampled at t with exact q̇, q̈, q⃛.
Trajectory interpolate_joints(BaselineKind kind, const Eigen::VectorXd& q0,
                              const Eigen::VectorXd& q1, const std::vector<double>& t);

/// The IK branch (one value per RobotModel::ik_branches() selector) whose solution of
/// p(q) is q itself, up to nearest_equivalent() and 1e-9; empty with `why` set when none is.
/// Robots with numerical IK have one branch, the empty selection.
std::optional<std::map<std::string, std::string>> ik_branch_of(const RobotModel& robot,
                                                               const Eigen::VectorXd& q,
                                                               std::string* why);

/// "elbow=up, ..." for messages.
std::string branch_text(const std::map<std::string, std::string>& branch);

/// Outcome of a task line: `trajectory` is empty unless ok.
struct CartesianLineResult {
  bool ok = false;
  /// Whether q_start was found on an IK branch, so that the line was followed from it: only
  /// then does a failure say something about the line rather than about the IK.
  bool started = false;
  SolveStatus failure = SolveStatus::kNotRun;  ///< why not ok
  std::string message;
  std::map<std::string, std::string> branch;
  Trajectory trajectory;
};

/// The task-space line between q_start and q_goal through IK, at the times t, of the tip frame:
///  - position (cartesian_line): p(t) = p0 + t Δp, p0 = p(q_start), Δp = p(q_goal) − p0, for a
///    model with as many position coordinates as joints;
///  - pose (pose_line): p(t) with R(t) = R0 exp(t [θ]×), θ = log(R0ᵀ R1), for a 6-joint model
///    with frame orientations.
/// Each sample is solved on the IK branch of q_start (closed-form models) or from the previous
/// sample (numerical IK), and moved by nearest_equivalent() to the previous one. The task
/// velocity is constant, ξ = Δp (and ω = R0 θ in the world), so J q̇ = ξ; the line is the
/// geodesic of `metric` (the arc-length or pose metric of the tip: docs/theory.md §2, §4), so
/// q̈ = a(q, q̇) is its spray and q⃛ the spray's derivative along the flow. Fails
/// (kInvalidInput / kSingularJacobian, with the t and the reason) where IK has no solution, J is
/// singular, or the IK solution jumps between samples.
CartesianLineResult task_line(const RobotModel& robot, const Metric& metric, bool pose,
                              const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_goal,
                              const std::vector<double>& t);

/// A baseline planner behind the BvpSolver interface, so that the driver runs and measures it
/// like a BVP strategy: no iterations and no right-hand sides; converged when the plan exists
/// and ends at q_goal (within 1e-8).
class Baseline final : public BvpSolver {
 public:
  /// `robot` must outlive the planner; `line_metric` is the arc-length (cartesian_line) or pose
  /// (pose_line) metric of the robot's tip, null for the joint-space baselines.
  Baseline(BaselineKind kind, const RobotModel& robot, std::unique_ptr<Metric> line_metric)
      : kind_(kind), robot_(robot), line_metric_(std::move(line_metric)) {}
  std::string_view name() const override { return ToString(kind_); }
  BaselineKind kind() const { return kind_; }
  BvpResult solve(const BvpProblem& problem) override;
  bool uses_integrator() const override { return false; }

 private:
  BaselineKind kind_;
  const RobotModel& robot_;
  std::unique_ptr<Metric> line_metric_;
};

/// A plan ends at the goal when max |q(1) − q_goal| is below this.
inline constexpr double kPlanEndTol = 1e-8;

}  // namespace geo
