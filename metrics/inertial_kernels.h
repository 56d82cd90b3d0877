#pragma once

#include <vector>

#include <Eigen/Core>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include "core/types.h"

/// Metric kernels on Pinocchio models: the tensor G(q), the geodesic spray a(q, v) = −Γ(q)(v, v),
/// its tangent map and ∂G/∂q of every metric that is the kinetic energy of some rigid-body model.
///
/// The idea. A Riemannian metric G on joint space whose quadratic form is the kinetic energy
/// T = ½ q̇ᵀ G(q) q̇ of a *metric model* (the robot's kinematic tree carrying chosen inertias) has
/// as geodesics exactly the free motions of that model (no torque, no gravity), by Lagrange's
/// equations. So
///  - G            = crba(metric model, q)                                   O(n d)
///  - spray a      = aba(metric model, q, v, τ = 0), gravity zero           O(n)
///  - [∂a/∂q ∂a/∂v] = computeABADerivatives(metric model, q, v, τ = 0)
///  - ∂G/∂q_k      = C(q, e_k) + C(q, e_k)ᵀ, C Pinocchio's Coriolis matrix (Ṁ = C + Cᵀ)
/// for the three metrics of the workbench, with a frame f (the tool):
///  - arc length (kFramePoint): G = JᵀJ, J the world Jacobian of f's origin. Metric model: every
///    link inertia zero plus a unit point mass at f's origin, T = ½ |ṗ_f|².
///  - pose (kFrameBody): G = J_vᵀJ_v + w² J_ωᵀJ_ω. Metric model: a body of mass 1 at f's origin
///    with rotational inertia w² I₃ (isotropic, so f's orientation does not matter).
///  - kinetic energy (kModel): G = M(q), the robot's own inertias and armature.
/// A regularization λ ≥ 0 (G + λI) is armature λ on every joint.
///
/// Singularity test. ABA eliminates the joints from the leaves to the root; its pivots
/// D_i = S_iᵀ I^A_i S_i + armature_i are the pivots of the reverse-order factorisation
/// G = Uᵀ D U (U unit upper triangular). Each D_i is a Schur complement of a principal
/// submatrix of G, so λ_min(G) ≤ D_i ≤ λ_max(G) and min D / max D ≥ 1 / κ₂(G). The spray is
/// reported singular when min D < singular_rcond · max D or a pivot is not finite: an O(n) test
/// that never flags a G whose 1/κ₂ ≥ singular_rcond, and always flags an exactly singular one.
///
/// Only joints whose velocity and configuration live in the same vector space are assumed by
/// the tests (revolute, prismatic); the kernels themselves accept any Pinocchio joint that
/// ABA supports (no mimic joints).
namespace geo::inertial {

/// Threshold on min D / max D below which the spray counts as singular (the workbench's
/// Metric::singular_rcond() default).
inline constexpr double kDefaultSingularRcond = 1e-12;

/// Which inertias the metric model carries.
enum class MetricInertia {
  kModel,       ///< the robot's own link inertias and armature: G = M(q)
  kFramePoint,  ///< a unit point mass at the frame's origin: G = JᵀJ (arc length)
  kFrameBody,  ///< mass 1 and rotational inertia w² I₃ at the frame: G = J_vᵀJ_v + w² J_ωᵀJ_ω
};

struct MetricModelSpec {
  MetricInertia inertia = MetricInertia::kModel;
  /// The tool frame (kFramePoint, kFrameBody); ignored by kModel.
  pinocchio::FrameIndex frame = 0;
  /// w in metres per radian (kFrameBody); ignored otherwise.
  double orientation_weight = 0.0;
  /// λ ≥ 0: G + λI, as armature λ on every joint (added to the robot's own armature for
  /// kModel).
  double regularization = 0.0;
};

/// The metric model of `spec` on `robot`: a copy of `robot` with gravity zero, armature as in
/// MetricModelSpec::regularization and, for the frame metrics, every joint and frame inertia
/// zero plus one body at the frame's origin (Model::appendBodyToJoint on the frame's parent
/// joint). Its kinetic-energy metric is the requested G.
/// Throws std::invalid_argument for a frame index out of range or fixed to the universe, a
/// negative or non-finite orientation weight or regularization.
pinocchio::Model make_metric_model(const pinocchio::Model& robot, const MetricModelSpec& spec);

/// Workspace of the kernels for one metric model, allocated once: after construction (and one
/// warm-up call of each kernel) tensor(), spray() and spray_tangent() do not touch the heap.
/// One KernelData per thread.
struct KernelData {
  explicit KernelData(const pinocchio::Model& model);

