#include "solvers/cvode.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "solvers/sundials_support.h"

namespace geo {

namespace {

using sundials::view;

// Owners of the CVODES objects (sundials_support.h has the context's and a vector's): each is
// released exactly once, whatever path leaves.
struct VectorArrayFree {
  int count = 0;
  void operator()(N_Vector* vs) const { N_VDestroyVectorArray(vs, count); }
};
struct MatrixFree {
  void operator()(SUNMatrix A) const { SUNMatDestroy(A); }
};
struct LinearSolverFree {
  void operator()(SUNLinearSolver ls) const { SUNLinSolFree(ls); }
};
struct MemoryFree {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

/// The name of a CVODE return flag ("CV_TOO_MUCH_WORK"); CVODE allocates it for the caller.
std::string flag_name(int flag) {
  return sundials::take_flag_name(CVodeGetReturnFlagName(flag), "CV_UNKNOWN");
}

bool is_rhs_failure(int flag) {
  switch (flag) {
    case CV_RHSFUNC_FAIL:
    case CV_FIRST_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR:
    case CV_SRHSFUNC_FAIL:
    case CV_FIRST_SRHSFUNC_ERR:
    case CV_REPTD_SRHSFUNC_ERR:
    case CV_UNREC_SRHSFUNC_ERR:
      return true;
    default:
      return false;
  }
}

/// The corrector of the sensitivities. Staggered: the state's Newton iteration converges
/// first, without touching the sensitivities, and only then is the (linear) sensitivity system
/// solved with the same iteration matrix; the simultaneous corrector would evaluate the
/// sensitivity right-hand side (a full variational rhs()) in every iteration of the state's.
constexpr int kCorrector = CV_STAGGERED;

}  // namespace

struct Cvode::Instance {
  int m = 0;  // base dimension
  int k = 0;  // sensitivities
  // Declared in the order of construction, so destruction runs in the reverse.
  sundials::ContextPtr ctx;
  sundials::VectorPtr x;
  std::unique_ptr<N_Vector, VectorArrayFree> s;
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixFree> A;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverFree> ls;
  std::unique_ptr<void, MemoryFree> mem;
};

/// The SUNDIALS callbacks; user_data is the Cvode integrator.
struct Cvode::Callbacks {
  /// A non-finite derivative (or state) is reported as recoverable: a smaller step may avoid
  /// the overflow, and CVODE gives up with a named flag when it does not.
  static int reject_non_finite(Cvode& self, double t) {
    return sundials::reject_non_finite(self.non_finite_, self.non_finite_t_, t);
  }

  static int rhs(double t, N_Vector x, N_Vector xdot, void* user_data) {
    Cvode& self = *static_cast<Cvode*>(user_data);
    const auto xv = view(x);
    auto fv = view(xdot);
    if (!xv.allFinite()) return reject_non_finite(self, t);
    ++self.rhs_calls_;
    const int code = self.ode_->base_rhs(t, xv, fv);
    if (code != 0) return code;
    return fv.allFinite() ? 0 : reject_non_finite(self, t);
  }

  /// All k sensitivity derivatives in one call of the system's rhs() on y = (x, s_1..s_k).
  static int sensitivity_rhs(int k, double t, N_Vector x, N_Vector /*xdot*/, N_Vector* s,
                             N_Vector* sdot, void* user_data, N_Vector /*tmp1*/,
                             N_Vector /*tmp2*/) {
    Cvode& self = *static_cast<Cvode*>(user_data);
    const Eigen::Index m = N_VGetLength(x), n = (k + 1) * m;
    auto y = self.y_full_.head(n);
    auto ydot = self.ydot_full_.head(n);
    y.head(m) = view(x);
    for (int i = 0; i < k; ++i) y.segment((i + 1) * m, m) = view(s[i]);
    if (!y.allFinite()) return reject_non_finite(self, t);
    ++self.rhs_calls_;
    const int code = self.ode_->rhs(t, y, ydot);
    if (code != 0) return code;
    for (int i = 0; i < k; ++i) {
      auto si = view(sdot[i]);
      si = ydot.segment((i + 1) * m, m);
      if (!si.allFinite()) return reject_non_finite(self, t);
    }
    return 0;
  }

