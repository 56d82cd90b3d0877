// The SUNDIALS CVODES integrator: accuracy against closed forms, its counters, the exact
// Jacobian of the geodesic system, forward sensitivities against an independent integration of
// the variational system and against finite differences, the paper's case by shooting, and
// every failure as a status with CVODE's flag name.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "integrator_test_support.h"
#include "solvers/cvode.h"
#include "solvers/geodesic_ode.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::check_observer_on_linear;
using tests::check_oscillator_error;
using tests::check_repeated_calls;
using tests::check_repeated_solves_identical;
using tests::check_rhs_failure;
using tests::check_too_much_work;
using tests::kP1;
using tests::kP2;
using tests::Linear;
using tests::max_abs;
using tests::Oscillator;
using tests::paper_line_error;
using tests::PaperCase;
using tests::record;
using tests::Recorder;
using tests::RhsFailureCase;
using tests::sample_times;
using tests::variational_end;
using Method = CvodeOptions::Method;

const char* method_name(Method method) { return method == Method::kAdams ? "adams" : "bdf"; }

CvodeOptions options(Method method, double rtol, double atol = 1e-14) {
  CvodeOptions o;
  o.method = method;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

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
      IntegrationResult r;
      ASSERT_NO_FATAL_FAILURE(
          check_oscillator_error(cvode, ode, rtol, method_name(method), previous, r));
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
    check_observer_on_linear(cvode, ode, {0.0, 0.0, 0.05, 0.3, 0.3, 0.77, 1.0});
  }
}

TEST(Cvode, RepeatedCallsGiveIdenticalResults) {
  // The CVODE memory is re-initialised, not re-created, between calls: the same call must give
  // the same bits, and a call with another system of the same size must not see the last one.
  Oscillator slow(1.0, true), fast(2.0, true);
  Cvode cvode(options(Method::kBdf, 1e-9));
  check_repeated_calls(cvode, slow, fast);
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
  const std::vector<double> t = sample_times(201);
  Shooting shooting(o, std::make_unique<Cvode>(options(method, 1e-10, 1e-12)));
  const BvpResult r = shooting.solve(BvpProblem{&c.metric, q_start, q_goal, t});
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  ASSERT_EQ(r.trajectory.q.rows(), 201);
  const double worst = paper_line_error(c, r.trajectory.q, t, elbow);
  const std::string m = method_name(method);
  record(m + "_worst_q", worst);
  record(m + "_iterations", r.iterations);
  record(m + "_rhs_evaluations", static_cast<double>(r.rhs_evaluations));
  const long steps = r.statistics.shooting.value().integrator_steps;
  record(m + "_integrator_steps", static_cast<double>(steps));
  record(m + "_solve_time_s", r.solve_time_s);
  EXPECT_LE(worst, 1e-8);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(steps, 0);
}

TEST(CvodeShooting, PaperCaseMatchesClosedFormAdams) { check_paper_shooting(Method::kAdams); }

TEST(CvodeShooting, RepeatedSolvesAreIdentical) {
  // The solver's one CVODE instance serves the variational shots, then the plain sampling pass
  // (sensitivities toggled off), then the next solve's shots (toggled on again): nothing of one
  // solve may leak into the next.
  check_repeated_solves_identical(std::make_unique<Cvode>(options(Method::kAdams, 1e-10, 1e-12)));
}
TEST(CvodeShooting, PaperCaseMatchesClosedFormBdf) { check_paper_shooting(Method::kBdf); }

// ---------------------------------------------------------------------------------------------
// Failures

TEST(CvodeFailure, TooMuchWorkNamesTheFlag) {
  CvodeOptions o = options(Method::kAdams, 1e-10);
  o.max_steps = 5;
  Cvode cvode(o);
  check_too_much_work(cvode, "CV_TOO_MUCH_WORK");
}

TEST(CvodeFailure, RightHandSideFailuresNameTheFlag) {
  const RhsFailureCase cases[] = {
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
  for (const RhsFailureCase& c : cases) {
    for (Method method : {Method::kAdams, Method::kBdf}) {
      SCOPED_TRACE(std::string(method_name(method)) + " " + c.flag);
      Cvode cvode(options(method, 1e-8));
      Eigen::VectorXd y;
      check_rhs_failure(cvode, c, y);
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

TEST(CvodeFailure, OptionChecksGiveTheFieldAndTheMessageApart) {
  CvodeOptions o;
  EXPECT_FALSE(o.Check().has_value());
  std::string error = "untouched";
  EXPECT_TRUE(o.IsValid(&error));
  EXPECT_EQ(error, "untouched");
  o.rtol = 2.0;
  tests::expect_option_error(o, "rtol", "expected a number in (0, 1), got 2");
  o = CvodeOptions{};
  o.atol = std::numeric_limits<double>::infinity();
  tests::expect_option_error(o, "atol", "expected a positive number, got inf");
  o = CvodeOptions{};
  o.max_steps = 0;
  tests::expect_option_error(o, "max_steps", "expected a positive integer, got 0");
  o = CvodeOptions{};
  o.max_step = -0.5;
  tests::expect_option_error(o, "max_step",
                             "expected a non-negative number (0 for no limit), got -0.5");
  // The first option out of range is the one reported.
  o.atol = 0.0;
  tests::expect_option_error(o, "atol", "expected a positive number, got 0");
  // From a config: the field's path, and the message as it stands.
  const nlohmann::json node = nlohmann::json::parse(R"({"max_step": -0.1})");
  Params params(node, "runs[0].integrator", nullptr);
  try {
    Cvode::from_params(params);
    ADD_FAILURE() << "max_step -0.1 was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "runs[0].integrator.max_step");
    EXPECT_STREQ(e.what(),
                 "runs[0].integrator.max_step: expected a non-negative number (0 for no limit), "
                 "got -0.1");
  }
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
