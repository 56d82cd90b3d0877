#pragma once

#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "core/option_error.h"
#include "solvers/integrator.h"

namespace geo {

/// Options of the CVODE integrator; defaults are the recommended settings.
struct CvodeOptions {
  enum class Method { kAdams, kBdf };

  Method method = Method::kAdams;  ///< Adams–Moulton (orders 1–12) or BDF (orders 1–5)
  double rtol = 1e-10;             ///< relative tolerance of the local error test
  double atol = 1e-12;             ///< absolute tolerance, every component
  long max_steps = 100000;         ///< internal steps per integrate() call at most
  double max_step = 0.0;           ///< largest step size; 0 for no limit

  /// The first option out of range, if any.
  std::optional<OptionError> Check() const;
  /// True when every option is in range; otherwise false with `error` = "field: message".
  bool IsValid(std::string* error) const;
};

/// SUNDIALS CVODES: variable-order, variable-step Adams or BDF with a Newton corrector on a
/// dense linear solver, the exact Jacobian when the system has one (OdeSystem::base_jacobian)
/// and CVODE's difference quotients otherwise. Output at t_out comes from CVODE's interpolant;
/// the stop time is t_out.back(), so no step ever evaluates F beyond it.
///
/// A system with sensitivities (OdeSystem::sensitivity_count() = k > 0, y = (x, s_1..s_k)) is
/// integrated as CVODES forward sensitivities: x by CVODE, the s_i by the staggered corrector,
/// with the sensitivities in the local error test (tolerances estimated from rtol and atol).
/// Their right-hand side is the system's own rhs() on the assembled y: all k tangents of f at
/// once, the exact derivative of ẋ = f(t, x).
///
/// The CVODE memory is kept between calls with the same base dimension and sensitivity count
/// (re-initialised, not re-created); a system without sensitivities of the same base dimension
/// reuses it with the sensitivities switched off, so the shots and the sampling pass of a
/// shooting solve share one instance. Measured: after the first call, integrate() does not
/// allocate (another sensitivity count of the same size re-creates the instance). Failures become a
/// status whose message names CVODE's return flag and the time reached; CVODE itself prints
/// nothing.
class Cvode final : public Integrator {
 public:
  explicit Cvode(const CvodeOptions& options);
  ~Cvode() override;
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  /// Reads method ("adams" | "bdf"), rtol, atol, max_steps and max_step (>= 0).
  static std::unique_ptr<Integrator> from_params(Params& params);

  const CvodeOptions& options() const { return options_; }
  std::string_view name() const override { return "cvode"; }
  IntegrationResult integrate(OdeSystem& ode, std::span<const double> t_out, VecOut y,
                              OdeObserver* observer) override;

 private:
  struct Callbacks;  // the SUNDIALS callbacks, with user_data = this
  struct Instance;   // one CVODES memory with its vectors, matrix and linear solver
  class Run;         // one integrate() call, in named steps (solvers/cvode.cc)

  /// Makes `instance_` fit (base dimension m, k sensitivities); false with `message` on failure.
  bool prepare(int m, int k, std::string& message);
  /// CVODE's counters since the last (re-)initialisation into `result`; false with `message`
  /// naming the getter that failed.
  bool collect_counters(int k, IntegrationResult& result, std::string& message);

  CvodeOptions options_;
  std::unique_ptr<Instance> instance_;

  // The call in progress, for the callbacks.
  OdeSystem* ode_ = nullptr;
  long rhs_calls_ = 0;
  bool non_finite_ = false;  ///< a guard rejected a non-finite state or derivative
  double non_finite_t_ = 0.0;
  std::string last_error_;  ///< CVODE's last error message
  // Workspace for assembling y = (x, s_1..s_k) and its derivative.
  Eigen::VectorXd y_full_, ydot_full_;
};

}  // namespace geo
