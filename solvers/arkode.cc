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

std::optional<OptionError> ArkodeOptions::Check() const {
  const ArkodeTable* t = find_arkode_table(table);
  if (t == nullptr) {
    std::vector<std::string> names;
    for (const ArkodeTable& entry : arkode_tables()) names.push_back(entry.name);
    return option_error("table", "unknown value \"", table,
                        "\" (no explicit table of the installed ARKODE is called so); expected ",
                        join_alternatives(names));
  }
  if (steps < 0)
    return option_error("steps", "expected a positive integer (fixed steps) or 0 (adaptive), got ",
                        steps);
  if (steps > 0) return std::nullopt;  // rtol, atol and max_steps are not used
  if (t->embedding_order == 0)
    return option_error("table", table,
                        " has no embedded method to estimate the error: adaptive stepping needs "
                        "one; give steps");
  if (!(rtol > 0.0 && rtol < 1.0))
    return option_error("rtol", "expected a number in (0, 1), got ", rtol);
  if (!(atol > 0.0 && std::isfinite(atol)))
    return option_error("atol", "expected a positive number, got ", atol);
  if (max_steps < 1)
    return option_error("max_steps", "expected a positive integer, got ", max_steps);
  return std::nullopt;
}

bool ArkodeOptions::IsValid(std::string* error) const { return is_valid(Check(), error); }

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
    : options_(options), table_(find_arkode_table(options.table)), invalid_(options.Check()) {}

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
        throw_if(option_error(adaptive, "only for adaptive stepping, which steps > 0 turns off; ",
                              "give steps or ", adaptive, ", not both"),
                 params);
      }
    }
  } else {
    o.rtol = params.bounded("rtol", o.rtol, kMinTol, kMaxTol);
    o.atol = params.bounded("atol", o.atol, kMinTol, kMaxTol);
    o.max_steps = params.integer("max_steps", static_cast<int>(o.max_steps), 1, 10000000);
  }
  throw_if(o.Check(), params);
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

/// One integrate() call, in the steps of Ceres' minimizer loop: start(), then
/// step_and_check_if_can_continue() until it returns false, then finish(). A step that ends the
/// call sets the status and the message (fail()) and returns false, as does the step that
/// reaches t1, which collects ARKODE's counters (reach_end()).
///
/// One step per ERKStepEvolve (ARK_ONE_STEP): the steps are those ARK_NORMAL takes, the outputs
/// in each step come from ARKODE's dense output (ERKStepGetDky; an output at the step's end is
/// the state itself), and the time of the state ARKODE leaves on a failure, the last step's
/// end, is known.
class Arkode::Run {
 public:
  Run(Arkode& arkode, OdeSystem& ode, std::span<const double> t_out, VecOut y,
      OdeObserver* observer)
      : arkode_(arkode),
        ode_(ode),
        t_out_(t_out),
        y_(y),
        observer_(observer),
        n_(ode.dimension()),
        step_limit_(arkode.options_.steps > 0 ? 2L * arkode.options_.steps + 2
                                              : arkode.options_.max_steps) {
    result_.t_reached = t_out.empty() ? 0.0 : t_out.front();
  }

  /// Checks the options and the arguments, makes the ERKStep instance of this dimension,
  /// re-initialises it at y(t0) and reports the outputs at t0.
  bool start() {
    if (arkode_.invalid_) {
      result_.status = IntegrationStatus::kStepFailed;
      result_.message = "arkode: invalid options: " + arkode_.invalid_->text();
      return false;
    }
    if (!accept_call()) return false;
    arkode_.ode_ = &ode_;
    arkode_.rhs_calls_ = 0;
    arkode_.rhs_failed_ = false;
    arkode_.non_finite_ = false;
    arkode_.last_error_.clear();
    if (arkode_.ydot_.size() < n_) {  // grows only: alternating sizes do not reallocate
      arkode_.ydot_.resize(n_);
    }
    std::string setup_error;
    in_ = arkode_.prepare(n_, setup_error);
    if (in_ == nullptr) return fail(IntegrationStatus::kStepFailed, setup_error);
    mem_ = in_->mem.get();
    t0_ = t_out_.front();
    t1_ = t_out_.back();
    t_reached_ = t0_;
    if (!reinitialize()) return false;
    if (observer_ != nullptr) {
      for (; next_ < t_out_.size() && t_out_[next_] <= t0_; ++next_) {
        if (!record_output(next_, t_out_[next_], y_)) return false;
      }
    }
    return true;
  }

