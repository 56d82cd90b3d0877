#pragma once

#include <memory>
#include <string>

#include "core/option_error.h"
#include "solvers/bvp_solver.h"

namespace geo {

/// Options of the continuation strategy (docs/theory.md §12); defaults are the recommended ones.
struct ContinuationOptions {
  enum class Homotopy {
    kMetric,  ///< "metric": G_s = (1 − s) I + s G (metrics/homotopy.h), from the joint line
    kGoal,    ///< "goal": q_goal(s) = q_start + s (q_goal − q_start), under G itself
  };
  Homotopy homotopy = Homotopy::kMetric;
  double initial_step = 0.25;  ///< the first step in s
  double min_step = 1e-3;      ///< a step halved below this ends the run (stalled)
  int max_steps = 200;         ///< continuation steps at most, accepted or not
  double max_time_s = 60.0;    ///< wall time at most, checked between steps
  int guess_samples = 101;     ///< samples of each accepted solution, the next step's guess

  /// The first option out of range, if any.
  std::optional<OptionError> Check() const;
  bool IsValid(std::string* error) const;
};

/// Continuation (homotopy) on top of a BVP strategy: the inner strategy (shooting, multiple
/// shooting or collocation) solves a family of problems from an easy one at s = 0 to the given
/// one at s = 1, each warm-started from the last accepted solution (BvpProblem::initial_guess).
/// Step control: an accepted step grows the next by 1.5; a failed one is halved and retried,
/// down to min_step. The result is the inner strategy's solve of the real problem from the last
/// guess, sampled at the problem's times; statistics add `continuation_steps`,
/// `rejected_steps` and `final_s` (1 when converged).
class Continuation final : public BvpSolver {
 public:
  Continuation(const ContinuationOptions& options, std::unique_ptr<BvpSolver> inner);
  /// Reads homotopy ("metric" | "goal"), initial_step, min_step, max_steps, max_time_s and
  /// `inner`, a bvp object of another strategy (default {"type": "shooting"}), made with the
  /// run's integrator.
  static std::unique_ptr<BvpSolver> from_params(Params& params, int dof,
                                                std::unique_ptr<Integrator> integrator);

  std::string_view name() const override { return "continuation"; }
  bool uses_integrator() const override { return inner_->uses_integrator(); }
  BvpResult solve(const BvpProblem& problem) override;

 private:
  ContinuationOptions options_;
  std::unique_ptr<BvpSolver> inner_;
};

}  // namespace geo
