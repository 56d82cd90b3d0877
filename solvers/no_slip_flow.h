#pragma once

#include <Eigen/Core>

#include "robots/drive_base.h"
#include "solvers/flow.h"

namespace geo {

/// The normal extremals of the no-slip problem (docs/theory.md §9): the least energy
/// ∫ q̇ᵀ G q̇ dt over motions with q̇ = B(q) u of a differential-drive base (robots/drive_base.h).
///
/// Pontryagin's normal extremals are the flow of H(q, p) = ½ pᵀ B Ĝ⁻¹ Bᵀ p, Ĝ = BᵀGB (eq T11).
/// Written in the coordinates (q, u, μ) with p = G q̇ + μ a(q)ᵀ, q̇ = B u (a bijection between
/// p and (u, μ) at each q, eq T12), Hamilton's equations become (eq T13)
///   q̇ = B(q) u,   G v̇ = −Ġv + ½ ∂_q(vᵀGv) + μ F v − μ̇ aᵀ,   u̇ = Bᵀ v̇,
///   μ̇ = (a·v̇₁ + ȧ·v) / (a G⁻¹ aᵀ),   v̇₁ = G⁻¹ μ F v + spray,
/// with v = q̇ and F_ki = ∂_k a_i − ∂_i a_k the exterior derivative of the constraint 1-form. So
/// v̇ is the metric's forced acceleration (Metric::forced_acceleration) under the torque
/// τ = μ F v − μ̇ aᵀ, the constraint a·q̇ = 0 holds identically (q̇ = B u), and the flow and
/// its exact tangent need only forced ABA passes and their analytical derivatives — no second
/// derivatives of G, which the (q, p) form would. The unknowns w = (u(0), μ(0)) stand for
/// p(0) = G B u(0) + μ(0) aᵀ.
///
/// State x = (q, u, μ), 2n values; the layout of ShootingFlow.
class NoSlipFlow final : public ShootingFlow {
 public:
  /// `metric` (with has_forced_acceleration()) and `drive` must outlive the flow.
  NoSlipFlow(const Metric& metric, const DriveBase& drive, Sensitivity sensitivity);

  int rhs(double t, VecIn y, VecOut ydot) override;
  int base_rhs(double t, VecIn x, VecOut xdot) override;
  bool has_jacobian() const override { return true; }
  int base_jacobian(double t, VecIn x, MatOut jac) override;

  // ShootingFlow
  /// u = Bᵀ q̇, μ = 0.
  void unknowns_for_velocity(VecIn q, VecIn qd, VecOut w) override;
  void velocity(VecIn x, VecOut qd) override;
  double invariant(VecIn x) override;
  bool kinematics(VecIn x, VecIn xdot, VecOut qd, VecOut qdd, VecOut qddd) override;
  const char* unknowns_name() const override { return "(u(0), μ(0))"; }

  /// p = G B u + μ aᵀ of a state (the costate of eq T12).
  Eigen::VectorXd costate(VecIn x);
  const DriveBase& drive() const { return drive_; }

 private:
  /// ẋ of the base system into xdot; keeps v, v̇, w, μ̇ and τ for tangent().
  bool values(VecIn x);
  /// The derivative of ẋ along the columns of dx (2n × m) into dxdot, at the state of the last
  /// values() call.
  bool tangent(VecIn x, MatIn dx, MatOut dxdot);

  const DriveBase& drive_;
  // values(): v = B u, F v, τ₁ = μ F v, v̇₁, w = G⁻¹ aᵀ, μ̇, τ = τ₁ − μ̇ aᵀ, v̇.
  Eigen::VectorXd v_, a_, Fv_, tau1_, vd1_, w_, tau_, vd_, xdot_;
  double mudot_ = 0.0;
  // tangent(): directions δq, δv, δτ (without the δμ̇ term), δ(F v), P, δv̇, the unit directions.
  Eigen::MatrixXd dq_, dv_, dtau_, dFv_, P_, dvd_, unit_;
  Eigen::VectorXd spare_;
};

}  // namespace geo
