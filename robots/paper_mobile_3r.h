#pragma once

#include <array>
#include <memory>

#include <Eigen/Core>

#include "robots/closed_form.h"

namespace geo {

/// The paper's mobile 3R manipulator (eq 7-10, 17): a platform at pose (x, y, z, φ) (eq 8)
/// carrying an arm whose base sits at (−d, 0, h) in the platform frame (eq 9), with a waist
/// joint θ1 about the vertical axis and two pitch joints θ2, θ3 of link lengths l2, l3.
/// In the platform frame (eq 17):
///   p = (c1 (l2 c2 + l3 c23) − d,  s1 (l2 c2 + l3 c23),  l2 s2 + l3 s23 + h),
/// and in the world p_world = (x, y, z) + Rz(φ) p. The platform is fixed: q = (θ1, θ2, θ3).
struct PaperMobile3rParams {
  double d = 1.0, h = 1.0;                      // arm base offset in the platform frame, eq (9)
  double l2 = 1.0, l3 = 1.0;                    // link lengths (the paper's a2, a3)
  double x = 0.0, y = 0.0, z = 0.0, phi = 0.0;  // platform pose, eq (8)
  Eigen::VectorXd lower, upper;                 // joint limits (rad), or empty: none
};

/// A point of the arm: eq (17) for link lengths (l2, l3), in the world frame of the platform pose,
/// with exact derivatives. The end effector takes the arm's (l2, l3), the elbow (l2, 0) and
/// link 1's end (0, 0): it lies on the waist axis at the shoulder, a constant map.
class PaperArmPoint final : public closed_form::TaskMap {
 public:
  using TaskJet = closed_form::TaskJet;
  using TaskMat = closed_form::TaskMat;

  /// Takes the platform pose and arm offset from `params`, the link lengths from l2, l3.
  PaperArmPoint(const PaperMobile3rParams& params, double l2, double l3);

  /// The shoulder (joint 2 axis) in world coordinates.
  const Eigen::Vector3d& shoulder() const { return shoulder_; }
  const Eigen::Matrix3d& world_R_platform() const { return world_R_platform_; }

  /// The point's world position, eq (17).
  Eigen::Vector3d position(VecIn q) const;
  /// J, dJ and, if `v` is not null, T(v) at fixed size (the pullback kernel's input; the same
  /// values as evaluate() and third_derivative_vv()).
  void fixed_jet(VecIn q, const Eigen::Vector3d* v, closed_form::FixedJet<3>& jet) const;

  int dof() const override { return 3; }
  int task_dim() const override { return 3; }
  void evaluate(VecIn q, TaskJet& jet) const override;
  void third_derivative_vv(VecIn q, VecIn v, TaskMat& T) const override;
  void evaluate_with_third(VecIn q, VecIn v, TaskJet& jet, TaskMat& T) const override;

 private:
  struct Trig;
  /// ∂^a1_θ1 ∂^a2_θ2 ∂^a3_θ3 of the arm point (without its constant offset), platform frame.
  Eigen::Vector3d partial(const Trig& trig, int a1, int a2, int a3) const;
  void fill_jet(const Trig& trig, TaskJet& jet) const;
  void fill_third(const Trig& trig, VecIn v, TaskMat& T) const;
  /// J and dJ[k] in the platform frame.
  void platform_jet(const Trig& trig, Eigen::Matrix3d& J, std::array<Eigen::Matrix3d, 3>& dJ) const;
  /// T(v) in the platform frame.
  Eigen::Matrix3d platform_third(const Trig& trig, double v0, double v1, double v2) const;
  /// Rotates platform-frame columns into the world frame (a no-op when φ = 0).
  void to_world(TaskMat& M) const;

  double l2_, l3_;
  Eigen::Matrix3d world_R_platform_;
  Eigen::Vector3d shoulder_;
  bool rotated_;  // φ ≠ 0: platform-frame derivatives need rotating
};

class PaperMobile3r final : public closed_form::ClosedFormRobot {
 public:
  explicit PaperMobile3r(const PaperMobile3rParams& params);
  /// Reads d, h, l2, l3 (positive), x, y, z, phi, lower, upper from a config's `robot` object.
  static std::unique_ptr<RobotModel> from_params(Params& params, const std::string& base_dir);

  const PaperMobile3rParams& params() const { return params_; }
  /// The shoulder (joint 2 axis) in world coordinates, the centre of the reachable shell.
  Eigen::Vector3d shoulder() const { return end_effector_.shoulder(); }

  // RobotModel
  std::string_view name() const override { return "paper_mobile_3r"; }
  const std::vector<JointInfo>& joints() const override { return joints_; }
  /// One frame, "end_effector".
  const std::vector<std::string>& frames() const override { return frames_; }
  std::map<std::string, std::vector<std::string>> ik_branches() const override;
  /// Closed-form IK of a position target; "up" is θ3 > 0, "down" θ3 < 0; θ1 faces the target
  /// (l2 c2 + l3 c23 > 0). The seed is not used.
  IkResult inverse_kinematics(const IkTarget& target, VecIn seed) const override;
  /// Moves θ1 and θ2 by multiples of 2π towards the reference; θ3 keeps the sign of its branch.
  Eigen::VectorXd nearest_equivalent(VecIn q, VecIn reference) const override;

  // ClosedFormRobot: the end effector (eq 17), and the point masses of assumption (e) at the
  // link end points: link 1's end (on the waist axis, at the shoulder: its Jacobian is zero), the
  // elbow and the end effector.
  const closed_form::TaskMap& task_map() const override { return end_effector_; }
  std::vector<closed_form::PointMass> point_masses() const override;

 private:
  PaperMobile3rParams params_;
  PaperArmPoint link1_end_, elbow_, end_effector_;
  std::vector<JointInfo> joints_;
  std::vector<std::string> frames_{"end_effector"};
};

}  // namespace geo
