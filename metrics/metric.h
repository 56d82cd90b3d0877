#pragma once

#include <cmath>
#include <memory>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/registry.h"
#include "core/types.h"

namespace geo {

class RobotModel;

/// The scratch space of a metric's evaluations (Pinocchio's Data to the metric's Model): made
/// once by Metric::make_data() for each solver, integrator or thread, and reused by every call,
/// so that the hot loops do not allocate. A metric never keeps state between calls anywhere
/// else, so one metric may serve many solvers at once, each with its own data.
class MetricData {
 public:
  explicit MetricData(int n) : G(n, n), Gv(n) {}
  virtual ~MetricData() = default;
  MetricData(const MetricData&) = delete;
  MetricData& operator=(const MetricData&) = delete;

  /// G (n × n) and G v (n), for Metric::speed(); implementations do not use them.
  Eigen::MatrixXd G;
  Eigen::VectorXd Gv;
};

/// A Riemannian metric G(q) on joint space and its geodesic spray.
///
/// Identities every implementation satisfies (and the conformance tests check):
///  - G is symmetric, and positive definite away from the metric's singular set;
///  - acceleration() returns the spray a = −Γ(q)(v, v), Γⁱ_kj = ½ gⁱᵐ (∂_j g_km + ∂_k g_jm −
///    ∂_m g_kj) (docs/theory.md eq T3), equal to christoffel_acceleration() where
///    tensor_derivatives() is implemented;
///  - acceleration_tangent() is the exact directional derivative of acceleration();
///  - the speed q̇ᵀ G q̇ is constant along the flow q̈ = a(q, q̇).
/// Where G is singular (below singular_rcond(), in the sense each metric documents), the
/// accelerations return false and leave their outputs unspecified: nothing is inverted blindly.
///
/// The public methods check sizes and forward to the protected virtual ones (one place for the
/// contract). Every method has a form taking the caller's MetricData, which does not allocate,
/// and a convenience form that makes a MetricData for the call (for tests, measures and other
/// one-off evaluations).
class Metric {
 public:
  virtual ~Metric() = default;
  virtual std::string_view name() const = 0;
  virtual int dimension() const = 0;
  /// A workspace for this metric's evaluations.
  virtual std::unique_ptr<MetricData> make_data() const = 0;

