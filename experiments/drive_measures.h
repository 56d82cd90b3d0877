#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "metrics/metric.h"
#include "robots/drive_base.h"

namespace geo {

/// How a planned whole-body trajectory uses its differential-drive base (robots/drive_base.h,
/// docs/theory.md §9): how much it slides, how its energy splits between the platform and the
/// arm, what the wheels do, and where a real drive ends when given the plan's speeds.
struct DriveMeasures {
  /// ∫ |a(q) q̇| dt (m): the sideways distance the platform slides (eq T9; 0 without slip).
  double slip = 0.0;
  double max_slip_speed = 0.0;   ///< max over the samples of |a(q) q̇| (m/s)
  double base_travel = 0.0;      ///< ∫ |(Ẋ, Ẏ)| dt (m)
  double slip_per_travel = 0.0;  ///< slip / base_travel; 0 when the platform does not travel
  /// ∫ q̇ᵀ G q̇ dt, and its parts: the platform block b = (X, Y, Φ), ∫ q̇_bᵀ G_bb q̇_b dt; the arm
  /// block a (every other coordinate), ∫ q̇_aᵀ G_aa q̇_a dt; and the cross terms
  /// coupling = energy − base − arm = ∫ 2 q̇_bᵀ G_ba q̇_a dt.
  double energy = 0.0;
  double base_energy = 0.0;
  double arm_energy = 0.0;
  double coupling_energy = 0.0;
  /// The wheel angles θ_r(t), θ_l(t) (rad) at the samples, from 0: the cumulative integrals of
  /// DriveBase::wheel_rates(forward speed, Φ̇).
  Eigen::VectorXd wheel_right, wheel_left;
  double max_wheel_speed = 0.0;  ///< max |ω| over the samples and both wheels (rad/s)
  /// |real (X, Y)(1) − plan (X, Y)(1)| (m), the real drive being the unicycle
  ///   Ẋ = v cos ψ,  Ẏ = v sin ψ,  Φ̇ = ω,   ψ = Φ + heading_offset,
  /// driven from q(0) by the plan's forward speed v = f(Φ) · (Ẋ, Ẏ) and turn rate ω = Φ̇; and the
  /// largest such distance over the samples.
  double drive_end_error = 0.0;
  double drive_max_deviation = 0.0;

  /// The scalars above by name (every field but the wheel angles), for a result's measures.
  std::map<std::string, double> scalars() const;
};

/// The drive measures of a trajectory sampled at equally spaced t (at least two samples, e.g.
/// t ∈ [0, 1]), q and q̇ one row per sample, under `metric` (G(q), dimension q.cols()).
/// Integrals: composite Simpson (integrate_samples, as the run's own energy); running integrals
/// (the wheel angles, the real drive's pose): cumulative_integral (core/quadrature.h), fourth
/// order. The real drive's heading Φ(0) + ∫ ω and position X(0) + ∫ v cos ψ, Y(0) + ∫ v sin ψ
/// are quadratures of the plan's speeds alone, independent of its X, Y, Φ after t = 0: for a
/// plan that obeys the no-slip constraint the end error is the quadrature error, for a sliding
/// one it is how far a real drive ends from it. Throws std::invalid_argument for mismatched
/// sizes or drive indices outside q.
DriveMeasures compute_drive_measures(const DriveBase& drive, const Metric& metric,
                                     const std::vector<double>& t, const Eigen::MatrixXd& q,
                                     const Eigen::MatrixXd& qd);

}  // namespace geo
