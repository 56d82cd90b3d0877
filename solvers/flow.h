#pragma once

#include <memory>

#include <Eigen/Core>

#include "core/stopwatch.h"
#include "metrics/metric.h"
#include "solvers/integrator.h"

namespace geo {

struct BvpProblem;

/// A first-order flow whose two-point problems shooting solves (docs/theory.md §9): the state
/// x = (q, w) ∈ R²ⁿ holds the configuration q and n more coordinates w, the problem fixes
/// q(0) = q_start and q(1) = q_goal, and w(0) is the unknown. Two flows implement it:
///  - GeodesicOde (solvers/geodesic_ode.h): w = q̇, the Riemannian geodesic equation;
///  - NoSlipFlow (solvers/no_slip_flow.h): w = (u, μ), the normal extremals of the no-slip
///    (sub-Riemannian) problem.
/// Each is optionally integrated with its variational equations, in OdeSystem's layout
///   y = (x, s_1, ..., s_k),  ṡ_i = ∂F/∂x s_i:
/// kUnknowns: k = n sensitivities with respect to w(0), S(0) = (0; I), so that the q part at
/// t = 1 is the exact Jacobian of the single-shooting residual; kState: k = 2n with respect to
/// x(0), S(0) = I (multiple shooting). A flow owns the metric workspace its evaluations use, so
/// integrating it does not allocate; where the metric is singular rhs() returns −1 and the
/// point is remembered for the status message.
class ShootingFlow : public OdeSystem {
 public:
  enum class Sensitivity { kNone, kVelocity, kState };

  ShootingFlow(const Metric& metric, Sensitivity sensitivity);

  int dimension() const override { return dimension_; }
  int sensitivity_count() const override { return k_; }
  int configuration_dimension() const { return n_; }

  /// Writes (q0, w0) and S(0) into y (of size dimension()).
  void initial_state(VecIn q0, VecIn w0, VecOut y) const;
  /// Views of the sensitivities in a state y: column i of sensitivity_q(y) is δq_i, of
  /// sensitivity_w(y) δw_i (n × k each).
  Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> sensitivity_q(VecIn y) const;
  Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> sensitivity_w(VecIn y) const;

  /// The unknowns w of a state at q moving with velocity q̇ (the projection of q̇ on what the
  /// flow allows): the initial guesses of shooting.
  virtual void unknowns_for_velocity(VecIn q, VecIn qd, VecOut w) = 0;
  /// q̇ of a state x.
  virtual void velocity(VecIn x, VecOut qd) = 0;
  /// q̇ᵀ G(q) q̇, constant along the exact flow (shooting's accuracy check).
  virtual double invariant(VecIn x) = 0;
  /// q̇, q̈ and the exact jerk at a state x with ẋ = F(x) (the samples). False where the metric
  /// is singular.
  virtual bool kinematics(VecIn x, VecIn xdot, VecOut qd, VecOut qdd, VecOut qddd) = 0;
  /// What the unknowns are called in messages ("q̇(0)").
  virtual const char* unknowns_name() const = 0;

  bool hit_singularity() const { return singular_; }
  double singular_t() const { return singular_t_; }
  const Eigen::VectorXd& singular_q() const { return singular_q_; }
  void clear_singularity() { singular_ = false; }
  /// The evaluations fail (rhs() returns −1) once `deadline` has passed, so that a wall-time
  /// limit also ends an integration in progress; timed_out() then says so.
  void set_deadline(SteadyClock::time_point deadline) {
    deadline_ = deadline;
    timed_out_ = false;
  }
  bool timed_out() const { return timed_out_; }
  const Metric& metric() const { return metric_; }
  /// The workspace of this flow's metric evaluations.
  MetricData& metric_data() const { return *data_; }

 protected:
  /// Records a singular point (the first of an integration) and returns −1.
  int fail(double t, VecIn q);
  /// True once the deadline has passed; the clock is read every 32nd call (an evaluation of
  /// the flow costs more than 32 clock reads' share of it).
  bool past_deadline() {
    if (timed_out_) return true;
    if ((++clock_calls_ & 31U) != 0U) return false;
    timed_out_ = past(deadline_);
    return timed_out_;
  }

  const Metric& metric_;
  std::unique_ptr<MetricData> data_;
  int n_;
  int k_;
  int dimension_;

 private:
  bool singular_ = false;
  bool timed_out_ = false;
  unsigned clock_calls_ = 0;
  SteadyClock::time_point deadline_ = SteadyClock::time_point::max();
  double singular_t_ = 0.0;
  Eigen::VectorXd singular_q_;
};

/// The flow of a problem: NoSlipFlow when problem.no_slip is set, else GeodesicOde.
std::unique_ptr<ShootingFlow> make_flow(const BvpProblem& problem,
                                        ShootingFlow::Sensitivity sensitivity);

}  // namespace geo
