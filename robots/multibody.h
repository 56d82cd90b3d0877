#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pinocchio/multibody/fwd.hpp>

#include "robots/drive_base.h"
#include "robots/robot_model.h"

namespace geo {

/// A robot whose kinematics and inertias are a Pinocchio model (docs/theory.md §6): URDF files,
/// DH tables, the generated chain, and the built-ins of robots/*.json. Every joint is one
/// coordinate (revolute about any axis, or prismatic; a URDF's continuous joints become
/// unbounded revolute joints), so q is a plain vector of angles and displacements and there is no
/// cap on its length. The model is immutable; every evaluation here makes its own pinocchio::Data
/// (the metrics keep theirs in a MetricData, allocated once).
///
/// Frames: every Pinocchio frame of the model but the universe, the tip first.
class MultibodyRobot final : public RobotModel {
 public:
  /// `model` must have only 1-DoF joints with nq == nv; `tip` names one of its frames. Throws
  /// std::invalid_argument otherwise (listing the frames).
  MultibodyRobot(std::string name, const pinocchio::Model& model, const std::string& tip);
  ~MultibodyRobot() override;
  MultibodyRobot(const MultibodyRobot&) = delete;
  MultibodyRobot& operator=(const MultibodyRobot&) = delete;

  /// `{"model": "urdf", "file", "tip", "base", "tool", "name"}`: a serial chain of a URDF file
  /// (`file` relative to `base_dir`, else to robots/; `package://example-robot-data/...` in the
  /// installed example-robot-data) from link `base` (default the root) to frame `tip`; with
  /// `tool` ({xyz, rpy}), a frame "tool" fixed at that placement on the tip becomes the tip.
  static std::unique_ptr<RobotModel> urdf_from_params(Params& params, const std::string& base_dir);
  /// `{"model": "dh", "convention", "links", "base", "tool", "tip"}`: a DH table.
  static std::unique_ptr<RobotModel> dh_from_params(Params& params, const std::string& base_dir);
  /// `{"model": "chain", "n"}`: the generated spatial n-link chain (1 <= n <= 1000).
  static std::unique_ptr<RobotModel> chain_from_params(Params& params, const std::string& base_dir);
  /// A built-in: robots/<name>.json (a robot object of another model, "urdf" or "dh"), with
  /// the keys of `params` but `model` replacing the file's.
  static std::unique_ptr<RobotModel> builtin_from_params(const std::string& name, Params& params,
                                                         const std::string& base_dir);

  const pinocchio::Model& model() const { return *model_; }
  /// Pinocchio's index of frame `frame` (an index into frames()).
  std::size_t frame_id(int frame) const { return frame_ids_.at(static_cast<size_t>(frame)); }
  /// The armature (rotor inertia Jm·G²) of each joint, from the model.
  Eigen::VectorXd armature() const;

  // RobotModel
  std::string_view name() const override { return name_; }
  const std::vector<JointInfo>& joints() const override { return joints_; }
  const std::vector<std::string>& frames() const override { return frames_; }
  Eigen::VectorXd frame_position(VecIn q, int frame) const override;
  /// Rows 0–2 of frame_twist_jacobian().
  Eigen::MatrixXd frame_jacobian(VecIn q, int frame) const override;
  bool has_orientation() const override { return true; }
  Eigen::Matrix3d frame_rotation(VecIn q, int frame) const override;
  /// Pinocchio's frame Jacobian in LOCAL_WORLD_ALIGNED.
  Eigen::MatrixXd frame_twist_jacobian(VecIn q, int frame) const override;
  /// Damped least squares within the joint limits from `seed` (robots/inverse_kinematics.h);
  /// a failure names the residual reached.
  IkResult inverse_kinematics(const IkTarget& target, VecIn seed) const override;
  const MultibodyRobot* multibody() const override { return this; }
  const DriveBase* drive_base() const override { return drive_ ? &*drive_ : nullptr; }
  /// Declares coordinates of the model a differential-drive base (the mobile models,
  /// robots/mobile.h); indices must be distinct coordinates.
  void set_drive_base(const DriveBase& drive);

 private:
  std::string name_;
  std::unique_ptr<const pinocchio::Model> model_;
  std::vector<std::string> frames_;
  std::vector<std::size_t> frame_ids_;
  std::vector<JointInfo> joints_;
  std::optional<DriveBase> drive_;
};

}  // namespace geo
