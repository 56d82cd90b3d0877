#include "robots/mobile.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/multibody/model.hpp>

#include "robots/drive_base.h"
#include "robots/multibody.h"
#include "robots/multibody_build.h"

namespace geo {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Adds a 1-DoF unbounded joint (no effort, speed or position limit, no friction or damping)
/// with its JOINT frame.
pinocchio::JointIndex add_unbounded_joint(pinocchio::Model& model, pinocchio::JointIndex parent,
                                          const pinocchio::JointModel& joint,
                                          const std::string& name) {
  const Eigen::VectorXd inf = Eigen::VectorXd::Constant(1, kInf);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  const pinocchio::JointIndex id =
      model.addJoint(parent, joint, pinocchio::SE3::Identity(), name, /*max_effort=*/inf,
                     /*max_velocity=*/inf, /*min_config=*/-inf, /*max_config=*/inf,
                     /*friction=*/zero, /*damping=*/zero);
  model.addJointFrame(id);
  return id;
}

/// {"xyz": [3], "rpy": [3]} (both optional, zero by default), R = Rz(yaw) Ry(pitch) Rx(roll).
pinocchio::SE3 read_placement(Params& params) {
  const Eigen::Vector3d xyz =
      params.has("xyz") ? Eigen::Vector3d(params.vector("xyz", 3)) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d rpy =
      params.has("rpy") ? Eigen::Vector3d(params.vector("rpy", 3)) : Eigen::Vector3d::Zero();
  params.finish();
  return pinocchio::SE3(rpy_rotation(rpy), xyz);
}

/// The whole-body robot of a platform, its drive and an arm (null: none) at `mount`. Throws
/// std::invalid_argument from build_mobile_model.
std::unique_ptr<MultibodyRobot> make_mobile_robot(const std::string& name,
                                                  const MobilePlatform& platform,
                                                  const DriveBase& drive, const MultibodyRobot* arm,
                                                  const pinocchio::SE3& mount) {
  const pinocchio::Model model =
      multibody::build_mobile_model(platform, arm ? &arm->model() : nullptr, mount);
  auto robot =
      std::make_unique<MultibodyRobot>(name, model, arm ? arm->frames().front() : "platform");
  robot->set_drive_base(drive);
  return robot;
}

}  // namespace

namespace multibody {

pinocchio::Model build_mobile_model(const MobilePlatform& platform, const pinocchio::Model* arm,
                                    const pinocchio::SE3& mount) {
  if (!(platform.mass > 0.0) || !std::isfinite(platform.mass) || !(platform.yaw_inertia > 0.0) ||
      !std::isfinite(platform.yaw_inertia)) {
    throw std::invalid_argument(
        "build_mobile_model: the platform's mass and yaw inertia must be positive");
  }
  pinocchio::Model base;
  const pinocchio::JointIndex x = add_unbounded_joint(base, 0, pinocchio::JointModelPX(), "base_x");
  const pinocchio::JointIndex y = add_unbounded_joint(base, x, pinocchio::JointModelPY(), "base_y");
  const pinocchio::JointIndex yaw =
      add_unbounded_joint(base, y, pinocchio::JointModelRZ(), "base_yaw");
  // Only Izz enters: the platform's angular velocity is Φ̇ e_z (mobile.h).
  const double I = platform.yaw_inertia;
  base.appendBodyToJoint(
      yaw, pinocchio::Inertia(platform.mass, Eigen::Vector3d::Zero(),
                              Eigen::Vector3d(0.5 * I, 0.5 * I, I).asDiagonal().toDenseMatrix()));
  const pinocchio::FrameIndex platform_frame =
      base.addBodyFrame("platform", yaw, pinocchio::SE3::Identity(),
                        static_cast<int>(base.getFrameId("base_yaw", pinocchio::JOINT)));
  if (arm == nullptr) return base;

  // appendModel only says "conflicting names": name the clash.
  for (const pinocchio::Frame& f : arm->frames) {
    if (f.name != "universe" && base.existFrame(f.name)) {
      throw std::invalid_argument("the arm's frame \"" + f.name +
                                  "\" has the name of a frame of the platform (base_x, base_y, "
                                  "base_yaw, platform)");
    }
  }
  for (pinocchio::JointIndex j = 1; j < arm->joints.size(); ++j) {
    if (base.existJointName(arm->names[j])) {
      throw std::invalid_argument("the arm's joint \"" + arm->names[j] +
                                  "\" has the name of a joint of the platform");
    }
  }
  pinocchio::Model model = pinocchio::appendModel(base, *arm, platform_frame, mount);
  for (pinocchio::JointIndex j = 1; j < arm->joints.size(); ++j) {
    const pinocchio::JointIndex out = model.getJointId(arm->names[j]);
    model.joints[out].jointVelocitySelector(model.armature) =
        arm->joints[j].jointVelocitySelector(arm->armature);
  }
  return model;
}

}  // namespace multibody

