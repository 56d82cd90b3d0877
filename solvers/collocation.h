#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/option_error.h"
#include "solvers/bvp_solver.h"

namespace Ipopt {
class IpoptApplication;
}

namespace geo {

/// Collocation scheme of the direct transcription.
enum class CollocationScheme {
  kHermiteSimpson,  ///< "hermite_simpson": compressed Hermite–Simpson, order 4
  kTrapezoidal,     ///< "trapezoidal": order 2
};

/// Options of the collocation strategy; defaults are the recommended settings.
struct CollocationOptions {
  enum class Hessian { kExact, kLimitedMemory };

  int nodes = 50;  ///< grid points t_k = k / (nodes − 1), at least 3
  CollocationScheme scheme = CollocationScheme::kHermiteSimpson;
  /// Ipopt's `tol` and `constr_viol_tol`: converged when the largest defect is below it.
  double tol = 1e-10;
  int max_iterations = 200;  ///< Ipopt `max_iter`
  /// kExact: the Lagrangian Hessian from central differences of the exact analytic Jacobian
  /// (the metric interface has no second derivatives of a(q, v)); kLimitedMemory: Ipopt's
  /// L-BFGS (`hessian_approximation limited-memory`).
  Hessian hessian = Hessian::kExact;
  /// Ipopt's sparse linear solver; this build (Debian's Ipopt 3.11) has MUMPS only.
  std::string linear_solver = "mumps";
  /// Ipopt's `print_level`, 0..12. 0 prints nothing; above 0 the journal goes to stderr
  /// (never stdout: the CLI may write its results there).
  int print_level = 0;
  /// Ipopt `max_cpu_time`, and a wall-time stop checked after every iteration: every run ends
  /// within about this.
  double max_time_s = 60.0;
  /// A solution whose speed q̇ᵀGq̇ (constant on an exact geodesic) varies by more than this,
  /// relative, over the nodes is reported as kInaccurate: the grid did not resolve the geodesic
  /// (or it straddles the metric's singular set, which no node lands on). Looser than
  /// shooting's default: the speed of a coarse but sound grid varies by its discretisation
  /// error (2e-5 for 20 trapezoidal nodes on the paper case), while a solution across the
  /// singular set varies by O(1).
  double speed_tol = 1e-3;
  /// The discretisation error estimate (docs/theory.md eq T20): a converged grid of N nodes is
  /// compared with the solution on the grid of 2N − 1 (the same nodes and their midpoints); the
  /// largest difference of q at the shared nodes, times 2ᵖ/(2ᵖ − 1) (p = 4 Hermite–Simpson, 2
  /// trapezoidal), estimates the error of the N-node solution. Above path_tol the solve is
  /// kInaccurate, unless mesh_refinement goes on to the finer grid, and again (doubling the
  /// intervals), until the estimate is within path_tol or the next grid would exceed max_nodes.
  bool error_estimate = true;
  double path_tol = 1e-6;
  bool mesh_refinement = true;
  int max_nodes = 2000;  ///< default: the larger of 2000 and 2 nodes − 1
  static constexpr int kMaxNodes = 40000;

  /// The first option out of range, if any.
  std::optional<OptionError> Check() const;
  /// True when every option is in range; otherwise false with `error` naming the option.
  bool IsValid(std::string* error) const;
};

/// The direct transcription of the geodesic BVP, independent of the optimiser (so that tests
/// can check its derivatives).
///
/// Unknowns: the nodal states x_k = (q_k, v_k) ∈ R²ⁿ on the uniform grid t_k = k h,
/// h = 1 / (N − 1); node k occupies x[2n k, 2n (k + 1)). Constraints: the defects of the
/// first-order geodesic system ẋ = f(x) = (v, a(q, v)), a = Metric::acceleration, one per
/// interval (2n each):
///  - Hermite–Simpson (compressed):
///      x_m = (x_k + x_{k+1}) / 2 + h/8 (f_k − f_{k+1}),
///      d_k = x_{k+1} − x_k − h/6 (f_k + 4 f_m + f_{k+1});
///  - trapezoidal: d_k = x_{k+1} − x_k − h/2 (f_k + f_{k+1}).
/// The Jacobian is exact: ∂f/∂x = [[0, I], [∂a/∂q, ∂a/∂v]] from Metric::acceleration_tangent,
/// with the chain rule through x_m for Hermite–Simpson:
///   ∂d_k/∂x_k     = −I − h/6 F_k − h/3 F_m − h²/12 F_m F_k,
///   ∂d_k/∂x_{k+1} =  I − h/6 F_{k+1} − h/3 F_m + h²/12 F_m F_{k+1}.
/// It is block banded: rows of interval k touch only the columns of nodes k and k + 1, stored
/// as one dense 2n × 4n block per interval, row-major.
///
/// After the first call of evaluate() and hessian(), none of the methods allocates.
class CollocationTranscription {
 public:
  /// The objective is zero (see Collocation), and hessian() evaluates at its own x
  /// (collocation_support::TranscriptionTnlp).
  static constexpr bool kHasObjective = false;

