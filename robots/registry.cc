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

/// The keys of a built-in robot: those of its file, which the config's override.
std::vector<ParamDoc> builtin_params(const char* kind) {
  return {{"any key of the file",
           std::string("robots/<name>.json is a `") + kind +
               "` object (above); a key the config gives overrides the file's (e.g. `\"base\": "
               "{\"xyz\": [-1, 0, 1]}` on `paper_arm`)",
           ""}};
}

}  // namespace

const RobotRegistry& robot_registry() {
  static const RobotRegistry registry(
      "robot model",
      {
          {"urdf",
           "a serial chain cut out of a URDF file by Pinocchio's parser: the joints on the path "
           "from `base` to `tip` are planned, the others locked at 0; fixed joints are folded and "
           "continuous joints become unbounded angles",
           &MultibodyRobot::urdf_from_params,
           {
               {"file",
                "the URDF: relative to the config's folder, else `robots/`; or "
                "`package://example-robot-data/<path>`",
                "required"},
               {"tip", "the tip frame (any frame of the file)", "required"},
               {"base", "the base link; positions are in its frame", "the root link"},
               {"tool",
                "`{\"xyz\", \"rpy\"}`: a frame `tool` fixed on the tip, which becomes the tip",
                "none"},
               {"name", "the robot's name in results", "the file's stem"},
           }},
          {"dh",
           "a Denavit-Hartenberg table with link inertias and armature, built into a Pinocchio "
           "model",
           &MultibodyRobot::dh_from_params,
           {
               {"convention",
                "`\"standard\"` (Aᵢ = Rz θ · Tz d · Tx a · Rx α) or `\"modified\"` (Craig: "
                "Rx α_{i−1} · Tx a_{i−1} · Rz θ · Tz d)",
                "\"standard\""},
               {"links",
                "one object per joint, base to tip (at most 1000), with the keys `links[i].…` "
                "below",
                "required"},
               {"links[i].type", "`\"revolute\"` or `\"prismatic\"`", "\"revolute\""},
               {"links[i].d, links[i].theta",
                "the constant one of d and θ: `d` for a revolute joint, `theta` for a prismatic "
                "one (the other is the joint variable)",
                "0"},
               {"links[i].a, links[i].alpha", "the link length and twist", "0"},
               {"links[i].offset", "the joint variable's constant part", "0"},
               {"links[i].lower, links[i].upper", "joint limits", "none"},
               {"links[i].velocity_limit", "the joint's velocity limit (> 0; `timing` uses it)",
                "none"},
               {"links[i].mass, links[i].com",
                "the link's mass (≥ 0) and centre of mass [3] in the link frame", "0, [0, 0, 0]"},
               {"links[i].inertia",
                "[ixx, iyy, izz, ixy, ixz, iyz] about the centre of mass in the link frame "
                "(positive semi-definite)",
                "zero"},
               {"links[i].motor_inertia, links[i].gear_ratio",
                "the motor's rotor inertia Jm and gear ratio G: armature Jm·G²", "0, 1"},
               {"links[i].name", "the joint's name", "joint1, joint2, …"},
               {"base", "`{\"xyz\", \"rpy\"}` of frame {0} in the world", "identity"},
               {"tool", "`{\"xyz\", \"rpy\"}` of the tool frame on the last link frame",
                "identity"},
               {"tip", "the tip frame", "\"tool\""},
               {"name", "the robot's name in results", "\"dh\""},
           }},
          {"chain",
           "a generated spatial n-link chain for scaling studies: unit link length and mass, "
           "alternating joint axes",
           &MultibodyRobot::chain_from_params,
           {
               {"n", "joints, 1 … 1000", "7"},
           }},
          {"puma560",
           "PUMA 560, standard DH with Corke's dynamics and motor inertias (robots/puma560.json)",
           builtin("puma560"), builtin_params("dh")},
          {"panda", "Franka Panda, 7 joints, example-robot-data's URDF (robots/panda.json)",
           builtin("panda"), builtin_params("urdf")},
          {"ur5", "UR5, 6 joints, example-robot-data's URDF (robots/ur5.json)", builtin("ur5"),
           builtin_params("urdf")},
          {"paper_arm",
           "the paper's 3R arm (eq 17) as a multibody model with its point masses (assumption "
           "e) as inertias (robots/paper_arm.json); it must reproduce `paper_mobile_3r` to 1e-13",
           builtin("paper_arm"), builtin_params("dh")},
          {"paper_mobile_3r",
           "the paper's 3R arm on a fixed platform, eq (17), in closed form (every derivative "
           "written out): the oracle of `paper_arm`",
           &PaperMobile3r::from_params,
           {
               {"d, h", "the arm base's offset (−d, 0, h) in the platform frame (eq 9)", "1, 1"},
               {"l2, l3", "link lengths (> 0)", "1, 1"},
               {"x, y, z, phi", "the platform pose (eq 8)", "0"},
               {"lower, upper",
                "joint limits [3] (rad), both or neither; collocation bounds its nodes by them",
                "none"},
               {"start.elbow, goal.elbow",
                "the IK branch of a `position` endpoint: `\"up\"` (θ3 > 0) or `\"down\"` (θ3 < 0)",
                "\"up\""},
           }},
          {"differential_drive",
           "the paper's differential-drive platform, eq (14), in closed form: q = (θr, θl) to "
           "the platform point (X, Y)",
           &DifferentialDrive::from_params,
           {
               {"r, b", "the wheel radius and the paper's b in Φ = (r/b)(θr − θl) (eq 14)", "1, 1"},
               {"start.direction, goal.direction",
                "the IK branch of a `position` endpoint: `\"forward\"` (θr + θl > 0) or "
                "`\"backward\"`",
                "\"forward\""},
           }},
          {"mobile",
           "a whole-body mobile manipulator (robots/mobile.h): a differential-drive platform "
           "carrying any multibody arm, q = (X, Y, Φ, arm joints…)",
           &mobile_from_params,
           {
               {"base",
                "`{\"type\": \"differential_drive\", \"mass\", \"inertia\" (yaw), "
                "\"wheel_radius\", \"track\", \"heading_offset\" (the drive direction in the "
                "platform frame)}`",
                "10 kg, 1 kg m², 0.1 m, 0.5 m, 0"},
               {"arm",
                "any multibody robot object (`{\"model\": \"panda\"}`, a `dh` table, a `urdf`); "
                "omitted: a bare platform",
                "none"},
               {"mount", "the arm base's placement `{\"xyz\", \"rpy\"}` on the platform",
                "identity"},
               {"name", "the robot's name in results", "mobile_<arm's name>"},
           }},
          {"paper_mobile_manipulator",
           "the paper's platform (eq 8, 14) and 3R arm (eq 9, 17) as one multibody model, q = "
           "(X, Y, Φ, θ1, θ2, θ3), with point masses (assumption e)",
           &paper_mobile_manipulator_from_params,
           {
               {"d, h, l2, l3",
                "the paper's 3R arm (eq 17) mounted at (−d, 0, h) on the platform (eq 9)",
                "1, 1, 1, 1"},
               {"platform_mass, platform_inertia",
                "the platform's mass and yaw inertia about its centre (> 0)", "1, 1"},
               {"masses",
                "the arm's point masses [3] at link 1's end (the shoulder), the elbow and the end "
                "effector",
                "[1, 1, 1]"},
               {"r, b",
                "wheels: Φ = (r/b)(θr − θl) (eq 14); the platform drives along (−sin Φ, cos Φ)",
                "1, 1"},
               {"lower, upper", "the arm's joint limits [3], both or neither", "none"},
           }},
      });
  return registry;
}

}  // namespace geo
