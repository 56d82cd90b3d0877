#include "solvers/arkode.h"
#include "solvers/auto_strategy.h"
#include "solvers/bvp_solver.h"
#include "solvers/collocation.h"
#include "solvers/continuation.h"
#include "solvers/cvode.h"
#include "solvers/integrator.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"

namespace geo {

const IntegratorRegistry& integrator_registry() {
  static const IntegratorRegistry registry(
      "integrator",
      {
          {"rk4", "classical Runge-Kutta, fixed step; param steps (default 400)",
           &Rk4::from_params},
          {"cvode",
           "SUNDIALS CVODES, adaptive Adams or BDF with the exact Jacobian and forward "
           "sensitivities; params method (adams | bdf, default adams), rtol (1e-10), "
           "atol (1e-12), max_steps (100000), max_step (0 = no limit)",
           &Cvode::from_params},
          {"arkode",
           "SUNDIALS ARKODE explicit Runge-Kutta (ERKStep), the sensitivities integrated with the "
           "state; params table (an ARKODE explicit Butcher table, lower case without ARKODE_, "
           "default verner_8_5_6), steps (> 0: fixed steps; default 0, adaptive), and when "
           "adaptive rtol (1e-10), atol (1e-12), max_steps (100000)",
           &Arkode::from_params},
      });
  return registry;
}

const BvpRegistry& bvp_registry() {
  static const BvpRegistry registry(
      "BVP strategy",
      {
          {"collocation",
           "direct transcription (Hermite-Simpson or trapezoidal defects on a uniform grid) solved "
           "with Ipopt; with a no-slip differential-drive base, the least-energy motion under "
           "q̇ = B(q) u (nodal configurations and controls) instead of the geodesic; params "
           "nodes, scheme, tol, max_iterations, hessian, linear_solver, print_level, max_time_s, "
           "speed_tol",
           &Collocation::from_params},
          {"shooting",
           "Newton on q̇(0) (or, with segments > 1, on the node states of multiple shooting) with "
           "the variational-equation Jacobian and a line search; params tol, max_iterations, "
           "segments (default 1; the integrator's steps are per segment), jacobian, min_step, "
           "speed_tol, initial_velocity",
           &Shooting::from_params},
          {"continuation",
           "homotopy from an easy problem (s = 0) to the given one (s = 1), each step an inner "
           "strategy's solve warm-started from the last; params homotopy (metric: (1 - s) I + s G "
           "from the joint line | goal: the goal moved from q_start), inner (a bvp object, default "
           "shooting), initial_step (0.25), min_step (1e-3), max_steps (200), max_time_s (60)",
           &Continuation::from_params},
          {"auto",
           "single shooting, then 4-segment multiple shooting, then Hermite-Simpson collocation "
           "(50 nodes), then continuation, stopping at the first that converges (recorded in "
           "statistics.auto_attempt); params tol (1e-10), max_time_s (60)",
           &AutoStrategy::from_params},
      });
  return registry;
}

}  // namespace geo
