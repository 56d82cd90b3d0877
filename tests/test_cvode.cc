// The SUNDIALS CVODES integrator: accuracy against closed forms, its counters, the exact
// Jacobian of the geodesic system, forward sensitivities against an independent integration of
// the variational system and against finite differences, the paper's case by shooting, and
// every failure as a status with CVODE's flag name.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "solvers/cvode.h"
#include "solvers/geodesic_ode.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::kP1;
using tests::kP2;
using tests::max_abs;
using tests::PaperCase;
using tests::record;
using Method = CvodeOptions::Method;

const char* method_name(Method method) { return method == Method::kAdams ? "adams" : "bdf"; }

CvodeOptions options(Method method, double rtol, double atol = 1e-14) {
  CvodeOptions o;
  o.method = method;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

/// x'' = −ω² x as y = (x, x'); y(t) = (cos ωt, −ω sin ωt) from y(0) = (1, 0). Optionally with
/// its (constant) Jacobian.
class Oscillator final : public OdeSystem {
 public:
  Oscillator(double omega, bool jacobian) : omega_(omega), jacobian_(jacobian) {}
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

/// y' = λ y componentwise.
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

// ---------------------------------------------------------------------------------------------
// Accuracy and counters

TEST(Cvode, OscillatorErrorFollowsTolerance) {
  // With rtol = atol·1e2 the local error per unit step is held near rtol; over one period-ish
  // (ωt = 1.3) the global error is a modest multiple of rtol, and it falls as rtol falls.
  for (Method method : {Method::kAdams, Method::kBdf}) {
    SCOPED_TRACE(method_name(method));
    double previous = std::numeric_limits<double>::infinity();
    for (double rtol : {1e-6, 1e-8, 1e-10}) {
      Oscillator ode(1.3, false);
      Cvode cvode(options(method, rtol, 1e-2 * rtol));
      Eigen::VectorXd y = ode.exact(0.0);
      const double ends[2] = {0.0, 1.0};
      const IntegrationResult r = cvode.integrate(ode, ends, y, nullptr);
      ASSERT_TRUE(r.ok()) << r.message;
      const double error = (y - ode.exact(1.0)).cwiseAbs().maxCoeff();
      record(std::string(method_name(method)) + "_error_rtol_1e" +
                 std::to_string(static_cast<int>(std::lround(std::log10(rtol)))),
             error);
      EXPECT_LE(error, 30.0 * rtol) << "rtol " << rtol;
      EXPECT_LT(error, previous) << "rtol " << rtol;
      previous = error;
      EXPECT_EQ(r.t_reached, 1.0);
      EXPECT_GT(r.steps, 0);
      EXPECT_EQ(r.rhs_evaluations, ode.calls);
      EXPECT_GE(r.rhs_evaluations, r.steps);  // at least one F per step
      EXPECT_TRUE(r.message.empty());
      // Without an exact Jacobian CVODE uses difference quotients (m = 2 extra F each).
      EXPECT_GT(r.jacobian_evaluations, 0);
      EXPECT_EQ(ode.jacobian_calls, 0);
    }
  }
}

TEST(Cvode, ExactJacobianIsUsedAndCounted) {
  for (Method method : {Method::kAdams, Method::kBdf}) {
    SCOPED_TRACE(method_name(method));
    Oscillator with(1.3, true), without(1.3, false);
    Cvode a(options(method, 1e-10)), b(options(method, 1e-10));
    Eigen::VectorXd y1 = with.exact(0.0), y2 = without.exact(0.0);
    const double ends[2] = {0.0, 1.0};
    const IntegrationResult r1 = a.integrate(with, ends, y1, nullptr);
    const IntegrationResult r2 = b.integrate(without, ends, y2, nullptr);
    ASSERT_TRUE(r1.ok()) << r1.message;
    ASSERT_TRUE(r2.ok()) << r2.message;
    EXPECT_GT(r1.jacobian_evaluations, 0);
    EXPECT_EQ(r1.jacobian_evaluations, with.jacobian_calls);
    EXPECT_EQ(r1.rhs_evaluations, with.calls);
    // Difference-quotient Jacobians call F through the same callback: they are counted.
    EXPECT_EQ(r2.rhs_evaluations, without.calls);
    EXPECT_EQ(without.jacobian_calls, 0);
    EXPECT_LE((y1 - with.exact(1.0)).cwiseAbs().maxCoeff(), 30e-10);
  }
}

TEST(Cvode, ObserverSeesInterpolantAndDerivative) {
  // y' = λy: every output must match e^{λt} to the tolerance, ẏ must be λy at the reported y
  // exactly (it is F evaluated there), and indices and times must be those asked for.
  Eigen::VectorXd lambda(3);
  lambda << -1.0, 0.5, -3.0;
  for (Method method : {Method::kAdams, Method::kBdf}) {
    SCOPED_TRACE(method_name(method));
    Linear ode(lambda);
    Cvode cvode(options(method, 1e-10, 1e-12));
    const std::vector<double> t_out{0.0, 0.0, 0.05, 0.3, 0.3, 0.77, 1.0};
    Eigen::VectorXd y = Eigen::VectorXd::Ones(3);
    Recorder rec;
    const IntegrationResult r = cvode.integrate(ode, t_out, y, &rec);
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
}

TEST(Cvode, RepeatedCallsGiveIdenticalResults) {
  // The CVODE memory is re-initialised, not re-created, between calls: the same call must give
  // the same bits, and a call with another system of the same size must not see the last one.
  Oscillator slow(1.0, true), fast(2.0, true);
  Cvode cvode(options(Method::kBdf, 1e-9));
  const double ends[2] = {0.0, 1.0};
  Eigen::VectorXd y1 = slow.exact(0.0), y2 = fast.exact(0.0), y3 = slow.exact(0.0);
  const IntegrationResult r1 = cvode.integrate(slow, ends, y1, nullptr);
  const IntegrationResult r2 = cvode.integrate(fast, ends, y2, nullptr);
  const IntegrationResult r3 = cvode.integrate(slow, ends, y3, nullptr);
  ASSERT_TRUE(r1.ok() && r2.ok() && r3.ok());
  EXPECT_EQ(y1, y3);
  EXPECT_EQ(r1.steps, r3.steps);
  EXPECT_EQ(r1.rhs_evaluations, r3.rhs_evaluations);
  EXPECT_LE((y2 - fast.exact(1.0)).cwiseAbs().maxCoeff(), 1e-7);
}

// ---------------------------------------------------------------------------------------------
// The geodesic system

TEST(GeodesicOdeJacobian, MatchesCentralDifferencesOfBaseRhs) {
  const PaperCase c;
  GeodesicOde ode(c.metric, GeodesicOde::Sensitivity::kNone);
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd x(6);
    x << tests::random_regular_angles(rng, c.robot.params(), 0.1), tests::random_vector(rng);
    Eigen::MatrixXd jac(6, 6);
    ASSERT_EQ(ode.base_jacobian(0.0, x, jac), 0);
    const auto f = [&](const Eigen::VectorXd& z) {
      Eigen::VectorXd out(6);
      EXPECT_EQ(ode.base_rhs(0.0, z, out), 0);
      return out;
    };
    for (int j = 0; j < 6; ++j) {
      const Eigen::VectorXd fd = tests::central_difference4(f, x, Eigen::VectorXd::Unit(6, j));
      const double scale = 1.0 + jac.col(j).cwiseAbs().maxCoeff();
      worst = std::max(worst, (fd - jac.col(j)).cwiseAbs().maxCoeff() / scale);
    }
    EXPECT_EQ(jac.topLeftCorner(3, 3), Eigen::MatrixXd::Zero(3, 3));
    EXPECT_EQ(jac.topRightCorner(3, 3), Eigen::MatrixXd::Identity(3, 3));
  }
  record("worst_relative_fd_error", worst);
  EXPECT_LE(worst, tests::kFdTol);
}

/// Integrates the paper's geodesic from q = IK(P1), v = IK(P2) − q with sensitivities.
Eigen::VectorXd variational_end(Integrator& integrator, GeodesicOde::Sensitivity s,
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

TEST(CvodeSensitivities, AgreeWithRk4OnTheVariationalSystem) {
  // RK4 with 2000 steps integrates (x, S) as one system with a global error ~1e-14 here; CVODES
  // integrates x and S separately (staggered corrector, sensitivities in the error test). Both
  // must agree to a small multiple of rtol.
  using S = GeodesicOde::Sensitivity;
  for (S s : {S::kVelocity, S::kState}) {
    Rk4 rk4(2000);
    const Eigen::VectorXd reference = variational_end(rk4, s);
    for (Method method : {Method::kAdams, Method::kBdf}) {
      SCOPED_TRACE(std::string(method_name(method)) + (s == S::kState ? " state" : " velocity"));
      Cvode cvode(options(method, 1e-10, 1e-12));
      IntegrationResult r;
      const Eigen::VectorXd y = variational_end(cvode, s, &r);
      const double error = (y - reference).cwiseAbs().maxCoeff() / max_abs(reference);
      const std::string key =
          std::string(method_name(method)) + (s == S::kState ? "_state" : "_velocity");
      record(key, error);
      record(key + "_steps", static_cast<double>(r.steps));
      record(key + "_rhs_evaluations", static_cast<double>(r.rhs_evaluations));
      EXPECT_LE(error, 1e-8);
      EXPECT_GT(r.steps, 0);
      EXPECT_GT(r.jacobian_evaluations, 0);
    }
  }
}

TEST(CvodeSensitivities, AgreeWithFiniteDifferencesOfTheFinalState) {
  // Column j of S(1) is ∂x(1)/∂x(0)_j (kState) or ∂x(1)/∂v(0)_j (kVelocity). Central
  // differences of x(1) from tightly integrated plain shots: truncation h² |x'''| ≈ 1e-8 with
  // h = 1e-4, integration noise ≈ 1e-13 / h = 1e-9.
  const PaperCase c;
  const Eigen::VectorXd q0 = c.ik(kP1, "up"), v0 = c.ik(kP2, "up") - q0;
  Cvode tight(options(Method::kBdf, 1e-13, 1e-15));
  GeodesicOde plain(c.metric, GeodesicOde::Sensitivity::kNone);
  const double ends[2] = {0.0, 1.0};
  const auto end_state = [&](const Eigen::VectorXd& x0) {
    Eigen::VectorXd x = x0;
    EXPECT_TRUE(tight.integrate(plain, ends, x, nullptr).ok());
    return x;
  };
  Eigen::VectorXd x0(6);
  x0 << q0, v0;
  using S = GeodesicOde::Sensitivity;
  for (S s : {S::kVelocity, S::kState}) {
    SCOPED_TRACE(s == S::kState ? "state" : "velocity");
    Cvode cvode(options(Method::kAdams, 1e-10, 1e-12));
    GeodesicOde ode(c.metric, s);
    const Eigen::VectorXd y = variational_end(cvode, s);
    const int k = ode.sensitivity_count();
    double worst = 0.0;
    for (int j = 0; j < k; ++j) {
      const Eigen::VectorXd dir = Eigen::VectorXd::Unit(6, s == S::kState ? j : 3 + j);
      const double h = 1e-4;
      const Eigen::VectorXd fd = (end_state(x0 + h * dir) - end_state(x0 - h * dir)) / (2 * h);
      worst = std::max(worst, (fd - y.segment(6 * (j + 1), 6)).cwiseAbs().maxCoeff());
    }
    record(s == S::kState ? "fd_state" : "fd_velocity", worst);
    EXPECT_LE(worst, 1e-6);
  }
}

// ---------------------------------------------------------------------------------------------
// The paper's case by shooting

void check_paper_shooting(Method method) {
  SCOPED_TRACE(method_name(method));
  const PaperCase c;
  const char* elbow = "up";
  const Eigen::VectorXd q_start = c.ik(kP1, elbow), q_goal = c.ik(kP2, elbow);
  ShootingOptions o;
  o.tol = 1e-12;
  std::vector<double> t(201);
  for (size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i) / 200.0;
  Shooting shooting(o, std::make_unique<Cvode>(options(method, 1e-10, 1e-12)));
  const BvpResult r = shooting.solve(BvpProblem{&c.metric, q_start, q_goal, t});
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  ASSERT_EQ(r.trajectory.q.rows(), 201);
  double worst = 0.0;
  for (size_t i = 0; i < t.size(); ++i) {
    const Eigen::VectorXd exact = c.ik(kP1 + t[i] * (kP2 - kP1), elbow);
    worst = std::max(worst, (r.trajectory.q.row(static_cast<Eigen::Index>(i)).transpose() - exact)
                                .cwiseAbs()
                                .maxCoeff());
  }
  const std::string m = method_name(method);
  record(m + "_worst_q", worst);
  record(m + "_iterations", r.iterations);
  record(m + "_rhs_evaluations", static_cast<double>(r.rhs_evaluations));
  record(m + "_integrator_steps", r.statistics.at("integrator_steps"));
  record(m + "_solve_time_s", r.solve_time_s);
  EXPECT_LE(worst, 1e-8);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.statistics.at("integrator_steps"), 0.0);
}

TEST(CvodeShooting, PaperCaseMatchesClosedFormAdams) { check_paper_shooting(Method::kAdams); }

TEST(CvodeShooting, RepeatedSolvesAreIdentical) {
  // The solver's one CVODE instance serves the variational shots, then the plain sampling pass
  // (sensitivities toggled off), then the next solve's shots (toggled on again): nothing of one
  // solve may leak into the next.
  const PaperCase c;
  const Eigen::VectorXd q_start = c.ik(kP1, "up"), q_goal = c.ik(kP2, "up");
  ShootingOptions o;
  o.tol = 1e-12;
  Shooting shooting(o, std::make_unique<Cvode>(options(Method::kAdams, 1e-10, 1e-12)));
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
TEST(CvodeShooting, PaperCaseMatchesClosedFormBdf) { check_paper_shooting(Method::kBdf); }

// ---------------------------------------------------------------------------------------------
// Failures

TEST(CvodeFailure, TooMuchWorkNamesTheFlag) {
  Oscillator ode(1.0, false);
  CvodeOptions o = options(Method::kAdams, 1e-10);
  o.max_steps = 5;
  Cvode cvode(o);
  Eigen::VectorXd y = ode.exact(0.0);
  const double ends[2] = {0.0, 1.0};
  const IntegrationResult r = cvode.integrate(ode, ends, y, nullptr);
  EXPECT_EQ(r.status, IntegrationStatus::kStepFailed);
  EXPECT_NE(r.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("max_steps 5"), std::string::npos) << r.message;
  EXPECT_GT(r.t_reached, 0.0);
  EXPECT_LT(r.t_reached, 1.0);
  EXPECT_EQ(r.steps, 5);
  // y is the state at t_reached, to the tolerance.
  EXPECT_LE((y - ode.exact(r.t_reached)).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(CvodeFailure, RightHandSideFailuresNameTheFlag) {
  struct Case {
    double t_fail;
    int code;
    IntegrationStatus status;
    const char* flag;
  };
  const Case cases[] = {
      // Unrecoverable (< 0), at the first call or later.
      {-1.0, -1, IntegrationStatus::kRhsFailed, "CV_RHSFUNC_FAIL"},
      {0.5, -1, IntegrationStatus::kRhsFailed, "CV_RHSFUNC_FAIL"},
      // Recoverable (> 0) or NaN at the first call: nothing to recover from.
      {-1.0, 1, IntegrationStatus::kRhsFailed, "CV_FIRST_RHSFUNC_ERR"},
      {-1.0, 0, IntegrationStatus::kNonFinite, "CV_FIRST_RHSFUNC_ERR"},
      // Recoverable or NaN from the first step on: every step size fails.
      {0.0, 1, IntegrationStatus::kRhsFailed, "CV_REPTD_RHSFUNC_ERR"},
      {0.0, 0, IntegrationStatus::kNonFinite, "CV_REPTD_RHSFUNC_ERR"},
  };
  for (const Case& c : cases) {
    for (Method method : {Method::kAdams, Method::kBdf}) {
      SCOPED_TRACE(std::string(method_name(method)) + " " + c.flag);
      FailsLater ode(c.t_fail, c.code);
      Cvode cvode(options(method, 1e-8));
      Eigen::VectorXd y = Eigen::VectorXd::Ones(1);
      const double ends[2] = {0.0, 1.0};
      const IntegrationResult r = cvode.integrate(ode, ends, y, nullptr);
      EXPECT_EQ(r.status, c.status) << r.message;
      EXPECT_NE(r.message.find(c.flag), std::string::npos) << r.message;
      EXPECT_NE(r.message.find("t = "), std::string::npos) << r.message;
      EXPECT_EQ(r.message.find("nan"), std::string::npos) << r.message;
      EXPECT_LE(r.t_reached, std::max(c.t_fail, 0.0));
      EXPECT_TRUE(y.allFinite());
    }
  }
}

TEST(CvodeFailure, SingularMetricOnThePathIsReported) {
  // The straight task line from P1 radially outwards at speed 3 reaches the workspace boundary
  // (the sphere of radius l2 + l3 about the shoulder, the stretched arm θ3 = 0, where G is
  // singular) before t = 1. Shooting must say so, not return NaN or an integrator error.
  // The threshold is raised from 1e-12 to 1e-6: near θ3 = 0 the spray's rounding error grows
  // like ε / rcond(G), and once it exceeds rtol (rcond ≲ 1e-6 here) CVODE's error test cannot
  // be met by any step, so with the default threshold it stalls at θ3 ≈ 1e-4 and ends with
  // CV_TOO_MUCH_WORK after max_steps instead of reaching the singular set.
  PaperCase c;
  c.metric.set_singular_rcond(1e-6);
  const Eigen::Vector3d out = (kP1 - c.robot.shoulder()).normalized();
  const Eigen::VectorXd q_start = c.ik(kP1, "up");
  TaskJet jet;
  c.robot.task_map().evaluate(q_start, jet);
  const Eigen::Vector3d v_task = 3.0 * out;
  ShootingOptions o;
  o.initial_velocity = Eigen::Matrix3d(jet.J).partialPivLu().solve(v_task);
  o.max_iterations = 3;
  for (Method method : {Method::kAdams, Method::kBdf}) {
    SCOPED_TRACE(method_name(method));
    Shooting shooting(o, std::make_unique<Cvode>(options(method, 1e-10, 1e-12)));
    const BvpResult r = shooting.solve(BvpProblem{&c.metric, q_start, c.ik(kP2, "up"), {}});
    EXPECT_EQ(r.status, SolveStatus::kSingularMetric) << r.message;
    EXPECT_NE(r.message.find("singular"), std::string::npos) << r.message;
    EXPECT_EQ(r.message.find("nan"), std::string::npos) << r.message;
    EXPECT_FALSE(std::isnan(r.boundary_error));
  }
}

TEST(CvodeFailure, InvalidOptionsNameTheField) {
  const auto make = [](const char* text) {
    const nlohmann::json node = nlohmann::json::parse(text);
    Params params(node, "integrator", nullptr);
    auto integrator = Cvode::from_params(params);
    params.finish();
    return integrator;
  };
  const auto expect_error = [&](const char* text, const std::string& field) {
    try {
      make(text);
      ADD_FAILURE() << text << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.path(), field) << e.what();
    }
  };
  expect_error(R"({"rtol": -1})", "integrator.rtol");
  expect_error(R"({"rtol": 0})", "integrator.rtol");
  expect_error(R"({"atol": 0})", "integrator.atol");
  expect_error(R"({"method": "euler"})", "integrator.method");
  expect_error(R"({"max_steps": 0})", "integrator.max_steps");
  expect_error(R"({"max_step": -0.1})", "integrator.max_step");
  expect_error(R"({"rtol": "tight"})", "integrator.rtol");
  expect_error(R"({"order": 3})", "integrator.order");
  const auto good = make(R"({"method": "bdf", "rtol": 1e-8, "max_step": 0.1})");
  const auto& cvode = dynamic_cast<const Cvode&>(*good);
  EXPECT_EQ(cvode.options().method, Method::kBdf);
  EXPECT_EQ(cvode.options().rtol, 1e-8);
  EXPECT_EQ(cvode.options().atol, 1e-12);
  EXPECT_EQ(cvode.options().max_steps, 100000);
  EXPECT_EQ(cvode.options().max_step, 0.1);
}

TEST(CvodeFailure, InvalidArgumentsAreStatuses) {
  Oscillator ode(1.0, false);
  Cvode cvode(options(Method::kAdams, 1e-8));
  Eigen::VectorXd y = ode.exact(0.0);
  const double one[1] = {0.0};
  const double backwards[2] = {1.0, 0.0};
  const double unsorted[3] = {0.0, 0.7, 0.5};
  EXPECT_EQ(cvode.integrate(ode, one, y, nullptr).status, IntegrationStatus::kStepFailed);
  EXPECT_EQ(cvode.integrate(ode, backwards, y, nullptr).status, IntegrationStatus::kStepFailed);
  Recorder rec;
  EXPECT_EQ(cvode.integrate(ode, unsorted, y, &rec).status, IntegrationStatus::kStepFailed);
  EXPECT_TRUE(rec.times.empty());
  Eigen::VectorXd wrong(3);
  wrong.setZero();
  const double ends[2] = {0.0, 1.0};
  EXPECT_EQ(cvode.integrate(ode, ends, wrong, nullptr).status, IntegrationStatus::kStepFailed);
  Eigen::VectorXd nan = ode.exact(0.0);
  nan[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(cvode.integrate(ode, ends, nan, nullptr).status, IntegrationStatus::kNonFinite);
}

}  // namespace
}  // namespace geo
