#pragma once

#include <memory>
#include <string>
#include <utility>

#include "metrics/metric.h"
#include "robots/robot_model.h"

namespace geo {

/// Arc-length metric: the pullback G = Jᵀ J of the Euclidean metric of a task map f
/// (eq 12, 13, 15, 18). Its first-kind Christoffel symbols are Γ_m,kj = Σ_a J_am ∂²f_a/∂q_k∂q_j,
/// so geodesics solve G q̈ = −Jᵀ (J̇ q̇): with J square and invertible, f(q(t)) is a straight
/// line at constant speed.
class ArcLengthMetric final : public Metric {
 public:
  /// `task` must outlive the metric. `name` is the one the metric reports: the pullback of a
  /// particular task map may be registered under its own name (wheel_arc_length).
  explicit ArcLengthMetric(const TaskMap& task, std::string name = "arc_length")
      : task_(task), name_(std::move(name)) {}
  /// The robot's task map; reads `singular_rcond` (default 1e-12) from a config's `metric`
  /// object.
  static std::unique_ptr<Metric> from_params(Params& params, const RobotModel& robot);
  /// As from_params, for `task` (which must outlive the metric), named `name`.
  static std::unique_ptr<ArcLengthMetric> make(Params& params, const TaskMap& task,
                                               std::string name);

  std::string_view name() const override { return name_; }
  int dimension() const override { return task_.dof(); }
  bool straight_line_geodesics() const override { return task_.task_dim() == task_.dof(); }
  void tensor(VecIn q, MatOut G) const override;
  /// ∂_k G = (∂_k J)ᵀ J + Jᵀ ∂_k J, exact from the task map's second derivatives.
  void tensor_derivatives(VecIn q, MatOut G, MatArray& dG) const override;
  /// The pullback route: G a = −Jᵀ h, h = J̇ v = Σ_ij ∂²f/∂q_i∂q_j v_i v_j.
  bool acceleration(VecIn q, VecIn v, VecOut a) const override;
  /// Differentiating G a = −Jᵀ h along (δq, δv):
  ///   G δa = −δJᵀ (J a + h) − Jᵀ (δJ a + δh),  δJ = Σ_k δq_k ∂_k J,
  ///   δh = T(δq) + 2 J̇ δv,  T the third derivative of f contracted with v twice.
  bool acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                            MatOut da) const override;

 private:
  const TaskMap& task_;
  std::string name_;
};

}  // namespace geo