  static int jacobian(double t, N_Vector x, N_Vector /*fx*/, SUNMatrix J, void* user_data,
                      N_Vector /*tmp1*/, N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
    Cvode& self = *static_cast<Cvode*>(user_data);
    const auto xv = view(x);
    if (!xv.allFinite()) return reject_non_finite(self, t);
    Eigen::Map<Eigen::MatrixXd> jac(SUNDenseMatrix_Data(J), xv.size(), xv.size());
    const int code = self.ode_->base_jacobian(t, xv, jac);
    if (code != 0) return code;
    return jac.allFinite() ? 0 : reject_non_finite(self, t);
  }

#if SUNDIALS_VERSION_MAJOR >= 7
  /// SUNDIALS 7: the context's error handler (SUNErrHandlerFn), which names no module.
  static void error(int /*line*/, const char* function, const char* /*file*/, const char* msg,
                    SUNErrCode /*code*/, void* user_data, SUNContext /*ctx*/) {
    Cvode& self = *static_cast<Cvode*>(user_data);
    sundials::record_error(self.last_error_, "CVODES", nullptr, function, msg);
  }
#else
  static void error(int /*code*/, const char* module, const char* function, char* msg,
                    void* user_data) {
    Cvode& self = *static_cast<Cvode*>(user_data);
    sundials::record_error(self.last_error_, "CVODES", module, function, msg);
  }
#endif
};

std::optional<OptionError> CvodeOptions::Check() const {
  if (!(rtol > 0.0 && rtol < 1.0))
    return option_error("rtol", "expected a number in (0, 1), got ", rtol);
  if (!(atol > 0.0 && std::isfinite(atol)))
    return option_error("atol", "expected a positive number, got ", atol);
  if (max_steps < 1)
    return option_error("max_steps", "expected a positive integer, got ", max_steps);
  if (!(max_step >= 0.0 && std::isfinite(max_step)))
    return option_error("max_step", "expected a non-negative number (0 for no limit), got ",
                        max_step);
  return std::nullopt;
}

bool CvodeOptions::IsValid(std::string* error) const { return is_valid(Check(), error); }

Cvode::Cvode(const CvodeOptions& options) : options_(options) {}

Cvode::~Cvode() = default;

std::unique_ptr<Integrator> Cvode::from_params(Params& params) {
  CvodeOptions o;
  o.method = params.choice("method", {"adams", "bdf"}, "adams") == "adams"
                 ? CvodeOptions::Method::kAdams
                 : CvodeOptions::Method::kBdf;
  // Tolerances in [kMinTol, kMaxTol], max_steps at most 10⁷ per integration (README "Bounds";
  // rk4.cc says why).
  o.rtol = params.bounded("rtol", o.rtol, kMinTol, kMaxTol);
  o.atol = params.bounded("atol", o.atol, kMinTol, kMaxTol);
  o.max_steps = params.integer("max_steps", static_cast<int>(o.max_steps), 1, 10000000);
  o.max_step = params.number("max_step", o.max_step);
  throw_if(o.Check(), params);
  return std::make_unique<Cvode>(o);
}

bool Cvode::prepare(int m, int k, std::string& message) {
  if (instance_ && instance_->m == m && instance_->k == k) return true;
  // A plain system of the same base dimension reuses an instance with sensitivities.
  if (instance_ && instance_->m == m && k == 0) return true;
  instance_.reset();
  auto fail = [&](const char* what, int flag = 0) {
    message = sundials::setup_failure("CVODE", what, flag != 0 ? flag_name(flag) : "", last_error_);
    return false;
  };
  auto in = std::make_unique<Instance>();
  in->m = m;
  in->k = k;
  SUNContext ctx = nullptr;
  if (sundials::create_context(&ctx) != 0 || ctx == nullptr) return fail("SUNContext_Create");
  in->ctx.reset(ctx);
#if SUNDIALS_VERSION_MAJOR >= 7
  if (sundials::route_errors(ctx, &Callbacks::error, this) != 0)
    return fail("SUNContext_PushErrHandler");
#endif
  in->x.reset(N_VNew_Serial(m, ctx));
  if (!in->x) return fail("N_VNew_Serial");
  // Fused vector operations: CVODES combines many short vectors (Nordsieck history, the k
  // sensitivities) per step, and without these each combination is a loop of single calls.
  if (N_VEnableFusedOps_Serial(in->x.get(), SUNTRUE) != 0) return fail("N_VEnableFusedOps_Serial");
  N_VConst(0.0, in->x.get());
  in->A.reset(SUNDenseMatrix(m, m, ctx));
  if (!in->A) return fail("SUNDenseMatrix");
  in->ls.reset(SUNLinSol_Dense(in->x.get(), in->A.get(), ctx));
  if (!in->ls) return fail("SUNLinSol_Dense");
  in->mem.reset(
      CVodeCreate(options_.method == CvodeOptions::Method::kAdams ? CV_ADAMS : CV_BDF, ctx));
  if (!in->mem) return fail("CVodeCreate");
  void* mem = in->mem.get();
  int flag = CV_SUCCESS;
#if SUNDIALS_VERSION_MAJOR < 7
  if ((flag = CVodeSetErrHandlerFn(mem, &Callbacks::error, this)) != CV_SUCCESS)
    return fail("CVodeSetErrHandlerFn", flag);
#endif
  if ((flag = CVodeSetUserData(mem, this)) != CV_SUCCESS) return fail("CVodeSetUserData", flag);
  if ((flag = CVodeInit(mem, &Callbacks::rhs, 0.0, in->x.get())) != CV_SUCCESS)
    return fail("CVodeInit", flag);
  if ((flag = CVodeSStolerances(mem, options_.rtol, options_.atol)) != CV_SUCCESS)
    return fail("CVodeSStolerances", flag);
  if ((flag = CVodeSetLinearSolver(mem, in->ls.get(), in->A.get())) != CV_SUCCESS)
    return fail("CVodeSetLinearSolver", flag);
  if ((flag = CVodeSetMaxNumSteps(mem, options_.max_steps)) != CV_SUCCESS)
    return fail("CVodeSetMaxNumSteps", flag);
  if ((flag = CVodeSetMaxStep(mem, options_.max_step)) != CV_SUCCESS)
    return fail("CVodeSetMaxStep", flag);
  if (k > 0) {
    in->s = std::unique_ptr<N_Vector, VectorArrayFree>(N_VCloneVectorArray(k, in->x.get()),
                                                       VectorArrayFree{k});
    if (!in->s) return fail("N_VCloneVectorArray");
    for (int i = 0; i < k; ++i) N_VConst(0.0, in->s.get()[i]);
    if ((flag = CVodeSensInit(mem, k, kCorrector, &Callbacks::sensitivity_rhs, in->s.get())) !=
        CV_SUCCESS)
      return fail("CVodeSensInit", flag);
    if ((flag = CVodeSensEEtolerances(mem)) != CV_SUCCESS)
      return fail("CVodeSensEEtolerances", flag);
    if ((flag = CVodeSetSensErrCon(mem, SUNTRUE)) != CV_SUCCESS)
      return fail("CVodeSetSensErrCon", flag);
  }
  instance_ = std::move(in);
  return true;
}

bool Cvode::collect_counters(int k, IntegrationResult& result, std::string& message) {
  void* mem = instance_->mem.get();
  bool ok = true;
  const auto get = [&](int (*getter)(void*, long*), const char* what) {
    long value = 0;
    const int flag = getter(mem, &value);
    if (flag == CV_SUCCESS) return value;
    if (ok) message = std::string(what) + " returned " + flag_name(flag);
    ok = false;
    return 0L;
  };
  result.steps = get(&CVodeGetNumSteps, "CVodeGetNumSteps");
  result.jacobian_evaluations = get(&CVodeGetNumJacEvals, "CVodeGetNumJacEvals");
  result.error_test_failures = get(&CVodeGetNumErrTestFails, "CVodeGetNumErrTestFails");
  result.nonlinear_solver_failures =
      get(&CVodeGetNumNonlinSolvConvFails, "CVodeGetNumNonlinSolvConvFails");
  if (k > 0) {
    result.error_test_failures += get(&CVodeGetSensNumErrTestFails, "CVodeGetSensNumErrTestFails");
    result.nonlinear_solver_failures +=
        get(&CVodeGetSensNumNonlinSolvConvFails, "CVodeGetSensNumNonlinSolvConvFails");
  }
  return ok;
}

/// One integrate() call, in the steps of Ceres' minimizer loop: start(), then
/// step_and_check_if_can_continue() until it returns false, then finish(). A step that ends the
/// call sets the status and the message (fail()) and returns false, as does the last output,
/// which collects CVODE's counters (reach_end()).
class Cvode::Run {
 public:
  Run(Cvode& cvode, OdeSystem& ode, std::span<const double> t_out, VecOut y, OdeObserver* observer)
      : cvode_(cvode),
        ode_(ode),
        t_out_(t_out),
        y_(y),
        observer_(observer),
        n_(ode.dimension()),
        k_(ode.sensitivity_count()),
        m_(ode.base_dimension()) {
    result_.t_reached = t_out.empty() ? 0.0 : t_out.front();
  }