std::unique_ptr<RobotModel> mobile_from_params(Params& params, const std::string& base_dir) {
  MobilePlatform platform;
  DriveBase drive;
  drive.x = 0;
  drive.y = 1;
  drive.phi = 2;
  drive.heading_offset = 0.0;
  drive.wheel_radius = 0.1;
  drive.track = 0.5;
  if (params.has("base")) {
    Params base = params.object("base");
    base.choice("type", {"differential_drive"}, "differential_drive");
    platform.mass = base.positive("mass", platform.mass);
    platform.yaw_inertia = base.positive("inertia", platform.yaw_inertia);
    drive.wheel_radius = base.positive("wheel_radius", drive.wheel_radius);
    drive.track = base.positive("track", drive.track);
    drive.heading_offset = base.number("heading_offset", drive.heading_offset);
    base.finish();
  }

  std::unique_ptr<RobotModel> arm;
  if (params.has("arm")) {
    Params arm_params = params.object("arm");
    arm = robot_registry()
              .find(arm_params.string("model"), arm_params.field("model"))
              .make(arm_params, base_dir);
    arm_params.finish();
    if (arm->multibody() == nullptr) {
      throw ConfigError(params.field("arm"),
                        "expected a multibody robot (urdf, dh, chain or a built-in on them); " +
                            std::string(arm->name()) + " is a closed-form model");
    }
  }
  pinocchio::SE3 mount = pinocchio::SE3::Identity();
  if (params.has("mount")) {
    if (!arm) throw ConfigError(params.field("mount"), "places the arm; there is no arm");
    Params mount_params = params.object("mount");
    mount = read_placement(mount_params);
  }
  const std::string name =
      params.string("name", arm ? "mobile_" + std::string(arm->name()) : "mobile");
  try {
    return make_mobile_robot(name, platform, drive, arm ? arm->multibody() : nullptr, mount);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(params.field("arm"), e.what());
  }
}

std::unique_ptr<RobotModel> paper_mobile_manipulator_from_params(Params& params,
                                                                 const std::string& /*base_dir*/) {
  const double d = params.number("d", 1.0);
  const double h = params.number("h", 1.0);
  const double l2 = params.positive("l2", 1.0);
  const double l3 = params.positive("l3", 1.0);
  MobilePlatform platform;
  platform.mass = params.positive("platform_mass", 1.0);
  platform.yaw_inertia = params.positive("platform_inertia", 1.0);
  const Eigen::VectorXd masses =
      params.has("masses") ? params.vector("masses", 3) : Eigen::VectorXd::Ones(3);
  for (int i = 0; i < 3; ++i) {
    if (!(masses[i] > 0.0)) {
      std::ostringstream msg;
      msg << "expected 3 positive masses (link 1's end, the elbow, the end effector), got "
          << masses.transpose();
      throw ConfigError(params.field("masses"), msg.str());
    }
  }
  DriveBase drive;
  drive.heading_offset = std::numbers::pi / 2.0;  // eq (14): along (−sin Φ, cos Φ)
  drive.wheel_radius = params.positive("r", 1.0);
  drive.track = params.positive("b", 1.0);  // eq (14): Φ = (r/b)(θr − θl)

  // The paper's 3R arm (robots/paper_arm.json), modified DH, with the point masses of
  // assumption (e) at the origin of frame {1} (the shoulder) and at (l_i, 0, 0) in {2}, {3}.
  multibody::DhTable table;
  table.convention = multibody::DhConvention::kModified;
  table.links.resize(3);
  table.links[0].name = "theta1";
  table.links[0].mass = masses[0];
  table.links[1].name = "theta2";
  table.links[1].alpha = std::numbers::pi / 2.0;
  table.links[1].mass = masses[1];
  table.links[1].com = Eigen::Vector3d(l2, 0.0, 0.0);
  table.links[2].name = "theta3";
  table.links[2].a = l2;
  table.links[2].mass = masses[2];
  table.links[2].com = Eigen::Vector3d(l3, 0.0, 0.0);
  table.tool = pinocchio::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(l3, 0.0, 0.0));
  if (params.has("lower") || params.has("upper")) {
    const Eigen::VectorXd lower = params.vector("lower", 3);
    const Eigen::VectorXd upper = params.vector("upper", 3);
    for (int i = 0; i < 3; ++i) {
      if (!(lower[i] < upper[i])) {
        std::ostringstream msg;
        msg << "expected upper[" << i << "] > lower[" << i << "], got " << upper[i]
            << " <= " << lower[i];
        throw ConfigError(params.field("upper"), msg.str());
      }
      table.links[static_cast<size_t>(i)].lower = lower[i];
      table.links[static_cast<size_t>(i)].upper = upper[i];
    }
  }
  const MultibodyRobot arm("paper_arm", multibody::build_dh_model(table), "tool");
  // Eq (9): the arm's base at (−d, 0, h) in the platform frame.
  const pinocchio::SE3 mount(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-d, 0.0, h));
  return make_mobile_robot("paper_mobile_manipulator", platform, drive, &arm, mount);
}

}  // namespace geo