  /// One step of ARKODE with the outputs it covers; false when it failed or reached t1.
  bool step_and_check_if_can_continue() {
    if (!within_step_limit() || !take_step() || !record_outputs()) return false;
    if (!at_end_) return true;
    reach_end();
    return false;
  }

  IntegrationResult finish() { return std::move(result_); }

 private:
  /// The result of a call that cannot start (sundials::reject_call) into result_; false then.
  bool accept_call() {
    std::string size_error;
    if (y_.size() != n_ || n_ < 1) {
      std::ostringstream msg;
      msg << "arkode: state of size " << y_.size() << " for a system of dimension " << n_;
      size_error = msg.str();
    }
    if (std::optional<IntegrationResult> rejected =
            sundials::reject_call("arkode", t_out_, size_error, y_)) {
      result_ = std::move(*rejected);
      return false;
    }
    return true;
  }

  /// ERKStep re-initialised at (t0, y), with the fixed step if any, to stop at t1, and the
  /// dense output's degree.
  bool reinitialize() {
    const ArkodeOptions& options = arkode_.options_;
    view(in_->y.get()) = y_;
    int flag = ERKStepReInit(mem_, &Callbacks::rhs, t0_, in_->y.get());
    if (flag != ARK_SUCCESS) return setup_failed("ERKStepReInit", flag);
    if (options.steps > 0 &&
        (flag = ERKStepSetFixedStep(mem_, (t1_ - t0_) / options.steps)) != ARK_SUCCESS)
      return setup_failed("ERKStepSetFixedStep", flag);
    if ((flag = ERKStepSetStopTime(mem_, t1_)) != ARK_SUCCESS)
      return setup_failed("ERKStepSetStopTime", flag);
    // The dense output's degree (ARKODE takes at most q − 1): 4 for an observer, a Hermite
    // quartic through y and F at the step's ends and one F inside; degree 5 costs three more F
    // per output and is no more accurate (both O(h^5), measured: ARKODE 6.4 estimates its inner
    // derivatives from the lower degrees). Without an observer cubic, which evaluates no F:
    // ARKODE interpolates even at the stop time, where every degree gives the state itself.
    if ((flag = ERKStepSetInterpolantDegree(mem_, observer_ != nullptr ? 4 : 3)) != ARK_SUCCESS)
      return setup_failed("ERKStepSetInterpolantDegree", flag);
    return true;
  }

  /// False, with ARK_TOO_MUCH_WORK, when the steps of this call are used up: max_steps when
  /// adaptive, 2 steps + 2 when fixed. ARKODE's own limit counts the steps of one
  /// ERKStepEvolve, here always one.
  bool within_step_limit() {
    if (taken_ < step_limit_) return true;
    std::ostringstream text;
    text << flag_name(ARK_TOO_MUCH_WORK) << " at t = " << t_reached_ << ", short of t = " << t1_
         << ": ";
    if (arkode_.options_.steps > 0) {
      text << "more than 2 steps + 2 = " << step_limit_ << " steps";
    } else {
      text << "max_steps " << arkode_.options_.max_steps << " reached";
    }
    count_steps();
    return fail(IntegrationStatus::kStepFailed, text.str());
  }

  /// One ERKStepEvolve, and y its step's end.
  bool take_step() {
    auto state = view(in_->y.get());
    double t_step = t_reached_;
    const int flag = ERKStepEvolve(mem_, t1_, in_->y.get(), &t_step, ARK_ONE_STEP);
    if (flag < 0) {
      // ARKODE leaves the last step's state, at t_reached, in y.
      if (state.allFinite()) y_ = state;
      return integration_failed(flag, t_reached_, false);
    }
    if (arkode_.rhs_failed_ || arkode_.non_finite_) {
      return integration_failed(flag, t_step, true);  // at the stop time
    }
    ++taken_;
    if (!state.allFinite()) {  // y keeps the last finite state
      std::ostringstream text;
      text << "state became non-finite at t = " << t_step;
      count_steps();
      return fail(IntegrationStatus::kNonFinite, text.str());
    }
    y_ = state;
    t_reached_ = t_step;
    result_.t_reached = t_reached_;
    at_end_ = flag == ARK_TSTOP_RETURN || t_reached_ >= t1_;
    return true;
  }

