#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/registry.h"
#include "core/types.h"

namespace geo {

class MultibodyRobot;
struct DriveBase;

enum class JointType { kRevolute, kPrismatic };
std::string_view ToString(JointType type);

/// One joint coordinate of a model.
struct JointInfo {
  std::string name;
  JointType type = JointType::kRevolute;
  /// Position limits (rad or m); infinite where the joint is unbounded (a continuous joint).
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  /// Largest speed (rad/s or m/s); infinite where the model gives none.
  double velocity_limit = std::numeric_limits<double>::infinity();
};

/// A target of inverse kinematics: the position of a frame, or its pose.
struct IkTarget {
  int frame = 0;             ///< index into RobotModel::frames()
  Eigen::VectorXd position;  ///< RobotModel::position_dim() values
  /// world_R_frame, for a pose target; none for a position target.
  std::optional<Eigen::Matrix3d> rotation;
  /// Branch selectors of models with closed-form IK (RobotModel::ik_branches()).
  std::map<std::string, std::string> branch;
};

/// Outcome of inverse kinematics; `message` explains a failure (the residual reached, or the
/// distance and the reach).
struct IkResult {
  bool ok = false;
  Eigen::VectorXd q;
  double residual = std::numeric_limits<double>::infinity();  ///< m (position), rad (rotation)
  std::string message;
};

/// A robot's joint space and the kinematics its metrics, endpoints and measures use: joints with
/// their limits, named frames with their world positions (and orientations), and inverse
/// kinematics. Models are immutable after construction and may be shared between threads.
///
/// Two kinds implement it: multibody models on Pinocchio (URDF, DH tables, generated chains;
/// multibody() is not null and every metric works on them), and the paper's hand-derived
/// closed-form models (robots/closed_form.h), kept as independent oracles.
class RobotModel {
 public:
  virtual ~RobotModel() = default;
  virtual std::string_view name() const = 0;
  int dof() const { return static_cast<int>(joints().size()); }
  virtual const std::vector<JointInfo>& joints() const = 0;

  /// Names of the frames the model reports; index 0 is the tip, the default frame of pullback
  /// metrics, task-space endpoints and measures.
  virtual const std::vector<std::string>& frames() const = 0;
  /// The index of frame `name`, or −1.
  int find_frame(std::string_view name) const;
  /// Coordinates of a frame position: 3, or 2 for a planar platform.
  virtual int position_dim() const { return 3; }
  /// The world position of `frame` at q (position_dim() values).
  virtual Eigen::VectorXd frame_position(VecIn q, int frame) const = 0;
  /// ∂ frame_position / ∂q, position_dim() × dof().
  virtual Eigen::MatrixXd frame_jacobian(VecIn q, int frame) const = 0;
  /// Whether frames have orientations (pose targets, the pose metric); the closed-form point
  /// models have none.
  virtual bool has_orientation() const { return false; }
  /// world_R_frame at q. Throws std::logic_error when !has_orientation().
  virtual Eigen::Matrix3d frame_rotation(VecIn q, int frame) const;
  /// The frame's Jacobian in world-aligned axes at its origin, 6 × dof(): rows 0–2 map q̇ to the
  /// velocity of the origin, rows 3–5 to the angular velocity. Throws std::logic_error when
  /// !has_orientation().
  virtual Eigen::MatrixXd frame_twist_jacobian(VecIn q, int frame) const;

  /// Names of the IK branch selectors a target may carry, with their allowed values
  /// (`{"elbow": {"up", "down"}}`, the first is the default); empty for numerical IK.
  virtual std::map<std::string, std::vector<std::string>> ik_branches() const { return {}; }
  /// Joint coordinates placing the target's frame at its position (and orientation), within
  /// the joint limits. Closed-form models take the branch; numerical IK starts from `seed`.
  virtual IkResult inverse_kinematics(const IkTarget& target, VecIn seed) const = 0;
  /// A configuration inside the limits to start numerical IK from when no seed is given.
  Eigen::VectorXd neutral() const;
  /// The coordinates of the same pose as q nearest to `reference`: revolute angles moved by
  /// multiples of 2π, within the limits. IK goals go through it, so that a plan between two IK
  /// solutions does not sweep a joint the long way round.
  virtual Eigen::VectorXd nearest_equivalent(VecIn q, VecIn reference) const;

  /// Joint limits (lower, upper) from joints(), or empty vectors when every joint is unbounded.
  std::pair<Eigen::VectorXd, Eigen::VectorXd> joint_limits() const;

  /// Model-specific figures about a planned trajectory (q and q̇ at equally spaced t on
  /// [0, 1]), by name, for the result's `measures` (e.g. where the real nonholonomic platform
  /// ends up). The default reports nothing.
  virtual std::map<std::string, double> trajectory_report(const Eigen::MatrixXd& /*q*/,
                                                          const Eigen::MatrixXd& /*qd*/) const {
    return {};
  }

  /// The Pinocchio model behind a multibody robot; null for the closed-form models.
  virtual const MultibodyRobot* multibody() const { return nullptr; }
  /// The differential-drive base of a whole-body model (robots/drive_base.h), whose no-slip
  /// constraint a run may plan under; null for a robot without one.
  virtual const DriveBase* drive_base() const { return nullptr; }
};

/// The frame a config object names in its `frame` field (default 0, the tip), as an index into
/// robot.frames(); a ConfigError listing the frames when it has no such frame.
int read_frame(Params& params, const RobotModel& robot);

/// R = Rz(yaw) Ry(pitch) Rx(roll) of rpy = (roll, pitch, yaw), URDF's convention.
Eigen::Matrix3d rpy_rotation(const Eigen::Vector3d& rpy);

/// Factories receive the `robot` object of a config and the folder that relative file names
/// (a URDF's `file`) are resolved against.
using RobotRegistry = Registry<RobotModel, Params&, const std::string&>;
/// Every robot model, by name.
const RobotRegistry& robot_registry();

}  // namespace geo
