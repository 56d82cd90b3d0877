#pragma once

#include <optional>

#include <nlohmann/json_fwd.hpp>

namespace geo {

// What a solve counted and measured, by strategy: BvpResult::statistics, written to the run's
// `statistics` in the result (docs/reference.md, runs[i].statistics) by statistics_json(). Each
// field is named by its key there; a group, or an optional field, is written only when the
// solve set it. Counters are integers; the result writes every value as a JSON number with a
// fraction (5.0), as it always has.

/// Newton shooting's (solvers/shooting.h), single or multiple; the integrator's counters summed
/// over every integration of the solve.
struct ShootingStatistics {
  int segments = 0;                    ///< S, 1 for single shooting
  double max_continuity_defect = 0.0;  ///< max |c_j| of the last iterate (0 when S = 1)
  long integrations = 0;               ///< Integrator::integrate calls (a shot makes S)
  long integrator_steps = 0;  ///< over the segments: a fixed-step integrator takes S·steps a shot
  long jacobian_evaluations = 0;       ///< the integrator's (CVODE's base Jacobian)
  long error_test_failures = 0;        ///< rejected steps (adaptive integrators)
  long nonlinear_solver_failures = 0;  ///< corrector convergence failures (implicit methods)
  bool operator==(const ShootingStatistics&) const = default;
};

/// The no-slip transcription's own (solvers/no_slip_collocation.h).
struct NoSlipCollocationStatistics {
  double energy = 0.0;             ///< the discrete energy E (= objective)
  long objective_evaluations = 0;  ///< Ipopt's calls of the objective
  long gradient_evaluations = 0;   ///< and of its gradient
  long nonfinite_evaluations = 0;  ///< evaluations that met a value that is not finite
  bool operator==(const NoSlipCollocationStatistics&) const = default;
};

/// Ipopt collocation's (solvers/collocation.h, solvers/no_slip_collocation.h), of the grid that
/// is the result.
struct CollocationStatistics {
  int nodes = 0, variables = 0, constraints = 0;  ///< the NLP's sizes
  int jacobian_nonzeros = 0, hessian_nonzeros = 0;
  double max_defect = 0.0;  ///< max |defect| at the solution (infinity without one)
  double objective = 0.0;   ///< Ipopt's (0 for the square geodesic system)
  int ipopt_iterations = 0;
  int ipopt_status = 0;  ///< Ipopt::ApplicationReturnStatus
  long constraint_evaluations = 0, jacobian_evaluations = 0, hessian_evaluations = 0;
  double speed_drift = 0.0;  ///< max relative change of q̇ᵀGq̇ over the nodes
  /// The geodesic transcription's: evaluations that met a singular metric.
  std::optional<long> singular_evaluations;
  /// Mesh refinements, when the error was estimated (CollocationOptions::error_estimate).
  std::optional<int> refinements;
  std::optional<NoSlipCollocationStatistics> no_slip;  ///< the no-slip transcription's
  bool operator==(const CollocationStatistics&) const = default;
};

/// Continuation's (solvers/continuation.h); the final solve's own are the inner strategy's.
struct ContinuationStatistics {
  int continuation_steps = 0;  ///< accepted steps in s
  int rejected_steps = 0;
  double final_s = 0.0;  ///< the homotopy parameter reached (1 when every step was taken)
  bool operator==(const ContinuationStatistics&) const = default;
};

/// The paper's split plan's (experiments/paper_split.h).
struct PaperSplitStatistics {
  double real_end_error = 0.0;         ///< |(X, Y)(1) − goal| of the plan driven for real
  double real_heading_error = 0.0;     ///< |Φ(1) − Φ_goal|
  double planned_platform_slip = 0.0;  ///< the eq-14 plan's own sideways motion ∫ (r/2)|s Φ̇| dt
  int wheel_iterations = 0, arm_iterations = 0;  ///< the two shooting solves'
  bool operator==(const PaperSplitStatistics&) const = default;
};

/// A solve's statistics: the groups of the strategies that took part (an outer strategy's
/// result carries the inner solve's: continuation's final solve, auto's converged attempt).
/// Empty when the solve did not run (invalid input), and for the baselines, which count
/// nothing.
struct BvpStatistics {
  std::optional<ShootingStatistics> shooting;
  std::optional<CollocationStatistics> collocation;
  std::optional<ContinuationStatistics> continuation;
  std::optional<PaperSplitStatistics> paper_split;
  /// The estimate of the discretisation error of q, when it was taken: shooting's step doubling
  /// (docs/theory.md eq T19), collocation's grid doubling (eq T20).
  std::optional<double> error_estimate;
  /// auto's attempt that converged (1 to 4, solvers/auto_strategy.h).
  std::optional<int> auto_attempt;
  bool operator==(const BvpStatistics&) const = default;

  /// A multi-leg run's statistics (experiments/experiment.cc, solve_through): adds a leg's,
  /// field by field. A group or optional field is present when any leg's is (a missing one
  /// counts 0). Counters become the legs' totals; the other fields (sizes, residuals, estimates,
  /// ipopt_status, auto_attempt, final_s) are summed as well, so for more than one leg they are
  /// the legs' sums, not a value of one leg.
  BvpStatistics& operator+=(const BvpStatistics& leg);
};

/// The run's `statistics` object: one key per field present (flattened: the groups' fields
/// side by side), each value a JSON number (null when not finite). The keys are listed once, in
/// bvp_statistics.cc. Two groups share one key, jacobian_evaluations (the integrator's and
/// Ipopt's): only a multi-leg run whose legs ended in different strategies (auto) has both, and
/// the key then holds their sum.
nlohmann::json statistics_json(const BvpStatistics& statistics);

}  // namespace geo
