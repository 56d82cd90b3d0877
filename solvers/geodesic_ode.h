#pragma once

#include <memory>

#include "metrics/metric.h"
#include "solvers/integrator.h"

namespace geo {

/// The geodesic equation as a first-order system, x = (q, v), ẋ = (v, a(q, v)) with
/// a = −Γ(q)(v, v), optionally with its variational equations (OdeSystem's layout)
///   y = (x, s_1, ..., s_k),  s_i = (δq_i, δv_i),  δq̇_i = δv_i,  δv̇_i = ∂a/∂q δq_i + ∂a/∂v δv_i.
/// kVelocity: k = n sensitivities with respect to v(0), S(0) = (0; I), so that the δq part at
/// t = 1 is the exact Jacobian of the single-shooting residual. kState: k = 2n sensitivities
/// with respect to (q(0), v(0)), S(0) = I (multiple shooting).
/// A singular metric makes rhs() return −1 and is remembered for the status message. The system
/// owns the metric workspace its evaluations use, so integrating it does not allocate.
class GeodesicOde final : public OdeSystem {
 public:
  enum class Sensitivity { kNone, kVelocity, kState };
  GeodesicOde(const Metric& metric, Sensitivity sensitivity);

  int dimension() const override { return dimension_; }
  int rhs(double t, VecIn y, VecOut ydot) override;
  int sensitivity_count() const override { return k_; }
  bool has_jacobian() const override { return true; }
  /// ∂f/∂x = [[0, I], [∂a/∂q, ∂a/∂v]], from the metric's exact tangent map.
  int base_jacobian(double t, VecIn x, MatOut jac) override;
  int base_rhs(double t, VecIn x, VecOut xdot) override;

  /// Writes (q0, v0) and S(0) into y (of size dimension()).
  void initial_state(VecIn q0, VecIn v0, VecOut y) const;

  /// Views of the sensitivities in a state y: column i of sensitivity_q(y) is δq_i, of
  /// sensitivity_v(y) δv_i (n × k each).
  Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> sensitivity_q(VecIn y) const;
  Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> sensitivity_v(VecIn y) const;

  bool hit_singularity() const { return singular_; }
  double singular_t() const { return singular_t_; }
  const Eigen::VectorXd& singular_q() const { return singular_q_; }
  const Metric& metric() const { return metric_; }
  /// The workspace of this system's metric evaluations.
  MetricData& metric_data() const { return *data_; }
  void clear_singularity() { singular_ = false; }

 private:
  int fail(double t, VecIn q);

  const Metric& metric_;
  std::unique_ptr<MetricData> data_;
  int n_;
  int k_;
  int dimension_;
  /// The unit directions (δq, δv) = ([I 0], [0 I]) whose tangents are the columns of
  /// [∂a/∂q, ∂a/∂v] (n × 2n each).
  Eigen::MatrixXd unit_dq_, unit_dv_;
  Eigen::VectorXd a_;  // base_jacobian's acceleration, not used
  bool singular_ = false;
  double singular_t_ = 0.0;
  Eigen::VectorXd singular_q_;
};

}  // namespace geo
