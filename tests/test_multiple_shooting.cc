// Multiple shooting (ShootingOptions::segments > 1) on the paper's arm with the arc-length
// metric, whose geodesics are, by theorem, q(t) = IK(p0 + t (p1 − p0)) on one IK branch
// (docs/theory.md §2): a closed-form reference for every trajectory below.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/experiment.h"
#include "integrator_test_support.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::kP1;
using tests::kP2;
using tests::PaperCase;
using tests::record;
using tests::sample_times;

ShootingOptions options(int segments) {
  ShootingOptions o;
  o.tol = 1e-12;
  o.max_iterations = 50;
  o.segments = segments;
  return o;
}

/// Max over the samples of |q − IK(p0 + t (p1 − p0))| on the elbow-up branch.
double closed_form_error(const PaperCase& c, const Trajectory& traj, const Eigen::Vector3d& p0,
                         const Eigen::Vector3d& p1) {
  double worst = 0.0;
  for (size_t i = 0; i < traj.t.size(); ++i) {
    const Eigen::VectorXd q = c.ik(p0 + traj.t[i] * (p1 - p0), "up");
    worst = std::max(
        worst, (traj.q.row(static_cast<Eigen::Index>(i)).transpose() - q).cwiseAbs().maxCoeff());
  }
  return worst;
}

// ---------------------------------------------------------------------------------------------
// The paper's case