  /// Checks the arguments, makes the CVODE instance fit, re-initialises it at y(t0) and reports
  /// the outputs at t0.
  bool start() {
    if (!accept_call()) return false;
    cvode_.ode_ = &ode_;
    cvode_.rhs_calls_ = 0;
    cvode_.non_finite_ = false;
    cvode_.last_error_.clear();
    if (cvode_.y_full_.size() < n_) {  // grows only: alternating system sizes do not reallocate
      cvode_.y_full_.resize(n_);
      cvode_.ydot_full_.resize(n_);
    }
    std::string setup_error;
    if (!cvode_.prepare(m_, k_, setup_error))
      return fail(IntegrationStatus::kStepFailed, setup_error);
    in_ = cvode_.instance_.get();
    mem_ = in_->mem.get();
    t0_ = t_out_.front();
    t1_ = t_out_.back();
    t_reached_ = t0_;
    if (!reinitialize()) return false;
    if (observer_ == nullptr) {
      next_ = t_out_.size() - 1;  // no intermediate output: straight to the end
      return true;
    }
    for (; next_ < t_out_.size() && t_out_[next_] <= t0_; ++next_) {
      if (!record_output(next_, t_out_[next_])) return false;
    }
    return true;
  }

  /// Integrates to the next output time and reports the solution there; false when that failed
  /// or was the last output.
  bool step_and_check_if_can_continue() {
    const double tout = t_out_[next_];
    if (tout > t_reached_ && !advance_to(tout)) return false;
    if (observer_ != nullptr && !record_output(next_, tout)) return false;
    if (++next_ < t_out_.size()) return true;
    reach_end();
    return false;
  }