  /// G(q), n × n.
  void tensor(VecIn q, MatOut G, MetricData& data) const {
    check_sizes(q, G);
    compute_tensor(q, G, data);
  }
  /// Geodesic acceleration a = −Γ(q)(v, v). False where G is singular.
  bool acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const {
    check_sizes(q, v, a);
    return compute_acceleration(q, v, a, data);
  }
  /// a as above and, for each column c of (dq, dv), the directional derivative
  /// da.col(c) = ∂a/∂q dq.col(c) + ∂a/∂v dv.col(c): the variational equations of the geodesic
  /// flow, and the exact jerk along it (dq = v, dv = a). False where G is singular.
  bool acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a, MatOut da,
                            MetricData& data) const {
    check_sizes(q, v, a);
    check_directions(dq, dv, da);
    return compute_acceleration_tangent(q, v, dq, dv, a, da, data);
  }
  /// Whether tensor_derivatives() is implemented: the Christoffel-symbol reference route
  /// (metrics/christoffel.h) and its tests need it; no solver does.
  virtual bool has_tensor_derivatives() const { return false; }
  /// G(q) and dG[k] = ∂G/∂q_k, exact; dG must hold n matrices of n × n. Throws
  /// std::logic_error when !has_tensor_derivatives().
  void tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                          MetricData& data) const;

  /// Whether the forced flow below is implemented (the multibody metrics). The no-slip flow
  /// (solvers/no_slip_flow.h) and the penalty metric (metrics/penalty.h) are built on it.
  virtual bool has_forced_acceleration() const { return false; }
  /// The forced geodesic acceleration a = G(q)⁻¹ τ − Γ(q)(v, v) (docs/theory.md eq T10): the
  /// motion of the metric's model under the generalised force τ. False where G is singular.
  /// Throws std::logic_error when !has_forced_acceleration().
  bool forced_acceleration(VecIn q, VecIn v, VecIn tau, VecOut a, MetricData& data) const;
  /// a as above and, for each column c, da.col(c) = ∂a/∂q dq.col(c) + ∂a/∂v dv.col(c) +
  /// G⁻¹ dtau.col(c), exact. False where G is singular.
  bool forced_acceleration_tangent(VecIn q, VecIn v, VecIn tau, MatIn dq, MatIn dv, MatIn dtau,
                                   VecOut a, MatOut da, MetricData& data) const;
  /// x = G(q)⁻¹ b. False where G is singular.
  bool solve(VecIn q, VecIn b, VecOut x, MetricData& data) const;
  /// g = ∂/∂q (vᵀ G(q) v) at fixed v, exact (the energy's gradient of collocation). Requires
  /// has_forced_acceleration().
  void energy_gradient(VecIn q, VecIn v, VecOut g, MetricData& data) const;

  /// The same, each with a workspace of its own (allocates).
  void tensor(VecIn q, MatOut G) const;
  bool acceleration(VecIn q, VecIn v, VecOut a) const;
  bool acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a, MatOut da) const;
  /// Sizes dG to n matrices of n × n.
  void tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG) const;

  /// The speed q̇ᵀ G(q) q̇, constant along an exact geodesic (the solvers' accuracy check).
  double speed(VecIn q, VecIn v, MetricData& data) const;
  double speed(VecIn q, VecIn v) const;

  /// True for pullbacks of a Euclidean task metric through a square task map (arc length with
  /// as many task coordinates as joints): their geodesics are straight task-space lines at
  /// constant speed, so q(t) = IK(p₀ + t (p₁ − p₀)) is a closed-form reference for every solver.
  virtual bool straight_line_geodesics() const { return false; }
  /// True for the pose metric on a non-redundant 6-joint arm: its geodesics are the straight
  /// position line with the constant-axis rotation between the end orientations (slerp), at
  /// constant speed — the closed-form reference of that metric (docs/theory.md §4).
  virtual bool pose_line_geodesics() const { return false; }
  /// The frame whose motion the metric measures (pullback metrics), or −1.
  virtual int frame() const { return -1; }

  /// Threshold on the reciprocal condition number of G below which G counts as singular.
  double singular_rcond() const { return singular_rcond_; }
  void set_singular_rcond(double rcond) { singular_rcond_ = rcond; }

 protected:
  virtual void compute_tensor(VecIn q, MatOut G, MetricData& data) const = 0;
  virtual bool compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const = 0;
  virtual bool compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                                            MatOut da, MetricData& data) const = 0;
  /// Only called when has_forced_acceleration(); sizes are checked.
  virtual bool compute_forced_acceleration(VecIn q, VecIn v, VecIn tau, VecOut a,
                                           MetricData& data) const;
  virtual bool compute_forced_acceleration_tangent(VecIn q, VecIn v, VecIn tau, MatIn dq, MatIn dv,
                                                   MatIn dtau, VecOut a, MatOut da,
                                                   MetricData& data) const;
  virtual bool compute_solve(VecIn q, VecIn b, VecOut x, MetricData& data) const;
  virtual void compute_energy_gradient(VecIn q, VecIn v, VecOut g, MetricData& data) const;
  /// Only called when has_tensor_derivatives(); dG is sized.
  virtual void compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                          MetricData& data) const;

 private:
  /// Throw std::invalid_argument naming the argument whose size is not the metric's (n, n × n,
  /// or n × m with the same m for dq, dv and da). Integer comparisons only: nothing allocates
  /// unless they throw.
  void check_sizes(VecIn q, MatOut G) const;
  void check_sizes(VecIn q, VecIn v, VecOut a) const;
  void check_directions(MatIn dq, MatIn dv, MatOut da) const;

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
