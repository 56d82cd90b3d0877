#pragma once

#include <optional>

#include "solvers/bvp_solver.h"
#include "solvers/geodesic_ode.h"

namespace geo {

/// Options of single shooting; defaults are the recommended settings.
struct ShootingOptions {
  enum class Jacobian { kVariational, kFiniteDifference };

  double tol = 1e-10;       ///< converged when max |q(1) − q_goal| <= tol
  int max_iterations = 50;  ///< Newton iterations at most
  /// kVariational: exact, from the variational equations integrated with the geodesic.
  /// kFiniteDifference: central differences of the residual (a check on the former).
  Jacobian jacobian = Jacobian::kVariational;
  double min_step = 1e-6;  ///< the backtracking line search gives up below this step fraction
  /// A converged shot whose speed q̇ᵀGq̇ (constant along exact geodesics) drifts by more than
  /// this, relative, between t = 0 and t = 1 is reported as kInaccurate: the integrator did not
  /// resolve it.
  double speed_tol = 1e-6;
  /// q̇(0) to start from; the joint-space line q_goal − q_start when absent.
  std::optional<Eigen::VectorXd> initial_velocity;

  /// True when every option is in range; otherwise false with `error` naming the option.
  bool IsValid(int dof, std::string* error) const;
};

/// Single shooting on the initial velocity: Newton's method on R(v0) = q(1; v0) − q_goal with a
/// backtracking line search on |R|₂. With the variational Jacobian, convergence is quadratic.
/// Deterministic: the same problem and options give the same iterates.
class Shooting final : public BvpSolver {
 public:
  Shooting(const ShootingOptions& options, std::unique_ptr<Integrator> integrator);
  /// Reads tol, max_iterations, jacobian ("variational" | "finite_difference"), min_step,
  /// speed_tol and initial_velocity (dof values) from a run's `bvp` object.
  static std::unique_ptr<BvpSolver> from_params(Params& params, int dof,
                                                std::unique_ptr<Integrator> integrator);

  std::string_view name() const override { return "shooting"; }
  const ShootingOptions& options() const { return options_; }
  BvpResult solve(const BvpProblem& problem) override;

 private:
  ShootingOptions options_;
  std::unique_ptr<Integrator> integrator_;
};

}  // namespace geo