TEST(MultipleShooting, PaperCaseMatchesTheClosedFormAndSingleShooting) {
  // The same RK4 step h = 1/400 as single shooting with 400 steps: each segment of length 1/S
  // takes ceil(400/S) steps (S = 3 puts the nodes 1/3, 2/3 between samples).
  const PaperCase c;
  const Eigen::VectorXd q_start = c.ik(kP1, "up"), q_goal = c.ik(kP2, "up");
  const BvpProblem problem{&c.metric, q_start, q_goal, sample_times(201)};
  Shooting single(options(1), std::make_unique<Rk4>(400));
  const BvpResult one = single.solve(problem);
  ASSERT_EQ(one.status, SolveStatus::kConverged) << one.message;
  for (int S : {2, 3, 4, 8}) {
    SCOPED_TRACE("segments = " + std::to_string(S));
    Shooting shooting(options(S), std::make_unique<Rk4>((400 + S - 1) / S));
    const BvpResult r = shooting.solve(problem);
    ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
    EXPECT_LE(r.boundary_error, 1e-12);
    const ShootingStatistics& statistics = r.statistics.shooting.value();
    EXPECT_EQ(statistics.segments, S);
    EXPECT_LE(statistics.max_continuity_defect, 1e-12);
    EXPECT_EQ(statistics.integrator_steps, statistics.integrations * ((400 + S - 1) / S));
    EXPECT_NE(r.message.find("converged after"), std::string::npos) << r.message;
    ASSERT_EQ(r.trajectory.q.rows(), 201);
    EXPECT_EQ(r.trajectory.t, problem.t_samples);
    ASSERT_TRUE(r.trajectory.qddd.allFinite());
    // RK4's global error at h = 1/400 is ~1e-11 here (test_shooting.cc); 1e-8 is the issue's
    // accuracy for the joint trajectory, and the two solutions differ by the two discretisation
    // errors only.
    const double err = closed_form_error(c, r.trajectory, kP1, kP2);
    const double vs_single = tests::max_abs(r.trajectory.q - one.trajectory.q);
    record("closed_form_error_S" + std::to_string(S), err);
    record("vs_single_S" + std::to_string(S), vs_single);
    EXPECT_LE(err, 1e-8);
    EXPECT_LE(vs_single, 1e-11);
    EXPECT_LE(tests::max_abs(r.trajectory.qd - one.trajectory.qd), 1e-10);
    EXPECT_LE(tests::max_abs(r.trajectory.qddd - one.trajectory.qddd), 1e-7);
    EXPECT_LE((r.initial_velocity - one.initial_velocity).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(MultipleShooting, NewtonConvergesQuadratically) {
  // e_k = max |R| after k iterations (the cap stops the solve there): both the boundary error
  // and the continuity defects, which start at O(0.1) from the joint-line guess.
  const PaperCase c;
  const BvpProblem problem{&c.metric, c.ik(kP1, "up"), c.ik(kP2, "up"), {}};
  for (int S : {2, 4, 8}) {
    SCOPED_TRACE("segments = " + std::to_string(S));
    std::vector<double> e, boundary, seen;
    for (int k = 0; k <= 4; ++k) {
      ShootingOptions o = options(S);
      o.tol = 1e-300;  // never met
      o.max_iterations = k;
      Shooting shooting(o, std::make_unique<Rk4>(400 / S));
      BvpProblem p = problem;
      if (k == 4) p.on_iteration = [&](int, double error) { seen.push_back(error); };
      const BvpResult r = shooting.solve(p);
      ASSERT_EQ(r.status, SolveStatus::kMaxIterations) << r.message;
      e.push_back(std::max(r.boundary_error, r.statistics.shooting.value().max_continuity_defect));
      boundary.push_back(r.boundary_error);
      record(std::string("S").append(std::to_string(S)).append("_e").append(std::to_string(k)),
             e.back());
    }
    // The callback sees the boundary error of each iterate: those of the capped runs.
    EXPECT_EQ(seen, boundary);
    EXPECT_GT(e[0], 1e-3);
    for (size_t k = 0; k + 1 < e.size(); ++k) {
      EXPECT_LT(e[k + 1], e[k]);
      // e_{k+1} <= C e_k² while above round-off; observed C <= 2.8 (the first step from the
      // joint line, S = 8), 0.2 to 0.7 afterwards.
      if (e[k] > 1e-10) {
        EXPECT_LE(e[k + 1], 5.0 * e[k] * e[k]) << "k = " << k;
      }
      if (k + 2 < e.size() && e[k + 1] > 1e-10) {
        EXPECT_LT(e[k + 2] / e[k + 1], 0.1 * e[k + 1] / e[k]) << "k = " << k;
      }
    }
    EXPECT_LE(e[4], 1e-13);
  }
}

TEST(MultipleShooting, FiniteDifferenceJacobianFindsTheSameSolution) {
  const PaperCase c;
  const BvpProblem problem{&c.metric, c.ik(kP1, "up"), c.ik(kP2, "up"), sample_times(51)};
  Shooting exact(options(4), std::make_unique<Rk4>(100));
  ShootingOptions o = options(4);
  o.jacobian = ShootingOptions::Jacobian::kFiniteDifference;
  Shooting fd(o, std::make_unique<Rk4>(100));
  const BvpResult a = exact.solve(problem), b = fd.solve(problem);
  ASSERT_EQ(a.status, SolveStatus::kConverged) << a.message;
  ASSERT_EQ(b.status, SolveStatus::kConverged) << b.message;
  EXPECT_LE((a.initial_velocity - b.initial_velocity).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LE(tests::max_abs(a.trajectory.q - b.trajectory.q), 1e-10);
}

// ---------------------------------------------------------------------------------------------
// The point of the feature: a long motion

TEST(MultipleShooting, LongMotionDefeatsSingleShootingButNotFourSegments) {
  // A 2.33-long end-effector line (8.5 times the paper's), elbow up, from (1.7, 0.4, −0.1) to
  // (−0.2, −0.85, −0.6): q turns by (−2.03, −1.05, 1.01) rad, and the closed form keeps
  // |sin θ3| >= 0.69 and the wrist radius r >= 0.60, far from the singular set det G = r² s3² = 0.
  // Single shooting's first shot, from the joint-line velocity dq = q_goal − q_start, is itself a
  // geodesic, so its task path is the straight line p0 + t J(q_start) dq: it reaches the sphere
  // |p − shoulder| = l2 + l3 = 2 (θ3 = 0, where G is singular) at t ≈ 0.33, and the shot blows
  // up. From the joint-line nodes, each quarter-segment's line stays inside the workspace.
  // (Observed: S = 2 and 3 fail the same way; S = 4 converges in 7 iterations, 5 to 8 in 5 to 7.)
  const PaperCase c;
  const Eigen::Vector3d p0(1.7, 0.4, -0.1), p1(-0.2, -0.85, -0.6);
  const Eigen::VectorXd q_start = c.ik(p0, "up"), q_goal = c.ik(p1, "up");
  ASSERT_EQ(q_start.size(), 3);
  ASSERT_EQ(q_goal.size(), 3);
  for (int i = 0; i <= 100; ++i) {
    const Eigen::VectorXd q = c.ik(p0 + (i / 100.0) * (p1 - p0), "up");
    ASSERT_TRUE(tests::away_from_singularities(c.robot.params(), q, 0.25)) << "i = " << i;
  }
  TaskJet jet;
  c.robot.task_map().evaluate(q_start, jet);
  const Eigen::Vector3d guess_velocity = Eigen::Matrix3d(jet.J) * (q_goal - q_start);
  // |p0 + t w| = 2 (the shoulder is at the origin with d = h = 0): the smallest root t*.
  const Eigen::Vector3d start = jet.p;
  const double a = guess_velocity.squaredNorm(), b = start.dot(guess_velocity),
               cc = start.squaredNorm() - 4.0;
  const double t_exit = (-b + std::sqrt(b * b - a * cc)) / a;
  record("guess_leaves_reach_at", t_exit);
  EXPECT_LT(t_exit, 0.34);

  // The same RK4 step for both, h = 1/1600.
  const BvpProblem problem{&c.metric, q_start, q_goal, sample_times(201)};
  Shooting single(options(1), std::make_unique<Rk4>(1600));
  const BvpResult one = single.solve(problem);
  record("single_status", static_cast<double>(one.status));
  EXPECT_NE(one.status, SolveStatus::kConverged) << one.message;
  EXPECT_TRUE(one.status == SolveStatus::kIntegrationFailed ||
              one.status == SolveStatus::kSingularMetric)
      << one.message;
  EXPECT_NE(one.message.find("initial guess"), std::string::npos) << one.message;
  EXPECT_TRUE(one.trajectory.empty());

  Shooting four(options(4), std::make_unique<Rk4>(400));
  const BvpResult r = four.solve(problem);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_LE(r.boundary_error, 1e-12);
  EXPECT_LE(r.statistics.shooting.value().max_continuity_defect, 1e-12);
  ASSERT_EQ(r.trajectory.q.rows(), 201);
  const double err = closed_form_error(c, r.trajectory, p0, p1);
  record("closed_form_error", err);
  record("iterations", r.iterations);
  record("rhs_evaluations", static_cast<double>(r.rhs_evaluations));
  EXPECT_LE(err, 1e-8);
}

TEST(MultipleShooting, ShippedLongMotionConfigShowsTheSame) {
  const std::filesystem::path path = std::filesystem::path(__FILE__).parent_path().parent_path() /
                                     "experiments" / "configs" / "long_motion_3r.json";
  std::ifstream in(path);
  ASSERT_TRUE(in.good()) << path;
  Experiment ex = load_experiment(nlohmann::json::parse(in));
  ASSERT_EQ(ex.runs.size(), 5u);
  const RunOutcome single = run_one(ex, 0), multiple = run_one(ex, 1);
  EXPECT_EQ(single.bvp.status, SolveStatus::kIntegrationFailed) << single.bvp.message;
  // CVODE cannot step over the singular set the first shot runs into: it stalls short of it,
  // and the stall is reported as the singular metric it is.
  const RunOutcome cvode = run_one(ex, 2);
  EXPECT_EQ(cvode.bvp.status, SolveStatus::kSingularMetric) << cvode.bvp.message;
  EXPECT_NE(cvode.bvp.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << cvode.bvp.message;
  // Collocation from the same joint-line guess needs no shot to survive: it converges too.
  for (size_t i = 3; i < 5; ++i) {
    const RunOutcome colloc = run_one(ex, i);
    EXPECT_EQ(colloc.bvp.status, SolveStatus::kConverged) << colloc.bvp.message;
  }
  ASSERT_EQ(multiple.bvp.status, SolveStatus::kConverged) << multiple.bvp.message;
  ASSERT_TRUE(multiple.has_measures);
  // A straight task line at constant speed: L = |p1 − p0| and energy L².
  const double L = (Eigen::Vector3d(-0.2, -0.85, -0.6) - Eigen::Vector3d(1.7, 0.4, -0.1)).norm();
  EXPECT_LE(multiple.measures.straightness, 1e-9);
  EXPECT_NEAR(multiple.measures.length, L, 1e-9);
  EXPECT_NEAR(multiple.measures.energy, L * L, 1e-8);
  EXPECT_LE(multiple.measures.speed_variation, 1e-8);
}

// ---------------------------------------------------------------------------------------------
// The pieces of the Newton step

TEST(MultipleShooting, TransitionJacobianMatchesFiniteDifferencesOfTheResidual) {
  // At a point that is not a solution (the joint-line guess, nudged), S = 3: the assembled
  // Jacobian, from the segments' variational transition matrices, against central differences
  // of R(z). RK4 on the variational equations is the exact derivative of the RK4 map, so the
  // two agree to the differences' own error (kFdTol, relative to the scale of J).
  const PaperCase c;
  const BvpProblem problem{&c.metric, c.ik(kP1, "up"), c.ik(kP2, "up"), {}};
  Rk4 rk4(50);
  ShootingSystem system(problem, rk4, 3, ShootingOptions::Jacobian::kVariational);
  const int N = system.unknowns();
  ASSERT_EQ(N, 15);
  Eigen::VectorXd z(N);
  system.initial_guess(std::nullopt, z);
  for (int k = 0; k < N; ++k) z[k] += 0.01 * std::sin(1.0 + k);
  Eigen::VectorXd R(N);
  ASSERT_TRUE(system.evaluate(z, R, true)) << system.message;
  Eigen::MatrixXd J(N, N);
  system.assemble_jacobian(J);

  const auto residual = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd r(N);
    EXPECT_TRUE(system.evaluate(x, r, false)) << system.message;
    return r;
  };
  Eigen::MatrixXd J_fd(N, N);
  for (int k = 0; k < N; ++k)
    J_fd.col(k) = tests::central_difference(residual, z, Eigen::VectorXd::Unit(N, k));
  const double scale = std::max(1.0, tests::max_abs(J));
  record("jacobian_vs_fd", tests::max_abs(J - J_fd) / scale);
  EXPECT_LE(tests::max_abs(J - J_fd), tests::kFdTol * scale);
  // The −I blocks of the continuity conditions are there, exactly.
  EXPECT_EQ(J.block(0, 3, 6, 6), -Eigen::MatrixXd::Identity(6, 6));
  EXPECT_EQ(J.block(6, 9, 6, 6), -Eigen::MatrixXd::Identity(6, 6));

  // The finite-difference option builds the same blocks.
  ShootingSystem fd(problem, rk4, 3, ShootingOptions::Jacobian::kFiniteDifference);
  Eigen::VectorXd R_fd(N);
  ASSERT_TRUE(fd.evaluate(z, R_fd, true)) << fd.message;
  EXPECT_EQ(R_fd, R);
  Eigen::MatrixXd J_option(N, N);
  fd.assemble_jacobian(J_option);
  EXPECT_LE(tests::max_abs(J - J_option), tests::kFdTol * scale);

  // The condensed Newton step (elimination of the −I blocks) is the dense solve J dz = −R.
  ASSERT_TRUE(system.evaluate(z, R, true));
  Eigen::VectorXd dz(N);
  const double rcond = system.newton_step(R, dz, 1e-14);
  EXPECT_GT(rcond, 1e-6);
  const Eigen::VectorXd dense = J.partialPivLu().solve(-R);
  record("condensed_vs_dense_step", (dz - dense).cwiseAbs().maxCoeff());
  EXPECT_LE((dz - dense).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, dense.cwiseAbs().maxCoeff()));
}

TEST(MultipleShooting, SpeedDriftSeesEverySegment) {
  // S = 2 with x_1 placed exactly at the end of the first segment: the speed q̇ᵀGq̇ is the same
  // at both ends of both segments (up to RK4's error), so the drift is ~0. Scaling v_1 by
  // (1 + δ) changes the speed of the second segment only, by (1 + δ)² − 1: the check must see it.
  const PaperCase c;
  const BvpProblem problem{&c.metric, c.ik(kP1, "up"), c.ik(kP2, "up"), {}};
  Rk4 rk4(200);
  ShootingSystem system(problem, rk4, 2, ShootingOptions::Jacobian::kVariational);
  Eigen::VectorXd z(system.unknowns()), R(system.unknowns());
  system.initial_guess(std::nullopt, z);
  ASSERT_TRUE(system.evaluate(z, R, false)) << system.message;
  z.segment(3, 6) += R.head(6);  // x_1 = φ_0(x_0)
  ASSERT_TRUE(system.evaluate(z, R, false)) << system.message;
  EXPECT_LE(R.head(6).cwiseAbs().maxCoeff(), 1e-15);
  const double resolved = system.speed_drift(z);
  record("drift_resolved", resolved);
  EXPECT_LE(resolved, 1e-9);
  const double delta = 1e-3;
  z.segment(6, 3) *= 1.0 + delta;
  ASSERT_TRUE(system.evaluate(z, R, false)) << system.message;
  EXPECT_NEAR(system.speed_drift(z), (1.0 + delta) * (1.0 + delta) - 1.0, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Validation

TEST(MultipleShooting, InvalidSegmentsAreRejectedNamingTheField) {
  const PaperCase c;
  const BvpProblem problem{&c.metric, c.ik(kP1, "up"), c.ik(kP2, "up"), {}};
  for (int S : {0, -2, 1001}) {
    ShootingOptions o = options(S);
    std::string error;
    EXPECT_FALSE(o.IsValid(3, &error));
    EXPECT_EQ(error.rfind("segments:", 0), 0u) << error;
    Shooting shooting(o, std::make_unique<Rk4>(100));
    const BvpResult r = shooting.solve(problem);
    EXPECT_EQ(r.status, SolveStatus::kInvalidInput) << r.message;
    EXPECT_NE(r.message.find("segments"), std::string::npos) << r.message;
    EXPECT_EQ(r.rhs_evaluations, 0);
  }
  for (const char* text : {R"({"segments": 0})", R"({"segments": 1001})", R"({"segments": 2.5})",
                           R"({"segments": "4"})"}) {
    const nlohmann::json node = nlohmann::json::parse(text);
    Params params(node, "bvp", nullptr);
    try {
      Shooting::from_params(params, 3, std::make_unique<Rk4>(100));
      ADD_FAILURE() << text << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.path(), "bvp.segments") << e.what();
    }
  }
  const nlohmann::json node = nlohmann::json::parse(R"({"segments": 1000})");
  Params params(node, "bvp", nullptr);
  const auto solver = Shooting::from_params(params, 3, std::make_unique<Rk4>(100));
  EXPECT_EQ(dynamic_cast<const Shooting&>(*solver).options().segments, 1000);
}

}  // namespace
}  // namespace geo