  /// `metric` must outlive the transcription; nodes >= 3.
  CollocationTranscription(const Metric& metric, int nodes, CollocationScheme scheme);

  int dof() const { return n_; }
  int nodes() const { return nodes_; }
  CollocationScheme scheme() const { return scheme_; }
  double step() const { return h_; }
  int variables() const { return 2 * n_ * nodes_; }
  int constraints() const { return 2 * n_ * (nodes_ - 1); }
  int jacobian_nonzeros() const { return (nodes_ - 1) * 2 * n_ * 4 * n_; }
  /// The lower triangle of the block-tridiagonal Lagrangian Hessian (2n × 2n blocks).
  int hessian_nonzeros() const;
  /// Where x_k (q_k, then v_k) starts in x.
  int node_offset(int k) const { return 2 * n_ * k; }

  /// The initial guess: `guess` at the nodes (guess_at(), solvers/bvp_solver.h) when given,
  /// else the joint line q_k = q_start + t_k (q_goal − q_start), v_k = q_goal − q_start; the
  /// end positions exact.
  void initial_guess(VecIn q_start, VecIn q_goal, const Trajectory* guess, double* x) const;

  /// Evaluates f, ∂f/∂x at every node (and midpoint) of `x`, for defects() and jacobian().
  /// False when the metric is singular at an evaluated point (then singular_q() is that q) or
  /// a value is not finite.
  bool evaluate(const double* x);
  /// The defects of the last evaluate(), constraints() values.
  void defects(double* g) const;
  /// The Jacobian values of the last evaluate(), in the order of jacobian_structure().
  void jacobian(double* values) const;
  void jacobian_structure(int* rows, int* cols) const;

  /// Lower triangle of ∇²(Σ_k λ_kᵀ d_k) at x, in the order of hessian_structure(): central
  /// differences (step ε^(1/3) max(1, |x_j|)) of the exact analytic gradient of λ_kᵀ d_k per
  /// interval, symmetrised. Intervals with λ_k = 0 contribute exactly 0 and are skipped. False
  /// as evaluate().
  bool hessian(const double* x, const double* lambda, double* values);
  void hessian_structure(int* rows, int* cols) const;

  /// The accelerations a_k of the last evaluate(), n × N.
  const Eigen::MatrixXd& node_accelerations() const { return a_nodes_; }
  /// Calls of Metric::acceleration and Metric::acceleration_tangent so far.
  long metric_evaluations() const { return metric_evaluations_; }
  /// Whether an evaluation met a singular metric, and its q (the last such).
  long singular_evaluations() const { return singular_evaluations_; }
  const Eigen::VectorXd& singular_q() const { return singular_q_; }

 private:
  /// One interval's jets and blocks, for interval_gradient().
  struct Interval {
    explicit Interval(int s);
    Eigen::VectorXd fk, fk1, fm, xm, g_plus, g_minus;
    Eigen::MatrixXd Fk, Fk1, Fm, Bk, Bk1;
  };

  /// f(x) and F = ∂f/∂x at one state, into f (2n) and F (2n × 2n).
  bool jet(const double* x, VecOut f, MatOut F);
  /// The two Jacobian blocks of one interval from the jets at its ends and its midpoint.
  void blocks(MatIn Fk, MatIn Fm, MatIn Fk1, MatOut Bk, MatOut Bk1) const;
  /// x_m of Hermite–Simpson.
  void midpoint(const double* xk, VecIn fk, const double* xk1, VecIn fk1, VecOut xm) const;
  /// ∂(λᵀ d_k)/∂(x_k, x_{k+1}) at z = (x_k, x_{k+1}), 4n values.
  bool interval_gradient(const double* z, const double* lambda, VecOut gradient);
  int hessian_diagonal_offset(int k) const;

  const Metric& metric_;
  int n_, nodes_;
  CollocationScheme scheme_;
  double h_;

