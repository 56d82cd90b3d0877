#pragma once

#include <Eigen/Core>

#include "solvers/integrator.h"

namespace geo {

/// The classical fourth-order Runge–Kutta method with `steps` equal steps over the interval
/// (the paper's "Runge-Kutta fourth step"). Global error O(h⁴), h = (t1 − t0) / steps.
/// Output times that fall between steps are filled by cubic Hermite interpolation of the step
/// ends (y, F) (core/hermite.h), an O(h⁴) dense output, and F is evaluated there.
class Rk4 final : public Integrator {
 public:
  explicit Rk4(int steps) : steps_(steps) {}
  /// Reads `steps` (default 400, at least 1).
  static std::unique_ptr<Integrator> from_params(Params& params);

  int steps() const { return steps_; }
  std::string_view name() const override { return "rk4"; }
  IntegrationResult integrate(OdeSystem& ode, std::span<const double> t_out, VecOut y,
                              OdeObserver* observer) override;
  /// Every component takes the same fixed steps, elementwise.
  bool base_state_ignores_sensitivities() const override { return true; }
  std::unique_ptr<Integrator> halved_step() const override {
    return std::make_unique<Rk4>(2 * steps_);
  }
  /// The method and its cubic Hermite dense output are both fourth order.
  int order() const override { return 4; }

 private:
  class Run;  // one integrate() call, in named steps (solvers/rk4.cc)

  int steps_;
  // Workspace, sized on first use: the stages (k1_ and f_next_ hold F at a step's start and
  // end, swapped after each step), the next state, a stage's state and the dense output.
  Eigen::VectorXd k1_, k2_, k3_, k4_, y_next_, f_next_, stage_, y_dense_, f_dense_;
};

}  // namespace geo