  pinocchio::Data data;
  /// Zero joint torques, the τ of every ABA pass.
  Eigen::VectorXd tau;
  /// Scratch unit vector e_k (tensor_derivatives()).
  Eigen::VectorXd unit;
  /// Zero velocities (solve(), energy_gradient()).
  Eigen::VectorXd zero;
  /// G⁻¹ dτ of one direction (forced_tangent()).
  Eigen::VectorXd column;
};

/// G(q), n × n, symmetric (crba of the metric model; its upper triangle mirrored).
void tensor(const pinocchio::Model& model, KernelData& kd, VecIn q, MatOut G);

/// The geodesic acceleration a = −Γ(q)(v, v): ABA (WORLD convention) on the metric model with
/// τ = 0, O(n).
/// Returns false, leaving `a` unspecified, where the pivot test flags G singular
/// (pivot_ratio() < singular_rcond, or a non-finite pivot or acceleration).
bool spray(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn v, VecOut a,
           double singular_rcond = kDefaultSingularRcond);

/// a as spray() and, for each column c of (dq, dv), the directional derivative
/// da.col(c) = ∂a/∂q dq.col(c) + ∂a/∂v dv.col(c) (computeABADerivatives, O(n² (n + m)) for m
/// columns). dq, dv and da are n × m with the same m. False where G is singular (outputs then
/// unspecified). kd.data.ddq_dq and kd.data.ddq_dv hold the full partial derivatives after a
/// call that returned true.
bool spray_tangent(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn v, MatIn dq,
                   MatIn dv, VecOut a, MatOut da, double singular_rcond = kDefaultSingularRcond);

/// The forced acceleration a = G⁻¹ τ + spray: ABA with the torque τ. False as spray().
bool forced(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn v, VecIn tau, VecOut a,
            double singular_rcond = kDefaultSingularRcond);

/// a as forced() and da.col(c) = ∂a/∂q dq.col(c) + ∂a/∂v dv.col(c) + G⁻¹ dtau.col(c)
/// (computeABADerivatives at τ, whose data.Minv is G⁻¹). False as spray().
bool forced_tangent(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn v, VecIn tau,
                    MatIn dq, MatIn dv, MatIn dtau, VecOut a, MatOut da,
                    double singular_rcond = kDefaultSingularRcond);

/// x = G(q)⁻¹ b: ABA at zero velocity with τ = b, O(n). False as spray().
bool solve(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn b, VecOut x,
           double singular_rcond = kDefaultSingularRcond);

/// g = ∂/∂q (vᵀ G v) at fixed v = 2 (D v − c), c = RNEA(q, v, 0) the Coriolis and centrifugal
/// torques and D = ∂/∂q RNEA(q, 0, v) = ∂(G(q) v)/∂q (Lagrange: c = Ġ v − ∂T/∂q). Does not
/// allocate after the first call.
void energy_gradient(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn v, VecOut g);

/// G(q) and dG[k] = ∂G/∂q_k for k < n, exact: ∂_k G = C(q, e_k) + C(q, e_k)ᵀ with C Pinocchio's
/// Coriolis matrix (n Coriolis passes, O(n² d)). Resizes dG to n matrices (allocates); meant for
/// reference routes and tests rather than inner loops.
void tensor_derivatives(const pinocchio::Model& model, KernelData& kd, VecIn q, MatOut G,
                        std::vector<Eigen::MatrixXd>& dG);

/// min_i D_i / max_i D_i over the articulated-body pivots of the last ABA pass on `data`
/// (spray(), spray_tangent(), pinocchio::aba in either convention, computeABADerivatives). It is
/// ≥ 1/κ₂(G); ≤ 0 where a pivot is ≤ 0 (G singular in floating point); NaN where a pivot is not
/// finite or none is positive; 1 for a model without degrees of freedom. A joint with several
/// degrees of freedom contributes the eigenvalues of its pivot block. Does not allocate.
double pivot_ratio(const pinocchio::Data& data, const pinocchio::Model& model);

}  // namespace geo::inertial
