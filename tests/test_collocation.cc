// Collocation (direct transcription solved with Ipopt) on the paper's case (docs/theory.md §7,
// finding 1: d = h = 0), whose arc-length geodesic is, by theorem, q(t) = IK(P1 + t (P2 − P1)) on
// one IK branch: a closed-form reference for the nodal values, the interpolant and the orders.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "collocation_test_support.h"
#include "core/params.h"
#include "solvers/collocation.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::collocation_options;
using tests::dense_jacobian;
using tests::kP1;
using tests::kP2;
using tests::paper_line_error;
using tests::PaperCase;
using tests::record;
using tests::sample_times;
using tests::StraightLine;

BvpResult solve_paper(const PaperCase& c, const CollocationOptions& o,
                      std::vector<double> t_samples, Eigen::VectorXd lower = {},
                      Eigen::VectorXd upper = {}) {
  const StraightLine line{c};
  Collocation solver(o);
  BvpProblem problem{&c.metric, line.q(0.0), line.q(1.0), std::move(t_samples)};
  problem.lower = std::move(lower);
  problem.upper = std::move(upper);
  return solver.solve(problem);
}

/// max_k |q_k − q(t_k)| over the nodes, read from a solve sampled at exactly the node times.
double nodal_error(const PaperCase& c, int nodes, CollocationScheme scheme) {
  const StraightLine line{c};
  CollocationOptions o = collocation_options(nodes, scheme);
  o.tol = 1e-13;             // well below the discretisation errors measured
  o.error_estimate = false;  // the grid's own error, unrefined (docs/theory.md eq T20)
  const BvpResult r = solve_paper(c, o, sample_times(nodes));
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.message;
  double worst = 0.0;
  for (int k = 0; k < nodes; ++k) {
    const double t = r.trajectory.t[static_cast<size_t>(k)];
    worst = std::max(worst, (r.trajectory.q.row(k).transpose() - line.q(t)).cwiseAbs().maxCoeff());
  }
  return worst;
}

/// A non-trivial point of the transcription: nodes near the paper's elbow-up path, random
/// velocities (so that f, ∂f/∂x and the midpoints are all exercised).
Eigen::VectorXd random_point(const PaperCase& c, int nodes, std::mt19937& rng) {
  const StraightLine line{c};
  Eigen::VectorXd x(6 * nodes);
  for (int k = 0; k < nodes; ++k) {
    x.segment(6 * k, 3) =
        line.q(static_cast<double>(k) / (nodes - 1)) + tests::random_vector(rng, 0.2);
    x.segment(6 * k + 3, 3) = tests::random_vector(rng, 1.0);
  }
  return x;
}

Eigen::VectorXd defects(CollocationTranscription& nlp, const Eigen::VectorXd& x) {
  Eigen::VectorXd g(nlp.constraints());
  EXPECT_TRUE(nlp.evaluate(x.data()));
  nlp.defects(g.data());
  return g;
}

Eigen::MatrixXd dense_hessian(CollocationTranscription& nlp, const Eigen::VectorXd& x,
                              const Eigen::VectorXd& lambda) {
  return tests::dense_hessian(
      nlp, [&](double* values) { return nlp.hessian(x.data(), lambda.data(), values); });
}

// ---------------------------------------------------------------------------------------------
// Derivatives of the transcription

class Transcription : public ::testing::TestWithParam<CollocationScheme> {};

