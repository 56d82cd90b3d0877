#include "robots/differential_drive.h"
#include "robots/mobile.h"
#include "robots/multibody.h"
#include "robots/paper_mobile_3r.h"
#include "robots/robot_model.h"

#include <string>

namespace geo {

namespace {

/// The factory of the built-in robots/<name>.json.
RobotRegistry::Factory builtin(const char* name) {
  return [name](Params& params, const std::string& base_dir) {
    return MultibodyRobot::builtin_from_params(name, params, base_dir);
  };
}

}  // namespace

const RobotRegistry& robot_registry() {
  static const RobotRegistry registry(
      "robot model",
      {
          {"urdf",
           "a serial chain of a URDF file through Pinocchio's parser; params file (relative to "
           "the config, else robots/; or package://example-robot-data/...), tip (a frame), base "
           "(a link; default the root), name",
           &MultibodyRobot::urdf_from_params},
          {"dh",
           "a Denavit-Hartenberg table; params convention (standard | modified), links (d, a, "
           "alpha, offset, type, theta, lower, upper, velocity_limit, mass, com, inertia, "
           "motor_inertia, gear_ratio), base and tool ({xyz, rpy}), tip (default tool), name",
           &MultibodyRobot::dh_from_params},
          {"chain",
           "a generated spatial n-link chain for scaling (unit length and mass, alternating "
           "axes); param n (1..1000, default 7)",
           &MultibodyRobot::chain_from_params},
          {"puma560",
           "PUMA 560, standard DH with Corke's dynamics and motor inertias (robots/puma560.json)",
           builtin("puma560")},
          {"panda", "Franka Panda, 7 joints, example-robot-data's URDF (robots/panda.json)",
           builtin("panda")},
          {"ur5", "UR5, 6 joints, example-robot-data's URDF (robots/ur5.json)", builtin("ur5")},
          {"paper_arm",
           "the paper's 3R arm (eq 17) as a multibody model with its point masses (assumption "
           "e) as inertias (robots/paper_arm.json)",
           builtin("paper_arm")},
          {"paper_mobile_3r",
           "the paper's 3R arm on a fixed platform, eq (17), closed form; params d, h, l2, l3, "
           "x, y, z, phi, lower, upper",
           &PaperMobile3r::from_params},
          {"differential_drive",
           "the paper's differential-drive platform, eq (14), closed form: q = (θr, θl) to the "
           "platform point (X, Y); params r, b",
           &DifferentialDrive::from_params},
          {"mobile",
           "a whole-body mobile manipulator: a differential-drive platform, q = (X, Y, Φ, arm "
           "joints…), carrying any multibody arm (robots/mobile.h); params base ({type: "
           "differential_drive, mass, inertia, wheel_radius, track, heading_offset}), arm (a robot "
           "object; none: a bare platform), mount ({xyz, rpy}), name",
           &mobile_from_params},
          {"paper_mobile_manipulator",
           "the paper's platform (eq 8, 14) and 3R arm (eq 9, 17) as one multibody model, q = (X, "
           "Y, Φ, θ1, θ2, θ3), with point masses (assumption e); params d, h, l2, l3, "
           "platform_mass, platform_inertia, masses, r, b, lower, upper",
           &paper_mobile_manipulator_from_params},
      });
  return registry;
}

}  // namespace geo
