#pragma once

#include <optional>
#include <span>
#include <vector>

#include <Eigen/LU>

#include "core/option_error.h"
#include "solvers/bvp_solver.h"
#include "solvers/flow.h"

namespace geo {

/// Options of (multiple) shooting; defaults are the recommended settings.
struct ShootingOptions {
  enum class Jacobian { kVariational, kFiniteDifference };

  double tol = 1e-10;       ///< converged when every residual component (max |q(1) − q_goal|
                            ///< and, with segments > 1, every continuity defect) is <= tol
  int max_iterations = 50;  ///< Newton iterations at most
  /// Shooting segments S in [1, 1000]: the geodesic is shot from the nodes t_j = j/S, j < S,
  /// whose states are unknowns too (multiple shooting). S = 1 is single shooting. The integrator
  /// is called once per segment, over [t_j, t_{j+1}]: a fixed-step integrator's `steps` (RK4)
  /// is per segment, so the whole geodesic takes S·steps steps.
  int segments = 1;
  static constexpr int kMaxSegments = 1000;
  /// kVariational: exact, from the variational equations integrated with the geodesic.
  /// kFiniteDifference: central differences of the residual (a check on the former); with
  /// segments > 1, of each segment's residual with respect to its own start state (2n shots
  /// per unknown node, as single shooting takes 2n per Jacobian).
  Jacobian jacobian = Jacobian::kVariational;
  double min_step = 1e-6;  ///< the backtracking line search gives up below this step fraction
  /// A converged shot whose speed q̇ᵀGq̇ (constant along exact geodesics) drifts by more than
  /// this, relative, between t = 0 and t = 1 is reported as kInaccurate: the integrator did not
  /// resolve it.
  double speed_tol = 1e-6;
  /// q̇(0) to start from; the joint-space line q_goal − q_start when absent. With segments > 1
  /// it replaces v_0 only: the interior nodes start on the joint-space line, q_j = q_start +
  /// t_j (q_goal − q_start), with its velocity v_j = q_goal − q_start.
  std::optional<Eigen::VectorXd> initial_velocity;
  /// Wall time of the solve at most (with BvpProblem::deadline, the earlier): checked before
  /// every Newton iteration and line-search trial, and inside the integrations (the flow's
  /// evaluations fail past it); the solve then ends kTimeLimit.
  double max_time_s = 60.0;
  /// With a fixed-step integrator (Integrator::halved_step), a converged solve estimates how far
  /// its samples are from the exact geodesic by step doubling (docs/theory.md eq T19) and is
  /// kInaccurate when the estimate exceeds path_tol (radians or metres, as q). Adaptive
  /// integrators control their error by rtol and atol instead.
  bool error_estimate = true;
  double path_tol = 1e-6;

  /// The first option out of range, if any.
  std::optional<OptionError> Check(int dof) const;
  /// True when every option is in range; otherwise false with `error` naming the option.
  bool IsValid(int dof, std::string* error) const;
};

/// The multiple-shooting equations of a problem with S segments, nodes t_j = j/S. Unknowns
///   z = (v_0, x_1, ..., x_{S−1}),  x_j = (q_j, v_j),  2nS − n values (q_0 = q_start is fixed);
/// residual, as many values:
///   R(z) = (c_0, ..., c_{S−2}, b),  c_j = φ_j(x_j) − x_{j+1},  b = q-part of φ_{S−1}(x_{S−1}) −
///   q_goal,
/// where φ_j is the geodesic flow from t_j to t_{j+1} and x_0 = (q_start, v_0). The Jacobian is
/// block bidiagonal: ∂c_j/∂x_j = Φ_j, the segment's 2n × 2n transition matrix (from the
/// variational equations, or central differences of the residual), and ∂c_j/∂x_{j+1} = −I.
/// Shooting::solve works on it; it is public so that tests can check its pieces.
class ShootingSystem {
 public:
  /// `problem` (valid) and `integrator` must outlive this object.
  ShootingSystem(const BvpProblem& problem, Integrator& integrator, int segments,
                 ShootingOptions::Jacobian jacobian);
  ShootingSystem(const ShootingSystem&) = delete;
  ShootingSystem& operator=(const ShootingSystem&) = delete;

  int segments() const { return S_; }
  int unknowns() const { return 2 * n_ * S_ - n_; }
  double node_time(int j) const { return static_cast<double>(j) / S_; }
  /// The joint-space line at the nodes, or BvpProblem::initial_guess there when given; `v0`, when
  /// given, replaces v_0 (ShootingOptions). For a
  /// flow whose unknowns are not q̇ (NoSlipFlow), the unknowns of the line's velocity
  /// (ShootingFlow::unknowns_for_velocity).
  void initial_guess(const std::optional<Eigen::VectorXd>& v0, VecOut z);
  /// q̇(0) of the iterate z.
  Eigen::VectorXd initial_velocity(VecIn z);
  /// The problem's flow (GeodesicOde, or NoSlipFlow under the no-slip constraint).
  ShootingFlow& flow() { return *plain_; }