  IntegrationResult finish() { return std::move(result_); }

 private:
  /// The result of a call that cannot start (sundials::reject_call) into result_; false then.
  bool accept_call() {
    std::string size_error;
    if (y_.size() != n_ || m_ * (k_ + 1) != n_ || m_ < 1) {
      std::ostringstream msg;
      msg << "cvode: state of size " << y_.size() << " for a system of dimension " << n_ << " with "
          << k_ << " sensitivities";
      size_error = msg.str();
    }
    if (std::optional<IntegrationResult> rejected =
            sundials::reject_call("cvode", t_out_, size_error, y_)) {
      result_ = std::move(*rejected);
      return false;
    }
    return true;
  }

  /// CVODE (and the sensitivities, or their absence) re-initialised at (t0, y), to stop at t1,
  /// with the system's Jacobian when it has one.
  bool reinitialize() {
    view(in_->x.get()) = y_.head(m_);
    for (int i = 0; i < k_; ++i) view(in_->s.get()[i]) = y_.segment((i + 1) * m_, m_);
    int flag = CVodeReInit(mem_, t0_, in_->x.get());
    if (flag != CV_SUCCESS) return setup_failed("CVodeReInit", flag);
    if (k_ > 0) {
      if ((flag = CVodeSensReInit(mem_, kCorrector, in_->s.get())) != CV_SUCCESS)
        return setup_failed("CVodeSensReInit", flag);
    } else if (in_->k > 0) {
      if ((flag = CVodeSensToggleOff(mem_)) != CV_SUCCESS)
        return setup_failed("CVodeSensToggleOff", flag);
    }
    if ((flag = CVodeSetStopTime(mem_, t1_)) != CV_SUCCESS)
      return setup_failed("CVodeSetStopTime", flag);
    if ((flag = CVodeSetJacFn(mem_, ode_.has_jacobian() ? &Callbacks::jacobian : nullptr)) !=
        CV_SUCCESS)
      return setup_failed("CVodeSetJacFn", flag);
    return true;
  }

