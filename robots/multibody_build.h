#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/spatial/se3.hpp>

/// Builders of Pinocchio models for the workbench's multibody robots: Denavit–Hartenberg tables,
/// serial chains cut out of URDF files, and generated n-link chains for scaling studies.
///
/// Every model built here has only 1-DoF joints (revolute or prismatic), so nq == nv == dof and
/// q is a plain vector of joint angles (rad) and displacements (m). Pinocchio's kinematics are
///   oMi = oMparent(i) · jointPlacements[i] · M_i(q_i),
/// with M_i(q_i) = Rz(q_i) for a revolute joint about its local z axis and Tz(q_i) for a prismatic
/// one, and a frame f attached to joint i sits at oMf = oMi · frames[f].placement.
namespace geo::multibody {

enum class DhConvention {
  /// Standard (distal) DH: frame {i} is fixed to link i at its distal end and joint i moves about
  /// z_{i−1}:  A_i = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i),  (i−1)M(i) = A_i.
  kStandard,
  /// Modified (proximal, Craig) DH: frame {i} is fixed to link i at joint i and joint i moves about
  /// z_i:  A_i = Rx(α_{i−1}) · Tx(a_{i−1}) · Rz(θ_i) · Tz(d_i). Row i of the table holds
  /// (a_{i−1}, α_{i−1}) in its `a` and `alpha` fields, next to its own θ_i, d_i.
  kModified,
};

/// One row of a DH table: the geometry of link i, its joint and its mass properties.
struct DhLink {
  enum class Type { kRevolute, kPrismatic };
  Type type = Type::kRevolute;
  /// Joint name; empty: "joint<i+1>" for row i (0-based).
  std::string name;
  /// Revolute: θ_i = q_i + offset and d fixed. Prismatic: d_i = q_i + offset and θ_i = theta.
  /// For DhConvention::kModified, `a` and `alpha` are the previous row's a_{i−1}, α_{i−1}.
  double d = 0.0, a = 0.0, alpha = 0.0;
  double theta = 0.0;   ///< prismatic only: the fixed joint angle (rad)
  double offset = 0.0;  ///< added to the joint variable (rad for revolute, m for prismatic)
  /// Position limits on q_i (rad or m) and speed limit (rad/s or m/s); infinite: none.
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double velocity_limit = std::numeric_limits<double>::infinity();
  /// Mass (kg) and centre of mass (m) in the link frame {i}.
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  /// Rotational inertia (kg m²) about the centre of mass, in the axes of the link frame {i}.
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  /// Motor rotor inertia Jm (kg m²) and gear ratio G: the armature Jm·G² is added to the joint's
  /// diagonal entry of the mass matrix (Pinocchio's Model::armature; crba and aba include it).
  double motor_inertia = 0.0, gear_ratio = 1.0;
};

struct DhTable {
  DhConvention convention = DhConvention::kStandard;
  std::vector<DhLink> links;
  /// World pose of the DH base frame {0}, and pose of the tool in the last link frame {n}.
  pinocchio::SE3 base = pinocchio::SE3::Identity();
  pinocchio::SE3 tool = pinocchio::SE3::Identity();
};

/// Empty when `table` is valid, else the first problem, prefixed with the offending field:
/// "links[2].inertia: not positive semi-definite (smallest eigenvalue -1e-01)". Checked: at least
/// one link; finite geometry, mass properties, offsets and motor data; limits not NaN, with
/// lower < +inf, upper > −inf and lower <= upper; velocity limit >= 0; mass >= 0 and motor inertia
/// >= 0; inertia symmetric and positive semi-definite up to a tolerance of 1e-9 × its largest
/// entry (the triangle inequality is not required: Corke's PUMA link 1, m = 0 and
/// I = diag(0, 0.35, 0), a lumped rotor term, is valid); joint names unique and not colliding with
/// the model's frame names ("universe", "tool", "link<k>"); base and tool rotations orthonormal
/// with determinant +1 (1e-9).
std::string dh_table_error(const DhTable& table);

/// The Pinocchio model of a DH table: one 1-DoF joint per row (JointModelRZ for revolute,
/// JointModelPZ for prismatic), named after the row, with the row's position and velocity limits
/// (lowerPositionLimit, upperPositionLimit, velocityLimit; effortLimit is infinite), its link
/// inertia appended with appendBodyToJoint and armature = Jm·G² (rotorInertia = Jm and
/// rotorGearRatio = G are recorded too).
///
/// With B_i the constant part of A_i,
///   revolute  B_i = Rz(offset_i) Tz(d_i) Tx(a_i) Rx(α_i),
///   prismatic B_i = Rz(theta_i) Tz(offset_i) Tx(a_i) Rx(α_i),
/// so that A_i = M_i(q_i) · B_i (the joint motion commutes with the z rotation and translation):
///   standard:  jointPlacements[1] = base, jointPlacements[i+1] = B_i; link i's inertia and the
///              frame "link<i>" sit at B_i in joint i's frame, which is DH frame {i−1} moved by
///              the joint; "tool" sits at B_n · tool on joint n.
///   modified:  jointPlacements[i] = (base, for i = 1) · Rx(α_{i−1}) Tx(a_{i−1}) C_i with
///              C_i = Rz(offset_i) Tz(d_i) (revolute) or Rz(theta_i) Tz(offset_i) (prismatic);
///              joint i's frame is DH frame {i}, where link i's inertia and "link<i>" sit at the
///              identity; "tool" sits at `tool` on joint n.
/// In both, oM("link<i>") = base · A_1 ⋯ A_i, "link0" (on the universe) is the base frame {0}, and
/// oM("tool") = base · A_1 ⋯ A_n · tool. Frames: the joints' (JOINT), "link<i>" (BODY), "tool"
/// (OP_FRAME). Throws std::invalid_argument with dh_table_error's message for an invalid table.
pinocchio::Model build_dh_model(const DhTable& table);

/// A serial chain cut out of a URDF model, and the index of its tip frame in `model`.
struct UrdfChain {
  pinocchio::Model model;
  pinocchio::FrameIndex tip = 0;
};

/// Parses the URDF file `path` with pinocchio::urdf::buildModel (fixed joints become frames,
/// their links' inertias are merged into the supporting joint) and keeps the joints on the
/// kinematic path from link `base` to frame `tip`. Every other joint is locked at its neutral
/// configuration (0 for revolute and prismatic joints) with pinocchio::buildReducedModel, which
/// merges the locked bodies' inertias into the nearest kept joint and turns their frames into
/// FIXED_JOINT frames.
///
///   base:  a link (a BODY frame); empty: the URDF root link.
///   tip:   any frame (link, joint or fixed-joint frame) below `base`: supported by the joint that
///          carries the base link, and moved by at least one joint below it; required. Links fixed
///          to the base link's body count as the base: UR's "base", a fixed child of "base_link",
///          is a valid base for "tool0".
/// The kept joints are the tip's supporting joints below the base link's joint.
///
/// Continuous joints (Pinocchio's RevoluteUnbounded joints, nq = 2 with q = (cos θ, sin θ)) become
/// revolute joints about the same axis with infinite limits, so nq == nv == dof and each
/// coordinate is one angle. Position, velocity and effort limits, friction, damping, armature and
/// inertias come from the file. The world frame of the result is the `base` link's frame at the
/// neutral configuration: frames fixed to the base (the base link itself included) and the first
/// joint's placement are expressed in it, so oM(base) = identity, and gravity is rotated into it
/// (g_base = baseRworldᵀ g). Every frame of the file is kept.
///
/// Throws std::invalid_argument naming the problem: a missing or unparsable file (with the path:
/// `URDF file "robot.urdf": no such file`, `URDF file "robot.urdf": cannot parse: …`), an unknown
/// base link or tip frame (with the valid names: `unknown frame "foo"; expected one of
/// panda_link0, panda_joint1, …`), a tip not below the base, a tip rigidly fixed to the base, or a
/// joint on the path that is not revolute, continuous or prismatic. Only the file's problems name
/// the file: callers know it, and say which of their fields the others are about.
UrdfChain load_urdf_chain(const std::string& path, const std::string& base, const std::string& tip);

/// A generated spatial n-link chain (n >= 1) for scaling studies: a standard-DH table of n revolute
/// joints with unit total length and mass,
///   a_i = 1/n,  d_i = a_i/10,  α_i = (−1)^(i+1) π/2 (i = 1…n: +π/2, −π/2, +π/2, …),  θ_i = q_i,
/// so that consecutive joint axes are perpendicular and alternate between two directions, the arm
/// being straight along x_0 at q = 0 apart from the d offsets. Each link i is a solid rod of mass
/// m = 1/n, length L = a_i and radius r = L/10 along its common normal x_i, from the previous joint
/// axis to frame {i}: centre of mass at (−L/2, 0, 0) in {i} and, about it,
///   I = diag(m r²/2, m (3r² + L²)/12, m (3r² + L²)/12)
/// (the d offsets are massless). No joint limits, no armature; the tip frame "tool" is {n}, and
/// the frames "link<i>" are the DH frames (see build_dh_model). Throws std::invalid_argument for
/// n < 1.
pinocchio::Model build_chain_model(int n);

}  // namespace geo::multibody
