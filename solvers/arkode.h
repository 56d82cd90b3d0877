#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/option_error.h"
#include "solvers/integrator.h"

namespace geo {

/// An explicit Butcher table of the installed ARKODE (SUNDIALS 6.4, ARKODE_ERKTableID): its
/// name is the enumerator's without the ARKODE_ prefix, in lower case (ARKODE_VERNER_8_5_6 →
/// "verner_8_5_6"; the digits are stages, embedding order and order).
struct ArkodeTable {
  std::string name;
  int id = -1;              ///< the ARKODE_ERKTableID
  int stages = 0;           ///< s: F evaluations per step (s − 1 when the table is FSAL)
  int order = 0;            ///< q: global error O(h^q)
  int embedding_order = 0;  ///< p of the embedded error estimate; 0 when there is none
  /// First same as last: the last stage is the step's solution (c_s = 1, a_sj = b_j), so its F
  /// is the next step's first stage.
  bool fsal = false;
};

/// Every explicit table the installed ARKODE defines, in the order of its enum.
const std::vector<ArkodeTable>& arkode_tables();
/// The table called `name`; null when there is none.
const ArkodeTable* find_arkode_table(const std::string& name);

/// Options of the ARKODE integrator; defaults are the recommended settings.
struct ArkodeOptions {
  std::string table = "verner_8_5_6";  ///< an entry of arkode_tables()
  /// > 0: fixed stepping, `steps` equal steps over each integrate() interval (as rk4); 0:
  /// adaptive stepping under rtol and atol.
  int steps = 0;
  double rtol = 1e-10;      ///< adaptive: relative tolerance of the local error test
  double atol = 1e-12;      ///< adaptive: absolute tolerance, every component
  long max_steps = 100000;  ///< adaptive: steps per integrate() call at most

  /// The first option out of range, if any.
  std::optional<OptionError> Check() const;
  /// True when every option is in range; otherwise false with `error` = "field: message".
  bool IsValid(std::string* error) const;
};

/// SUNDIALS ARKODE's explicit Runge–Kutta stepper (ERKStep) with any of its Butcher tables, at
/// fixed steps (h = (t1 − t0) / steps) or adaptive under rtol and atol with the table's
/// embedded error estimate. The stop time is t_out.back(), so no stage evaluates F beyond it.
///
/// Steps are taken one per ERKStepEvolve (ARK_ONE_STEP; the steps do not depend on the output
/// times, as with ARK_NORMAL), so that the state left by a failure has a known time. An output
/// at a step's end is the state itself; one inside a step is ARKODE's dense output
/// (ERKStepGetDky), a Hermite interpolant of degree min(q − 1, 4) at one F per output, whose
/// error is O(h^min(q, 5)): between the steps a sixth- or eighth-order table is fifth order
/// (ARKODE's degree 5 is no more accurate, measured). The observer gets F at each output,
/// evaluated at the output state.
///
/// SUNDIALS 6.4 takes the last stage's F as the next step's first whenever c_s = 1, also for
/// tables whose last stage is not the step's solution (9 of its 15: verner_8_5_6,
/// fehlberg_13_7_8, heun_euler_2_1_2, ...), which costs them their order (verner_8_5_6 falls to
/// 3); fixed in SUNDIALS 7.0. For those tables this integrator makes ARKODE evaluate F at each
/// step's end (solvers/arkode.cc), so every table keeps its order: s evaluations per step, s − 1
/// for a true FSAL table (ArkodeTable::fsal: bogacki_shampine_4_2_3, dormand_prince_7_4_5).
///
/// A system with sensitivities (OdeSystem::sensitivity_count() > 0) is integrated as one state,
/// y = (x, s_1..s_k) through rhs(): the variational equations ride along with x. Every
/// component takes the same steps, elementwise, and those steps are chosen on x alone: fixed, or
/// adaptive under an error test whose weights are rtol and atol on x and zero on the s_i, with
/// ARKODE's weighted RMS norm taken over the weighted components only (solvers/arkode.cc). So x
/// comes out bitwise as when integrated alone (base_state_ignores_sensitivities()), and the
/// sensitivities are integrated at x's steps without an error test of their own.
///
/// One ERKStep memory per state dimension is kept (the four most recently used; shooting uses
/// two, the variational and the plain shots), created and primed by one step of ẏ = 0 on first
/// use and re-initialised (ERKStepReInit) on each call: after the first call with a given
/// dimension, integrate() does not allocate (tests/test_allocation.cc). Failures become a
/// status whose message names ARKODE's return flag and the time reached; ARKODE prints nothing.
/// ERKStep does not retry a step whose F failed recoverably (or was non-finite): that ends the
/// integration (ARK_UNREC_RHSFUNC_ERR).
class Arkode final : public Integrator {
 public:
  /// Invalid options are reported by integrate() as a kStepFailed status.
  explicit Arkode(const ArkodeOptions& options);
  ~Arkode() override;
  Arkode(const Arkode&) = delete;
  Arkode& operator=(const Arkode&) = delete;

  /// Reads table (default verner_8_5_6) and either steps (> 0: fixed) or rtol, atol and
  /// max_steps (adaptive, the default); giving steps with any of the adaptive three is an error
  /// at that field.
  static std::unique_ptr<Integrator> from_params(Params& params);

  const ArkodeOptions& options() const { return options_; }
  /// The Butcher table of the options; null when its name is unknown.
  const ArkodeTable* table() const { return table_; }
  std::string_view name() const override { return "arkode"; }
  IntegrationResult integrate(OdeSystem& ode, std::span<const double> t_out, VecOut y,
                              OdeObserver* observer) override;
  /// Fixed steps, or adaptive steps chosen on the base state alone.
  bool base_state_ignores_sensitivities() const override { return true; }
  /// With fixed steps, the same table at twice the steps; adaptive: null.
  std::unique_ptr<Integrator> halved_step() const override;
  /// The table's order, at most 5 (the order of the dense output between steps).
  int order() const override;

 private:
  struct Callbacks;  // the SUNDIALS callbacks, with user_data = this
  struct Instance;   // one ERKStep memory with its state vector
  struct Workspace;  // the SUNContext and the instances, most recently used last
  class Run;         // one integrate() call, in named steps (solvers/arkode.cc)

  /// The instance of dimension n, created when there is none; null with `message` on failure.
  Instance* prepare(int n, std::string& message);

  ArkodeOptions options_;
  const ArkodeTable* table_ = nullptr;
  std::optional<OptionError> invalid_;  ///< why the options are invalid, if they are
  std::unique_ptr<Workspace> workspace_;

  // The call in progress, for the callbacks.
  OdeSystem* ode_ = nullptr;
  long rhs_calls_ = 0;
  bool rhs_failed_ = false;  ///< F returned non-zero (possibly inside ARKODE's interpolation)
  int rhs_code_ = 0;
  double rhs_failed_t_ = 0.0;
  bool non_finite_ = false;  ///< a guard rejected a non-finite state or derivative
  double non_finite_t_ = 0.0;
  std::string last_error_;  ///< ARKODE's last error message
  Eigen::VectorXd ydot_;    ///< F at an output, for the observer
};

}  // namespace geo
