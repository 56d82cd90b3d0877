#include "solvers/arkode.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <sstream>
#include <string>

#include <arkode/arkode.h>
#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include "solvers/sundials_support.h"

namespace geo {

namespace {

/// The explicit tables of ARKODE_ERKTableID by name; arkode_tables() reads their orders from
/// ARKODE itself.
struct TableName {
  ARKODE_ERKTableID id;
  const char* name;
};
constexpr TableName kTableNames[] = {
    {ARKODE_HEUN_EULER_2_1_2, "heun_euler_2_1_2"},
    {ARKODE_BOGACKI_SHAMPINE_4_2_3, "bogacki_shampine_4_2_3"},
    {ARKODE_ARK324L2SA_ERK_4_2_3, "ark324l2sa_erk_4_2_3"},
    {ARKODE_ZONNEVELD_5_3_4, "zonneveld_5_3_4"},
    {ARKODE_ARK436L2SA_ERK_6_3_4, "ark436l2sa_erk_6_3_4"},
    {ARKODE_SAYFY_ABURUB_6_3_4, "sayfy_aburub_6_3_4"},
    {ARKODE_CASH_KARP_6_4_5, "cash_karp_6_4_5"},
    {ARKODE_FEHLBERG_6_4_5, "fehlberg_6_4_5"},
    {ARKODE_DORMAND_PRINCE_7_4_5, "dormand_prince_7_4_5"},
    {ARKODE_ARK548L2SA_ERK_8_4_5, "ark548l2sa_erk_8_4_5"},
    {ARKODE_VERNER_8_5_6, "verner_8_5_6"},
    {ARKODE_FEHLBERG_13_7_8, "fehlberg_13_7_8"},
    {ARKODE_KNOTH_WOLKE_3_3, "knoth_wolke_3_3"},
    {ARKODE_ARK437L2SA_ERK_7_3_4, "ark437l2sa_erk_7_3_4"},
    {ARKODE_ARK548L2SAb_ERK_8_4_5, "ark548l2sab_erk_8_4_5"},
};
// A SUNDIALS with other tables must be listed here: every table the headers define is accepted.
static_assert(std::size(kTableNames) == ARKODE_MAX_ERK_NUM - ARKODE_MIN_ERK_NUM + 1,
              "kTableNames must list every ARKODE_ERKTableID");

using sundials::view;

// Owners of the ARKODE objects (sundials_support.h has the context's and a vector's): each is
// released exactly once, whatever path leaves.
struct MemoryFree {
  void operator()(void* mem) const { ERKStepFree(&mem); }
};
struct TableFree {
  void operator()(ARKodeButcherTable B) const { ARKodeButcherTable_Free(B); }
};

/// The name of an ARKODE return flag ("ARK_TOO_MUCH_WORK"); ARKODE allocates it for the caller.
std::string flag_name(int flag) {
  return sundials::take_flag_name(ERKStepGetReturnFlagName(flag), "ARK_UNKNOWN");
}

bool is_rhs_failure(int flag) {
  switch (flag) {
    case ARK_RHSFUNC_FAIL:
    case ARK_FIRST_RHSFUNC_ERR:
    case ARK_REPTD_RHSFUNC_ERR:
    case ARK_UNREC_RHSFUNC_ERR:
      return true;
    default:
      return false;
  }
}

/// SUNDIALS 6.4's ERKStep takes the last stage's F for F(t_{n+1}, y_{n+1}) whenever c_s = 1
/// (|c_s − 1| <= 1e-10, arkode_erkstep.c, erkStep_FullRHS), also for tables whose last stage is
/// not the step's solution (a_sj ≠ b_j). Those lose their order (verner_8_5_6 falls to 3, its
/// dense output too); SUNDIALS 7.0 fixed it ("methods with c[s-1] = 1 but a[s-1,j] != b[j] were
/// incorrectly treated as having the first same as last property"). A step post-processing
/// function makes ARKODE 6.4 evaluate F at each step's end instead (ARK_FULLRHS_START), which is
/// what these tables need and costs them nothing more than their s evaluations per step.
bool misreads_last_stage(const ArkodeTable& table) {
  const std::unique_ptr<ARKodeButcherTableMem, TableFree> B(
      ARKodeButcherTable_LoadERK(static_cast<ARKODE_ERKTableID>(table.id)));
  return B && std::abs(B->c[B->stages - 1] - 1.0) <= 1e-10 && !table.fsal;
}

/// The step post-processing function of misreads_last_stage(): it changes nothing.
int keep_step(double /*t*/, N_Vector /*y*/, void* /*user_data*/) { return 0; }

/// z = Σ c_i X_i on serial vectors in one pass over the elements: each z_j is written once,
/// after every X_i[j] is read, so z may be any of the X_i; the terms are summed in the order of
/// SUNDIALS's general case. N_VLinearCombination_Serial makes a pass over z per term, which on
/// the short states of shooting (6 to 42 values) was a third of a solve (measured); every stage
/// and every step of ERKStep is one such combination.
int linear_combination(int nvec, double* c, N_Vector* X, N_Vector z) {
  constexpr int kMaxTerms = 32;  // ARKODE combines at most stages + 1 vectors here
  if (nvec < 1 || nvec > kMaxTerms) return N_VLinearCombination_Serial(nvec, c, X, z);
  const double* x[kMaxTerms];
  for (int i = 0; i < nvec; ++i) x[i] = NV_DATA_S(X[i]);
  double* zd = NV_DATA_S(z);
  const sunindextype n = NV_LENGTH_S(z);
  for (sunindextype j = 0; j < n; ++j) {
    double sum = c[0] * x[0][j];
    for (int i = 1; i < nvec; ++i) sum += c[i] * x[i][j];
    zd[j] = sum;
  }
  return 0;
}

/// The error weights at fixed steps, where ARKODE uses them only for its too-much-accuracy
/// check (uround · |y|_WRMS > 1): zero, so that the check passes as it would anyway. ARKODE's
/// default there, the smallest normal double, makes that norm of every step run in subnormal
/// arithmetic (a tenth of a solve, measured).
int zero_weights(N_Vector /*y*/, N_Vector ewt, void* /*user_data*/) {
  N_VConst(0.0, ewt);
  return 0;
}

/// The weighted RMS norm over the components of nonzero weight, sqrt(Σ' (x_i w_i)² / m') with m'
/// their number (0 when there is none), in the order of N_VWrmsNorm_Serial. With the weights of
/// base_weights() the step size and error control of ERKStep see the base state x of a system
/// with sensitivities alone, as if it were integrated by itself.
sunrealtype wrms_norm_of_weighted(N_Vector x, N_Vector w) {
  const double* xd = NV_DATA_S(x);
  const double* wd = NV_DATA_S(w);
  const sunindextype n = NV_LENGTH_S(x);
  double sum = 0.0;
  sunindextype count = 0;
  for (sunindextype j = 0; j < n; ++j) {
    if (wd[j] == 0.0) continue;
    const double p = xd[j] * wd[j];
    sum += p * p;
    ++count;
  }
  return count == 0 ? 0.0 : std::sqrt(sum / static_cast<double>(count));
}

/// ERKStep memories kept at once, one per state dimension. Shooting alternates two (its
/// variational and its plain shots); a third serves another system without evicting them.
constexpr size_t kMaxInstances = 4;

}  // namespace

const std::vector<ArkodeTable>& arkode_tables() {
  static const std::vector<ArkodeTable> tables = [] {
    std::vector<ArkodeTable> out;
    for (const TableName& t : kTableNames) {
      const std::unique_ptr<ARKodeButcherTableMem, TableFree> B(ARKodeButcherTable_LoadERK(t.id));
      ArkodeTable table;
      table.name = t.name;
      table.id = static_cast<int>(t.id);
      if (B) {
        table.stages = B->stages;
        table.order = B->q;
        table.embedding_order = B->d != nullptr ? B->p : 0;
        const int last = B->stages - 1;
        table.fsal = B->c[last] == 1.0 && std::equal(B->b, B->b + B->stages, B->A[last]);
      }
      out.push_back(std::move(table));
    }
    return out;
  }();
  return tables;
}

const ArkodeTable* find_arkode_table(const std::string& name) {
  for (const ArkodeTable& t : arkode_tables()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::optional<ArkodeOptions::Violation> ArkodeOptions::Check() const {
  std::ostringstream msg;
  const ArkodeTable* t = find_arkode_table(table);
  if (t == nullptr) {
    std::vector<std::string> names;
    for (const ArkodeTable& entry : arkode_tables()) names.push_back(entry.name);
    msg << "unknown value \"" << table << "\" (no explicit table of the installed ARKODE is "
        << "called so); expected " << join_alternatives(names);
    return Violation{"table", msg.str()};
  }
  if (steps < 0) {
    msg << "expected a positive integer (fixed steps) or 0 (adaptive), got " << steps;
    return Violation{"steps", msg.str()};
  }
  if (steps > 0) return std::nullopt;  // rtol, atol and max_steps are not used
  if (t->embedding_order == 0) {
    msg << table << " has no embedded method to estimate the error: adaptive stepping needs "
        << "one; give steps";
    return Violation{"table", msg.str()};
  }
  if (!(rtol > 0.0 && rtol < 1.0)) {
    msg << "expected a number in (0, 1), got " << rtol;
    return Violation{"rtol", msg.str()};
  }
  if (!(atol > 0.0 && std::isfinite(atol))) {
    msg << "expected a positive number, got " << atol;
    return Violation{"atol", msg.str()};
  }
  if (max_steps < 1) {
    msg << "expected a positive integer, got " << max_steps;
    return Violation{"max_steps", msg.str()};
  }
  return std::nullopt;
}

bool ArkodeOptions::IsValid(std::string* error) const {
  const std::optional<Violation> v = Check();
  if (v && error != nullptr) *error = v->field + ": " + v->message;
  return !v;
}

struct Arkode::Instance {
  int n = 0;  // state dimension
  // Declared in the order of construction, so destruction runs in the reverse.
  sundials::VectorPtr y;      // the state
  sundials::VectorPtr dense;  // dense output
  std::unique_ptr<void, MemoryFree> mem;
};

struct Arkode::Workspace {
  sundials::ContextPtr ctx;                          // outlives the instances
  std::vector<std::unique_ptr<Instance>> instances;  // most recently used last
};

/// The SUNDIALS callbacks; user_data is the Arkode integrator.
struct Arkode::Callbacks {
  /// A non-finite state or derivative is reported as recoverable, which ERKStep turns into a
  /// named failure; the flag says why.
  static int reject_non_finite(Arkode& self, double t) {
    return sundials::reject_non_finite(self.non_finite_, self.non_finite_t_, t);
  }

  static int rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
    Arkode& self = *static_cast<Arkode*>(user_data);
    const auto yv = view(y);
    auto fv = view(ydot);
    if (self.ode_ == nullptr) {  // prepare()'s priming step
      fv.setZero();
      return 0;
    }
    if (!yv.allFinite()) return reject_non_finite(self, t);
    ++self.rhs_calls_;
    const int code = self.ode_->rhs(t, yv, fv);
    if (code != 0) {
      if (!self.rhs_failed_) {
        self.rhs_failed_ = true;
        self.rhs_code_ = code;
        self.rhs_failed_t_ = t;
      }
      return code;
    }
    return fv.allFinite() ? 0 : reject_non_finite(self, t);
  }

  /// The adaptive error weights: 1 / (rtol |x_i| + atol) on the base state x (the first
  /// base_dimension() components, as ARKODE's scalar tolerances give them) and 0 on the
  /// sensitivities, which wrms_norm_of_weighted() then leaves out: the steps are those of x
  /// integrated alone, whether or not the variational equations ride along
  /// (base_state_ignores_sensitivities()).
  static int base_weights(N_Vector y, N_Vector ewt, void* user_data) {
    const Arkode& self = *static_cast<const Arkode*>(user_data);
    const auto yv = view(y);
    auto w = view(ewt);
    const Eigen::Index m = self.ode_ != nullptr ? self.ode_->base_dimension() : yv.size();
    for (Eigen::Index i = 0; i < m; ++i) {
      const double tol = self.options_.rtol * std::abs(yv[i]) + self.options_.atol;
      if (!(tol > 0.0)) return -1;
      w[i] = 1.0 / tol;
    }
    w.tail(yv.size() - m).setZero();
    return 0;
  }

#if SUNDIALS_VERSION_MAJOR >= 7
  /// SUNDIALS 7: the context's error handler (SUNErrHandlerFn), which names no module; its
  /// warnings go to the logger instead (sundials::route_errors).
  static void error(int /*line*/, const char* function, const char* /*file*/, const char* msg,
                    SUNErrCode /*code*/, void* user_data, SUNContext /*ctx*/) {
    Arkode& self = *static_cast<Arkode*>(user_data);
    sundials::record_error(self.last_error_, "ARKODE", nullptr, function, msg);
  }
#else
  static void error(int code, const char* module, const char* function, char* msg,
                    void* user_data) {
    if (code == ARK_WARNING) return;  // nothing ends on a warning; errors are kept for messages
    Arkode& self = *static_cast<Arkode*>(user_data);
    sundials::record_error(self.last_error_, "ARKODE", module, function, msg);
  }
#endif
};

Arkode::Arkode(const ArkodeOptions& options)
    : options_(options), table_(find_arkode_table(options.table)) {
  options_.IsValid(&invalid_);
}

Arkode::~Arkode() = default;

std::unique_ptr<Integrator> Arkode::halved_step() const {
  if (options_.steps <= 0) return nullptr;
  ArkodeOptions halved = options_;
  halved.steps = 2 * options_.steps;
  return std::make_unique<Arkode>(halved);
}

int Arkode::order() const { return table_ == nullptr ? 0 : std::min(table_->order, 5); }

std::unique_ptr<Integrator> Arkode::from_params(Params& params) {
  ArkodeOptions o;
  o.table = params.string("table", o.table);
  // Steps and max_steps at most 10⁷ per integration, tolerances in [kMinTol, kMaxTol] (README
  // "Bounds"; rk4.cc says why).
  o.steps = params.integer("steps", o.steps, 0, 10000000);
  if (o.steps > 0) {
    for (const char* adaptive : {"rtol", "atol", "max_steps"}) {
      if (params.has(adaptive)) {
        throw ConfigError(params.field(adaptive),
                          "only for adaptive stepping, which steps > 0 turns off; give steps or " +
                              std::string(adaptive) + ", not both");
      }
    }
  } else {
    o.rtol = params.bounded("rtol", o.rtol, kMinTol, kMaxTol);
    o.atol = params.bounded("atol", o.atol, kMinTol, kMaxTol);
    o.max_steps = params.integer("max_steps", static_cast<int>(o.max_steps), 1, 10000000);
  }
  if (const std::optional<ArkodeOptions::Violation> v = o.Check()) {
    throw ConfigError(params.field(v->field), v->message);
  }
  return std::make_unique<Arkode>(o);
}

Arkode::Instance* Arkode::prepare(int n, std::string& message) {
  if (!workspace_) workspace_ = std::make_unique<Workspace>();
  Workspace& ws = *workspace_;
  auto& instances = ws.instances;
  const auto found = std::find_if(instances.begin(), instances.end(),
                                  [n](const std::unique_ptr<Instance>& in) { return in->n == n; });
  if (found != instances.end()) {
    std::rotate(found, found + 1, instances.end());  // most recently used last
    return instances.back().get();
  }
  auto fail = [&](const char* what, int flag = 0) -> Instance* {
    message =
        sundials::setup_failure("ARKODE", what, flag != 0 ? flag_name(flag) : "", last_error_);
    return nullptr;
  };
  if (!ws.ctx) {
    SUNContext ctx = nullptr;
    if (sundials::create_context(&ctx) != 0 || ctx == nullptr) return fail("SUNContext_Create");
    ws.ctx.reset(ctx);
#if SUNDIALS_VERSION_MAJOR >= 7
    if (sundials::route_errors(ctx, &Callbacks::error, this) != 0)
      return fail("SUNContext_PushErrHandler");
#endif
  }
  auto in = std::make_unique<Instance>();
  in->n = n;
  in->y.reset(N_VNew_Serial(n, ws.ctx.get()));
  if (!in->y) return fail("N_VNew_Serial");
  // Fused vector operations: each stage and each step is one linear combination of up to s + 1
  // vectors (N_VLinearCombination), which is otherwise a loop of pairwise sums; and that one in
  // a single pass. Set on the template before ERKStepCreate, so every vector ARKODE clones
  // from it has them.
  if (N_VEnableFusedOps_Serial(in->y.get(), SUNTRUE) != 0) return fail("N_VEnableFusedOps_Serial");
  in->y->ops->nvlinearcombination = &linear_combination;
  in->y->ops->nvwrmsnorm = &wrms_norm_of_weighted;
  N_VConst(0.0, in->y.get());
  in->dense.reset(N_VClone(in->y.get()));
  if (!in->dense) return fail("N_VClone");
  in->mem.reset(ERKStepCreate(&Callbacks::rhs, 0.0, in->y.get(), ws.ctx.get()));
  if (!in->mem) return fail("ERKStepCreate");
  void* mem = in->mem.get();
  int flag = ARK_SUCCESS;
#if SUNDIALS_VERSION_MAJOR < 7
  if ((flag = ERKStepSetErrHandlerFn(mem, &Callbacks::error, this)) != ARK_SUCCESS)
    return fail("ERKStepSetErrHandlerFn", flag);
#endif
  if ((flag = ERKStepSetUserData(mem, this)) != ARK_SUCCESS)
    return fail("ERKStepSetUserData", flag);
  if ((flag = ERKStepSetTableNum(mem, static_cast<ARKODE_ERKTableID>(table_->id))) != ARK_SUCCESS)
    return fail("ERKStepSetTableNum", flag);
  if (misreads_last_stage(*table_) &&
      (flag = ERKStepSetPostprocessStepFn(mem, &keep_step)) != ARK_SUCCESS)
    return fail("ERKStepSetPostprocessStepFn", flag);
  if (options_.steps == 0) {
    if ((flag = ERKStepWFtolerances(mem, &Callbacks::base_weights)) != ARK_SUCCESS)
      return fail("ERKStepWFtolerances", flag);
  } else if ((flag = ERKStepWFtolerances(mem, &zero_weights)) != ARK_SUCCESS) {
    return fail("ERKStepWFtolerances", flag);
  }
  // Priming: one step of ẏ = 0 with the dense output at degree 4, so that ARKODE sets up (and
  // allocates) the stage vectors and the interpolant's now, not within a counted call.
  OdeSystem* const caller = ode_;
  ode_ = nullptr;
  double t_primed = 0.0;
  if ((flag = ERKStepSetInterpolantDegree(mem, 4)) != ARK_SUCCESS)
    return fail("ERKStepSetInterpolantDegree", flag);
  if ((flag = ERKStepSetStopTime(mem, 1.0)) != ARK_SUCCESS) return fail("ERKStepSetStopTime", flag);
  if (options_.steps > 0 && (flag = ERKStepSetFixedStep(mem, 1.0)) != ARK_SUCCESS)
    return fail("ERKStepSetFixedStep", flag);
  flag = ERKStepEvolve(mem, 1.0, in->y.get(), &t_primed, ARK_ONE_STEP);
  ode_ = caller;
  if (flag < 0) return fail("ERKStepEvolve (priming)", flag);
  if (instances.size() >= kMaxInstances) instances.erase(instances.begin());  // least recent
  instances.push_back(std::move(in));
  return instances.back().get();
}

IntegrationResult Arkode::integrate(OdeSystem& ode, std::span<const double> t_out, VecOut y,
                                    OdeObserver* observer) {
  IntegrationResult result;
  result.t_reached = t_out.empty() ? 0.0 : t_out.front();
  const int n = ode.dimension();
  if (!invalid_.empty()) {
    result.status = IntegrationStatus::kStepFailed;
    result.message = "arkode: invalid options: " + invalid_;
    return result;
  }
  std::string size_error;
  if (y.size() != n || n < 1) {
    std::ostringstream msg;
    msg << "arkode: state of size " << y.size() << " for a system of dimension " << n;
    size_error = msg.str();
  }
  if (std::optional<IntegrationResult> rejected =
          sundials::reject_call("arkode", t_out, size_error, y)) {
    return std::move(*rejected);
  }

  ode_ = &ode;
  rhs_calls_ = 0;
  rhs_failed_ = false;
  non_finite_ = false;
  last_error_.clear();
  if (ydot_.size() < n) ydot_.resize(n);  // grows only: alternating sizes do not reallocate
  const auto failed = [&](IntegrationStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.rhs_evaluations = rhs_calls_;
    ode_ = nullptr;
    return result;
  };
  std::string setup_error;
  Instance* in = prepare(n, setup_error);
  if (in == nullptr) return failed(IntegrationStatus::kStepFailed, setup_error);

  void* mem = in->mem.get();
  const double t0 = t_out.front(), t1 = t_out.back();
  auto state = view(in->y.get());
  state = y;
  const auto setup_failed = [&](const char* what, int flag) {
    return failed(IntegrationStatus::kStepFailed,
                  sundials::setup_failure("ARKODE", what, flag_name(flag), last_error_));
  };
  int flag = ERKStepReInit(mem, &Callbacks::rhs, t0, in->y.get());
  if (flag != ARK_SUCCESS) return setup_failed("ERKStepReInit", flag);
  if (options_.steps > 0 &&
      (flag = ERKStepSetFixedStep(mem, (t1 - t0) / options_.steps)) != ARK_SUCCESS)
    return setup_failed("ERKStepSetFixedStep", flag);
  if ((flag = ERKStepSetStopTime(mem, t1)) != ARK_SUCCESS)
    return setup_failed("ERKStepSetStopTime", flag);
  // The dense output's degree (ARKODE takes at most q − 1): 4 for an observer, a Hermite
  // quartic through y and F at the step's ends and one F inside; degree 5 costs three more F
  // per output and is no more accurate (both O(h^5), measured: ARKODE 6.4 estimates its inner
  // derivatives from the lower degrees). Without an observer cubic, which evaluates no F:
  // ARKODE interpolates even at the stop time, where every degree gives the state itself.
  if ((flag = ERKStepSetInterpolantDegree(mem, observer != nullptr ? 4 : 3)) != ARK_SUCCESS)
    return setup_failed("ERKStepSetInterpolantDegree", flag);

  const auto counters = [&]() {
    long value = 0;
    result.steps = ERKStepGetNumSteps(mem, &value) == ARK_SUCCESS ? value : 0;
    result.error_test_failures = ERKStepGetNumErrTestFails(mem, &value) == ARK_SUCCESS ? value : 0;
  };
  // Reports the state `at` of output `index` with F there, evaluated for the observer.
  auto ydot = ydot_.head(n);
  const auto report = [&](size_t index, double t, VecIn at) {
    return sundials::report_output(ode, *observer, static_cast<int>(index), t, at, ydot, rhs_calls_,
                                   result);
  };
  // A failure of F seen by the callback, or ARKODE's flag, as a status and message: in the step
  // from t (interpolating = false) or in the dense output at output t.
  const auto step_failed = [&](int arkode_flag, double t, bool interpolating) {
    std::ostringstream text;
    IntegrationStatus status = IntegrationStatus::kStepFailed;
    if (non_finite_) {
      status = IntegrationStatus::kNonFinite;
      text << "state or right-hand side became non-finite at t = " << non_finite_t_ << "; ";
    } else if (rhs_failed_ || is_rhs_failure(arkode_flag)) {
      status = IntegrationStatus::kRhsFailed;
      if (rhs_failed_) {
        text << "right-hand side failed (code " << rhs_code_ << ") at t = " << rhs_failed_t_
             << "; ";
      }
    }
    text << (interpolating ? "in ARKODE's dense output at output t = "
                           : "ARKODE failed in the step from t = ")
         << t;
    // ARKODE ignores a failure of F in its dense output (degrees 4 and 5 evaluate F): no flag.
    if (arkode_flag < 0) {
      text << ": " << flag_name(arkode_flag);
      if (!last_error_.empty()) text << " (" << last_error_ << ")";
    }
    counters();
    return failed(status, text.str());
  };

  size_t next = 0;
  if (observer != nullptr) {
    for (; next < t_out.size() && t_out[next] <= t0; ++next) {
      if (!report(next, t_out[next], y)) return failed(result.status, result.message);
    }
  }
  // One step per ERKStepEvolve (ARK_ONE_STEP): the steps are those ARK_NORMAL takes, the outputs
  // in each step come from ARKODE's dense output (ERKStepGetDky; an output at the step's end is
  // the state itself), and the time of the state ARKODE leaves on a failure, the last step's
  // end, is known.
  const long step_limit = options_.steps > 0 ? 2L * options_.steps + 2 : options_.max_steps;
  auto dense = view(in->dense.get());
  double t_reached = t0;
  long taken = 0;
  for (bool at_end = false; !at_end;) {
    if (taken >= step_limit) {
      std::ostringstream text;
      // ARKODE's own limit counts the steps of one ERKStepEvolve, here always one.
      text << flag_name(ARK_TOO_MUCH_WORK) << " at t = " << t_reached << ", short of t = " << t1
           << ": ";
      if (options_.steps > 0) {
        text << "more than 2 steps + 2 = " << step_limit << " steps";
      } else {
        text << "max_steps " << options_.max_steps << " reached";
      }
      counters();
      return failed(IntegrationStatus::kStepFailed, text.str());
    }
    double t_step = t_reached;
    flag = ERKStepEvolve(mem, t1, in->y.get(), &t_step, ARK_ONE_STEP);
    if (flag < 0) {
      // ARKODE leaves the last step's state, at t_reached, in y.
      if (state.allFinite()) y = state;
      return step_failed(flag, t_reached, false);
    }
    if (rhs_failed_ || non_finite_) return step_failed(flag, t_step, true);  // at the stop time
    ++taken;
    if (!state.allFinite()) {  // y keeps the last finite state
      std::ostringstream text;
      text << "state became non-finite at t = " << t_step;
      counters();
      return failed(IntegrationStatus::kNonFinite, text.str());
    }
    y = state;
    t_reached = t_step;
    result.t_reached = t_reached;
    at_end = flag == ARK_TSTOP_RETURN || t_reached >= t1;
    for (; observer != nullptr && next < t_out.size() && t_out[next] <= t_reached; ++next) {
      const double tout = t_out[next];
      const bool interpolated = tout < t_reached;
      if (interpolated) {
        if ((flag = ERKStepGetDky(mem, tout, 0, in->dense.get())) != ARK_SUCCESS)
          return step_failed(flag, tout, true);
        if (rhs_failed_ || non_finite_) return step_failed(ARK_SUCCESS, tout, true);
      }
      if (!(interpolated ? report(next, tout, dense) : report(next, tout, y))) {
        counters();
        return failed(result.status, result.message);
      }
    }
  }

  counters();
  result.rhs_evaluations = rhs_calls_;
  result.t_reached = t_reached;
  ode_ = nullptr;
  return result;
}

}  // namespace geo
