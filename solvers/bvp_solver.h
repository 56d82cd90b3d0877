#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/registry.h"
#include "core/status.h"
#include "core/stopwatch.h"
#include "metrics/metric.h"
#include "robots/drive_base.h"
#include "solvers/bvp_statistics.h"
#include "solvers/integrator.h"

namespace geo {

struct Trajectory;

/// The geodesic two-point boundary value problem q(0) = q_start, q(1) = q_goal.
struct BvpProblem {
  const Metric* metric = nullptr;
  Eigen::VectorXd q_start, q_goal;
  /// Times at which the solution is reported in BvpResult::trajectory; empty for none.
  std::vector<double> t_samples;
  /// Joint limits, when the robot model has them (empty otherwise): strategies that can
  /// impose bounds (collocation) do; the others report a violation in their message.
  Eigen::VectorXd lower, upper;
  /// The no-slip constraint of a differential-drive base (robots/drive_base.h), or null. When
  /// set, the problem is the sub-Riemannian one (docs/theory.md §9): the least-energy motion
  /// with q̇ = B(q) u, whose normal extremals shooting integrates (solvers/no_slip_flow.h) and
  /// whose energy collocation minimises (solvers/no_slip_collocation.h). Both need a metric with
  /// has_forced_acceleration().
  const DriveBase* no_slip = nullptr;
  /// A first guess of the solution, or null for the joint line q_start + t (q_goal − q_start):
  /// samples at increasing times from 0 to 1 with q and q̇ (`bvp.initial_guess`, e.g. the task
  /// line). Shooting starts from its q̇(0) and, with segments, from its states at the nodes;
  /// collocation from its states at the nodes; both read it by guess_at().
  const Trajectory* initial_guess = nullptr;
  /// Called after each iteration with its number and the boundary error reached (optional;
  /// for progress reports on long solves). Each grid of a collocation's mesh refinement
  /// numbers its iterations from 0 again.
  std::function<void(int iteration, double boundary_error)> on_iteration;
  /// The time by which the solve must end, set by whoever hands the problem on (an outer
  /// strategy's max_time_s: auto, continuation); none by default. Every strategy also has a
  /// max_time_s of its own, counted from its start, and ends by the earlier of the two with
  /// SolveStatus::kTimeLimit (solve_deadline()).
  SteadyClock::time_point deadline = SteadyClock::time_point::max();
  /// Whether the solve estimates its discretisation error (shooting with a fixed-step
  /// integrator, collocation: docs/theory.md eq T19, T20) where its options ask for it. Outer
  /// strategies turn it off for the solves whose accuracy does not matter: continuation's
  /// intermediate steps, auto's collocation attempt (which shooting polishes).
  bool estimate_error = true;

  /// What every strategy relies on: a metric, endpoints of its dimension and finite, sample
  /// times increasing from 0 to 1, consistent joint limits containing both endpoints. False
  /// with `error` naming the broken rule otherwise.
  bool IsValid(std::string* error) const;
};

/// The earlier of problem.deadline and max_time_s after the solve's start (`clock`'s).
SteadyClock::time_point solve_deadline(const BvpProblem& problem, const Stopwatch& clock,
                                       double max_time_s);

/// A sampled trajectory; row i of each matrix is the value at t[i].
struct Trajectory {
  std::vector<double> t;
  Eigen::MatrixXd q, qd, qdd, qddd;
  bool empty() const { return t.empty(); }
};

/// q and q̇ of a guess at t ∈ [0, 1], linear between its samples (a first guess needs no more).
void guess_at(const Trajectory& guess, double t, VecOut q, VecOut qd);

/// How a BVP solve ended. Starts as "not run".
struct BvpResult {
  SolveStatus status = SolveStatus::kNotRun;
  std::string message = "not run";
  int iterations = 0;                ///< Newton (or optimiser) iterations
  long rhs_evaluations = 0;          ///< geodesic right-hand sides evaluated by the solve
  double solve_time_s = 0.0;         ///< wall time of the solve, excluding the sampling pass
  double boundary_error = 0.0;       ///< max |q(1) − q_goal| of the last iterate
  Eigen::VectorXd initial_velocity;  ///< q̇(0) of the last iterate
  /// p(0) = G q̇(0) + μ(0) aᵀ of the last iterate, for the no-slip problem solved by shooting on
  /// its normal extremals (docs/theory.md eq T12); empty otherwise.
  Eigen::VectorXd initial_costate;
  /// Strategy- and integrator-specific counters and residuals (integrator steps, error-test
  /// failures, optimiser statistics...), by strategy; written to the run's `statistics` in the
  /// result (statistics_json()).
  BvpStatistics statistics;
  /// The last iterate at BvpProblem::t_samples; empty when it could not be sampled.
  Trajectory trajectory;
};

class BvpSolver {
 public:
  virtual ~BvpSolver() = default;
  virtual std::string_view name() const = 0;
  virtual BvpResult solve(const BvpProblem& problem) = 0;
  /// False for strategies that do not integrate (collocation): a run then takes no integrator.
  virtual bool uses_integrator() const { return true; }
};

/// Factories receive the `bvp` object, the joint-space dimension and the run's integrator.
using BvpRegistry = Registry<BvpSolver, Params&, int, std::unique_ptr<Integrator>>;
/// Every BVP strategy, by name.
const BvpRegistry& bvp_registry();

}  // namespace geo