TEST_P(Transcription, JacobianMatchesCentralDifferences) {
  const PaperCase c;
  std::mt19937 rng(7);
  constexpr int kNodes = 5;
  CollocationTranscription nlp(c.metric, kNodes, GetParam());
  ASSERT_EQ(nlp.variables(), 30);
  ASSERT_EQ(nlp.constraints(), 24);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd x = random_point(c, kNodes, rng);
    const Eigen::MatrixXd J = dense_jacobian(nlp, x);
    double worst = 0.0;
    for (int j = 0; j < nlp.variables(); ++j) {
      const Eigen::VectorXd e = Eigen::VectorXd::Unit(nlp.variables(), j);
      const Eigen::VectorXd fd = tests::central_difference4(
          [&](const Eigen::VectorXd& y) { return defects(nlp, y); }, x, e);
      worst = std::max(worst, (fd - J.col(j)).cwiseAbs().maxCoeff());
    }
    record("worst_jacobian_error", worst);
    EXPECT_LE(worst, tests::kFdTol * (1.0 + J.cwiseAbs().maxCoeff())) << "trial " << trial;
  }
  // Block banded: interval k's rows touch only nodes k and k + 1.
  const Eigen::MatrixXd J = dense_jacobian(nlp, random_point(c, kNodes, rng));
  EXPECT_EQ(J.block(0, 12, 6, 18).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(J.block(18, 0, 6, 18).cwiseAbs().maxCoeff(), 0.0);
}

TEST_P(Transcription, HessianMatchesSecondDifferencesOfTheLagrangian) {
  // wᵀ H u against the polarised second difference of L(x) = λᵀ d(x).
  const PaperCase c;
  std::mt19937 rng(8);
  constexpr int kNodes = 4;
  CollocationTranscription nlp(c.metric, kNodes, GetParam());
  const Eigen::VectorXd x = random_point(c, kNodes, rng);
  Eigen::VectorXd lambda(nlp.constraints());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = tests::uniform(rng, -1.0, 1.0);
  const Eigen::MatrixXd H = dense_hessian(nlp, x, lambda);
  const auto L = [&](const Eigen::VectorXd& y) { return lambda.dot(defects(nlp, y)); };
  const double worst = tests::worst_hessian_error(L, H, x, rng);
  record("worst_hessian_error", worst);
  EXPECT_LE(worst, 1e-5);
  // Zero multipliers give exactly zero (the square solve's case).
  EXPECT_EQ(dense_hessian(nlp, x, Eigen::VectorXd::Zero(nlp.constraints())).cwiseAbs().maxCoeff(),
            0.0);
}

INSTANTIATE_TEST_SUITE_P(Schemes, Transcription,
                         ::testing::Values(CollocationScheme::kHermiteSimpson,
                                           CollocationScheme::kTrapezoidal),
                         [](const auto& test) { return tests::scheme_name(test.param); });

// ---------------------------------------------------------------------------------------------
// The paper's geodesic

TEST(PaperCollocation, HermiteSimpsonMatchesTheClosedForm) {
  const PaperCase c;
  const StraightLine line{c};
  const std::vector<double> t = sample_times(201);
  const BvpResult r = solve_paper(c, CollocationOptions{}, t);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_NE(r.message.find("Solve_Succeeded"), std::string::npos) << r.message;
  EXPECT_EQ(r.boundary_error, 0.0);  // q_{N−1} is fixed to q_goal
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.rhs_evaluations, 0);
  EXPECT_LE(r.statistics.collocation.value().max_defect, 1e-10);
  EXPECT_EQ(r.statistics.collocation.value().variables, 300);
  EXPECT_EQ(r.statistics.collocation.value().constraints, 294);
  record("iterations", r.iterations);
  record("solve_time_s", r.solve_time_s);
  double worst_q = 0.0, worst_qd = 0.0;
  for (size_t i = 0; i < t.size(); ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    worst_q = std::max(worst_q,
                       (r.trajectory.q.row(row).transpose() - line.q(t[i])).cwiseAbs().maxCoeff());
    worst_qd = std::max(
        worst_qd, (r.trajectory.qd.row(row).transpose() - line.qd(t[i])).cwiseAbs().maxCoeff());
  }
  record("worst_q", worst_q);
  record("worst_qd", worst_qd);
  EXPECT_LE((r.initial_velocity - line.qd(0.0)).cwiseAbs().maxCoeff(), 1e-7);
  // Bounds from the measured errors (HS_50_ERRORS in the report) with a factor ~3 of margin.
  EXPECT_LE(worst_q, 3e-9);
  EXPECT_LE(worst_qd, 3e-8);
}

