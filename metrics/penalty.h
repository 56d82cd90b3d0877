#pragma once

#include <memory>
#include <string>

#include "metrics/metric.h"
#include "robots/drive_base.h"

namespace geo {

/// A penalty metric of a differential-drive base (docs/theory.md §9, eq T14): a metric G of the
/// whole body plus the sideways velocity weighted by w,
///   G_w(q) = G(q) + w a(q)ᵀ a(q),   a(q) q̇ = the platform's sideways velocity (eq T9),
/// as planners do that make sliding expensive rather than impossible. Its geodesics are
/// Riemannian (they slide, less as w grows) and tend to the no-slip extremals as w → ∞: their
/// Euler–Lagrange equation is the no-slip flow's (solvers/no_slip_flow.h) with the multiplier
/// μ = w a·q̇,
///   G v̇ = −Ġv + ½∂_q(vᵀGv) + w s F v − w ṡ aᵀ,   s = a·v,   ṡ (1 + w a G⁻¹ aᵀ) = a·v̇₁ + ȧ·v,
/// so the spray is G's forced acceleration (Metric::forced_acceleration) under that torque, and
/// its tangent is exact from G's forced tangent. G must have has_forced_acceleration().
class PenaltyMetric final : public Metric {
 public:
  /// `base` must have has_forced_acceleration(); `drive` is copied; weight > 0.
  PenaltyMetric(std::unique_ptr<Metric> base, const DriveBase& drive, double weight);
  /// `{"type": "penalty", "penalty": w, "metric": {<a metric of the robot>, default
  /// kinetic_energy}}` on a robot with a differential-drive base.
  static std::unique_ptr<Metric> from_params(Params& params, const RobotModel& robot);

  double weight() const { return weight_; }
  const Metric& base() const { return *base_; }

  std::string_view name() const override { return name_; }
  int dimension() const override { return base_->dimension(); }
  std::unique_ptr<MetricData> make_data() const override;
  bool has_tensor_derivatives() const override { return base_->has_tensor_derivatives(); }

 protected:
  void compute_tensor(VecIn q, MatOut G, MetricData& data) const override;
  void compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                  MetricData& data) const override;
  bool compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const override;
  bool compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a, MatOut da,
                                    MetricData& data) const override;

 private:
  struct Data;
  /// The acceleration and the force terms the tangent reuses.
  bool values(VecIn q, VecIn v, Data& d) const;

  std::unique_ptr<Metric> base_;
  DriveBase drive_;
  double weight_;
  std::string name_;
};

}  // namespace geo
