#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "metrics/metric.h"
#include "robots/drive_base.h"
#include "solvers/bvp_solver.h"
#include "solvers/collocation.h"

namespace Ipopt {
class IpoptApplication;
}

namespace geo {

/// The direct transcription of the no-slip (sub-Riemannian) problem of a differential-drive
/// base (docs/theory.md §9), independent of the optimiser (so that tests can check its
/// derivatives):
///   minimise E = ∫₀¹ q̇ᵀ G(q) q̇ dt  subject to  q̇ = f(q, u) = B(q) u,  q(0), q(1) fixed,
/// with B the allowed velocities of the DriveBase (n × (n − 1), BᵀB = I, a function of Φ only).
///
/// Unknowns, on the uniform grid t_k = k h, h = 1 / (N − 1): the nodal configurations q_k ∈ Rⁿ
/// and controls u_k ∈ Rⁿ⁻¹ and, for Hermite–Simpson, a midpoint control u_m,k per interval.
/// Node k's block z_k = (q_k, u_k) (s = 2n − 1 values) starts at node_offset(k) and u_m,k
/// follows it (midpoint_offset(k)), so that interval k's unknowns (z_k, u_m,k, z_{k+1}) are the
/// w contiguous values from node_offset(k), w = 2s + (n − 1) (Hermite–Simpson) or 2s
/// (trapezoidal).
///
/// Constraints, n per interval, with f_k = B(q_k) u_k:
///  - Hermite–Simpson: q_m = (q_k + q_{k+1}) / 2 + h/8 (f_k − f_{k+1}), f_m = B(q_m) u_m,
///      d_k = q_{k+1} − q_k − h/6 (f_k + 4 f_m + f_{k+1});
///  - trapezoidal: d_k = q_{k+1} − q_k − h/2 (f_k + f_{k+1}).
/// Objective, the same quadrature of L(q, u) = vᵀ G(q) v, v = B(q) u:
///  - Hermite–Simpson: Σ_k h/6 (L_k + 4 L(q_m, u_m) + L_{k+1});
///  - trapezoidal: Σ_k h/2 (L_k + L_{k+1}).
///
/// First derivatives are exact. With F = ∂f/∂q (one non-zero column, Φ's: ∂f/∂Φ = −ℓ(Φ) u₀ in
/// the X, Y rows, robots/drive_base.h):
///   ∂L/∂u = 2 Bᵀ G v,   ∂L/∂q = ∂_q(vᵀGv)|_v + 2 Fᵀ G v   (Metric::energy_gradient),
/// and the chain rule through the midpoint y_m = (q_m, u_m) of interval k, whose Jacobian with
/// respect to the interval's unknowns is
///   Y = ∂y_m/∂(q_k, u_k, u_m, q_{k+1}, u_{k+1})
///     = [[I/2 + h/8 F_k, h/8 B_k, 0, I/2 − h/8 F_{k+1}, −h/8 B_{k+1}], [0, 0, I, 0, 0]],
/// so ∂d_k/∂(interval) = [−I, 0, 0, I, 0] − h/6 [F_k B_k | 0 | F_{k+1} B_{k+1}] − 2h/3 [F_m B_m] Y
/// (trapezoidal: [−I, 0, I, 0] − h/2 [F_k B_k | F_{k+1} B_{k+1}]). The constraint Jacobian is
/// block banded: one dense n × w block per interval, row-major.
///
/// The Lagrangian Hessian σ ∇²E + Σ_k λ_kᵀ ∇²d_k is a sum over the points y_p (nodes and, for
/// Hermite–Simpson, midpoints) of σ ω_p ∇²L(y_p) + Σ_i μ_p,i ∇²f_i(y_p), ω_p the quadrature
/// weight and μ_p the multipliers carried by f at that point (−h/6 (λ_{k−1} + λ_k) at node k,
/// −2h/3 λ_k at the midpoint; −h/2 (λ_{k−1} + λ_k) for the trapezoid), composed with the
/// maps of the points: the identity at a node, and at a midpoint Yᵀ(…)Y plus the curvature of
/// q_m, Σ_i c_i ∇²q_m,i with c = ∂/∂q_m of that point's term (∇²q_m,i = h/8 ∇²f_i(y_k) −
/// h/8 ∇²f_i(y_{k+1})). Everything is exact — ∇²f (only the (Φ, Φ) and (Φ, u₀) entries are
/// non-zero) and ∂²L/∂u² = 2 BᵀGB — except the q-columns of ∇²L(q, u), which the metric
/// interface (no second derivatives of G) does not give: they are central differences (step
/// ε^(1/3) max(1, |q_j|)) of the exact ∇L along each q_j, symmetrised, 2n gradient evaluations
/// per point (skipped where σ ω_p = 0). So the Hessian is block banded too: the node blocks of
/// (q_k, u_k) (all of it for the trapezoid), and for Hermite–Simpson the couplings of each
/// interval.
///
/// After the first call of evaluate() and hessian(), none of the methods allocates.
class NoSlipTranscription {
 public:
  /// objective(), gradient() and hessian() read the last evaluate()
  /// (collocation_support::TranscriptionTnlp).
  static constexpr bool kHasObjective = true;