TEST(PaperCollocation, ObservedOrdersAreFourAndTwo) {
  const PaperCase c;
  for (const auto& [scheme, order, name] :
       {std::tuple{CollocationScheme::kHermiteSimpson, 4.0, "hermite_simpson"},
        std::tuple{CollocationScheme::kTrapezoidal, 2.0, "trapezoidal"}}) {
    SCOPED_TRACE(name);
    // h = 1/4, 1/8, 1/16, 1/32: the error ratio of successive halvings is 2^order.
    std::vector<double> errors;
    for (int nodes : {5, 9, 17, 33}) errors.push_back(nodal_error(c, nodes, scheme));
    tests::expect_observed_orders(errors, order, name);
  }
}

/// The largest joint error of a solve's samples against the closed form, elbow up.
double worst_sampled_q_error(const PaperCase& c, const BvpResult& r) {
  return paper_line_error(c, r.trajectory.q, r.trajectory.t, "up");
}

TEST(PaperCollocation, FourteenHermiteSimpsonNodesReachOneInHundredMillion) {
  // The node count the experiment configs cite: the smallest N whose interpolant (201 samples)
  // is within 1e-8 of the closed form. The nodal values alone get there from N = 9
  // (6.9e-9); between nodes the cubic Hermite of q adds its own O(h⁴) error.
  const PaperCase c;
  const std::vector<double> t = sample_times(201);
  const double at13 = worst_sampled_q_error(
      c, solve_paper(c, collocation_options(13, CollocationScheme::kHermiteSimpson), t));
  const double at14 = worst_sampled_q_error(
      c, solve_paper(c, collocation_options(14, CollocationScheme::kHermiteSimpson), t));
  record("error_13_nodes", at13);
  record("error_14_nodes", at14);
  EXPECT_GT(at13, 1e-8);
  EXPECT_LE(at14, 1e-8);
}

TEST(PaperCollocation, HessianModesTakeTheSameNewtonSteps) {
  // The system is square: with J nonsingular the primal step of Ipopt's KKT system is −J⁻¹ d
  // whatever the Hessian block, and with the zero objective the multipliers (hence the exact
  // Hessian) stay 0. Both modes therefore take the same steps: same solution, same count.
  const PaperCase c;
  CollocationOptions exact, lbfgs;
  lbfgs.hessian = CollocationOptions::Hessian::kLimitedMemory;
  const BvpResult a = solve_paper(c, exact, sample_times(51));
  const BvpResult b = solve_paper(c, lbfgs, sample_times(51));
  ASSERT_EQ(a.status, SolveStatus::kConverged) << a.message;
  ASSERT_EQ(b.status, SolveStatus::kConverged) << b.message;
  record("iterations_exact", a.iterations);
  record("iterations_limited_memory", b.iterations);
  EXPECT_LE(a.iterations, b.iterations);
  EXPECT_EQ(b.statistics.collocation.value().hessian_evaluations, 0);
  EXPECT_GT(a.statistics.collocation.value().hessian_evaluations, 0);
  EXPECT_LE(tests::max_abs(a.trajectory.q - b.trajectory.q), 1e-12);
  EXPECT_LE(tests::max_abs(a.trajectory.qd - b.trajectory.qd), 1e-12);
}

TEST(PaperCollocation, ReportsEveryIteration) {
  const PaperCase c;
  const StraightLine line{c};
  std::vector<int> iterations;
  std::vector<double> violations;
  // One grid: each grid of a mesh refinement numbers its iterations from 0 again.
  CollocationOptions one_grid;
  one_grid.error_estimate = false;
  Collocation solver{one_grid};
  BvpProblem problem{&c.metric, line.q(0.0), line.q(1.0), {}};
  problem.on_iteration = [&](int i, double violation) {
    iterations.push_back(i);
    violations.push_back(violation);
  };
  const BvpResult r = solver.solve(problem);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  ASSERT_EQ(iterations.size(), static_cast<size_t>(r.iterations + 1));  // 0 is the start
  for (size_t i = 0; i < iterations.size(); ++i) EXPECT_EQ(iterations[i], static_cast<int>(i));
  EXPECT_LE(violations.back(), 1e-10);
  EXPECT_TRUE(r.trajectory.empty());
}