  /// R(z) and, when `with_jacobian`, the transition blocks. False when an integration failed;
  /// `failure` and `message` then say how. With `samples` (only without the Jacobian, and only
  /// for an integrator whose base state ignores the sensitivities), the same shots also sample
  /// the geodesic at problem.t_samples into *samples, as sample() would integrate them again
  /// (the output times do not change the steps of any integrator here); sampled() then says
  /// whether every sample was taken.
  bool evaluate(VecIn z, VecOut R, bool with_jacobian, Trajectory* samples = nullptr);
  /// True when the last evaluate() sampled the whole trajectory of its z.
  bool sampled() const { return sampled_; }
  /// The dense Jacobian (unknowns() square) from the blocks of the last evaluate with the
  /// Jacobian; Newton steps do not form it (newton_step eliminates the −I blocks instead).
  void assemble_jacobian(MatOut J) const;
  /// Solves J dz = −R by eliminating x_1..x_{S−1} (δx_{j+1} = Φ_j δx_j + c_j), which leaves the
  /// n × n system M δv_0 = −(b + P Φ_{S−1} a_{S−1}), M = P Φ_{S−1} ⋯ Φ_1 Φ_0 (0; I); det J = ±det
  /// M. Returns rcond(M) (the step is only written when it is above the singularity threshold).
  double newton_step(VecIn R, VecOut dz, double min_rcond);
  /// max over the segments of |s − s_0| / s_0, s the speed q̇ᵀGq̇ at each segment's start and end
  /// and s_0 that at t = 0, for the z and ends of the last successful evaluate.
  double speed_drift(VecIn z);
  /// Samples the geodesic at problem.t_samples, each time integrated from the node of its segment
  /// ([t_j, t_{j+1}), t = 1 in the last), with the exact jerk. False, `out` empty and `message`
  /// extended, on failure.
  bool sample(VecIn z, Trajectory& out);

  /// Every flow's evaluations fail past `deadline` (ShootingFlow::set_deadline); a shot that
  /// ran out of time then fails with kTimeLimit.
  void set_deadline(SteadyClock::time_point deadline);
  /// Whether an evaluation since the last set_deadline() found the deadline passed.
  bool timed_out() const;

  /// Integrator counters summed over every integration of the solve.
  long rhs_evaluations = 0, integrator_steps = 0, jacobian_evaluations = 0, error_test_failures = 0,
       nonlinear_solver_failures = 0, integrations = 0;
  SolveStatus failure = SolveStatus::kNotRun;
  std::string message;

 private:
  /// Segment j's integration from x; with an observer, also at `outputs` (the segment's ends
  /// first and last).
  bool shoot(int j, VecIn x, bool with_jacobian, VecOut end, OdeObserver* observer = nullptr,
             std::span<const double> outputs = {});
  /// Sizes `out` for problem.t_samples.
  void size_samples(Trajectory& out) const;
  /// The output times of segment j's sampling integration into times_ and index_ (the sample of
  /// each output, −1 for a segment end that is no sample): its samples t_j <= t < t_{j+1}
  /// (t <= 1 in the last) from sample `next` on, which is advanced past them, between its own
  /// ends. False when the segment holds no sample.
  bool segment_outputs(int j, size_t& next);
  bool shoot_finite_difference(int j, VecIn z, VecIn x);
  void segment_residual(int j, VecIn z, VecIn end, VecOut r) const;
  void start_state(int j, VecIn z, VecOut x) const;
  void count(const IntegrationResult& r);
  /// LU of M_ into lu_; returns the exact 1-norm reciprocal condition number of M_.
  double factor_newton_matrix();

  const BvpProblem& problem_;
  Integrator& integrator_;
  int n_, S_;
  bool exact_;
  std::unique_ptr<ShootingFlow> sensitive_v_, sensitive_x_, plain_;
  Eigen::VectorXd y_v_, y_x_, y_plain_;
  Eigen::MatrixXd phi_;   // 2n × 2nS: Φ_j at columns 2n j (only block 0's v columns are used)
  Eigen::MatrixXd ends_;  // 2n × S: φ_j(x_j)
  Eigen::VectorXd x_, x_plus_, x_minus_, r_plus_, r_minus_;
  // newton_step's workspace: the elimination's A_j (2n × n) and a_j (2n), the condensed n × n
  // Newton matrix, its inverse and LU.
  Eigen::MatrixXd A_, A_next_;
  Eigen::VectorXd a_, a_next_;
  Eigen::MatrixXd M_, M_inverse_, identity_;
  Eigen::VectorXd rhs_, dv_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  // The sampling integrations' output times and their samples (segment_outputs()).
  std::vector<double> times_;
  std::vector<int> index_;
  bool sampled_ = false;
};

/// Shooting on the initial velocity (segments = 1) or multiple shooting on the node states:
/// Newton's method on R(z) = 0 (ShootingSystem) with a backtracking line search on |R|₂. With
/// the variational Jacobian, convergence is quadratic. Deterministic: the same problem and
/// options give the same iterates.
class Shooting final : public BvpSolver {
 public:
  Shooting(const ShootingOptions& options, std::unique_ptr<Integrator> integrator);
  /// Reads tol, max_iterations, segments, jacobian ("variational" | "finite_difference"),
  /// min_step, speed_tol, initial_velocity (dof values), max_time_s, error_estimate and
  /// path_tol from a run's `bvp` object.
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