  /// `metric` (with has_forced_acceleration()) and `drive` (three distinct coordinates of the
  /// metric's) must outlive the transcription; nodes >= 3. Throws std::invalid_argument
  /// otherwise.
  NoSlipTranscription(const Metric& metric, const DriveBase& drive, int nodes,
                      CollocationScheme scheme);

  int dof() const { return n_; }
  int controls() const { return m_; }
  int nodes() const { return nodes_; }
  CollocationScheme scheme() const { return scheme_; }
  double step() const { return h_; }
  const DriveBase& drive() const { return drive_; }
  int variables() const { return nodes_ * s_ + (nodes_ - 1) * c_; }
  int constraints() const { return n_ * (nodes_ - 1); }
  int jacobian_nonzeros() const { return (nodes_ - 1) * n_ * w_; }
  /// The lower triangles of the node blocks and, for Hermite–Simpson, each interval's couplings.
  int hessian_nonzeros() const;
  /// Where q_k (then u_k) and, for Hermite–Simpson, u_m,k start in x.
  int node_offset(int k) const { return k * (s_ + c_); }
  int midpoint_offset(int k) const { return k * (s_ + c_) + s_; }

  /// The initial guess: q on the joint line q_start + t (q_goal − q_start), u = Bᵀ(q)
  /// (q_goal − q_start) at every node and midpoint (DriveBase::controls), the ends exact. When
  /// the line's forward speed is below 10⁻³ of its X, Y displacement at every node (a lateral
  /// move, whose guess would sit on the saddle between the mirror-image manoeuvres, u₀ = 0 and
  /// ∂f/∂Φ = 0), the line's heading is tilted by 10⁻³ sin(πt) rad. With `guess` (guess_at(),
  /// solvers/bvp_solver.h): its q at the nodes and midpoints, u = Bᵀ(q) q̇ of its q̇; the ends
  /// exact.
  void initial_guess(VecIn q_start, VecIn q_goal, const Trajectory* guess, double* x) const;

  /// Evaluates v, F, G, L and ∇L at every node (and midpoint) of `x`, for the methods below.
  /// False when a value is not finite (then nonfinite_q() is where).
  bool evaluate(const double* x);
  /// The objective, its gradient (variables() values), the defects (constraints() values) and
  /// the Jacobian values (in the order of jacobian_structure()) of the last evaluate().
  double objective() const;
  void gradient(double* grad) const;
  void defects(double* g) const;
  void jacobian(double* values) const;
  void jacobian_structure(int* rows, int* cols) const;

  /// Lower triangle of σ ∇²E + Σ_k λ_kᵀ ∇²d_k at the x of the last evaluate(), in the order of
  /// hessian_structure() (see the class comment). False as evaluate().
  bool hessian(double obj_factor, const double* lambda, double* values);
  void hessian_structure(int* rows, int* cols) const;

  /// f_k = B(q_k) u_k and the speed L_k = f_kᵀ G(q_k) f_k of the last evaluate().
  const Eigen::VectorXd& node_velocity(int k) const { return jets_[static_cast<size_t>(k)].v; }
  double node_speed(int k) const { return jets_[static_cast<size_t>(k)].L; }
  /// Calls of Metric::tensor and Metric::energy_gradient so far.
  long metric_evaluations() const { return metric_evaluations_; }
  /// Evaluations that met a value that is not finite, and the last such q.
  long nonfinite_evaluations() const { return nonfinite_evaluations_; }
  const Eigen::VectorXd& nonfinite_q() const { return nonfinite_q_; }

 private:
  /// Everything the derivatives need at one point y = (q, u).
  struct Jet {
    Jet(int n, int m);
    Eigen::MatrixXd B, F, G;   // n × m, n × n (F = ∂(Bu)/∂q), n × n
    Eigen::VectorXd v, Gv, g;  // n, n, ∇L (s = n + m: ∂L/∂q then ∂L/∂u)
    double L = 0.0;
  };

  bool jet(const double* q, const double* u, Jet& j);
  /// q_m of interval k from its node jets.
  void midpoint(int k, const double* x, VecOut qm) const;
  /// Y = ∂y_m/∂(interval k's unknowns), s × w (Hermite–Simpson).
  void midpoint_map(const Jet& jk, const Jet& jk1, MatOut Y) const;
  /// H += scale Σ_i c_i ∇²f_i at (q, u), s × s.
  void add_velocity_hessian(const double* q, const double* u, VecIn c, double scale,
                            MatOut H) const;
  /// H += weight ∇²L at y = (q, u) with jet j, s × s; weight 0 adds nothing and evaluates nothing.
  bool add_energy_hessian(const double* q, const double* u, const Jet& j, double weight, MatOut H);
  /// Quadrature weight of node k in the objective.
  double node_weight(int k) const;
  int hessian_node_offset(int k) const { return k * s_ * (s_ + 1) / 2; }
  int hessian_interval_offset(int k) const;