// ---------------------------------------------------------------------------------------------
// Joint limits. A segment whose elbow angle θ3 peaks mid-way (closest approach to the shoulder
// at t = 1/2), so that a limit can cut the path with both ends inside it.

const Eigen::Vector3d kPa(1.2, -0.4, 1.0), kPb(1.2, 0.4, 1.0);

TEST(CollocationLimits, InactiveLimitsLeaveTheSolutionUnchanged) {
  const PaperCase c;
  const auto q = [&](double t) { return c.ik(kPa + t * (kPb - kPa), "up"); };
  const double peak = q(0.5)[2];
  ASSERT_GT(peak, q(0.0)[2] + 0.05);
  CollocationOptions o = collocation_options(20, CollocationScheme::kHermiteSimpson);
  const BvpProblem free_problem{&c.metric, q(0.0), q(1.0), sample_times(20)};
  BvpProblem limited = free_problem;
  limited.lower = Eigen::Vector3d(-3.0, -3.0, -3.0);
  limited.upper = Eigen::Vector3d(3.0, 3.0, peak + 0.01);
  const BvpResult a = Collocation(o).solve(free_problem);
  const BvpResult b = Collocation(o).solve(limited);
  ASSERT_EQ(a.status, SolveStatus::kConverged) << a.message;
  ASSERT_EQ(b.status, SolveStatus::kConverged) << b.message;
  // Both satisfy the same defects to 1e-10: their nodal values agree to that order.
  EXPECT_LE(tests::max_abs(a.trajectory.q - b.trajectory.q), 1e-9);
}

