#pragma once

#include <memory>

#include "metrics/metric.h"
#include "robots/differential_drive.h"

namespace geo {

/// The paper's wheel metric, eq (16) as printed, on q = (θr, θl):
///   G = (r²/4)(1 + k) I,   k = (r s / b)²,   s = θr + θl.
/// It is the diagonal of the exact pullback JᵀJ of eq (14), (r²/4)[[1 + k, 1 − k], [1 − k, 1 + k]],
/// with the off-diagonal 1 − k dropped (docs/theory.md §7, finding 2), so its geodesics do not
/// drive the platform along a straight line. G is conformally flat, G = φ(s) I with φ = (r²/4)(1 +
/// c s²), c = (r/b)², and never singular (its reciprocal condition number is 1). Its connection in
/// closed form, with w = ∂s/∂q = (1, 1) and λ = φ'/(2φ) = c s / (1 + c s²):
///   Γⁱ_kj vᵏ vʲ = λ (2 (w·v) vⁱ − |v|² wⁱ),   so   a = λ (|v|² w − 2 (w·v) v).
class PaperWheelMetric final : public Metric {
 public:
  /// Wheel radius r and half-track b, both positive.
  PaperWheelMetric(double r, double b) : r_(r), b_(b) {}
  /// Needs the robot model differential_drive, whose r and b it takes; no parameters.
  static std::unique_ptr<Metric> from_params(Params& params, const RobotModel& robot);

  std::string_view name() const override { return "paper_wheel"; }
  int dimension() const override { return 2; }
  std::unique_ptr<MetricData> make_data() const override;
  bool has_tensor_derivatives() const override { return true; }

 protected:
  void compute_tensor(VecIn q, MatOut G, MetricData& data) const override;
  /// ∂G/∂θr = ∂G/∂θl = φ'(s) I.
  void compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                  MetricData& data) const override;
  bool compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const override;
  /// With λ' = c (1 − c s²) / (1 + c s²)²,
  ///   δa = λ' (w·δq)(|v|² w − 2 (w·v) v) + 2 λ ((v·δv) w − (w·δv) v − (w·v) δv).
  bool compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a, MatOut da,
                                    MetricData& data) const override;

 private:
  /// G = φ I has reciprocal condition number 1: regular unless the threshold exceeds 1 or φ
  /// is not a finite positive number.
  bool regular(double phi) const;

  double r_, b_;
};

/// The differential drive of `robot`; otherwise a ConfigError at `params`' `type` field saying
/// that metric `metric` needs it.
const DifferentialDrive& require_differential_drive(const Params& params, const RobotModel& robot,
                                                    std::string_view metric);

/// Factory of `wheel_arc_length`: the exact pullback JᵀJ of eq (14), the ArcLengthMetric of the
/// differential drive's task map, (r²/4)[[1 + k, 1 − k], [1 − k, 1 + k]], det G = r⁴ k / 4:
/// singular at s = 0. Needs the robot model differential_drive; reads `singular_rcond`.
std::unique_ptr<Metric> wheel_arc_length_from_params(Params& params, const RobotModel& robot);

}  // namespace geo