  Eigen::MatrixXd dq_, dv_, da_;  // the tangent directions [I 0], [0 I] and ∂a/∂(q, v)
  Eigen::MatrixXd f_nodes_, F_nodes_, a_nodes_;  // 2n × N, 2n × 2n N, n × N
  Eigen::MatrixXd f_mid_, F_mid_;                // Hermite–Simpson midpoints
  Eigen::MatrixXd x_;                            // the last x, 2n × N
  std::vector<double> z_;                        // one interval's (x_k, x_{k+1}), perturbed
  Eigen::MatrixXd hess_block_;                   // 4n × 4n
  std::unique_ptr<MetricData> data_;             // the metric's workspace
  Eigen::VectorXd a_, xm_;                       // n, 2n
  mutable Eigen::MatrixXd Bk_, Bk1_;             // jacobian()'s blocks, 2n × 2n
  Interval interval_;
  long metric_evaluations_ = 0, singular_evaluations_ = 0;
  Eigen::VectorXd singular_q_;
};

/// Direct transcription of the geodesic BVP, solved with Ipopt (TNLP interface). A problem with
/// BvpProblem::no_slip set is the sub-Riemannian one, which solve() hands, with the same options,
/// to solve_no_slip (solvers/no_slip_collocation.h); the rest of this comment is about the
/// Riemannian problem.
///
/// q_0 = q_start and q_{N−1} = q_goal are fixed by equal bounds (Ipopt removes them), so the
/// system is square: 2n (N − 1) unknowns and as many defects. The objective is zero. With a
/// square, nonsingular constraint Jacobian J the primal step of Ipopt's KKT system is the
/// Newton step −J⁻¹ d whatever the Hessian, so Ipopt runs Newton's method on the defects with
/// its filter line search (and the barrier when joint limits are present); an objective such as
/// the discrete energy could not select among feasible points (they are isolated) and would only
/// distract the filter. With a zero objective the multipliers stay 0 and the exact Lagrangian
/// Hessian is 0, so the Hessian mode changes nothing but cost (tests measure it). It shapes
/// only multiplier steps and the primal steps of Ipopt's restoration phase (which is not square;
/// it runs when limits cut the path). "exact" is user-supplied, from central differences of the
/// exact first derivatives: the metric interface has no second derivatives of a(q, v).
///
/// Joint limits (problem.lower/upper) bound every node's q; Hermite–Simpson midpoints are not
/// bounded. A limit that cuts the collocated geodesic leaves no feasible point: Ipopt then
/// reports infeasibility, mapped to kStalled.
///
/// The trajectory is sampled from the scheme's own interpolant, per interval:
///  - Hermite–Simpson: q the cubic Hermite of (q_k, v_k, q_{k+1}, v_{k+1}), q̇ the cubic Hermite
///    of (v_k, a_k, v_{k+1}, a_{k+1}), q̈ and q⃛ its first and second derivatives;
///  - trapezoidal (ẋ linear between f_k and f_{k+1}, x its integral): q = q_k + v_k τ +
///    (v_{k+1} − v_k) τ² / 2h, q̇ = v_k + a_k τ + (a_{k+1} − a_k) τ² / 2h, q̈ and q⃛ its
///    derivatives (τ = t − t_k).
/// (q̇ is the velocity state's interpolant, not the derivative of q's: they differ by the
/// discretisation error.)
class Collocation final : public BvpSolver {
 public:
  explicit Collocation(const CollocationOptions& options);
  ~Collocation() override;
  /// Reads nodes, scheme ("hermite_simpson" | "trapezoidal"), tol, max_iterations, hessian
  /// ("exact" | "limited-memory"), linear_solver ("mumps"), print_level, max_time_s,
  /// speed_tol, error_estimate, path_tol, mesh_refinement and max_nodes from a run's `bvp`
  /// object. The integrator is not used.
  static std::unique_ptr<BvpSolver> from_params(Params& params, int dof,
                                                std::unique_ptr<Integrator> integrator);

  std::string_view name() const override { return "collocation"; }
  bool uses_integrator() const override { return false; }
  const CollocationOptions& options() const { return options_; }
  BvpResult solve(const BvpProblem& problem) override;

 private:
  struct Grid;  // one grid's solve: its problem, first guess, Ipopt solve and result
  /// The Riemannian problem on a grid of `nodes` from `guess` (null: the problem's own).
  std::unique_ptr<Grid> solve_grid(Ipopt::IpoptApplication& app, const BvpProblem& problem,
                                   int nodes, const Trajectory* guess, const Stopwatch& clock);
  /// Eq T20 on a converged grid: estimates its error against the next grid and, with
  /// mesh_refinement, refines until the estimate is within path_tol; returns the grid reported.
  std::unique_ptr<Grid> estimate_and_refine(Ipopt::IpoptApplication& app, const BvpProblem& problem,
                                            std::unique_ptr<Grid> grid, const Stopwatch& clock);

  struct IpoptState;  // the Ipopt applications, one per problem kind (Riemannian, no-slip),
                      // each made on its kind's first solve and kept: its set-up (option
                      // registration) costs more than a small solve
  CollocationOptions options_;
  std::unique_ptr<IpoptState> ipopt_;
};

}  // namespace geo
