#include "solvers/rk4.h"

#include <cmath>
#include <sstream>
#include <utility>

#include "core/hermite.h"

namespace geo {

namespace {

std::string at_time(const char* what, double t, int code = 0) {
  std::ostringstream msg;
  msg << what;
  if (code != 0) msg << " (code " << code << ")";
  msg << " at t = " << t;
  return msg.str();
}

}  // namespace

std::unique_ptr<Integrator> Rk4::from_params(Params& params) {
  // At most 10⁷ steps per integration (README "Bounds"): no memory grows with them, but beyond,
  // one integration of the variational system takes minutes and round-off outweighs the O(h⁴)
  // truncation error (h = 10⁻⁷ on t ∈ [0, 1]).
  return std::make_unique<Rk4>(params.integer("steps", 400, 1, 10000000));
}

/// One integrate() call, in the steps of Ceres' minimizer loop: start(), then
/// step_and_check_if_can_continue() until it returns false, then finish(). A step that ends the
/// integration early sets the status and the message (fail()) and returns false; the state y
/// then holds the last step's end, at result.t_reached.
class Rk4::Run {
 public:
  Run(Rk4& rk4, OdeSystem& ode, std::span<const double> t_out, VecOut y, OdeObserver* observer)
      : rk4_(rk4), ode_(ode), t_out_(t_out), y_(y), observer_(observer) {}

  /// Checks the arguments, sizes the workspace, evaluates F at t0 and reports the outputs there.
  bool start() {
    if (rk4_.steps_ < 1 || t_out_.size() < 2 || !(t_out_.back() > t_out_.front())) {
      return fail(IntegrationStatus::kStepFailed,
                  "rk4 needs steps >= 1 and at least two increasing output times");
    }
    n_ = ode_.dimension();
    if (rk4_.k1_.size() < n_) {  // grows only: alternating system sizes do not reallocate
      for (Eigen::VectorXd* v : {&rk4_.k1_, &rk4_.k2_, &rk4_.k3_, &rk4_.k4_, &rk4_.y_next_,
                                 &rk4_.f_next_, &rk4_.stage_, &rk4_.y_dense_, &rk4_.f_dense_}) {
        v->resize(n_);
      }
    }
    f_start_ = rk4_.k1_.data();
    f_end_ = rk4_.f_next_.data();
    t0_ = t_out_.front();
    t1_ = t_out_.back();
    h_ = (t1_ - t0_) / rk4_.steps_;
    match_ = 1e-10 * std::abs(h_);
    result_.t_reached = t0_;
    if (!evaluate(t0_, y_, View(f_start_, n_))) return false;
    if (observer_ != nullptr) {
      for (; next_out_ < t_out_.size() && t_out_[next_out_] <= t0_ + match_; ++next_out_) {
        observer_->at(static_cast<int>(next_out_), t_out_[next_out_], y_, View(f_start_, n_));
      }
    }
    return true;
  }

  /// One step, from t_s to t_{s+1}, with the outputs it covers; false when it failed or was the
  /// last.
  bool step_and_check_if_can_continue() {
    if (!take_step() || !record_outputs()) return false;
    advance();
    return step_ < rk4_.steps_;
  }

  IntegrationResult finish() { return std::move(result_); }

 private:
  using View = Eigen::Map<Eigen::VectorXd>;

  View work(Eigen::VectorXd& v) const { return View(v.data(), n_); }

