#pragma once

#include <Eigen/Core>

#include "core/types.h"

namespace geo {

/// A differential-drive base inside a whole-body model q = (…, X, Y, Φ, …) (docs/theory.md §9):
/// which coordinates are the platform's position X, Y (m) and heading Φ (rad), which way it
/// drives, and its wheels.
///
/// The platform drives along f(Φ) = (cos ψ, sin ψ), ψ = Φ + heading_offset, and cannot move
/// along the lateral direction ℓ(Φ) = (sin ψ, −cos ψ). The no-slip constraint is
///   a(q) q̇ = ℓ(Φ) · (Ẋ, Ẏ) = 0                                     (docs/theory.md eq T9)
/// (the paper's platform, eq 14, drives along (−sin Φ, cos Φ): heading_offset = π/2 and
/// a(q) q̇ = Ẋ cos Φ + Ẏ sin Φ). The allowed velocities are q̇ = B(q) u with the orthonormal
/// columns of B the forward direction f (in the X, Y rows) and the unit vectors of every other
/// coordinate (Φ and the arm's joints) in index order, so u = (forward speed, Φ̇, θ̇…) and
/// BᵀB = I. B depends on Φ only: ∂B/∂Φ has one non-zero column, ∂f/∂ψ = −ℓ, and Bᵀ ∂B/∂Φ = 0.
///
/// Wheels: forward speed v = (r/2)(ω_r + ω_l) and turn rate Φ̇ = (r / track)(ω_r − ω_l); the
/// paper's eq 14 writes Φ = (r/b)(θ_r − θ_l), i.e. track = b.
struct DriveBase {
  int x = 0, y = 1, phi = 2;  ///< indices into q, distinct
  double heading_offset = 0.0;
  double wheel_radius = 1.0;
  double track = 1.0;

  Eigen::Vector2d forward(double Phi) const;
  Eigen::Vector2d lateral(double Phi) const;
  /// a(q) q̇: the platform's sideways velocity (m/s).
  double lateral_speed(VecIn q, VecIn qd) const;
  /// f(Φ) · (Ẋ, Ẏ): the platform's forward speed (m/s).
  double forward_speed(VecIn q, VecIn qd) const;
  /// The constraint's row a(q), n values (zero but at X, Y).
  void constraint_row(VecIn q, VecOut a) const;
  /// The index in u of coordinate i (i ≠ x, y): 1 + the coordinates before it other than X, Y.
  int control_index(int i) const;
  /// q̇ = B(q) u (u has n − 1 values).
  void velocity(VecIn q, VecIn u, VecOut qd) const;
  /// u = Bᵀ q̇ (the controls of an allowed q̇; the projection of any other).
  void controls(VecIn q, VecIn qd, VecOut u) const;
  /// B(q), n × (n − 1).
  void allowed_velocities(VecIn q, MatOut B) const;
  /// F v, F_ki = ∂_k a_i − ∂_i a_k the exterior derivative of the constraint form (eq T13):
  /// −f Φ̇ in the X, Y rows, f·(Ẋ, Ẏ) in the Φ row, 0 elsewhere. ȧ·v is v[phi] · Fv[phi].
  void curvature_velocity(VecIn q, VecIn v, VecOut Fv) const;
  /// δ(F v) along δΦ = dPhi and δv = dv: ℓ δΦ Φ̇ − f δΦ̇ in the X, Y rows, −ℓ·(Ẋ, Ẏ) δΦ +
  /// f·(δẊ, δẎ) in the Φ row, 0 elsewhere. δ(ȧ·v) is dv[phi] Fv[phi] + v[phi] dFv[phi].
  void curvature_velocity_tangent(VecIn q, VecIn v, double dPhi, VecIn dv, VecOut dFv) const;
  /// Wheel rates (ω_r, ω_l) of a forward speed and a turn rate.
  Eigen::Vector2d wheel_rates(double forward_speed, double turn_rate) const;
};

}  // namespace geo