  const Metric& metric_;
  const DriveBase& drive_;
  int n_, m_, s_, c_, w_, nodes_;
  CollocationScheme scheme_;
  double h_;

  std::unique_ptr<MetricData> data_;  // the metric's workspace
  std::vector<Jet> jets_;             // nodes 0..N−1, then the Hermite–Simpson midpoints
  Eigen::VectorXd x_;                 // the last x
  Eigen::MatrixXd qm_;                // Hermite–Simpson midpoints, n × (N − 1)
  // Workspaces: Y, [F B], P Y and an interval's Jacobian block (s × w, n × s, s × w, n × w),
  // Bᵀ G (m × n), the gradient along an interval (w), the Hessian's node blocks (s × s N) and
  // interval block (w × w), a point's Hessian P (s × s), the difference quotients of ∇L (s × n),
  // the shifted q, c and μ (n), and the jets of the differences.
  mutable Eigen::MatrixXd Y_, FB_;
  Eigen::MatrixXd PY_;
  mutable Eigen::MatrixXd J_;
  Eigen::MatrixXd BtG_;
  mutable Eigen::VectorXd gz_;
  Eigen::MatrixXd node_hess_, interval_hess_, P_, D_;
  Eigen::VectorXd q_shift_, c_vec_, mu_;
  Jet plus_, minus_;
  /// For each lower-triangle entry (i, j) of an interval block, i >= j, in row order: where it
  /// goes — ≥ 0 an offset among the interval's own entries, −1 node k's block, −2 node k + 1's.
  std::vector<int> interval_entry_;
  long metric_evaluations_ = 0, nonfinite_evaluations_ = 0;
  Eigen::VectorXd nonfinite_q_;
};

/// Collocation's solve of a no-slip problem (problem.no_slip set, problem and options valid):
/// NoSlipTranscription with Ipopt on `app` (an application made by
/// collocation_support::make_application(options) for no-slip solves only: this sets its
/// bound_relax_factor to 0), within options.max_time_s of `started`.
///
/// q_0 = q_start and q_{N−1} = q_goal are fixed by equal bounds; joint limits (problem.lower,
/// upper) bound every interior node's q (not the midpoints). Limits are routinely active here,
/// so Ipopt does not relax them (its default relaxes each by 1e-8 and projects the solution
/// back at the end, which would break the defects of a node on a limit by as much). Unlike the
/// Riemannian square system, the defects leave (n − 1)(N − 1) − 1 (trapezoidal) or 2 (n − 1)(N − 1)
/// − 1 (Hermite–Simpson) degrees of freedom, among which the energy selects: the Hessian matters,
/// and "limited-memory" (L-BFGS) takes more iterations to the same point.
///
/// Statuses as Collocation: kConverged for Solve_Succeeded with max defect <= tol (and, for
/// Hermite–Simpson, the nodal speed q̇ᵀGq̇, constant along a normal extremal, within speed_tol
/// of the start's; else kInaccurate: its nodal controls converge at order 2. The trapezoid's
/// end controls are first order, so its drift is only reported), kMaxIterations for the iteration
/// and time caps, kStalled for infeasibility and failed restoration, kIntegrationFailed where a
/// value was not finite. G is never inverted, so there is no singular-metric status.
///
/// BvpResult: boundary_error = max |q_{N−1} − q_goal| (0: fixed), initial_velocity = B(q_0) u_0,
/// rhs_evaluations = metric evaluations (tensor and energy_gradient calls), statistics
/// "energy" (= "objective", the discrete E), "max_defect", "speed_drift", sizes and Ipopt's
/// counters. The trajectory is sampled from the scheme's interpolant, per interval (τ = t − t_k):
///  - Hermite–Simpson: q the cubic Hermite of (q_k, f_k, q_{k+1}, f_{k+1}) (through q_m at the
///    midpoint), u the quadratic through u_k, u_m, u_{k+1};
///  - trapezoidal: q = q_k + f_k τ + (f_{k+1} − f_k) τ² / 2h (the integral of the linear f),
///    u linear between u_k and u_{k+1};
/// and then q̇ = B(q) u, so that the sampled velocity satisfies the no-slip constraint exactly,
/// and q̈, q⃛ the derivatives of B(q(t)) u(t) along q̇ = B(q) u (with Φ̇ the Φ control, u̇ and ü
/// the interpolant's derivatives): in the X, Y rows q̈ = f u̇₀ − ℓ Φ̇ u₀ and
/// q⃛ = f (ü₀ − Φ̇² u₀) − ℓ (Φ̈ u₀ + 2 Φ̇ u̇₀), elsewhere u̇ and ü. (These are the velocity of
/// the drive under the interpolated controls, not the derivative of the interpolant of q: the
/// two differ by the discretisation error.)
BvpResult solve_no_slip(const BvpProblem& problem, const CollocationOptions& options,
                        Ipopt::IpoptApplication& app, const Stopwatch& clock);

}  // namespace geo
