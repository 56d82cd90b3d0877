#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"

namespace geo {

/// Planners the geodesic is compared against (model.md §4: the paper's claim that the geodesic
/// beats polynomial and heuristic planners). Each gives exact, analytic derivatives.
enum class BaselineKind {
  kJointLinear,  ///< "joint_linear": q0 + t (q1 − q0)
  kQuintic,  ///< "quintic": q0 + (q1 − q0) s(t), s = 10t³ − 15t⁴ + 6t⁵ (s', s'' = 0 at ends)
  kCartesianLine,  ///< "cartesian_line": IK along p(t) = p0 + t (p1 − p0) on the start's branch
};

std::string_view ToString(BaselineKind kind);
std::optional<BaselineKind> BaselineKindFromString(std::string_view name);

/// joint_linear or quintic between q0 and q1, sampled at t with exact q̇, q̈, q⃛.
Trajectory interpolate_joints(BaselineKind kind, const Eigen::VectorXd& q0,
                              const Eigen::VectorXd& q1, const std::vector<double>& t);

/// The IK branch (one value per RobotModel::ik_branches() selector) whose solution of
/// p(q) is q itself, up to nearest_equivalent() and 1e-9; empty with `why` set when none is.
std::optional<std::map<std::string, std::string>> ik_branch_of(const RobotModel& robot,
                                                               const Eigen::VectorXd& q,
                                                               std::string* why);

/// "elbow=up, ..." for messages.
std::string branch_text(const std::map<std::string, std::string>& branch);

/// Outcome of the Cartesian line: `trajectory` is empty unless ok.
struct CartesianLineResult {
  bool ok = false;
  SolveStatus failure = SolveStatus::kNotRun;  ///< why not ok
  std::string message;
  std::map<std::string, std::string> branch;
  Trajectory trajectory;
};

/// q(t) = IK(p0 + t (p1 − p0)), p0 = f(q_start), p1 = f(q_goal), on the IK branch of q_start,
/// each sample moved by nearest_equivalent() to the previous one. With J square and regular,
/// J q̇ = Δp, q̈ = −J⁻¹ H(q̇, q̇), q⃛ = −J⁻¹ (3 H(q̇, q̈) + T(q̇, q̇, q̇)), where
/// H(u, w) = Σ_kj ∂²f/∂q_k∂q_j u_k w_j and T(u, u, u) = Σ_kij ∂³f/∂q_k∂q_i∂q_j u_k u_i u_j.
/// For a pullback (arc-length) metric of that task map this is the geodesic (model.md §1).
/// Fails (kInvalidInput / kSingularJacobian, with the t and the reason) where IK has no
/// solution, J is singular, or the IK solution jumps between samples.
CartesianLineResult cartesian_line(const RobotModel& robot, const Eigen::VectorXd& q_start,
                                   const Eigen::VectorXd& q_goal, const std::vector<double>& t);

/// A baseline planner behind the BvpSolver interface, so that the driver runs and measures it
/// like a BVP strategy: no iterations and no right-hand sides; converged when the plan exists
/// and ends at q_goal (within 1e-8).
class Baseline final : public BvpSolver {
 public:
  /// `robot` must outlive the planner.
  Baseline(BaselineKind kind, const RobotModel& robot) : kind_(kind), robot_(robot) {}
  std::string_view name() const override { return ToString(kind_); }
  BaselineKind kind() const { return kind_; }
  BvpResult solve(const BvpProblem& problem) override;
  bool uses_integrator() const override { return false; }

 private:
  BaselineKind kind_;
  const RobotModel& robot_;
};

/// A plan ends at the goal when max |q(1) − q_goal| is below this.
inline constexpr double kPlanEndTol = 1e-8;

}  // namespace geo
