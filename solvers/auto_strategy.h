#pragma once

#include <memory>
#include <string>
#include <vector>

#include "solvers/bvp_solver.h"

namespace geo {

/// `bvp.type: "auto"` (docs/theory.md §12): the strategies in order of cost — single shooting,
/// 4-segment multiple shooting, Hermite–Simpson collocation at 50 nodes, then continuation (the
/// metric homotopy over 4-segment shooting) — each with the same `tol`, stopping at the first
/// that converges; a converged collocation is polished by 4-segment shooting from its
/// trajectory, so that every accepted result is the integrator's shooting solution. The result is
/// that solve's, with `auto_attempt` (1 to 4) in the statistics and the strategy named in the
/// message; when none converges, the last failure with every attempt's status. Every attempt passes
/// the strategies' own invariant checks (a solve flagged inaccurate is not accepted). The wall time
/// is bounded by `max_time_s` over all attempts.
class AutoStrategy final : public BvpSolver {
 public:
  struct Attempt {
    std::string name;
    std::unique_ptr<BvpSolver> solver;
    /// Solved again from this attempt's converged trajectory (its first guess), when set: the
    /// shooting polish of a collocation solve, whose accuracy is the mesh's, not the
    /// integrator's (docs/theory.md §12). The polished result replaces it when it converges.
    BvpSolver* polish = nullptr;
  };
  AutoStrategy(std::vector<Attempt> attempts, std::unique_ptr<Integrator> integrator,
               double max_time_s);
  ~AutoStrategy() override;
  /// Reads `tol` (default 1e-10) and `max_time_s` (default 60); nothing else.
  static std::unique_ptr<BvpSolver> from_params(Params& params, int dof,
                                                std::unique_ptr<Integrator> integrator);

  std::string_view name() const override { return "auto"; }
  BvpResult solve(const BvpProblem& problem) override;

 private:
  std::vector<Attempt> attempts_;
  std::unique_ptr<Integrator> integrator_;  ///< shared by the shooting attempts
  double max_time_s_;
};

}  // namespace geo
