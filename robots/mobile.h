#pragma once

#include <memory>
#include <string>

#include <pinocchio/multibody/fwd.hpp>
#include <pinocchio/spatial/fwd.hpp>

#include "core/params.h"
#include "robots/robot_model.h"

/// Whole-body mobile manipulators: a planar differential-drive platform carrying an arm, as one
/// Pinocchio model (docs/theory.md §6, §9), so that every metric of a multibody robot sees the
/// platform and the arm together and a run may plan under the platform's no-slip constraint
/// (robots/drive_base.h, eq T9).
///
/// The model's joints, in q order:
///   "base_x"    prismatic along the world x axis, X (m), unbounded;
///   "base_y"    prismatic along the world y axis, Y (m), unbounded;
///   "base_yaw"  revolute about the vertical z axis, Φ (rad), unbounded;
///   the arm's joints, in the arm model's order, with the arm's own limits, speed limits,
///   friction, damping and armature;
/// so that q = (X, Y, Φ, θ…) and the platform frame is world_T_platform = (X, Y, 0) · Rz(Φ)
/// (the paper's eq 8 with z = 0). The arm's base sits at the fixed placement `mount` in the
/// platform frame, so a point p_arm(θ) of the arm (in its own base frame) is at
///   p(q) = (X, Y, 0) + Rz(Φ) (mount ∘ p_arm(θ)).
///
/// The platform is one body on base_yaw (BODY frame "platform", at the platform frame) with its
/// mass m at the origin and rotational inertia diag(I/2, I/2, I) about it: its angular velocity
/// is always Φ̇ e_z, so only the yaw inertia I enters the kinetic energy (the x and y moments,
/// those of a flat disc, only make the inertia physical). base_x and base_y carry nothing, so the
/// kinetic-energy metric of a bare platform is G = diag(m, m, I), and with an arm the XY block of
/// G is the total mass times I₂ (the linear momentum of the whole body).
///
/// Frames: every frame of the platform ("base_x", "base_y", "base_yaw", "platform") and of the
/// arm (those on the arm's universe now sit on base_yaw); the tip is the arm's tip frame, or
/// "platform" for a bare platform.
namespace geo {

/// The platform body of a whole-body model.
struct MobilePlatform {
  double mass = 10.0;        ///< kg, at the platform frame's origin
  double yaw_inertia = 1.0;  ///< kg m², about the vertical axis through the origin
};

namespace multibody {

/// The whole-body Pinocchio model above: the platform joints and body, then `arm` (null: a bare
/// platform) appended at `mount` in the platform frame (pinocchio::appendModel, with the arm's
/// armature, which appendModel does not carry over, copied by joint). `arm` must have only 1-DoF
/// joints with nq == nv. Throws std::invalid_argument when a name of the arm (a joint or a frame)
/// is one of the platform's, or when the mass or the inertia is not positive.
pinocchio::Model build_mobile_model(const MobilePlatform& platform, const pinocchio::Model* arm,
                                    const pinocchio::SE3& mount);

}  // namespace multibody

/// `{"model": "mobile", "base", "arm", "mount", "name"}`: a differential-drive platform carrying
/// any multibody arm of the registry.
///   base   {"type": "differential_drive", "mass" (kg, default 10), "inertia" (yaw, kg m²,
///          default 1), "wheel_radius" (m, default 0.1), "track" (m, default 0.5),
///          "heading_offset" (rad, default 0: the platform drives along its x axis)}; optional.
///          Every number positive but heading_offset (any finite value).
///   arm    a robot object of the registry (`{"model": "panda"}`, a `dh` table, a `urdf` chain…)
///          that is a multibody robot; optional: without it the robot is the bare platform (a
///          unicycle, q = (X, Y, Φ), tip "platform").
///   mount  {"xyz", "rpy"} (both optional, zero by default; R = Rz(yaw) Ry(pitch) Rx(roll)): the
///          arm's base in the platform frame; only with an arm.
///   name   default "mobile_<arm name>", or "mobile".
/// The drive base (MultibodyRobot::drive_base()) is X, Y, Φ = q0, q1, q2 with the heading
/// offset, wheel radius and track: the platform drives along (cos ψ, sin ψ), ψ = Φ +
/// heading_offset, and Φ̇ = (wheel_radius / track)(ω_r − ω_l).
std::unique_ptr<RobotModel> mobile_from_params(Params& params, const std::string& base_dir);

/// `{"model": "paper_mobile_manipulator", d, h, l2, l3, platform_mass, platform_inertia, masses,
/// r, b, lower, upper}`: the seed paper's mobile 3R manipulator as one body,
/// q = (X, Y, Φ, θ1, θ2, θ3).
///   - The platform at (X, Y, 0) with heading Φ (eq 8) is a differential drive with wheel radius
///     r and the paper's b: Φ = (r/b)(θr − θl) (eq 14), so track = b; it drives along
///     (−sin Φ, cos Φ) (eq 14): heading_offset = π/2, and the no-slip constraint is
///     Ẋ cos Φ + Ẏ sin Φ = 0.
///   - The arm is the paper's 3R arm of robots/paper_arm.json (modified DH: θ1 about z; θ2 with
///     α = π/2; link l2 along x, then θ3; the tool l3 along x), its base at (−d, 0, h) in the
///     platform frame (eq 9) with the identity rotation, so that in the platform frame the end
///     effector is eq (17):
///       p = (c1 (l2 c2 + l3 c23) − d,  s1 (l2 c2 + l3 c23),  l2 s2 + l3 s23 + h),
///     and in the world (X, Y, 0) + Rz(Φ) p.
///   - Masses (assumption e): the platform's platform_mass at its origin with yaw inertia
///     platform_inertia (about its centroid), and the arm's point masses (masses = m1, m2, m3) at
///     the link end points: m1 at link 1's end, on the waist axis at the shoulder (−d, 0, h) (it
///     does not move relative to the platform, but moves with it, so it counts in the whole
///     body), m2 at the elbow, m3 at the end effector.
/// Parameters (defaults): d [1], h [1] (any finite value: d = h = 0 is the reachable reading of
/// docs/theory.md §7), l2 [1], l3 [1], platform_mass [1], platform_inertia [1], masses [1, 1, 1],
/// r [1], b [1] (all positive), and optional joint limits lower, upper (3 values each, lower <
/// upper) for θ. The tip is the DH model's "tool", the end effector.
std::unique_ptr<RobotModel> paper_mobile_manipulator_from_params(Params& params,
                                                                 const std::string& base_dir);

}  // namespace geo
