#pragma once

#include <cmath>
#include <memory>
#include <string_view>

#include "core/registry.h"
#include "core/types.h"

namespace geo {

class RobotModel;

/// A Riemannian metric G(q) on joint space and its geodesic spray.
///
/// Identities every implementation satisfies (and tests check):
///  - G is symmetric, and positive definite away from the metric's singular set;
///  - tensor_derivatives() gives the exact ∂G/∂q_k;
///  - acceleration() returns qdd = −Γ(q)(v, v), Γⁱ_kj = ½ gⁱᵐ (∂_j g_km + ∂_k g_jm − ∂_m g_kj)
///    (eq 5, 6), equal to christoffel_acceleration() of the same metric;
///  - acceleration_tangent() is the exact directional derivative of acceleration().
/// Where G is singular (reciprocal condition number below singular_rcond()), the
/// accelerations return false and leave their outputs unspecified: nothing is inverted blindly.
class Metric {
 public:
  virtual ~Metric() = default;
  virtual std::string_view name() const = 0;
  virtual int dimension() const = 0;

  /// G(q), n × n.
  virtual void tensor(VecIn q, MatOut G) const = 0;
  /// G(q) and dG[k] = ∂G/∂q_k for k < n, exact.
  virtual void tensor_derivatives(VecIn q, MatOut G, MatArray& dG) const = 0;

  /// Geodesic acceleration a = −Γ(q)(v, v). False where G is singular.
  virtual bool acceleration(VecIn q, VecIn v, VecOut a) const = 0;
  /// a as above and, for each column c of (dq, dv), the directional derivative
  /// da.col(c) = ∂a/∂q dq.col(c) + ∂a/∂v dv.col(c): the variational equations of the geodesic
  /// flow, and the exact jerk along it (dq = v, dv = a). False where G is singular.
  virtual bool acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                                    MatOut da) const = 0;

  /// True for pullbacks of a Euclidean task metric through a square task map (arc length):
  /// their geodesics are straight task-space lines at constant speed, so q(t) =
  /// IK(p₀ + t (p₁ − p₀)) is a closed-form reference for every solver.
  virtual bool straight_line_geodesics() const { return false; }

  /// The speed q̇ᵀ G(q) q̇, constant along an exact geodesic (the solvers' accuracy check).
  double speed(VecIn q, VecIn v) const {
    Mat G(dimension(), dimension());
    tensor(q, G);
    return v.dot(G * v);
  }

  /// Threshold on the reciprocal condition number of G below which G counts as singular.
  double singular_rcond() const { return singular_rcond_; }
  void set_singular_rcond(double rcond) { singular_rcond_ = rcond; }

 private:
  double singular_rcond_ = 1e-12;
};

/// |s − s0| / s0 for speeds s = q̇ᵀ G q̇ (|s| when s0 = 0): how far a discrete solution drifts
/// from the constant speed of an exact geodesic.
inline double relative_speed_change(double s, double s0) {
  return s0 > 0.0 ? std::abs(s - s0) / s0 : std::abs(s);
}

using MetricRegistry = Registry<Metric, Params&, const RobotModel&>;
/// Every metric, by name.
const MetricRegistry& metric_registry();

}  // namespace geo
