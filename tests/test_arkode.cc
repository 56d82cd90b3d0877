// The SUNDIALS ARKODE explicit Runge–Kutta integrator: its tables, the observed order of every
// table at fixed steps and of its dense output, adaptive steps against their tolerance, the
// variational equations against central differences, the paper's case by shooting against the
// closed form, every failure as a status with ARKODE's flag name, and its options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <arkode/arkode_butcher_erk.h>
#include <Eigen/Core>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "integrator_test_support.h"
#include "solvers/arkode.h"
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
using tests::Oscillator;
using tests::paper_line_error;
using tests::PaperCase;
using tests::record;
using tests::Recorder;
using tests::RhsFailureCase;
using tests::sample_times;
using tests::variational_end;

ArkodeOptions fixed(const std::string& table, int steps) {
  ArkodeOptions o;
  o.table = table;
  o.steps = steps;
  return o;
}

ArkodeOptions adaptive(double rtol, double atol, const std::string& table = "verner_8_5_6") {
  ArkodeOptions o;
  o.table = table;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

/// The error at t1 = 10 of `steps` fixed steps of `table` on the oscillator (ω = 1.3).
double oscillator_error(const std::string& table, int steps, IntegrationResult* result = nullptr) {
  Oscillator ode(1.3);
  Arkode arkode(fixed(table, steps));
  Eigen::VectorXd y = ode.exact(0.0);
  const double ends[2] = {0.0, 10.0};
  const IntegrationResult r = arkode.integrate(ode, ends, y, nullptr);
  EXPECT_TRUE(r.ok()) << table << ": " << r.message;
  if (result != nullptr) *result = r;
  return (y - ode.exact(10.0)).cwiseAbs().maxCoeff();
}

// ---------------------------------------------------------------------------------------------
// The tables

TEST(ArkodeTables, EveryInstalledTableIsListedWithTheOrdersItsNameStates) {
  // ARKODE's names end in the stages, the embedding's order (when there is one) and the
  // method's order: verner_8_5_6 has 8 stages, an order-5 embedding and order 6. The orders
  // listed are ARKODE's own (ARKodeButcherTable_LoadERK), so the name and the table must agree.
  const std::vector<ArkodeTable>& tables = arkode_tables();
  ASSERT_EQ(tables.size(), static_cast<size_t>(ARKODE_MAX_ERK_NUM - ARKODE_MIN_ERK_NUM + 1));
  std::vector<int> ids;
  for (const ArkodeTable& t : tables) {
    SCOPED_TRACE(t.name);
    ids.push_back(t.id);
    EXPECT_EQ(find_arkode_table(t.name), &t);
    std::vector<int> digits;
    size_t end = t.name.size();
    while (end > 0 && std::isdigit(static_cast<unsigned char>(t.name[end - 1]))) {
      size_t begin = end;
      while (begin > 0 && std::isdigit(static_cast<unsigned char>(t.name[begin - 1]))) --begin;
      digits.insert(digits.begin(), std::stoi(t.name.substr(begin, end - begin)));
      if (begin == 0 || t.name[begin - 1] != '_') break;
      end = begin - 1;
    }
    ASSERT_GE(digits.size(), 2u);
    const size_t k = digits.size();
    EXPECT_EQ(t.order, digits[k - 1]);
    EXPECT_EQ(t.embedding_order, k >= 3 ? digits[k - 2] : 0);
    EXPECT_EQ(t.stages, k >= 3 ? digits[k - 3] : digits[k - 2]);
    for (char ch : t.name) EXPECT_FALSE(std::isupper(static_cast<unsigned char>(ch)));
  }
  std::sort(ids.begin(), ids.end());
  for (size_t i = 0; i < ids.size(); ++i)
    EXPECT_EQ(ids[i], ARKODE_MIN_ERK_NUM + static_cast<int>(i));
  EXPECT_EQ(find_arkode_table("VERNER_8_5_6"), nullptr);
  EXPECT_EQ(find_arkode_table("verner_6_5"), nullptr);
}

// ---------------------------------------------------------------------------------------------
// Accuracy and counters

TEST(Arkode, FixedStepsObservedOrderIsTheTablesOrder) {
  // Global error C h^q: halving h divides it by 2^q. For each table the step count doubles from
  // 10 until the error is asymptotic (below 1e-6) while the half-step error stays far above
  // round-off (1e-12 ≫ steps · ε), so that the ratio measures truncation only. This also checks
  // the work-around of SUNDIALS 6.4's misread last stage (solvers/arkode.cc): without it
  // verner_8_5_6 shows order 3 and sayfy_aburub_6_3_4 order 2.
  for (const ArkodeTable& t : arkode_tables()) {
    SCOPED_TRACE(t.name);
    double order = 0.0;
    for (int steps = 10; steps <= 163840; steps *= 2) {
      const double coarse = oscillator_error(t.name, steps);
      if (coarse > 1e-6) continue;
      const double fine = oscillator_error(t.name, 2 * steps);
      ASSERT_GT(fine, 1e-12) << "steps " << steps << ": no asymptotic range above round-off";
      order = std::log2(coarse / fine);
      record(t.name + "_steps", steps);
      break;
    }
    record(t.name + "_order", order);
    EXPECT_GE(order, t.order - 0.25);
    EXPECT_LE(order, t.order + 0.25);
  }
}

TEST(Arkode, FixedStepsCountTheirStepsAndEvaluations) {
  // F at t0 and s per step, or s − 1 for a table whose last stage is the step's end (FSAL:
  // Dormand–Prince), reused as the next step's first. Without outputs between the ends the
  // dense output evaluates nothing, and a second call counts the same.
  for (const char* table : {"verner_8_5_6", "dormand_prince_7_4_5", "fehlberg_13_7_8"}) {
    SCOPED_TRACE(table);
    Arkode arkode(fixed(table, 37));
    const ArkodeTable& t = *arkode.table();
    const long per_step = t.fsal ? t.stages - 1 : t.stages;
    const double ends[2] = {0.0, 1.0};
    for (int call = 0; call < 2; ++call) {
      Oscillator ode(1.0);
      Eigen::VectorXd y = ode.exact(0.0);
      const IntegrationResult r = arkode.integrate(ode, ends, y, nullptr);
      ASSERT_TRUE(r.ok()) << r.message;
      EXPECT_EQ(r.steps, 37);
      EXPECT_EQ(r.rhs_evaluations, ode.calls);
      EXPECT_EQ(r.rhs_evaluations, 1 + per_step * 37) << "call " << call;
      EXPECT_EQ(r.error_test_failures, 0);
      EXPECT_EQ(r.t_reached, 1.0);
      EXPECT_TRUE(r.message.empty());
    }
  }
  EXPECT_TRUE(find_arkode_table("dormand_prince_7_4_5")->fsal);
  EXPECT_FALSE(find_arkode_table("verner_8_5_6")->fsal);
}

TEST(Arkode, AdaptiveErrorFollowsTolerance) {
  // With atol = rtol·1e-2 the local error per step is held near rtol; over ωt = 1.3 the global
  // error is a modest multiple of rtol, and it falls as rtol falls.
  for (const char* table : {"verner_8_5_6", "dormand_prince_7_4_5", "fehlberg_13_7_8"}) {
    SCOPED_TRACE(table);
    double previous = std::numeric_limits<double>::infinity();
    for (double rtol : {1e-6, 1e-8, 1e-10}) {
      Oscillator ode(1.3);
      Arkode arkode(adaptive(rtol, 1e-2 * rtol, table));
      IntegrationResult r;
      ASSERT_NO_FATAL_FAILURE(check_oscillator_error(arkode, ode, rtol, table, previous, r));
    }
  }
}

TEST(Arkode, ObserverSeesDenseOutputAndDerivative) {
  // y' = λy: every output must match e^{λt} to the tolerance, ẏ must be λy at the reported y
  // exactly (it is F evaluated there), and indices and times must be those asked for.
  Eigen::VectorXd lambda(3);
  lambda << -1.0, 0.5, -3.0;
  for (const ArkodeOptions& o : {adaptive(1e-10, 1e-12), fixed("verner_8_5_6", 40)}) {
    SCOPED_TRACE(o.steps > 0 ? "fixed" : "adaptive");
    Linear ode(lambda);
    Arkode arkode(o);
    check_observer_on_linear(arkode, ode, {0.0, 0.0, 0.05, 0.3, 0.3, 0.77, 1.0, 1.0});
  }
}

TEST(Arkode, OutputsDoNotChangeTheSteps) {
  // ARK_NORMAL steps past each output and interpolates: the end state with outputs is, bit for
  // bit, the one without.
  for (const ArkodeOptions& o : {adaptive(1e-9, 1e-11), fixed("verner_8_5_6", 13)}) {
    SCOPED_TRACE(o.steps > 0 ? "fixed" : "adaptive");
    Oscillator ode(1.3);
    Arkode arkode(o);
    Eigen::VectorXd y1 = ode.exact(0.0), y2 = ode.exact(0.0);
    const std::vector<double> ends{0.0, 2.0}, many{0.0, 0.1, 0.25, 0.7, 1.3, 1.9, 2.0};
    Recorder rec;
    const IntegrationResult r1 = arkode.integrate(ode, ends, y1, nullptr);
    const IntegrationResult r2 = arkode.integrate(ode, many, y2, &rec);
    ASSERT_TRUE(r1.ok() && r2.ok());
    EXPECT_EQ(y1, y2);
    EXPECT_EQ(r1.steps, r2.steps);
  }
}

TEST(Arkode, DenseOutputBetweenStepsHasOrderMinQ5) {
  // Outputs at 12 times that move within the steps as the step count doubles. The dense output
  // is ARKODE's Hermite interpolant of degree min(q − 1, 4), O(h^min(q, 5)): with q = 6 the
  // sixth order of the step ends is not carried between them (solvers/arkode.h). The
  // error constant depends on where an output falls within its step, so the order is measured
  // over two halvings at once (factor 4 in h).
  for (const char* table :
       {"verner_8_5_6", "fehlberg_13_7_8", "dormand_prince_7_4_5", "zonneveld_5_3_4"}) {
    SCOPED_TRACE(table);
    const int order_expected = std::min(find_arkode_table(table)->order, 5);
    Oscillator ode(1.3);
    const double t1 = 10.0;
    std::vector<double> t_out{0.0};
    for (int j = 0; j < 12; ++j) t_out.push_back(t1 * (j + 0.3) / 12);
    t_out.push_back(t1);
    std::vector<double> errors;
    for (int steps = 40; steps <= 640; steps *= 2) {
      Arkode arkode(fixed(table, steps));
      Eigen::VectorXd y = ode.exact(0.0);
      Recorder rec;
      ASSERT_TRUE(arkode.integrate(ode, t_out, y, &rec).ok());
      ASSERT_EQ(rec.times, t_out);
      double error = 0.0;
      for (size_t i = 1; i + 1 < t_out.size(); ++i) {
        error = std::max(error, (rec.states[i] - ode.exact(t_out[i])).cwiseAbs().maxCoeff());
      }
      errors.push_back(error);
    }
    for (size_t k = 0; k + 2 < errors.size(); ++k) {
      const double order = std::log2(errors[k] / errors[k + 2]) / 2.0;
      record(std::string(table) + "_dense_order_" + std::to_string(40 << k), order);
      EXPECT_GE(order, order_expected - 0.25) << "errors " << errors[k] << ", " << errors[k + 2];
      EXPECT_LE(order, order_expected + 0.25) << "errors " << errors[k] << ", " << errors[k + 2];
    }
  }
}

TEST(Arkode, RepeatedCallsGiveIdenticalResults) {
  // The ERKStep memory is re-initialised, not re-created, between calls: the same call must give
  // the same bits, and a call with another system of the same size, or of another size, must
  // not see the last one.
  for (const ArkodeOptions& o : {adaptive(1e-9, 1e-11), fixed("verner_8_5_6", 11)}) {
    SCOPED_TRACE(o.steps > 0 ? "fixed" : "adaptive");
    Oscillator slow(1.0), fast(2.0);
    Linear other(Eigen::Vector3d(-1.0, 0.5, 2.0));
    Arkode arkode(o);
    ASSERT_NO_FATAL_FAILURE(check_repeated_calls(arkode, slow, fast, &other));
  }
}

// ---------------------------------------------------------------------------------------------
// The variational equations in the state

TEST(ArkodeSensitivities, AgreeWithCentralDifferencesOfTheFinalState) {
  // Column j of S(1) is ∂x(1)/∂x(0)_j (kState) or ∂x(1)/∂v(0)_j (kVelocity). At fixed steps the
  // variational equations integrated with x are the exact derivative of the discrete flow, so
  // fourth-order central differences of the same flow (truncation and round-off ≈ ε^(4/5)
  // relative) agree to kFdTol. Adaptive steps differentiate the flow of the exact equations to
  // the tolerance: against differences of a tight integration (rtol 1e-13, noise 1e-13 / h with
  // h = 1e-4), to 1e-6.
  const PaperCase c;
  const Eigen::VectorXd q0 = c.ik(kP1, "up"), v0 = c.ik(kP2, "up") - q0;
  GeodesicOde plain(c.metric, GeodesicOde::Sensitivity::kNone);
  const double ends[2] = {0.0, 1.0};
  Eigen::VectorXd x0(6);
  x0 << q0, v0;
  using S = GeodesicOde::Sensitivity;
  for (const bool fixed_steps : {true, false}) {
    Arkode arkode(fixed_steps ? fixed("verner_8_5_6", 12) : adaptive(1e-10, 1e-12));
    Arkode tight(fixed_steps ? fixed("verner_8_5_6", 12) : adaptive(1e-13, 1e-15));
    const auto end_state = [&](const Eigen::VectorXd& x) {
      Eigen::VectorXd out = x;
      EXPECT_TRUE(tight.integrate(plain, ends, out, nullptr).ok());
      return out;
    };
    for (S s : {S::kVelocity, S::kState}) {
      SCOPED_TRACE(std::string(fixed_steps ? "fixed " : "adaptive ") +
                   (s == S::kState ? "state" : "velocity"));
      GeodesicOde ode(c.metric, s);
      const Eigen::VectorXd y = variational_end(arkode, s);
      double worst = 0.0;
      for (int j = 0; j < ode.sensitivity_count(); ++j) {
        const Eigen::VectorXd dir = Eigen::VectorXd::Unit(6, s == S::kState ? j : 3 + j);
        Eigen::VectorXd fd;
        if (fixed_steps) {
          fd = tests::central_difference4(end_state, x0, dir);
        } else {
          const double h = 1e-4;
          fd = (end_state(x0 + h * dir) - end_state(x0 - h * dir)) / (2 * h);
        }
        const Eigen::VectorXd column = y.segment(6 * (j + 1), 6);
        worst =
            std::max(worst, (fd - column).cwiseAbs().maxCoeff() / (1.0 + tests::max_abs(column)));
      }
      record(std::string(fixed_steps ? "fixed_" : "adaptive_") +
                 (s == S::kState ? "state" : "velocity"),
             worst);
      EXPECT_LE(worst, fixed_steps ? tests::kFdTol : 1e-6);
    }
  }
}

TEST(ArkodeSensitivities, TheBaseStateIsBitwiseThatOfThePlainIntegration) {
  // Every component takes the same steps, elementwise, and the steps are chosen on x alone:
  // fixed, or adaptive with zero error weights on the sensitivities. x integrated with its
  // sensitivities is x integrated alone, bit for bit (what base_state_ignores_sensitivities()
  // promises shooting), and so are the steps.
  const PaperCase c;
  const Eigen::VectorXd q0 = c.ik(kP1, "up"), v0 = c.ik(kP2, "up") - q0;
  for (const ArkodeOptions& o :
       {fixed("verner_8_5_6", 9), adaptive(1e-10, 1e-12), adaptive(1e-6, 1e-8),
        adaptive(1e-8, 1e-10, "dormand_prince_7_4_5"), adaptive(1e-8, 1e-10, "fehlberg_13_7_8")}) {
    SCOPED_TRACE(o.table + (o.steps > 0 ? " fixed" : " rtol " + std::to_string(o.rtol)));
    Arkode arkode(o);
    ASSERT_TRUE(arkode.base_state_ignores_sensitivities());
    GeodesicOde plain(c.metric, GeodesicOde::Sensitivity::kNone);
    Eigen::VectorXd x(6);
    plain.initial_state(q0, v0, x);
    const double ends[2] = {0.0, 1.0};
    const IntegrationResult alone = arkode.integrate(plain, ends, x, nullptr);
    ASSERT_TRUE(alone.ok()) << alone.message;
    using S = GeodesicOde::Sensitivity;
    for (S s : {S::kVelocity, S::kState}) {
      IntegrationResult with;
      const Eigen::VectorXd y = variational_end(arkode, s, &with);
      EXPECT_EQ(Eigen::VectorXd(y.head(6)), x);
      EXPECT_EQ(with.steps, alone.steps);
      EXPECT_EQ(with.error_test_failures, alone.error_test_failures);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The paper's case by shooting

/// Shoots the paper's line and returns its largest joint error over 201 samples against the
/// closed form IK(P1 + t (P2 − P1)).
double paper_shooting_error(const ArkodeOptions& options, BvpResult* out = nullptr) {
  const PaperCase c;
  const Eigen::VectorXd q_start = c.ik(kP1, "up"), q_goal = c.ik(kP2, "up");
  ShootingOptions o;
  o.tol = 1e-12;
  const std::vector<double> t = sample_times(201);
  Shooting shooting(o, std::make_unique<Arkode>(options));
  const BvpResult r = shooting.solve(BvpProblem{&c.metric, q_start, q_goal, t});
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.message;
  const double worst = r.trajectory.q.rows() == 201 ? paper_line_error(c, r.trajectory.q, t, "up")
                                                    : std::numeric_limits<double>::infinity();
  if (out != nullptr) *out = r;
  return worst;
}

TEST(ArkodeShooting, PaperCaseMatchesClosedFormWithFewerEvaluationsThanRk4) {
  // Verner's order-6 pair against RK4-50, the fewest RK4 steps whose samples are within 1e-10 of
  // the closed form (800 right-hand sides per solve without samples, results/BENCHMARKS.md).
  // The step ends are within 1e-10 at 5 steps (166 right-hand sides); between them the samples
  // come from the fifth-order dense output, which needs 18 (582): 20 here, for margin. Adaptive
  // steps hold the error test on the base state alone (the sensitivities ride along): at rtol
  // 1e-10 the step ends are within it, but the steps are long enough (58 per solve, measured)
  // for the dense output between them to be 1.9e-9 off; rtol 1e-12 brings every sample within
  // 1e-10. The evaluations counted are a solve's without samples, as the benchmarks time it.
  struct Case {
    const char* label;
    ArkodeOptions options;
    double sample_tol;  ///< on every one of the 201 samples
    long max_rhs;       ///< per solve without samples
  };
  const Case cases[] = {{"fixed_5", fixed("verner_8_5_6", 5), 1e-7, 200},
                        {"fixed_20", fixed("verner_8_5_6", 20), 1e-10, 700},
                        {"adaptive_1e-10", adaptive(1e-10, 1e-12), 5e-9, 600},
                        {"adaptive_1e-12", adaptive(1e-12, 1e-14), 1e-10, 1200}};
  const PaperCase paper;
  const Eigen::VectorXd q_start = paper.ik(kP1, "up"), q_goal = paper.ik(kP2, "up");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.label);
    BvpResult r;
    const double error = paper_shooting_error(c.options, &r);
    ShootingOptions o;
    o.tol = 1e-10;             // the benchmarks' tol
    o.error_estimate = false;  // the solve's own evaluations (eq T19's estimate adds two shots)
    Shooting shooting(o, std::make_unique<Arkode>(c.options));
    const BvpResult timed = shooting.solve(BvpProblem{&paper.metric, q_start, q_goal, {}});
    ASSERT_EQ(timed.status, SolveStatus::kConverged) << timed.message;
    record(std::string(c.label) + "_worst_q", error);
    record(std::string(c.label) + "_iterations", timed.iterations);
    record(std::string(c.label) + "_rhs_evaluations", static_cast<double>(timed.rhs_evaluations));
    record(std::string(c.label) + "_integrator_steps",
           static_cast<double>(timed.statistics.shooting.value().integrator_steps));
    EXPECT_LE(error, c.sample_tol);
    EXPECT_LE(timed.rhs_evaluations, c.max_rhs);
    if (c.options.steps == 5) {
      // The samples at the step ends t = k / 5 (every 40th) are the integrated states.
      double worst_end = 0.0;
      for (int i = 0; i <= 200; i += 40) {
        const Eigen::VectorXd exact = paper.ik(kP1 + (i / 200.0) * (kP2 - kP1), "up");
        worst_end =
            std::max(worst_end, (r.trajectory.q.row(i).transpose() - exact).cwiseAbs().maxCoeff());
      }
      record("fixed_5_worst_q_at_step_ends", worst_end);
      EXPECT_LE(worst_end, 1e-10);
    }
  }
}

TEST(ArkodeShooting, RepeatedSolvesAreIdentical) {
  // The solver's ERKStep memories serve the variational shots, the plain shots (fixed steps)
  // and the sampling pass; nothing of one solve may leak into the next.
  for (const ArkodeOptions& options : {adaptive(1e-10, 1e-12), fixed("verner_8_5_6", 10)}) {
    check_repeated_solves_identical(std::make_unique<Arkode>(options));
  }
}

TEST(ArkodeShooting, SingularMetricOnThePathIsReported) {
  // The straight task line from P1 radially outwards at speed 3 reaches the workspace boundary
  // (the stretched arm θ3 = 0, where G is singular) at t ≈ 0.05 (see the CVODE test of the same
  // name for the raised threshold). Adaptive steps shrink onto it until the metric refuses a
  // stage: a singular metric. Fixed steps may step across it, a stage state overflowing first:
  // then a failure that says where, never NaN.
  PaperCase c;
  c.metric.set_singular_rcond(1e-6);
  const Eigen::Vector3d out = (kP1 - c.robot.shoulder()).normalized();
  const Eigen::VectorXd q_start = c.ik(kP1, "up");
  TaskJet jet;
  c.robot.task_map().evaluate(q_start, jet);
  ShootingOptions o;
  o.initial_velocity = Eigen::Matrix3d(jet.J).partialPivLu().solve(3.0 * out);
  o.max_iterations = 3;
  for (const ArkodeOptions& options : {adaptive(1e-10, 1e-12), fixed("verner_8_5_6", 400)}) {
    SCOPED_TRACE(options.steps > 0 ? "fixed" : "adaptive");
    Shooting shooting(o, std::make_unique<Arkode>(options));
    const BvpResult r = shooting.solve(BvpProblem{&c.metric, q_start, c.ik(kP2, "up"), {}});
    if (options.steps == 0) {
      EXPECT_EQ(r.status, SolveStatus::kSingularMetric) << r.message;
      EXPECT_NE(r.message.find("singular"), std::string::npos) << r.message;
    } else {
      EXPECT_NE(r.status, SolveStatus::kConverged) << r.message;
      EXPECT_NE(r.message.find("non-finite at t = 0.05"), std::string::npos) << r.message;
    }
    EXPECT_EQ(r.message.find("nan"), std::string::npos) << r.message;
    EXPECT_FALSE(std::isnan(r.boundary_error));
  }
}

// ---------------------------------------------------------------------------------------------
// Failures

TEST(ArkodeFailure, TooMuchWorkNamesTheFlag) {
  ArkodeOptions o = adaptive(1e-10, 1e-12);
  o.max_steps = 5;
  Arkode arkode(o);
  check_too_much_work(arkode, "ARK_TOO_MUCH_WORK");
}

TEST(ArkodeFailure, RightHandSideFailuresNameTheFlag) {
  // ERKStep gives up on any failure of F, recoverable or not: at t0 (the first F) with
  // ARK_RHSFUNC_FAIL, in a stage with ARK_RHSFUNC_FAIL (< 0) or ARK_UNREC_RHSFUNC_ERR (> 0).
  const RhsFailureCase cases[] = {
      {-1.0, -1, IntegrationStatus::kRhsFailed, "ARK_RHSFUNC_FAIL"},
      {0.5, -1, IntegrationStatus::kRhsFailed, "ARK_RHSFUNC_FAIL"},
      {-1.0, 1, IntegrationStatus::kRhsFailed, "ARK_RHSFUNC_FAIL"},
      {0.5, 1, IntegrationStatus::kRhsFailed, "ARK_UNREC_RHSFUNC_ERR"},
      {-1.0, 0, IntegrationStatus::kNonFinite, "ARK_RHSFUNC_FAIL"},
      {0.5, 0, IntegrationStatus::kNonFinite, "ARK_UNREC_RHSFUNC_ERR"},
  };
  for (const RhsFailureCase& c : cases) {
    for (const ArkodeOptions& o : {adaptive(1e-8, 1e-10), fixed("verner_8_5_6", 7)}) {
      SCOPED_TRACE(std::string(o.steps > 0 ? "fixed " : "adaptive ") + c.flag + " code " +
                   std::to_string(c.code) + " after " + std::to_string(c.t_fail));
      Arkode arkode(o);
      Eigen::VectorXd y;
      const IntegrationResult r = check_rhs_failure(arkode, c, y);
      if (c.t_fail > 0.0) {
        EXPECT_LE(std::abs(y[0] - std::exp(-r.t_reached)), 1e-7);
      }
    }
  }
}

TEST(ArkodeFailure, FailureInsideTheDenseOutputIsReported) {
  // The dense output (degree 4) evaluates F once inside the step it interpolates in, and ARKODE
  // ignores a failure there: the integrator must catch it. With 4 steps of h = 0.25 the output
  // at t = 0.6 is interpolated after the third step: F for the output at t0, ARKODE's at t0, 8
  // per step (Verner's stages), then the interpolant's, call 2 + 3·8 + 1, which fails here.
  class FailsOnCall final : public OdeSystem {
   public:
    explicit FailsOnCall(long n) : n_(n) {}
    int dimension() const override { return 1; }
    int rhs(double, VecIn y, VecOut ydot) override {
      ydot = -y;
      return ++calls_ == n_ ? -3 : 0;
    }

   private:
    long n_, calls_ = 0;
  };
  const long n = 2 + 3 * 8 + 1;
  FailsOnCall ode(n);
  Arkode arkode(fixed("verner_8_5_6", 4));
  ASSERT_EQ(arkode.table()->stages, 8);
  Eigen::VectorXd y = Eigen::VectorXd::Ones(1);
  const std::vector<double> t_out{0.0, 0.6, 1.0};
  Recorder rec;
  const IntegrationResult r = arkode.integrate(ode, t_out, y, &rec);
  EXPECT_EQ(r.status, IntegrationStatus::kRhsFailed) << r.message;
  EXPECT_NE(r.message.find("code -3"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("dense output at output t = 0.6"), std::string::npos) << r.message;
  EXPECT_EQ(r.rhs_evaluations, n);
  EXPECT_EQ(rec.times.size(), 1u) << "nothing is reported from a failed interpolation";
}

TEST(ArkodeFailure, InvalidOptionsNameTheField) {
  const auto make = [](const char* text) {
    const nlohmann::json node = nlohmann::json::parse(text);
    Params params(node, "integrator", nullptr);
    auto integrator = Arkode::from_params(params);
    params.finish();
    return integrator;
  };
  const auto expect_error = [&](const char* text, const std::string& field,
                                const std::string& says = "") {
    try {
      make(text);
      ADD_FAILURE() << text << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.path(), field) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"rtol": -1})", "integrator.rtol");
  expect_error(R"({"rtol": 0})", "integrator.rtol");
  expect_error(R"({"rtol": "tight"})", "integrator.rtol");
  expect_error(R"({"atol": 0})", "integrator.atol");
  expect_error(R"({"max_steps": 0})", "integrator.max_steps");
  expect_error(R"({"steps": -1})", "integrator.steps");
  expect_error(R"({"steps": 2.5})", "integrator.steps");
  expect_error(R"({"steps": 10, "rtol": 1e-8})", "integrator.rtol", "not both");
  expect_error(R"({"steps": 10, "atol": 1e-8})", "integrator.atol", "not both");
  expect_error(R"({"steps": 10, "max_steps": 100})", "integrator.max_steps", "not both");
  // An unknown table lists every one ARKODE has.
  expect_error(R"({"table": "verner_6_5"})", "integrator.table", "verner_8_5_6");
  expect_error(R"({"table": "VERNER_8_5_6"})", "integrator.table", "fehlberg_13_7_8");
  expect_error(R"({"table": "ARKODE_VERNER_8_5_6"})", "integrator.table", "knoth_wolke_3_3");
  expect_error(R"({"table": 3})", "integrator.table");
  // Knoth–Wolke has no embedding: fixed steps only.
  expect_error(R"({"table": "knoth_wolke_3_3"})", "integrator.table", "embedded");
  expect_error(R"({"method": "adams"})", "integrator.method");

  const auto defaults = make("{}");
  const auto& a = dynamic_cast<const Arkode&>(*defaults);
  EXPECT_EQ(a.options().table, "verner_8_5_6");
  EXPECT_EQ(a.options().steps, 0);
  EXPECT_EQ(a.options().rtol, 1e-10);
  EXPECT_EQ(a.options().atol, 1e-12);
  EXPECT_EQ(a.options().max_steps, 100000);
  EXPECT_TRUE(a.base_state_ignores_sensitivities());
  EXPECT_EQ(a.table()->order, 6);
  const auto good = make(R"({"table": "knoth_wolke_3_3", "steps": 40})");
  const auto& b = dynamic_cast<const Arkode&>(*good);
  EXPECT_EQ(b.options().table, "knoth_wolke_3_3");
  EXPECT_EQ(b.options().steps, 40);
  EXPECT_TRUE(b.base_state_ignores_sensitivities());
  // Every installed table is accepted, and the registry knows the integrator.
  for (const ArkodeTable& t : arkode_tables()) {
    const std::string text = R"({"table": ")" + t.name + R"(", "steps": 4})";
    EXPECT_NO_THROW(make(text.c_str())) << t.name;
  }
  const nlohmann::json node = nlohmann::json::parse(R"({"table": "dormand_prince_7_4_5"})");
  Params params(node, "integrator", nullptr);
  const auto registered = integrator_registry().find("arkode", "integrator.type").make(params);
  EXPECT_EQ(registered->name(), "arkode");
}

TEST(ArkodeFailure, OptionChecksGiveTheFieldAndTheMessageApart) {
  EXPECT_FALSE(ArkodeOptions{}.Check().has_value());
  EXPECT_FALSE(fixed("knoth_wolke_3_3", 10).Check().has_value());  // no embedding needed
  tests::expect_option_error(
      adaptive(1e-8, 1e-10, "knoth_wolke_3_3"), "table",
      "knoth_wolke_3_3 has no embedded method to estimate the error: adaptive stepping needs "
      "one; give steps");
  tests::expect_option_error(fixed("verner_8_5_6", -1), "steps",
                             "expected a positive integer (fixed steps) or 0 (adaptive), got -1");
  tests::expect_option_error(adaptive(1.5, 1e-10), "rtol", "expected a number in (0, 1), got 1.5");
  tests::expect_option_error(adaptive(1e-8, -1.0), "atol", "expected a positive number, got -1");
  ArkodeOptions o;
  o.max_steps = 0;
  tests::expect_option_error(o, "max_steps", "expected a positive integer, got 0");
  o.table = "no_such_table";
  const std::optional<OptionError> unknown = o.Check();
  ASSERT_TRUE(unknown.has_value());
  EXPECT_EQ(unknown->field, "table");
  EXPECT_EQ(unknown->message.rfind("unknown value \"no_such_table\" (no explicit table", 0), 0u)
      << unknown->message;
  // An integrator of invalid options says so in its status, with the same text.
  Oscillator ode(1.0);
  Eigen::VectorXd y = ode.exact(0.0);
  const double ends[2] = {0.0, 1.0};
  const IntegrationResult r = Arkode(o).integrate(ode, ends, y, nullptr);
  EXPECT_EQ(r.status, IntegrationStatus::kStepFailed);
  EXPECT_EQ(r.message, "arkode: invalid options: " + unknown->text());
  // From a config: steps with an adaptive option names the latter.
  const nlohmann::json node = nlohmann::json::parse(R"({"steps": 10, "atol": 1e-9})");
  Params params(node, "runs[0].integrator", nullptr);
  try {
    Arkode::from_params(params);
    ADD_FAILURE() << "steps with atol was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "runs[0].integrator.atol");
    EXPECT_STREQ(e.what(),
                 "runs[0].integrator.atol: only for adaptive stepping, which steps > 0 turns off; "
                 "give steps or atol, not both");
  }
}

TEST(ArkodeFailure, InvalidArgumentsAreStatuses) {
  Oscillator ode(1.0);
  Arkode arkode(adaptive(1e-8, 1e-10));
  Eigen::VectorXd y = ode.exact(0.0);
  const double one[1] = {0.0};
  const double backwards[2] = {1.0, 0.0};
  const double unsorted[3] = {0.0, 0.7, 0.5};
  EXPECT_EQ(arkode.integrate(ode, one, y, nullptr).status, IntegrationStatus::kStepFailed);
  EXPECT_EQ(arkode.integrate(ode, backwards, y, nullptr).status, IntegrationStatus::kStepFailed);
  Recorder rec;
  EXPECT_EQ(arkode.integrate(ode, unsorted, y, &rec).status, IntegrationStatus::kStepFailed);
  EXPECT_TRUE(rec.times.empty());
  Eigen::VectorXd wrong = Eigen::VectorXd::Zero(3);
  const double ends[2] = {0.0, 1.0};
  EXPECT_EQ(arkode.integrate(ode, ends, wrong, nullptr).status, IntegrationStatus::kStepFailed);
  Eigen::VectorXd nan = ode.exact(0.0);
  nan[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(arkode.integrate(ode, ends, nan, nullptr).status, IntegrationStatus::kNonFinite);
  // Options built by hand are checked too: a status, not an abort.
  ArkodeOptions bad;
  bad.table = "no_such_table";
  Arkode invalid(bad);
  EXPECT_EQ(invalid.table(), nullptr);
  const IntegrationResult r = invalid.integrate(ode, ends, y, nullptr);
  EXPECT_EQ(r.status, IntegrationStatus::kStepFailed);
  EXPECT_NE(r.message.find("table"), std::string::npos) << r.message;
  EXPECT_EQ(ode.calls, 0);
}

}  // namespace
}  // namespace geo