  /// The outputs up to the step's end: ARKODE's dense output inside the step, y at its end.
  bool record_outputs() {
    if (observer_ == nullptr) return true;
    auto dense = view(in_->dense.get());
    for (; next_ < t_out_.size() && t_out_[next_] <= t_reached_; ++next_) {
      const double tout = t_out_[next_];
      const bool interpolated = tout < t_reached_;
      if (interpolated) {
        const int flag = ERKStepGetDky(mem_, tout, 0, in_->dense.get());
        if (flag != ARK_SUCCESS) return integration_failed(flag, tout, true);
        if (arkode_.rhs_failed_ || arkode_.non_finite_)
          return integration_failed(ARK_SUCCESS, tout, true);
      }
      if (!(interpolated ? record_output(next_, tout, dense) : record_output(next_, tout, y_))) {
        count_steps();
        return false;
      }
    }
    return true;
  }

  /// Output `index`: the state `at` with F there, evaluated for the observer.
  bool record_output(size_t index, double t, VecIn at) {
    auto ydot = arkode_.ydot_.head(n_);
    if (sundials::report_output(ode_, *observer_, static_cast<int>(index), t, at, ydot,
                                arkode_.rhs_calls_, result_)) {
      return true;
    }
    return stop();
  }

  /// A failure of F seen by the callback, or ARKODE's flag, as a status and message: in the
  /// step from t (interpolating = false) or in the dense output at output t.
  bool integration_failed(int flag, double t, bool interpolating) {
    std::ostringstream text;
    IntegrationStatus status = IntegrationStatus::kStepFailed;
    if (arkode_.non_finite_) {
      status = IntegrationStatus::kNonFinite;
      text << "state or right-hand side became non-finite at t = " << arkode_.non_finite_t_ << "; ";
    } else if (arkode_.rhs_failed_ || is_rhs_failure(flag)) {
      status = IntegrationStatus::kRhsFailed;
      if (arkode_.rhs_failed_) {
        text << "right-hand side failed (code " << arkode_.rhs_code_
             << ") at t = " << arkode_.rhs_failed_t_ << "; ";
      }
    }
    text << (interpolating ? "in ARKODE's dense output at output t = "
                           : "ARKODE failed in the step from t = ")
         << t;
    // ARKODE ignores a failure of F in its dense output (degrees 4 and 5 evaluate F): no flag.
    if (flag < 0) {
      text << ": " << flag_name(flag);
      if (!arkode_.last_error_.empty()) text << " (" << arkode_.last_error_ << ")";
    }
    count_steps();
    return fail(status, text.str());
  }

  /// The last step taken and its outputs reported: ARKODE's counters, the evaluations and t1
  /// into the result.
  void reach_end() {
    count_steps();
    result_.t_reached = t_reached_;
    stop();
  }

  /// ARKODE's steps and error test failures into the result (0 where a getter fails).
  void count_steps() {
    long value = 0;
    result_.steps = ERKStepGetNumSteps(mem_, &value) == ARK_SUCCESS ? value : 0;
    result_.error_test_failures =
        ERKStepGetNumErrTestFails(mem_, &value) == ARK_SUCCESS ? value : 0;
  }

  /// A checked SUNDIALS call that returned `flag`.
  bool setup_failed(const char* what, int flag) {
    return fail(IntegrationStatus::kStepFailed,
                sundials::setup_failure("ARKODE", what, flag_name(flag), arkode_.last_error_));
  }

  bool fail(IntegrationStatus status, std::string message) {
    result_.status = status;
    result_.message = std::move(message);
    return stop();
  }

  /// Ends the call (the status is set): its evaluations counted, the system released; false.
  bool stop() {
    result_.rhs_evaluations = arkode_.rhs_calls_;
    arkode_.ode_ = nullptr;
    return false;
  }

  Arkode& arkode_;
  OdeSystem& ode_;
  const std::span<const double> t_out_;
  VecOut y_;  // the state at the last step's end
  OdeObserver* const observer_;
  const int n_;
  const long step_limit_;  // steps per call at most
  IntegrationResult result_;

  Instance* in_ = nullptr;
  void* mem_ = nullptr;  // in_'s ERKStep memory
  double t0_ = 0.0, t1_ = 0.0;
  double t_reached_ = 0.0;  // the last step's end
  long taken_ = 0;          // steps taken in this call
  bool at_end_ = false;     // the last step reached t1
  size_t next_ = 0;         // the first output not yet reported
};

IntegrationResult Arkode::integrate(OdeSystem& ode, std::span<const double> t_out, VecOut y,
                                    OdeObserver* observer) {
  Run run(*this, ode, t_out, y, observer);
  if (run.start()) {
    while (run.step_and_check_if_can_continue()) {
    }
  }
  return run.finish();
}

}  // namespace geo
