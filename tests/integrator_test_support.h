#pragma once

// Test systems, an observer and sampling helpers shared by the integrator tests (RK4, CVODE,
// ARKODE) and the shooting tests; sample_times() and paper_line_error() are test_support.h's.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/option_error.h"
#include "solvers/geodesic_ode.h"
#include "solvers/integrator.h"
#include "solvers/shooting.h"
#include "test_support.h"

namespace geo::tests {

/// x'' = −ω² x as y = (x, x'); y(t) = (cos ωt, −ω sin ωt) from y(0) = (1, 0). Optionally with
/// its (constant) Jacobian.
class Oscillator final : public OdeSystem {
 public:
  explicit Oscillator(double omega, bool jacobian = false) : omega_(omega), jacobian_(jacobian) {}
  int dimension() const override { return 2; }
  int rhs(double, VecIn y, VecOut ydot) override {
    ++calls;
    ydot[0] = y[1];
    ydot[1] = -omega_ * omega_ * y[0];
    return 0;
  }
  bool has_jacobian() const override { return jacobian_; }
  int base_jacobian(double, VecIn, MatOut jac) override {
    ++jacobian_calls;
    jac << 0.0, 1.0, -omega_ * omega_, 0.0;
    return 0;
  }
  Eigen::Vector2d exact(double t) const {
    return Eigen::Vector2d(std::cos(omega_ * t), -omega_ * std::sin(omega_ * t));
  }
  long calls = 0, jacobian_calls = 0;

 private:
  double omega_;
  bool jacobian_;
};

/// y' = λ y componentwise (several λ at once).
class Linear final : public OdeSystem {
 public:
  explicit Linear(Eigen::VectorXd lambda) : lambda_(std::move(lambda)) {}
  int dimension() const override { return static_cast<int>(lambda_.size()); }
  int rhs(double, VecIn y, VecOut ydot) override {
    ydot = lambda_.cwiseProduct(y);
    return 0;
  }
  const Eigen::VectorXd& lambda() const { return lambda_; }

 private:
  Eigen::VectorXd lambda_;
};

/// y' = −y until t_fail, then the right-hand side returns `code` (or NaN when code is 0).
class FailsLater final : public OdeSystem {
 public:
  FailsLater(double t_fail, int code) : t_fail_(t_fail), code_(code) {}
  int dimension() const override { return 1; }
  int rhs(double t, VecIn y, VecOut ydot) override {
    ydot = -y;
    if (t <= t_fail_) return 0;
    if (code_ == 0) ydot[0] = std::numeric_limits<double>::quiet_NaN();
    return code_;
  }

