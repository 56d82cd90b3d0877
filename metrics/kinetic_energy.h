#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "metrics/metric.h"
#include "robots/closed_form.h"

namespace geo {

/// Kinetic-energy metric of a closed-form robot whose mass sits in point masses (the paper's
/// assumption e): T = ½ q̇ᵀ G q̇ with G = Σᵢ mᵢ Jᵢᵀ Jᵢ, Jᵢ the Jacobian of the position of point i
/// (closed_form::ClosedFormRobot::point_masses). On multibody robots, kinetic_energy is the mass
/// matrix of the model's inertias (metrics/inertial.h); the paper arm's point masses are then
/// inertias of its model (robots/paper_arm.json). G is the mass matrix, so its geodesics are the
/// free motions of the robot with no torque and no gravity, M q̈ + C(q, q̇) q̇ = 0, and T is constant
/// along them. With cᵢ = Jᵢᵀ hᵢ, hᵢ = J̇ᵢ v = Σ_kj ∂²fᵢ/∂q_k∂q_j v_k v_j, the spray solves G a = −Σᵢ
/// mᵢ cᵢ.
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
  KineticEnergyMetric(const closed_form::ClosedFormRobot& robot, const Eigen::VectorXd& masses);
  /// The closed-form point masses for the closed-form models (reads `masses`, default 1 for
  /// every point mass, and `singular_rcond`, default 1e-12); the multibody mass matrix
  /// (InertialMetric) otherwise.
  static std::unique_ptr<Metric> from_params(Params& params, const RobotModel& robot);
  /// Empty when `masses` suit `robot`; otherwise what is wrong with them.
  static std::string mass_error(const closed_form::ClosedFormRobot& robot,
                                const Eigen::VectorXd& masses);

  std::string_view name() const override { return "kinetic_energy"; }
  int dimension() const override { return n_; }
  std::unique_ptr<MetricData> make_data() const override;
  bool has_tensor_derivatives() const override { return true; }

  /// A mass point with positive mass (points of zero mass contribute nothing and are dropped).
  struct Point {
    const closed_form::TaskMap* map;
    double mass;
  };

 protected:
  void compute_tensor(VecIn q, MatOut G, MetricData& data) const override;
  /// ∂_k G = Σᵢ mᵢ ((∂_k Jᵢ)ᵀ Jᵢ + Jᵢᵀ ∂_k Jᵢ), exact from the points' second derivatives.
  void compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                  MetricData& data) const override;
  bool compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const override;
  /// Differentiating G a = −c, c = Σᵢ mᵢ Jᵢᵀ hᵢ: G ∂a/∂q_k = −(∂_k G a + ∂_k c) with
  /// ∂_k c = Σᵢ mᵢ ((∂_k Jᵢ)ᵀ hᵢ + Jᵢᵀ Tᵢ e_k) (Tᵢ the third derivative contracted with v twice),
  /// and G ∂a/∂v = −Σᵢ 2 mᵢ Jᵢᵀ J̇ᵢ.
  bool compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a, MatOut da,
                                    MetricData& data) const override;

 private:
  std::vector<Point> points_;
  int n_;
  bool fixed_3x3_;  // every point maps 3 joints to 3 coordinates: the unrolled code path
};

}  // namespace geo