TEST(CollocationLimits, LimitCuttingTheGeodesicIsInfeasible) {
  // The defect system is square: a feasible point satisfies every defect and so is the discrete
  // geodesic itself; bounds cannot bend it into a different, bounded curve. A limit below its
  // peak leaves no feasible point, and Ipopt (after its restoration phase) says so. Its
  // iterates stay within the bounds at every node.
  const PaperCase c;
  const auto q = [&](double t) { return c.ik(kPa + t * (kPb - kPa), "up"); };
  const double cap = q(0.5)[2] - 0.01;
  BvpProblem problem{&c.metric, q(0.0), q(1.0), sample_times(20)};
  problem.lower = Eigen::Vector3d(-3.0, -3.0, -3.0);
  problem.upper = Eigen::Vector3d(3.0, 3.0, cap);
  const BvpResult r =
      Collocation(collocation_options(20, CollocationScheme::kHermiteSimpson)).solve(problem);
  EXPECT_EQ(r.status, SolveStatus::kInfeasible) << r.message;
  EXPECT_NE(r.message.find("Infeasible_Problem_Detected"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("joint limits"), std::string::npos) << r.message;
  ASSERT_EQ(r.trajectory.q.rows(), 20);  // sampled at the nodes
  EXPECT_LE(r.trajectory.q.col(2).maxCoeff(), cap);
  EXPECT_GT(r.statistics.collocation.value().max_defect, 1e-3);
}

TEST(CollocationLimits, EndpointOutsideTheLimitsIsInvalidInput) {
  const PaperCase c;
  const StraightLine line{c};
  BvpProblem problem{&c.metric, line.q(0.0), line.q(1.0), {}};
  problem.lower = Eigen::Vector3d(-1.0, -1.0, -1.0);
  problem.upper = Eigen::Vector3d(1.0, 1.0, 0.8);  // q_goal's θ3 is 0.895
  const BvpResult r = Collocation(CollocationOptions{}).solve(problem);
  EXPECT_EQ(r.status, SolveStatus::kInvalidInput);
  EXPECT_NE(r.message.find("q_goal"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("joint limits"), std::string::npos) << r.message;
}

// ---------------------------------------------------------------------------------------------
// Failures and options

TEST(CollocationStatus, IterationCapIsReported) {
  const PaperCase c;
  CollocationOptions o;
  o.max_iterations = 1;
  const BvpResult r = solve_paper(c, o, sample_times(11));
  tests::expect_iteration_cap(r);
  EXPECT_NE(r.message.find("max defect"), std::string::npos) << r.message;
  EXPECT_GT(r.statistics.collocation.value().max_defect, 1e-10);
}

TEST(CollocationStatus, TimeLimitIsReported) {
  // max_time_s bounds both Ipopt's CPU time and (through the iteration callback) wall time.
  const PaperCase c;
  CollocationOptions o;
  o.max_time_s = 1e-9;
  tests::expect_time_limit(solve_paper(c, o, {}));
}

TEST(CollocationStatus, StartOnSingularSetIsReported) {
  // θ3 = 0: det G = 0, the geodesic acceleration does not exist at node 0.
  const PaperCase c;
  const BvpProblem problem{&c.metric, Eigen::Vector3d(0.0, 0.5, 0.0),
                           Eigen::Vector3d(0.2, 0.6, 0.9), sample_times(11)};
  const BvpResult r = Collocation(CollocationOptions{}).solve(problem);
  EXPECT_EQ(r.status, SolveStatus::kSingularMetric) << r.message;
  EXPECT_NE(r.message.find("singular"), std::string::npos) << r.message;
  EXPECT_GT(r.statistics.collocation.value().singular_evaluations.value(), 0);
  EXPECT_TRUE(r.trajectory.empty());
}

TEST(CollocationStatus, IpoptNeverWritesToStdout) {
  const PaperCase c;
  for (int print_level : {0, 5}) {
    CollocationOptions o;
    o.print_level = print_level;
    ::testing::internal::CaptureStdout();
    ::testing::internal::CaptureStderr();
    const BvpResult r = solve_paper(c, o, {});
    const std::string out = ::testing::internal::GetCapturedStdout();
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(r.status, SolveStatus::kConverged) << r.message;
    EXPECT_EQ(out, "") << "print_level " << print_level;
    if (print_level == 0) {
      EXPECT_EQ(err, "");
    } else {
      EXPECT_NE(err.find("Number of Iterations"), std::string::npos) << err;
    }
  }
}

TEST(CollocationOptionsTest, FromParamsNamesTheBrokenField) {
  const struct {
    nlohmann::json bvp;
    std::string path, fragment;
  } cases[] = {
      {{{"nodes", 2}}, "bvp.nodes", ""},
      {{{"scheme", "rk"}}, "bvp.scheme", "\"hermite_simpson\" or \"trapezoidal\""},
      {{{"hessian", "bfgs"}}, "bvp.hessian", "\"exact\" or \"limited-memory\""},
      {{{"linear_solver", "ma27"}}, "bvp.linear_solver", "mumps"},
      {{{"print_level", 13}}, "bvp.print_level", ""},
      {{{"tol", -1.0}}, "bvp.tol", ""},
      {{{"max_time_s", 0.0}}, "bvp.max_time_s", ""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.bvp.dump());
    Params params(c.bvp, "bvp", nullptr);
    try {
      Collocation::from_params(params, 3, nullptr);
      ADD_FAILURE() << "no ConfigError";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.path(), c.path) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << e.what();
    }
  }
  // The registered entry reads the defaults and takes no integrator.
  const nlohmann::json bvp = {{"type", "collocation"}, {"nodes", 30}, {"scheme", "trapezoidal"}};
  Params params(bvp, "bvp", nullptr);
  const auto& entry = bvp_registry().find(params.string("type"), params.field("type"));
  const std::unique_ptr<BvpSolver> solver = entry.make(params, 3, nullptr);
  params.finish();
  EXPECT_EQ(solver->name(), "collocation");
  EXPECT_FALSE(solver->uses_integrator());
  const auto& o = static_cast<const Collocation&>(*solver).options();
  EXPECT_EQ(o.nodes, 30);
  EXPECT_EQ(o.scheme, CollocationScheme::kTrapezoidal);
  EXPECT_EQ(o.tol, 1e-10);
  EXPECT_EQ(o.max_iterations, 200);
}

}  // namespace
}  // namespace geo
