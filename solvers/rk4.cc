#include "solvers/rk4.h"

#include <cmath>
#include <sstream>
#include <utility>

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

IntegrationResult Rk4::integrate(OdeSystem& ode, std::span<const double> t_out, VecOut y,
                                 OdeObserver* observer) {
  IntegrationResult result;
  if (steps_ < 1 || t_out.size() < 2 || !(t_out.back() > t_out.front())) {
    result.status = IntegrationStatus::kStepFailed;
    result.message = "rk4 needs steps >= 1 and at least two increasing output times";
    return result;
  }
  const Eigen::Index n = ode.dimension();
  if (k1_.size() < n) {  // grows only: alternating system sizes do not reallocate
    for (Eigen::VectorXd* v :
         {&k1_, &k2_, &k3_, &k4_, &y_next_, &f_next_, &stage_, &y_dense_, &f_dense_}) {
      v->resize(n);
    }
  }
  using View = Eigen::Map<Eigen::VectorXd>;
  View k2(k2_.data(), n), k3(k3_.data(), n), k4(k4_.data(), n), y_next(y_next_.data(), n),
      stage(stage_.data(), n), y_dense(y_dense_.data(), n), f_dense(f_dense_.data(), n);
  // F at the current step's start and at its end, swapped after each step.
  double* f_start = k1_.data();
  double* f_end = f_next_.data();
  const double t0 = t_out.front(), t1 = t_out.back();
  const double h = (t1 - t0) / steps_;
  const double match = 1e-10 * std::abs(h);  // output times closer than this to a node use it
  result.t_reached = t0;

  // Evaluates F and turns every failure into a status; true when the caller may go on. A stage
  // state that overflowed is reported as such, never handed to the right-hand side.
  auto eval = [&](double t, const auto& state, View f) {
    if (!state.allFinite()) {
      result.status = IntegrationStatus::kNonFinite;
      result.message = at_time("state became non-finite", t);
      return false;
    }
    const int code = ode.rhs(t, state, f);
    ++result.rhs_evaluations;
    if (code != 0) {
      result.status = IntegrationStatus::kRhsFailed;
      result.message = at_time("right-hand side failed", t, code);
      return false;
    }
    return true;
  };

  if (!eval(t0, y, View(f_start, n))) return result;
  size_t next_out = 0;
  if (observer != nullptr) {
    for (; next_out < t_out.size() && t_out[next_out] <= t0 + match; ++next_out) {
      observer->at(static_cast<int>(next_out), t_out[next_out], y, View(f_start, n));
    }
  }
  for (int s = 0; s < steps_; ++s) {
    const double t = t0 + s * h;
    const double t_next = (s + 1 == steps_) ? t1 : t0 + (s + 1) * h;
    const View k1(f_start, n), f_next(f_end, n);
    stage = y + (0.5 * h) * k1;
    if (!eval(t + 0.5 * h, stage, k2)) return result;
    stage = y + (0.5 * h) * k2;
    if (!eval(t + 0.5 * h, stage, k3)) return result;
    stage = y + h * k3;
    if (!eval(t_next, stage, k4)) return result;
    y_next = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    ++result.steps;
    if (!y_next.allFinite()) {
      result.status = IntegrationStatus::kNonFinite;
      result.message = at_time("state became non-finite", t_next);
      return result;
    }
    const bool wants_output = observer != nullptr && next_out < t_out.size();
    if (s + 1 < steps_ || wants_output) {
      if (!eval(t_next, y_next, f_next)) return result;
    }
    if (wants_output) {
      for (; next_out < t_out.size() && t_out[next_out] <= t_next + match; ++next_out) {
        const double tau = t_out[next_out];
        if (std::abs(tau - t_next) <= match) {
          observer->at(static_cast<int>(next_out), tau, y_next, f_next);
          continue;
        }
        // Cubic Hermite interpolation on [t, t_next] from (y, F) at both ends.
        const double th = (tau - t) / h;
        const double h00 = (1.0 + 2.0 * th) * (1.0 - th) * (1.0 - th);
        const double h10 = th * (1.0 - th) * (1.0 - th);
        const double h01 = th * th * (3.0 - 2.0 * th);
        const double h11 = th * th * (th - 1.0);
        y_dense = h00 * y + (h10 * h) * k1 + h01 * y_next + (h11 * h) * f_next;
        if (!eval(tau, y_dense, f_dense)) return result;
        observer->at(static_cast<int>(next_out), tau, y_dense, f_dense);
      }
    }
    y = y_next;
    std::swap(f_start, f_end);
    result.t_reached = t_next;
  }
  return result;
}

}  // namespace geo