  /// The four stages and y_{s+1}; then F(t_{s+1}, y_{s+1}), the next step's first stage, unless
  /// this is the last step and no output needs it.
  bool take_step() {
    t_ = t0_ + step_ * h_;
    t_next_ = (step_ + 1 == rk4_.steps_) ? t1_ : t0_ + (step_ + 1) * h_;
    const View k1(f_start_, n_), f_next(f_end_, n_);
    View k2 = work(rk4_.k2_), k3 = work(rk4_.k3_), k4 = work(rk4_.k4_), y_next = work(rk4_.y_next_),
         stage = work(rk4_.stage_);
    stage = y_ + (0.5 * h_) * k1;
    if (!evaluate(t_ + 0.5 * h_, stage, k2)) return false;
    stage = y_ + (0.5 * h_) * k2;
    if (!evaluate(t_ + 0.5 * h_, stage, k3)) return false;
    stage = y_ + h_ * k3;
    if (!evaluate(t_next_, stage, k4)) return false;
    y_next = y_ + (h_ / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    ++result_.steps;
    if (!y_next.allFinite()) {
      return fail(IntegrationStatus::kNonFinite, at_time("state became non-finite", t_next_));
    }
    const bool wants_output = observer_ != nullptr && next_out_ < t_out_.size();
    if (step_ + 1 < rk4_.steps_ || wants_output) return evaluate(t_next_, y_next, f_next);
    return true;
  }

  /// The outputs in (t_s, t_{s+1}] (within match_ of t_{s+1}: y_{s+1} itself); between the
  /// step's ends the cubic Hermite interpolant of (y, F) at both (core/hermite.h), with F
  /// evaluated there.
  bool record_outputs() {
    if (observer_ == nullptr) return true;
    const View k1(f_start_, n_), f_next(f_end_, n_);
    const View y_next = work(rk4_.y_next_);
    View y_dense = work(rk4_.y_dense_), f_dense = work(rk4_.f_dense_);
    for (; next_out_ < t_out_.size() && t_out_[next_out_] <= t_next_ + match_; ++next_out_) {
      const double tau = t_out_[next_out_];
      if (std::abs(tau - t_next_) <= match_) {
        observer_->at(static_cast<int>(next_out_), tau, y_next, f_next);
        continue;
      }
      y_dense = CubicHermite((tau - t_) / h_, h_).value(y_, k1, y_next, f_next);
      if (!evaluate(tau, y_dense, f_dense)) return false;
      observer_->at(static_cast<int>(next_out_), tau, y_dense, f_dense);
    }
    return true;
  }

  /// y_{s+1} becomes the current state, and its F the next step's first stage.
  void advance() {
    y_ = work(rk4_.y_next_);
    std::swap(f_start_, f_end_);
    result_.t_reached = t_next_;
    ++step_;
  }

  /// F(t, state) into f, every failure a status; true when the integration may go on. A stage
  /// state that overflowed is reported as such, never handed to the right-hand side.
  template <class State>
  bool evaluate(double t, const State& state, View f) {
    if (!state.allFinite()) {
      return fail(IntegrationStatus::kNonFinite, at_time("state became non-finite", t));
    }
    const int code = ode_.rhs(t, state, f);
    ++result_.rhs_evaluations;
    if (code != 0) {
      return fail(IntegrationStatus::kRhsFailed, at_time("right-hand side failed", t, code));
    }
    return true;
  }

  bool fail(IntegrationStatus status, std::string message) {
    result_.status = status;
    result_.message = std::move(message);
    return false;
  }

  Rk4& rk4_;
  OdeSystem& ode_;
  const std::span<const double> t_out_;
  VecOut y_;  // the current state: y(t_s)
  OdeObserver* const observer_;
  IntegrationResult result_;

  Eigen::Index n_ = 0;
  double t0_ = 0.0, t1_ = 0.0, h_ = 0.0;
  double match_ = 0.0;             // output times closer than this to a node use it
  int step_ = 0;                   // s: the steps taken
  double t_ = 0.0, t_next_ = 0.0;  // the step's ends, t_s and t_{s+1}
  // F at the current step's start and at its end (k1_ and f_next_), swapped after each step.
  double* f_start_ = nullptr;
  double* f_end_ = nullptr;
  size_t next_out_ = 0;  // the first output not yet reported
};

IntegrationResult Rk4::integrate(OdeSystem& ode, std::span<const double> t_out, VecOut y,
                                 OdeObserver* observer) {
  Run run(*this, ode, t_out, y, observer);
  if (run.start()) {
    while (run.step_and_check_if_can_continue()) {
    }
  }
  return run.finish();
}

}  // namespace geo
