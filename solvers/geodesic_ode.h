#pragma once

#include <memory>

#include "metrics/metric.h"
#include "solvers/flow.h"

namespace geo {

/// The geodesic equation as a first-order system, x = (q, v), ẋ = (v, a(q, v)) with
/// a = −Γ(q)(v, v) (docs/theory.md eq T2), a ShootingFlow whose unknowns are w = v = q̇, with its
/// variational equations s_i = (δq_i, δv_i), δq̇_i = δv_i, δv̇_i = ∂a/∂q δq_i + ∂a/∂v δv_i from
/// the metric's exact tangent map.
class GeodesicOde final : public ShootingFlow {
 public:
  GeodesicOde(const Metric& metric, Sensitivity sensitivity);

  int rhs(double t, VecIn y, VecOut ydot) override;
  bool has_jacobian() const override { return true; }
  /// ∂f/∂x = [[0, I], [∂a/∂q, ∂a/∂v]], from the metric's exact tangent map.
  int base_jacobian(double t, VecIn x, MatOut jac) override;
  int base_rhs(double t, VecIn x, VecOut xdot) override;

  /// sensitivity_w(y): the δv of each sensitivity.
  Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> sensitivity_v(VecIn y) const {
    return sensitivity_w(y);
  }

  // ShootingFlow
  void unknowns_for_velocity(VecIn q, VecIn qd, VecOut w) override;
  void velocity(VecIn x, VecOut qd) override { qd = x.segment(n_, n_); }
  double invariant(VecIn x) override;
  /// q̇ = v, q̈ = a and the jerk d/dt a = ∂a/∂q v + ∂a/∂v a (the tangent map along the flow).
  bool kinematics(VecIn x, VecIn xdot, VecOut qd, VecOut qdd, VecOut qddd) override;
  const char* unknowns_name() const override { return "q̇(0)"; }

 private:
  /// The unit directions (δq, δv) = ([I 0], [0 I]) whose tangents are the columns of
  /// [∂a/∂q, ∂a/∂v] (n × 2n each).
  Eigen::MatrixXd unit_dq_, unit_dv_;
  Eigen::VectorXd a_;  // base_jacobian's and kinematics' acceleration
};

}  // namespace geo
