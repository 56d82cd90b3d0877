#pragma once

#include <memory>
#include <string>
#include <utility>

#include "metrics/metric.h"
#include "robots/closed_form.h"

namespace geo {

/// Arc-length metric of a closed-form task map f (robots/closed_form.h): the pullback G = Jᵀ J
/// of the Euclidean metric (eq 12, 13, 15, 18). Its first-kind Christoffel symbols are
/// Γ_m,kj = Σ_a J_am ∂²f_a/∂q_k∂q_j, so geodesics solve G q̈ = −Jᵀ (J̇ q̇): with J square and
/// invertible, f(q(t)) is a straight line at constant speed. The kernel is chosen when the metric
/// is built: for a square 2 × 2 or 3 × 3 map, a fixed-size instance that solves J a = −J̇ q̇ with
/// J's closed-form inverse; otherwise the general one on G. Singular where the exact 1-norm
/// reciprocal condition number of G (Eigen's estimate of it, in the general kernel) is below
/// singular_rcond(). On multibody robots, arc_length is metrics/inertial.h's instead.
class ArcLengthMetric final : public Metric {
 public:
  /// `task` must outlive the metric. `name` is the one the metric reports: the pullback of a
  /// particular task map may be registered under its own name (wheel_arc_length).
  explicit ArcLengthMetric(const closed_form::TaskMap& task, std::string name = "arc_length");
  /// The pullback of the robot's tip.
  explicit ArcLengthMetric(const closed_form::ClosedFormRobot& robot)
      : ArcLengthMetric(robot.task_map()) {}
  /// The robot's tip: the closed-form pullback for the closed-form models, the multibody
  /// pullback (InertialMetric) otherwise. Reads `singular_rcond` (default 1e-12) and, on
  /// multibody robots, `frame` and `regularization`.
  static std::unique_ptr<Metric> from_params(Params& params, const RobotModel& robot);
  /// The closed-form pullback of `task` (which must outlive the metric), named `name`; reads
  /// `singular_rcond`.
  static std::unique_ptr<ArcLengthMetric> make(Params& params, const closed_form::TaskMap& task,
                                               std::string name);

  std::string_view name() const override { return name_; }
  int dimension() const override { return task_.dof(); }
  std::unique_ptr<MetricData> make_data() const override;
  bool straight_line_geodesics() const override { return task_.task_dim() == task_.dof(); }
  int frame() const override { return 0; }
  bool has_tensor_derivatives() const override { return true; }

 protected:
  void compute_tensor(VecIn q, MatOut G, MetricData& data) const override;
  /// ∂_k G = (∂_k J)ᵀ J + Jᵀ ∂_k J, exact from the task map's second derivatives.
  void compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                  MetricData& data) const override;
  /// The pullback route: G a = −Jᵀ h, h = J̇ v = Σ_ij ∂²f/∂q_i∂q_j v_i v_j.
  bool compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const override;
  /// Differentiating G a = −Jᵀ h along (δq, δv):
  ///   G δa = −δJᵀ (J a + h) − Jᵀ (δJ a + δh),  δJ = Σ_k δq_k ∂_k J,
  ///   δh = T(δq) + 2 J̇ δv,  T the third derivative of f contracted with v twice.
  bool compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a, MatOut da,
                                    MetricData& data) const override;

 private:
  using Spray = bool (*)(const closed_form::TaskMap&, double, VecIn, VecIn, VecOut);
  using Tangent = bool (*)(const closed_form::TaskMap&, double, VecIn, VecIn, MatIn, MatIn, VecOut,
                           MatOut);

  const closed_form::TaskMap& task_;
  std::string name_;
  Spray spray_;  // the kernel instance chosen at construction
  Tangent tangent_;
};

}  // namespace geo