 private:
  double t_fail_;
  int code_;
};

/// Records every observer call.
class Recorder final : public OdeObserver {
 public:
  void at(int index, double t, VecIn y, VecIn ydot) override {
    indices.push_back(index);
    times.push_back(t);
    states.emplace_back(y);
    derivatives.emplace_back(ydot);
  }
  std::vector<int> indices;
  std::vector<double> times;
  std::vector<Eigen::VectorXd> states, derivatives;
};

/// t0 + (t1 − t0) i / intervals for i = 0..intervals.
inline std::vector<double> linspace(double t0, double t1, int intervals) {
  std::vector<double> t(static_cast<size_t>(intervals) + 1);
  for (int i = 0; i <= intervals; ++i) t[static_cast<size_t>(i)] = t0 + (t1 - t0) * i / intervals;
  return t;
}

/// Integrates the oscillator `ode` (ω = 1.3) over [0, 1] with `integrator` at tolerance rtol:
/// its error at t = 1, recorded as "<label>_error_rtol_1e<log10 rtol>", must be within 30 rtol
/// and below `previous` (the error at the last, larger rtol), which it replaces; every F is
/// counted, at least one per step. The result in `r`.
inline void check_oscillator_error(Integrator& integrator, Oscillator& ode, double rtol,
                                   const std::string& label, double& previous,
                                   IntegrationResult& r) {
  Eigen::VectorXd y = ode.exact(0.0);
  const double ends[2] = {0.0, 1.0};
  r = integrator.integrate(ode, ends, y, nullptr);
  ASSERT_TRUE(r.ok()) << r.message;
  const double error = (y - ode.exact(1.0)).cwiseAbs().maxCoeff();
  record(label + "_error_rtol_1e" + std::to_string(static_cast<int>(std::lround(std::log10(rtol)))),
         error);
  EXPECT_LE(error, 30.0 * rtol) << "rtol " << rtol;
  EXPECT_LT(error, previous) << "rtol " << rtol;
  previous = error;
  EXPECT_EQ(r.t_reached, 1.0);
  EXPECT_GT(r.steps, 0);
  EXPECT_EQ(r.rhs_evaluations, ode.calls);
  EXPECT_GE(r.rhs_evaluations, r.steps);  // at least one F per step
}

/// y' = λy from y = 1 with the observer at t_out (repeated times included): every output must
/// match e^{λt} within 30e-10, ẏ must be λy at the reported y exactly (it is F evaluated there),
/// and indices and times must be those asked for.
inline void check_observer_on_linear(Integrator& integrator, Linear& ode,
                                     const std::vector<double>& t_out) {
  const Eigen::VectorXd& lambda = ode.lambda();
  Eigen::VectorXd y = Eigen::VectorXd::Ones(3);
  Recorder rec;
  const IntegrationResult r = integrator.integrate(ode, t_out, y, &rec);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(rec.times, t_out);
  for (size_t i = 0; i < t_out.size(); ++i) {
    EXPECT_EQ(rec.indices[i], static_cast<int>(i));
    const Eigen::VectorXd exact = (lambda * t_out[i]).array().exp().matrix();
    EXPECT_LE((rec.states[i] - exact).cwiseAbs().maxCoeff(), 30e-10) << "t = " << t_out[i];
    EXPECT_EQ(rec.derivatives[i], Eigen::VectorXd(lambda.cwiseProduct(rec.states[i])));
  }
  EXPECT_EQ(rec.states.front(), Eigen::VectorXd(Eigen::VectorXd::Ones(3)));
  EXPECT_EQ(rec.states.back(), y);
}

/// Calls of one integrator over [0, 1] on `slow`, on `fast` (the same size), on `other` (another
/// size; skipped when null) and on `slow` again: the last must give the first's bits, steps and
/// evaluations, and `fast` its own solution.
inline void check_repeated_calls(Integrator& integrator, Oscillator& slow, Oscillator& fast,
                                 OdeSystem* other = nullptr) {
  const double ends[2] = {0.0, 1.0};
  Eigen::VectorXd y1 = slow.exact(0.0), y2 = fast.exact(0.0), y3 = slow.exact(0.0);
  const IntegrationResult r1 = integrator.integrate(slow, ends, y1, nullptr);
  const IntegrationResult r2 = integrator.integrate(fast, ends, y2, nullptr);
  if (other != nullptr) {
    Eigen::VectorXd z = Eigen::VectorXd::Ones(other->dimension());
    const IntegrationResult rz = integrator.integrate(*other, ends, z, nullptr);
    ASSERT_TRUE(rz.ok()) << rz.message;
  }
  const IntegrationResult r3 = integrator.integrate(slow, ends, y3, nullptr);
  ASSERT_TRUE(r1.ok() && r2.ok() && r3.ok());
  EXPECT_EQ(y1, y3);
  EXPECT_EQ(r1.steps, r3.steps);
  EXPECT_EQ(r1.rhs_evaluations, r3.rhs_evaluations);
  EXPECT_LE((y2 - fast.exact(1.0)).cwiseAbs().maxCoeff(), 1e-7);
}

/// Integrates the paper's geodesic from q = IK(P1), v = IK(P2) − q with sensitivities.
inline Eigen::VectorXd variational_end(Integrator& integrator, GeodesicOde::Sensitivity s,
                                       IntegrationResult* result = nullptr) {
  const PaperCase c;
  GeodesicOde ode(c.metric, s);
  const Eigen::VectorXd q0 = c.ik(kP1, "up"), v0 = c.ik(kP2, "up") - q0;
  Eigen::VectorXd y(ode.dimension());
  ode.initial_state(q0, v0, y);
  const double ends[2] = {0.0, 1.0};
  const IntegrationResult r = integrator.integrate(ode, ends, y, nullptr);
  EXPECT_TRUE(r.ok()) << r.message;
  if (result != nullptr) *result = r;
  return y;
}

/// Two shooting solves of the paper's line (elbow up, tol 1e-12, outputs at 0, ¼, ½, 1) with one
/// solver on `integrator` must be identical: nothing of one solve may leak into the next.
inline void check_repeated_solves_identical(std::unique_ptr<Integrator> integrator) {
  const PaperCase c;
  const Eigen::VectorXd q_start = c.ik(kP1, "up"), q_goal = c.ik(kP2, "up");
  ShootingOptions o;
  o.tol = 1e-12;
  Shooting shooting(o, std::move(integrator));
  const BvpProblem problem{&c.metric, q_start, q_goal, {0.0, 0.25, 0.5, 1.0}};
  const BvpResult first = shooting.solve(problem);
  const BvpResult second = shooting.solve(problem);
  ASSERT_EQ(first.status, SolveStatus::kConverged) << first.message;
  EXPECT_EQ(second.status, first.status);
  EXPECT_EQ(second.iterations, first.iterations);
  EXPECT_EQ(second.rhs_evaluations, first.rhs_evaluations);
  EXPECT_EQ(second.initial_velocity, first.initial_velocity);
  EXPECT_EQ(second.trajectory.q, first.trajectory.q);
  EXPECT_EQ(second.trajectory.qdd, first.trajectory.qdd);
}

/// `integrator`, limited to 5 steps, on the oscillator (ω = 1) over [0, 1]: a kStepFailed whose
/// message names `flag` and the limit, after exactly 5 steps, with y the state at t_reached.
inline void check_too_much_work(Integrator& integrator, const char* flag) {
  Oscillator ode(1.0);
  Eigen::VectorXd y = ode.exact(0.0);
  const double ends[2] = {0.0, 1.0};
  const IntegrationResult r = integrator.integrate(ode, ends, y, nullptr);
  EXPECT_EQ(r.status, IntegrationStatus::kStepFailed);
  EXPECT_NE(r.message.find(flag), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("max_steps 5"), std::string::npos) << r.message;
  EXPECT_GT(r.t_reached, 0.0);
  EXPECT_LT(r.t_reached, 1.0);
  EXPECT_EQ(r.steps, 5);
  // y is the state at t_reached, to the tolerance.
  EXPECT_LE((y - ode.exact(r.t_reached)).cwiseAbs().maxCoeff(), 1e-8);
}

/// A failure of F (FailsLater) and how the integrator must report it.
struct RhsFailureCase {
  double t_fail;
  int code;
  IntegrationStatus status;
  const char* flag;
};

/// FailsLater(c.t_fail, c.code) over [0, 1] from y = 1: status c.status, a message that names
/// c.flag and the time but no NaN, t_reached no later than the failure and a finite y, which is
/// left in `y`.
inline IntegrationResult check_rhs_failure(Integrator& integrator, const RhsFailureCase& c,
                                           Eigen::VectorXd& y) {
  FailsLater ode(c.t_fail, c.code);
  y = Eigen::VectorXd::Ones(1);
  const double ends[2] = {0.0, 1.0};
  const IntegrationResult r = integrator.integrate(ode, ends, y, nullptr);
  EXPECT_EQ(r.status, c.status) << r.message;
  EXPECT_NE(r.message.find(c.flag), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("t = "), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find("nan"), std::string::npos) << r.message;
  EXPECT_LE(r.t_reached, std::max(c.t_fail, 0.0));
  EXPECT_TRUE(y.allFinite());
  return r;
}

/// An integrator's options (CvodeOptions, ArkodeOptions) out of range: Check() names `field`
/// with `message`, and IsValid() says "field: message".
template <class Options>
void expect_option_error(const Options& bad, const std::string& field, const std::string& message) {
  const std::optional<OptionError> e = bad.Check();
  ASSERT_TRUE(e.has_value()) << field;
  EXPECT_EQ(e->field, field);
  EXPECT_EQ(e->message, message);
  std::string text;
  EXPECT_FALSE(bad.IsValid(&text));
  EXPECT_EQ(text, field + ": " + message);
}

}  // namespace geo::tests
