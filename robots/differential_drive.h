#pragma once

#include <memory>

#include <Eigen/Core>

#include "robots/closed_form.h"

namespace geo {

/// Wheel radius r and half-track b (the paper: "2b = distance between the wheel", r = b = 1).
struct DifferentialDriveParams {
  double r = 1.0;
  double b = 1.0;
};

/// The paper's differential-drive platform as a task map of the wheel angles q = (θr, θl),
/// eq (14):
///   X = −(r/2) sin Φ (θr + θl),   Y = (r/2) cos Φ (θr + θl),   Φ = (r/b)(θr − θl).
/// With s = θr + θl the platform point is (r s / 2)(−sin Φ, cos Φ): s is a signed radius and Φ
/// a polar angle, so the map is singular at s = 0 (the origin), where Φ is undetermined.
///
/// Eq (14) is holonomic: the pose is a function of the wheel angles. A real differential drive
/// is not (docs/theory.md §7, finding 3); trajectory_report() drives a planned wheel trajectory
/// through the real kinematics and reports how far it ends from the eq-14 pose.
class DifferentialDrive final : public closed_form::ClosedFormRobot, public closed_form::TaskMap {
 public:
  using TaskJet = closed_form::TaskJet;
  using TaskMat = closed_form::TaskMat;

  explicit DifferentialDrive(const DifferentialDriveParams& params) : params_(params) {}
  /// Reads r and b (positive, default 1) from a config's `robot` object.
  static std::unique_ptr<RobotModel> from_params(Params& params, const std::string& base_dir);

  const DifferentialDriveParams& params() const { return params_; }
  /// Φ = (r/b)(θr − θl), eq (14).
  double heading(VecIn q) const { return (params_.r / params_.b) * (q[0] - q[1]); }

  // RobotModel
  std::string_view name() const override { return "differential_drive"; }
  const std::vector<JointInfo>& joints() const override { return joints_; }
  /// One frame, "platform": the point (X, Y).
  const std::vector<std::string>& frames() const override { return frames_; }
  /// "direction": "forward" (θr + θl > 0, the default) or "backward" (θr + θl < 0).
  std::map<std::string, std::vector<std::string>> ik_branches() const override;
  /// Closed form: θr + θl = ±2ρ/r with ρ = |(X, Y)|, Φ from atan2. Fails at the origin.
  IkResult inverse_kinematics(const IkTarget& target, VecIn seed) const override;
  /// Φ is defined modulo 2π, so θr − θl modulo 2π b / r: shifts (θr, θl) by multiples of
  /// (π b / r)(1, −1) to the equivalent nearest the reference (θr + θl, the branch, is kept).
  Eigen::VectorXd nearest_equivalent(VecIn q, VecIn reference) const override;
  /// Drives the sampled wheel trajectory (q, q̇ at equally spaced t on [0, 1]) through the real
  /// nonholonomic kinematics
  ///   Ẋ = −(r/2)(ωr + ωl) sin Φ,  Ẏ = (r/2)(ωr + ωl) cos Φ,  Φ̇ = (r/b)(ωr − ωl),
  /// from the eq-14 pose at q(0). Φ(t) = (r/b)(θr − θl)(t) is exact at the samples, so X and Y
  /// are quadratures of sampled integrands (fourth order, cumulative; integrated by parts so
  /// that the integrand is the difference of the two models' velocities). Reports
  /// "nonholonomic_end_error" = |real (X, Y)(1) − eq14(q(1))| and
  /// "nonholonomic_max_deviation" = max over the samples of the same distance.
  std::map<std::string, double> trajectory_report(const Eigen::MatrixXd& q,
                                                  const Eigen::MatrixXd& qd) const override;

  // ClosedFormRobot and TaskMap: the platform point (X, Y).
  const closed_form::TaskMap& task_map() const override { return *this; }
  int dof() const override { return 2; }
  int task_dim() const override { return 2; }
  void evaluate(VecIn q, TaskJet& jet) const override;
  void third_derivative_vv(VecIn q, VecIn v, TaskMat& T) const override;

 private:
  DifferentialDriveParams params_;
  std::vector<JointInfo> joints_{{"theta_r"}, {"theta_l"}};
  std::vector<std::string> frames_{"platform"};
};

}  // namespace geo
