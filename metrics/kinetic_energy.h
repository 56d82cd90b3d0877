#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "metrics/metric.h"
#include "robots/robot_model.h"

namespace geo {

/// Kinetic-energy metric of a robot whose mass sits in point masses (the paper's assumption e):
/// T = ½ q̇ᵀ G q̇ with G = Σᵢ mᵢ Jᵢᵀ Jᵢ, Jᵢ the Jacobian of the position of point i
/// (RobotModel::mass_point). G is the mass matrix, so its geodesics are the free motions of the
/// robot with no torque and no gravity, M q̈ + C(q, q̇) q̇ = 0, and T is constant along them.
/// With cᵢ = Jᵢᵀ hᵢ, hᵢ = J̇ᵢ v = Σ_kj ∂²fᵢ/∂q_k∂q_j v_k v_j, the spray solves G a = −Σᵢ mᵢ cᵢ.
///
/// For the paper's arm (link 1's end on the waist axis, the elbow, the end effector) G is block
/// diagonal: g11 = m_elbow l2² c2² + m_ee r², r = l2 c2 + l3 c23, and a (θ2, θ3) block of
/// determinant m_ee l2² l3² (m_elbow + m_ee s3²). With both masses positive it is singular only
/// where the elbow and the end effector are both on the waist axis (c2 = 0 and c23 = 0, i.e.
/// θ2 = ±π/2, θ3 ∈ {0, π}), where the waist rotates no mass: a set of curves, against the two
/// surfaces (r = 0, s3 = 0) of the arc-length metric.
class KineticEnergyMetric final : public Metric {
 public:
  /// One mass per mass point of `robot`, each >= 0 and not all zero (std::invalid_argument
  /// otherwise, with mass_error()'s message). `robot` must outlive the metric.
  KineticEnergyMetric(const RobotModel& robot, const Eigen::VectorXd& masses);
  /// Reads `masses` (default: 1 for every mass point) and `singular_rcond` (default 1e-12) from
  /// a config's `metric` object.
  static std::unique_ptr<Metric> from_params(Params& params, const RobotModel& robot);
  /// Empty when `masses` suit `robot`; otherwise what is wrong with them.
  static std::string mass_error(const RobotModel& robot, const Eigen::VectorXd& masses);

  std::string_view name() const override { return "kinetic_energy"; }
  int dimension() const override { return n_; }
  void tensor(VecIn q, MatOut G) const override;
  /// ∂_k G = Σᵢ mᵢ ((∂_k Jᵢ)ᵀ Jᵢ + Jᵢᵀ ∂_k Jᵢ), exact from the points' second derivatives.
  void tensor_derivatives(VecIn q, MatOut G, MatArray& dG) const override;
  bool acceleration(VecIn q, VecIn v, VecOut a) const override;
  /// Differentiating G a = −c, c = Σᵢ mᵢ Jᵢᵀ hᵢ: G ∂a/∂q_k = −(∂_k G a + ∂_k c) with
  /// ∂_k c = Σᵢ mᵢ ((∂_k Jᵢ)ᵀ hᵢ + Jᵢᵀ Tᵢ e_k) (Tᵢ the third derivative contracted with v twice),
  /// and G ∂a/∂v = −Σᵢ 2 mᵢ Jᵢᵀ J̇ᵢ.
  bool acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                            MatOut da) const override;

  /// A mass point with positive mass (points of zero mass contribute nothing and are dropped).
  struct Point {
    const TaskMap* map;
    double mass;
  };

 private:
  std::vector<Point> points_;
  int n_;
  bool fixed_3x3_;  // every point maps 3 joints to 3 coordinates: the unrolled code path
};

}  // namespace geo
