#pragma once

#include <optional>
#include <string_view>

namespace geo {

/// How a run ended. Every value has a JSON name (ToString / FromString).
enum class SolveStatus {
  kNotRun,             ///< "not_run": the solver has not been called
  kConverged,          ///< "converged": the boundary error is within tolerance
  kMaxIterations,      ///< "max_iterations": the iteration cap was reached first
  kIntegrationFailed,  ///< "integration_failed": a step failed or produced non-finite values
  kSingularMetric,     ///< "singular_metric": G became singular along the trajectory
  kSingularJacobian,   ///< "singular_jacobian": the Newton matrix lost rank
  kStalled,            ///< "stalled": the line search found no step that lowers the residual
  kInvalidInput,       ///< "invalid_input": the problem or the options break a stated rule
  kInaccurate,         ///< "inaccurate": converged, but an invariant check shows the integrator
                       ///< did not resolve the solution
  kLimitsViolated,     ///< "joint_limits_violated": a plan that leaves the robot's joint limits
  kMissesGoal,         ///< "misses_goal": a plan whose execution by the real robot does not end
                       ///< at q_goal (the paper's platform plan, driven by a real drive)
  kNoGeodesic,         ///< "no_geodesic": no smooth geodesic joins the endpoints, proved by
                       ///< the closed form's absence (docs/theory.md §13)
  kTimeLimit,          ///< "time_limit": the run's wall-time limit (max_time_s) ran out first
  kInfeasible,         ///< "infeasible": the optimiser found no point meeting the constraints
                       ///< (collocation: joint limits that cut the collocated geodesic)
};

std::string_view ToString(SolveStatus status);
std::optional<SolveStatus> SolveStatusFromString(std::string_view name);

}  // namespace geo