  /// CVODE's steps up to tout (interpolated there), then y = (x, s_1..s_k) at tout.
  bool advance_to(double tout) {
    int flag = CVode(mem_, tout, in_->x.get(), &t_reached_, CV_NORMAL);
    result_.t_reached = t_reached_;
    if (flag < 0) return integration_failed(flag);
    y_.head(m_) = view(in_->x.get());
    if (k_ > 0) {
      double t_sens = 0.0;
      if ((flag = CVodeGetSens(mem_, &t_sens, in_->s.get())) != CV_SUCCESS)
        return setup_failed("CVodeGetSens", flag);
      copy_sensitivities();
    }
    if (!y_.allFinite()) {
      std::ostringstream text;
      text << "state became non-finite at t = " << t_reached_;
      return fail(IntegrationStatus::kNonFinite, text.str());
    }
    return true;
  }

  /// CVODE's failure `flag` as a status and message naming it and the time reached; y the
  /// state reached (the last successful step), for callers that inspect it.
  bool integration_failed(int flag) {
    std::ostringstream text;
    IntegrationStatus status =
        is_rhs_failure(flag) ? IntegrationStatus::kRhsFailed : IntegrationStatus::kStepFailed;
    if (cvode_.non_finite_) {
      status = IntegrationStatus::kNonFinite;
      text << "state or right-hand side became non-finite at t = " << cvode_.non_finite_t_ << "; ";
    }
    text << "CVODE failed at t = " << t_reached_ << ": " << flag_name(flag);
    if (flag == CV_TOO_MUCH_WORK) {
      text << " (max_steps " << cvode_.options_.max_steps << " reached)";
    } else if (!cvode_.last_error_.empty()) {
      text << " (" << cvode_.last_error_ << ")";
    }
    y_.head(m_) = view(in_->x.get());
    if (k_ > 0 && CVodeGetSensDky(mem_, t_reached_, 0, in_->s.get()) == CV_SUCCESS) {
      copy_sensitivities();
    }
    std::string ignored;  // the failure itself is the message
    cvode_.collect_counters(k_, result_, ignored);
    return fail(status, text.str());
  }

  void copy_sensitivities() {
    for (int i = 0; i < k_; ++i) y_.segment((i + 1) * m_, m_) = view(in_->s.get()[i]);
  }

  /// Output `index` at t: y with ẏ from the system's rhs, to the observer.
  bool record_output(size_t index, double t) {
    auto ydot = cvode_.ydot_full_.head(n_);
    if (sundials::report_output(ode_, *observer_, static_cast<int>(index), t, y_, ydot,
                                cvode_.rhs_calls_, result_)) {
      return true;
    }
    return stop();
  }

  /// The last output reported: CVODE's counters, the evaluations and t1 into the result.
  void reach_end() {
    std::string unavailable;
    if (!cvode_.collect_counters(k_, result_, unavailable)) {
      fail(IntegrationStatus::kStepFailed, "CVODE statistics unavailable: " + unavailable);
      return;
    }
    result_.t_reached = t_reached_;
    stop();
  }

  /// A checked SUNDIALS call that returned `flag`.
  bool setup_failed(const char* what, int flag) {
    return fail(IntegrationStatus::kStepFailed,
                sundials::setup_failure("CVODE", what, flag_name(flag), cvode_.last_error_));
  }

  bool fail(IntegrationStatus status, std::string message) {
    result_.status = status;
    result_.message = std::move(message);
    return stop();
  }

  /// Ends the call (the status is set): its evaluations counted, the system released; false.
  bool stop() {
    result_.rhs_evaluations = cvode_.rhs_calls_;
    cvode_.ode_ = nullptr;
    return false;
  }

  Cvode& cvode_;
  OdeSystem& ode_;
  const std::span<const double> t_out_;
  VecOut y_;  // y = (x, s_1..s_k) at the last output
  OdeObserver* const observer_;
  const int n_, k_, m_;  // dimension, sensitivities, base dimension
  IntegrationResult result_;

  Instance* in_ = nullptr;
  void* mem_ = nullptr;  // in_'s CVODE memory
  double t0_ = 0.0, t1_ = 0.0;
  double t_reached_ = 0.0;  // CVODE's time
  size_t next_ = 0;         // the first output not yet reported
};

IntegrationResult Cvode::integrate(OdeSystem& ode, std::span<const double> t_out, VecOut y,
                                   OdeObserver* observer) {
  Run run(*this, ode, t_out, y, observer);
  if (run.start()) {
    while (run.step_and_check_if_can_continue()) {
    }
  }
  return run.finish();
}

}  // namespace geo
