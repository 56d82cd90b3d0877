#pragma once

#include <memory>
#include <span>
#include <string>

#include "core/registry.h"
#include "core/types.h"

namespace geo {

/// ẏ = F(t, y). rhs() follows the SUNDIALS contract: 0 on success, > 0 for a recoverable
/// failure (a smaller step might succeed), < 0 for an unrecoverable one.
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual int dimension() const = 0;
  virtual int rhs(double t, VecIn y, VecOut ydot) = 0;

  /// Variational structure, for integrators that treat sensitivities specially (CVODES forward
  /// sensitivities). A system with k = sensitivity_count() > 0 has the state
  ///   y = (x, s_1, ..., s_k),  ẋ = f(t, x),  ṡ_i = ∂f/∂x(t, x) s_i,
  /// with x of size base_dimension() and dimension() = (k + 1) base_dimension(); rhs() gives the
  /// whole of ẏ. The default is a plain system (k = 0).
  virtual int sensitivity_count() const { return 0; }
  int base_dimension() const { return dimension() / (sensitivity_count() + 1); }
  /// True when base_jacobian() is implemented.
  virtual bool has_jacobian() const { return false; }
  /// The exact ∂f/∂x at (t, x), base_dimension() square; same return contract as rhs().
  virtual int base_jacobian(double /*t*/, VecIn /*x*/, MatOut /*jac*/) { return -1; }
  /// ẋ = f(t, x) of the base system alone (x of size base_dimension()); for a plain system it
  /// is rhs().
  virtual int base_rhs(double t, VecIn x, VecOut xdot) { return rhs(t, x, xdot); }
};

/// Receives the solution at each requested output time, with ẏ = F(t, y) there.
class OdeObserver {
 public:
  virtual ~OdeObserver() = default;
  virtual void at(int index, double t, VecIn y, VecIn ydot) = 0;
};

enum class IntegrationStatus { kSuccess, kRhsFailed, kNonFinite, kStepFailed };

/// What one integrate() call did. Counters are for this call only.
struct IntegrationResult {
  IntegrationStatus status = IntegrationStatus::kSuccess;
  std::string message;  ///< empty on success
  double t_reached = 0.0;
  long steps = 0;
  long rhs_evaluations = 0;            ///< calls of OdeSystem::rhs / base_rhs
  long jacobian_evaluations = 0;       ///< calls of OdeSystem::base_jacobian
  long error_test_failures = 0;        ///< rejected steps (adaptive integrators)
  long nonlinear_solver_failures = 0;  ///< corrector convergence failures (implicit methods)
  bool ok() const { return status == IntegrationStatus::kSuccess; }
};

/// Integrates an OdeSystem over [t_out.front(), t_out.back()] (increasing times), reporting
/// the solution at each t_out[i] to the observer (if any). `y` holds y(t_out.front()) on entry
/// and the state reached on return. After the first call with a given dimension, integrate()
/// does not allocate.
class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string_view name() const = 0;
  virtual IntegrationResult integrate(OdeSystem& ode, std::span<const double> t_out, VecOut y,
                                      OdeObserver* observer) = 0;
  /// True if the base state x of a system with sensitivities comes out bitwise the same as
  /// when x is integrated alone (fixed steps, or an error control that sees x alone), and the
  /// output times do not change the steps. Shooting then integrates a trial it expects to
  /// converge without its Jacobian, and takes the samples from that integration.
  virtual bool base_state_ignores_sensitivities() const { return false; }
  /// A fixed-step integrator: the same method with half its step (twice the steps), for the
  /// step-doubling estimate of the discretisation error (docs/theory.md eq T19). Null for an
  /// adaptive integrator, which controls its error itself (rtol, atol).
  virtual std::unique_ptr<Integrator> halved_step() const { return nullptr; }
  /// The order p of the global error O(hᵖ) at the output times (the dense output's included),
  /// for halved_step()'s estimate; 0 when unknown.
  virtual int order() const { return 0; }
};

using IntegratorRegistry = Registry<Integrator, Params&>;
/// Every integrator, by name.
const IntegratorRegistry& integrator_registry();

}  // namespace geo
