#include "solvers/arkode.h"
#include "solvers/auto_strategy.h"
#include "solvers/bvp_solver.h"
#include "solvers/collocation.h"
#include "solvers/continuation.h"
#include "solvers/cvode.h"
#include "solvers/integrator.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"

#include <string>

namespace geo {

namespace {

/// The names of the installed ARKODE's explicit tables, for the `table` row.
std::string arkode_table_names() {
  std::string names;
  for (const ArkodeTable& table : arkode_tables()) {
    names += (names.empty() ? "`" : ", `") + table.name + "`";
  }
  return names;
}

constexpr const char* kTolRange =
    "every `tol` of every strategy is in [1e-15, 1e-2], every `speed_tol` in [1e-15, 1]";
constexpr const char* kTimeRange = "in [1e-3, 86400]";

}  // namespace

const IntegratorRegistry& integrator_registry() {
  static const IntegratorRegistry registry(
      "integrator",
      {
          {"rk4",
           "classical Runge-Kutta, fixed step, with a cubic Hermite dense output",
           &Rk4::from_params,
           {
               {"steps", "equal steps per integration (per segment in multiple shooting), 1 to 10⁷",
                "400"},
           }},
          {"cvode",
           "SUNDIALS CVODES, adaptive Adams or BDF with a dense Newton corrector, the exact "
           "Jacobian and forward sensitivities (error control on them too)",
           &Cvode::from_params,
           {
               {"method", "`\"adams\"` or `\"bdf\"`", "\"adams\""},
               {"rtol", "relative tolerance, also applied to the sensitivities; in [1e-15, 1e-2]",
                "1e-10"},
               {"atol", "absolute tolerance, also applied to the sensitivities; in [1e-15, 1e-2]",
                "1e-12"},
               {"max_steps", "steps per integration at most, 1 to 10⁷ (`CV_TOO_MUCH_WORK` beyond)",
                "100000"},
               {"max_step", "the largest step, 0 for no limit", "0"},
           }},
          {"arkode",
           "SUNDIALS ARKODE's explicit Runge-Kutta stepper (ERKStep) with any of its Butcher "
           "tables, fixed-step or adaptive; the shooting sensitivities are integrated in the "
           "state",
           &Arkode::from_params,
           {
               {"table",
                "an explicit Butcher table of the installed ARKODE, its name in lower case "
                "without the `ARKODE_` prefix: " +
                    arkode_table_names(),
                "\"verner_8_5_6\""},
               {"steps",
                "1 to 10⁷: that many fixed steps per integration (per segment); 0: adaptive", "0"},
               {"rtol",
                "adaptive only: relative tolerance on the whole state, sensitivities "
                "included; in [1e-15, 1e-2]",
                "1e-10"},
               {"atol", "adaptive only: absolute tolerance on the whole state; in [1e-15, 1e-2]",
                "1e-12"},
               {"max_steps", "adaptive only: steps per integration at most, 1 to 10⁷", "100000"},
           }},
      });
  return registry;
}

const BvpRegistry& bvp_registry() {
  static const BvpRegistry registry(
      "BVP strategy",
      {
          {"collocation",
           "direct transcription of x = (q, q̇) on a uniform grid (Hermite-Simpson or trapezoidal "
           "defects), the end positions fixed, solved with Ipopt; joint limits bound the nodes. "
           "With a no-slip differential-drive base, the least-energy motion under q̇ = B(q) u "
           "(nodal configurations and controls) instead of the geodesic. Takes no integrator",
           &Collocation::from_params,
           {
               {"nodes", "uniform grid points, 3 to 20000", "50"},
               {"scheme",
                "`\"hermite_simpson\"` (order 4, compressed) or `\"trapezoidal\"` (order 2)",
                "\"hermite_simpson\""},
               {"tol",
                std::string("Ipopt `tol` and `constr_viol_tol`; converged when the max defect ≤ "
                            "tol; ") +
                    kTolRange,
                "1e-10"},
               {"max_iterations", "Ipopt `max_iter`", "200"},
               {"hessian",
                "`\"exact\"` (supplied: central differences of the exact constraint Jacobian) or "
                "`\"limited-memory\"` (Ipopt's L-BFGS)",
                "\"exact\""},
               {"linear_solver", "`\"mumps\"` (the only one in Debian's Ipopt)", "\"mumps\""},
               {"print_level", "Ipopt's journal (0 … 12), written to stderr, never stdout", "0"},
               {"max_time_s",
                std::string("CPU and wall-time limit of the solve, ") + kTimeRange +
                    " (checked per Ipopt iteration: set-up and one factorisation are not "
                    "interrupted)",
                "60"},
               {"speed_tol",
                "a solution whose speed q̇ᵀGq̇ varies by more than this (relative) over the nodes "
                "is `inaccurate`",
                "1e-3"},
               {"error_estimate",
                "estimate the discretisation error against the grid of 2N − 1 nodes (the same "
                "nodes and their midpoints; docs/theory.md eq T20)",
                "true"},
               {"path_tol",
                "a converged solve whose estimated error (radians or metres, as q) exceeds this is "
                "`inaccurate`, unless `mesh_refinement` goes on; in [1e-15, 1]",
                "1e-6"},
               {"mesh_refinement",
                "above `path_tol`, solve again on the grid of doubled intervals, until the "
                "estimate is within `path_tol` or the next grid would exceed `max_nodes`",
                "true"},
               {"max_nodes", "the largest grid mesh refinement may reach, `nodes` to 40000",
                "the larger of 2000 and 2 `nodes` − 1"},
           }},
          {"shooting",
           "Newton on q̇(0) (or, with segments > 1, on the node states of multiple shooting) with "
           "the variational-equation Jacobian and a backtracking line search",
           &Shooting::from_params,
           {
               {"tol",
                std::string("converged when every residual component (boundary, and continuity "
                            "between segments) ≤ tol; ") +
                    kTolRange,
                "1e-10"},
               {"segments",
                "multiple shooting with S segments, 1 ≤ S ≤ 1000 (the integrator's `steps` are "
                "per segment)",
                "1"},
               {"max_iterations", "Newton iterations at most (≥ 0)", "50"},
               {"jacobian",
                "`\"variational\"` (exact) or `\"finite_difference\"` (central, a check)",
                "\"variational\""},
               {"min_step", "the line search gives up below this step fraction", "1e-6"},
               {"speed_tol",
                "a converged solve whose speed q̇ᵀGq̇ drifts by more than this (relative) along "
                "any segment is `inaccurate`",
                "1e-6"},
               {"initial_velocity",
                "q̇(0) to start from (the first segment's; inner nodes start on the joint line)",
                "q_goal − q_start"},
               {"max_time_s",
                std::string("wall time of the solve at most, ") + kTimeRange +
                    ": checked before every Newton iteration and line-search trial and inside the "
                    "integrations; the solve then ends `time_limit`",
                "60"},
               {"error_estimate",
                "with a fixed-step integrator, estimate the converged solution's error by step "
                "doubling (docs/theory.md eq T19); adaptive integrators control it by rtol and "
                "atol instead",
                "true"},
               {"path_tol",
                "a converged solve whose estimated error (radians or metres, as q) exceeds this is "
                "`inaccurate`; in [1e-15, 1]",
                "1e-6"},
           }},
          {"continuation",
           "homotopy from an easy problem (s = 0) to the given one (s = 1), each step an inner "
           "strategy's solve warm-started from the last; the step in s grows ×1.5 when accepted "
           "and halves when not",
           &Continuation::from_params,
           {
               {"homotopy",
                "`\"metric\"`: G_s = (1 − s) I + s G from the joint line (docs/theory.md §12), or "
                "`\"goal\"`: the goal moved out from q_start",
                "\"metric\""},
               {"inner",
                "the strategy solving each step, a bvp object (`{\"type\": \"shooting\", "
                "\"segments\": 4}`, collocation, …; not a continuation) with the run's "
                "integrator",
                "{\"type\": \"shooting\"}"},
               {"initial_step", "the first step in s (> 0)", "0.25"},
               {"min_step", "the smallest step in s before `stalled`", "1e-3"},
               {"max_steps", "steps at most", "200"},
               {"max_time_s", std::string("wall time at most, ") + kTimeRange, "60"},
           }},
          {"auto",
           "single shooting, then 4-segment multiple shooting, then Hermite-Simpson collocation "
           "(50 nodes, polished by 4-segment shooting from its trajectory), then continuation; "
           "the first that converges is the result (`statistics.auto_attempt`, and the message "
           "names it); nothing else is an option",
           &AutoStrategy::from_params,
           {
               {"tol", "the tolerance of every attempt", "1e-10"},
               {"max_time_s", std::string("wall time of all attempts at most, ") + kTimeRange,
                "60"},
           }},
      });
  return registry;
}

}  // namespace geo
