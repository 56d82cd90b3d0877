#include "solvers/bvp_solver.h"
#include "solvers/integrator.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"

namespace geo {

const IntegratorRegistry& integrator_registry() {
  static const IntegratorRegistry registry(
      "integrator", {
                        {"rk4", "classical Runge-Kutta, fixed step; param steps (default 400)",
                         &Rk4::from_params},
                    });
  return registry;
}

const BvpRegistry& bvp_registry() {
  static const BvpRegistry registry(
      "BVP strategy",
      {
          {"shooting",
           "Newton on q̇(0) (or, with segments > 1, on the node states of multiple shooting) with "
           "the variational-equation Jacobian and a line search; params tol, max_iterations, "
           "segments (default 1; the integrator's steps are per segment), jacobian, min_step, "
           "speed_tol, initial_velocity",
           &Shooting::from_params},
      });
  return registry;
}

}  // namespace geo
