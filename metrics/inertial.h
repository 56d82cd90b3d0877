#pragma once

#include <memory>
#include <string>

#include <pinocchio/multibody/fwd.hpp>

#include "metrics/metric.h"
#include "robots/multibody.h"

namespace geo {

/// The metrics of a multibody robot (docs/theory.md §5), each the kinetic energy
/// T = ½ q̇ᵀ G q̇ of a *metric model*: the robot's kinematic tree with chosen inertias
/// (metrics/inertial_kernels.h):
///  - arc_length: a unit point mass at the frame's origin, G = JᵀJ (J the origin's linear
///    Jacobian);
///  - pose: mass 1 and rotational inertia w² I₃ at the frame, G = J_vᵀJ_v + w² J_ωᵀJ_ω;
///  - kinetic_energy: the robot's own inertias and armature (Jm·G²), G = M(q);
///  - `regularization` λ: G + λI, armature λ on every joint.
/// Then G = CRBA, the spray is ABA with τ = 0 and gravity off (O(n)), its tangent map ABA's
/// analytical derivatives, and ∂G/∂q_k = C(q, e_k) + C(q, e_k)ᵀ from the Coriolis matrix. For the
/// pullbacks, ABA with τ = 0 solves exactly G a = −Jᵀ(J̇q̇), J̇q̇ the frame's classical
/// acceleration at q̈ = 0 (docs/theory.md eq T5): the metric model's RNEA at q̈ = 0 is Jᵀ(J̇q̇).
/// Singular where the smallest articulated-body pivot is below singular_rcond() times the
/// largest (a bound that is at least 1/κ₂(G)).
class InertialMetric final : public Metric {
 public:
  enum class Kind { kArcLength, kPose, kKineticEnergy };

  /// `robot` must outlive the metric; `frame` indexes robot.frames() (not used by
  /// kKineticEnergy). Throws std::invalid_argument for a negative weight or regularization.
  InertialMetric(const MultibodyRobot& robot, Kind kind, int frame, double orientation_weight,
                 double regularization);
  ~InertialMetric() override;

  /// Factories of the registry's arc_length, pose and kinetic_energy on multibody robots: read
  /// `frame` (default the tip; not kinetic_energy), `orientation_weight` (pose, m/rad, default
  /// 1), `regularization` (λ >= 0, default 0) and `singular_rcond` (default 1e-12). A metric whose
  /// G has rank below the joint count everywhere (arc_length on more than 3 joints, pose on more
  /// than 6) is refused without a regularization.
  static std::unique_ptr<Metric> arc_length_from_params(Params& params, const RobotModel& robot);
  static std::unique_ptr<Metric> pose_from_params(Params& params, const RobotModel& robot);
  static std::unique_ptr<Metric> kinetic_energy_from_params(Params& params,
                                                            const RobotModel& robot);

  Kind kind() const { return kind_; }
  double regularization() const { return regularization_; }
  double orientation_weight() const { return orientation_weight_; }
  /// The metric model (its kinetic energy is this metric).
  const pinocchio::Model& metric_model() const { return *model_; }

  std::string_view name() const override;
  int dimension() const override { return n_; }
  std::unique_ptr<MetricData> make_data() const override;
  bool has_tensor_derivatives() const override { return true; }
  /// ABA with a torque, its analytical derivatives, and RNEA derivatives for energy_gradient.
  bool has_forced_acceleration() const override { return true; }
  /// Unregularised arc length of a 3-joint robot: its geodesics are the straight lines of the
  /// frame's origin.
  bool straight_line_geodesics() const override;
  /// Unregularised pose metric of a 6-joint robot: straight position line with slerp.
  bool pose_line_geodesics() const override;
  int frame() const override { return kind_ == Kind::kKineticEnergy ? -1 : frame_; }

 protected:
  void compute_tensor(VecIn q, MatOut G, MetricData& data) const override;
  void compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                  MetricData& data) const override;
  bool compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const override;
  bool compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a, MatOut da,
                                    MetricData& data) const override;
  bool compute_forced_acceleration(VecIn q, VecIn v, VecIn tau, VecOut a,
                                   MetricData& data) const override;
  bool compute_forced_acceleration_tangent(VecIn q, VecIn v, VecIn tau, MatIn dq, MatIn dv,
                                           MatIn dtau, VecOut a, MatOut da,
                                           MetricData& data) const override;
  bool compute_solve(VecIn q, VecIn b, VecOut x, MetricData& data) const override;
  void compute_energy_gradient(VecIn q, VecIn v, VecOut g, MetricData& data) const override;

 private:
  Kind kind_;
  int frame_;
  double orientation_weight_, regularization_;
  int n_;
  std::unique_ptr<const pinocchio::Model> model_;
};

}  // namespace geo
