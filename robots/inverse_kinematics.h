#pragma once

#include <limits>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <pinocchio/multibody/fwd.hpp>

/// Numerical inverse kinematics on Pinocchio models with 1-DoF joints (nq == nv, as built by
/// robots/multibody_build.h).
namespace geo::multibody {

/// The world position of a frame, and for a pose target its orientation world_R_frame.
struct IkTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::optional<Eigen::Matrix3d> rotation;
};

struct IkOptions {
  /// Largest number of Levenberg–Marquardt trials (each one forward kinematics and Jacobian).
  int max_iterations = 500;
  /// Convergence threshold on the residual (see solve_ik): m, and rad for the rotation part.
  double tolerance = 1e-12;
};

struct IkOutcome {
  bool ok = false;  ///< residual <= tolerance
  Eigen::VectorXd q;
  double residual = std::numeric_limits<double>::infinity();  ///< at q
  int iterations = 0;                                         ///< trials performed
  std::string message;                                        ///< empty when ok
};

/// Solves FK(q) = target for frame `frame` by projected Levenberg–Marquardt from `seed`.
///
/// Error, with oMf = (R, p) the frame's pose at q and (R*, p*) the target:
///   position target:  e = p − p*                                   (3, world axes),
///   pose target:      e = (p − p*,  log3(R R*ᵀ))                    (6, world axes),
/// where log3(R R*ᵀ) is the rotation vector turning the target orientation into the current one.
/// Its Jacobian uses the LOCAL_WORLD_ALIGNED frame Jacobian J = (J_v; J_ω):
///   ∂(p − p*)/∂q = J_v,   ∂log3(E)/∂q = Jlog3(E) · Eᵀ · J_ω   with E = R R*ᵀ,
/// since Ė = [ω] E = E [Eᵀω] and Jlog3 is the right Jacobian of log3. The residual is |p − p*|
/// for a position target and max(|p − p*|, |log3(R R*ᵀ)|) for a pose target: each part must meet
/// the tolerance in its own unit.
///
/// Iteration, minimising F(q) = ½|e(q)|² within the joint limits (projected Levenberg–Marquardt
/// with an active set): the damped least-squares step
///   δ = −J_Aᵀ (J_A J_Aᵀ + λI)⁻¹ e   (= −(J_AᵀJ_A + λI)⁻¹ J_Aᵀ e, solved in task space),
/// where J_A is J without the columns of the joints that sit at a limit and that the step would
/// push beyond it (found by repeating the solve until no such joint is left), is clamped to the
/// limits, δp = clamp(q + δ, lower, upper) − q, and accepted when F decreases. Holding the joints
/// at their limits instead of clamping their steps keeps the step a descent direction along the
/// limits; clamped steps alone stall, creeping with growing λ. The damping adapts to the gain
/// ratio ρ = (F(q) − F(q + δp)) / (F(q) − ½|e + J δp|²) by Nielsen's rule: on acceptance
/// λ ← λ · max(1/3, 1 − (2ρ − 1)³) and ν ← 2, on rejection λ ← λ · ν and ν ← 2ν; with s =
/// max diag(J Jᵀ) at the seed, λ starts at 1e-3 s and stays above 1e-15 s. The seed is clamped to
/// the limits first, so every iterate is within them.
///
/// The search ends when the residual is <= tolerance (ok), after max_iterations trials, or when no
/// step decreases F any more (λ > 1e16 s, where steps are below rounding: a local minimum of F
/// within the limits, or a target out of reach). It is local: from a seed far from every solution
/// it may end in such a minimum, and callers wanting a global answer restart from other seeds.
/// A failure's message names the residual reached:
///   "IK did not converge: residual 3.1e-04 m after 500 iterations",
///   "IK did not converge: residual 2.0e-01 (position 2.0e-01 m, rotation 1.4e-02 rad) after 41
///   iterations (no step decreases the error: …)" for a pose target that stalled.
///
/// `data` must be pinocchio::Data(model); it is the workspace. Throws std::invalid_argument when
/// model.nq != model.nv, the seed has not nq entries or is not finite, the frame does not exist,
/// the target is not finite, its rotation is not orthonormal with determinant +1 (1e-9), or the
/// options are negative.
IkOutcome solve_ik(const pinocchio::Model& model, pinocchio::Data& data,
                   pinocchio::FrameIndex frame, const IkTarget& target, const Eigen::VectorXd& seed,
                   const IkOptions& options = {});

}  // namespace geo::multibody
