// Single shooting on the paper's case (docs/theory.md §7, finding 1: d = h = 0). The arc-length
// geodesic between two IK solutions is, by theorem, q(t) = IK(P1 + t (P2 − P1)) on the same branch:
// a closed-form reference for the trajectory, its derivatives and every measure.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/experiment.h"
#include "experiments/measures.h"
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
using tests::sample_times;
using tests::StraightLine;

constexpr int kSamples = 201;

ShootingOptions paper_options() {
  ShootingOptions o;
  o.tol = 1e-12;
  o.max_iterations = 50;
  return o;
}

BvpResult solve(const PaperCase& c, const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_goal,
                const ShootingOptions& options,
                std::vector<double> t_samples = sample_times(kSamples)) {
  Shooting shooting(options, std::make_unique<Rk4>(400));
  const BvpProblem problem{&c.metric, q_start, q_goal, std::move(t_samples)};
  return shooting.solve(problem);
}

bool all_finite(const Trajectory& traj) {
  return traj.q.allFinite() && traj.qd.allFinite() && traj.qdd.allFinite() && traj.qddd.allFinite();
}

// ---------------------------------------------------------------------------------------------
// Inverse kinematics (docs/theory.md §7, finding 1)

TEST(PaperIk, ReachableReadingMatchesModelDoc) {
  const PaperCase c;
  const Eigen::VectorXd up1 = c.ik(kP1, "up"), up2 = c.ik(kP2, "up");
  const Eigen::VectorXd down1 = c.ik(kP1, "down"), down2 = c.ik(kP2, "down");
  ASSERT_EQ(up1.size(), 3);
  ASSERT_EQ(up2.size(), 3);
  ASSERT_EQ(down1.size(), 3);
  ASSERT_EQ(down2.size(), 3);
  // docs/theory.md §7 quotes 6 decimals.
  EXPECT_LE((up1 - Eigen::Vector3d(0.036230, 0.509484, 0.787968)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE((up2 - Eigen::Vector3d(0.207950, 0.566151, 0.895163)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE((down1 - Eigen::Vector3d(0.036230, 1.297451, -0.787968)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE((down2 - Eigen::Vector3d(0.207950, 1.461313, -0.895163)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR((kP2 - kP1).norm(), 0.272777, 1e-6);
}

TEST(PaperIk, ForwardOfInverseIsIdentity) {
  std::mt19937 rng(40);
  for (int trial = 0; trial < 1000; ++trial) {
    const PaperMobile3rParams p = tests::random_params(rng);
    const PaperMobile3r robot(p);
    // A reachable target: the forward map of a configuration with θ1 facing it (r > 0).
    const Eigen::Vector3d q = tests::random_regular_angles(rng, p, 0.05);
    TaskJet jet;
    robot.task_map().evaluate(q, jet);
    for (const char* elbow : {"up", "down"}) {
      const IkResult ik = position_ik(robot, jet.p, {{"elbow", elbow}});
      ASSERT_TRUE(ik.ok) << ik.message;
      EXPECT_EQ(ik.q[2] > 0.0, std::string(elbow) == "up");
      TaskJet back;
      robot.task_map().evaluate(ik.q, back);
      // Distances are O(5); atan2/acos are accurate to a few ulps, amplified by the lever arm.
      EXPECT_LE((Eigen::Vector3d(back.p) - Eigen::Vector3d(jet.p)).norm(), 1e-12)
          << "q = " << q.transpose() << ", elbow " << elbow;
    }
  }
}

TEST(PaperIk, AsWrittenIsOutOfReach) {
  // d = h = 1 as printed: the shoulder is at (−1, 0, 1) and P1, P2 lie 2.18947 and 2.0138 from
  // it, beyond l2 + l3 = 2.
  const PaperMobile3r robot{PaperMobile3rParams{}};
  const IkResult ik1 = position_ik(robot, kP1, {{"elbow", "up"}});
  EXPECT_FALSE(ik1.ok);
  EXPECT_NE(ik1.message.find("2.18947"), std::string::npos) << ik1.message;
  EXPECT_NE(ik1.message.find("reach"), std::string::npos) << ik1.message;
  const IkResult ik2 = position_ik(robot, kP2, {{"elbow", "down"}});
  EXPECT_FALSE(ik2.ok);
  EXPECT_NE(ik2.message.find("2.0138"), std::string::npos) << ik2.message;
  EXPECT_NE(ik2.message.find("reach"), std::string::npos) << ik2.message;
}

// ---------------------------------------------------------------------------------------------
// The paper's geodesic against the closed form

void check_straight_line_geodesic(const char* elbow) {
  SCOPED_TRACE(std::string("elbow ") + elbow);
  const PaperCase c;
  const StraightLine line{c, elbow};
  const Eigen::VectorXd q_start = line.q(0.0), q_goal = line.q(1.0);
  ASSERT_EQ(q_start.size(), 3);
  ASSERT_EQ(q_goal.size(), 3);
  const BvpResult r = solve(c, q_start, q_goal, paper_options());
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_LE(r.boundary_error, 1e-12);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.rhs_evaluations, 0);
  const Trajectory& traj = r.trajectory;
  ASSERT_EQ(traj.t.size(), static_cast<size_t>(kSamples));
  ASSERT_EQ(traj.q.rows(), kSamples);
  ASSERT_TRUE(all_finite(traj));
  EXPECT_EQ(Eigen::VectorXd(traj.qd.row(0).transpose()), r.initial_velocity);

  // RK4 with h = 1/400 has a global error of order 1e-11 on this short, slow path; 1e-8 is the
  // accuracy the issue asks of the joint trajectory.
  double worst_q = 0.0, worst_qd = 0.0, worst_qdd = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const double t = traj.t[static_cast<size_t>(i)];
    EXPECT_EQ(t, static_cast<double>(i) / (kSamples - 1));
    worst_q = std::max(worst_q, (traj.q.row(i).transpose() - line.q(t)).cwiseAbs().maxCoeff());
    worst_qd = std::max(worst_qd, (traj.qd.row(i).transpose() - line.qd(t)).cwiseAbs().maxCoeff());
    if (i > 0 && i + 1 < kSamples) {
      worst_qdd =
          std::max(worst_qdd, (traj.qdd.row(i).transpose() - line.qdd(t)).cwiseAbs().maxCoeff());
    }
  }
  record("worst_q", worst_q);
  record("worst_qd", worst_qd);
  record("worst_qdd", worst_qdd);
  EXPECT_LE(worst_q, 1e-8);
  EXPECT_LE(worst_qd, 1e-8);
  // The reference q̈ is a central difference of the analytic q̇: its own error is ~ε^(2/3)
  // |q⃛| ≈ 1e-10, so 1e-7 bounds the sum with margin.
  EXPECT_LE(worst_qdd, 1e-7);

  // The exact jerk (the tangent map along the flow) against the fourth-order central difference
  // of the sampled q̈, spacing Δ = 1/200: truncation Δ⁴/30 |q⁽⁷⁾| ≈ 2e-11 |q⁽⁷⁾| and the RK4
  // error of q̈ (≈1e-11) amplified by 18/(12Δ) = 300: both far below 1e-7 (1 + |q⃛|).
  const double dt = 1.0 / (kSamples - 1);
  double worst_jerk = 0.0;
  for (int i = 2; i + 2 < kSamples; ++i) {
    const Eigen::RowVectorXd fd = (8.0 * (traj.qdd.row(i + 1) - traj.qdd.row(i - 1)) -
                                   (traj.qdd.row(i + 2) - traj.qdd.row(i - 2))) /
                                  (12.0 * dt);
    worst_jerk = std::max(worst_jerk, (fd - traj.qddd.row(i)).cwiseAbs().maxCoeff());
  }
  record("worst_jerk", worst_jerk);
  EXPECT_LE(worst_jerk, 1e-7 * (1.0 + max_abs(traj.qddd)));

  // Measures: a straight task path at constant speed |P2 − P1|, so length L = |P2 − P1| and
  // energy = L² on t ∈ [0, 1].
  const Eigen::MatrixXd task = task_points(c.robot, 0, traj.q);
  const Measures m = compute_measures(c.metric, traj, task, q_goal);
  const double L = (kP2 - kP1).norm();
  record("straightness", m.straightness);
  record("speed_variation", m.speed_variation);
  EXPECT_LE(m.straightness, 1e-9);
  EXPECT_NEAR(m.length, L, 1e-9);
  EXPECT_NEAR(m.energy, L * L, 1e-9);
  EXPECT_LE(m.speed_variation, 1e-8);
  EXPECT_LE(m.boundary_error, 1e-12);
  EXPECT_TRUE(std::isfinite(m.max_jerk));
  EXPECT_LE((Eigen::Vector3d(task.row(0).transpose()) - kP1).norm(), 1e-12);
  EXPECT_LE((Eigen::Vector3d(task.row(kSamples - 1).transpose()) - kP2).norm(), 1e-12);
}

TEST(PaperShooting, ElbowUpGeodesicIsTheStraightLine) { check_straight_line_geodesic("up"); }

TEST(PaperShooting, ElbowDownGeodesicIsTheStraightLine) { check_straight_line_geodesic("down"); }

TEST(PaperShooting, NewtonConvergesQuadratically) {
  // e_k = boundary error after k Newton iterations (the cap stops the solve there).
  const PaperCase c;
  const Eigen::VectorXd q_start = c.ik(kP1, "up"), q_goal = c.ik(kP2, "up");
  std::vector<double> e;
  for (int k = 0; k <= 4; ++k) {
    ShootingOptions o;
    o.tol = 1e-300;  // never met: every run stops at the cap
    o.max_iterations = k;
    const BvpResult r = solve(c, q_start, q_goal, o, {});
    ASSERT_EQ(r.status, SolveStatus::kMaxIterations) << r.message;
    ASSERT_EQ(r.iterations, k);
    e.push_back(r.boundary_error);
    std::string name = "e";  // not "e" + to_string(k): GCC 12 warns falsely (-Wrestrict)
    name += std::to_string(k);
    record(name, r.boundary_error);
  }
  // Quadratic: e_{k+1} <= C e_k² while e_k is above round-off (observed C ≈ 0.6), so the
  // number of correct digits doubles; and super-linear: the ratios e_{k+1}/e_k shrink.
  EXPECT_GT(e[0], 1e-3) << "the joint-space line is not already a solution";
  for (size_t k = 0; k + 1 < e.size(); ++k) {
    EXPECT_LT(e[k + 1], e[k]);
    if (e[k] > 1e-10) {
      EXPECT_LE(e[k + 1], 2.0 * e[k] * e[k]) << "k = " << k;
    }
    if (k + 2 < e.size() && e[k + 1] > 1e-10) {
      EXPECT_LT(e[k + 2] / e[k + 1], 0.1 * e[k + 1] / e[k]) << "k = " << k;
    }
  }
  EXPECT_LE(e[4], 1e-13);
}

TEST(PaperShooting, FiniteDifferenceJacobianFindsTheSameSolution) {
  const PaperCase c;
  const Eigen::VectorXd q_start = c.ik(kP1, "up"), q_goal = c.ik(kP2, "up");
  const BvpResult exact = solve(c, q_start, q_goal, paper_options());
  ShootingOptions o = paper_options();
  o.jacobian = ShootingOptions::Jacobian::kFiniteDifference;
  const BvpResult fd = solve(c, q_start, q_goal, o);
  ASSERT_EQ(exact.status, SolveStatus::kConverged) << exact.message;
  ASSERT_EQ(fd.status, SolveStatus::kConverged) << fd.message;
  EXPECT_LE((fd.initial_velocity - exact.initial_velocity).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LE(max_abs(fd.trajectory.q - exact.trajectory.q), 1e-10);
  // Central differences cost 2n = 6 extra shots per Jacobian.
  EXPECT_GT(fd.rhs_evaluations, exact.rhs_evaluations);
}

TEST(PaperShooting, Deterministic) {
  const PaperCase c;
  const Eigen::VectorXd q_start = c.ik(kP1, "up"), q_goal = c.ik(kP2, "up");
  Shooting shooting(paper_options(), std::make_unique<Rk4>(400));
  const BvpProblem problem{&c.metric, q_start, q_goal, sample_times(kSamples)};
  const BvpResult first = shooting.solve(problem);
  const BvpResult second = shooting.solve(problem);                    // same solver object
  const BvpResult fresh = solve(c, q_start, q_goal, paper_options());  // a new one
  for (const BvpResult* r : {&second, &fresh}) {
    EXPECT_EQ(r->status, first.status);
    EXPECT_EQ(r->iterations, first.iterations);
    EXPECT_EQ(r->rhs_evaluations, first.rhs_evaluations);
    EXPECT_EQ(r->boundary_error, first.boundary_error);
    EXPECT_EQ(r->initial_velocity, first.initial_velocity);
    EXPECT_EQ(r->trajectory.t, first.trajectory.t);
    EXPECT_EQ(r->trajectory.q, first.trajectory.q);
    EXPECT_EQ(r->trajectory.qd, first.trajectory.qd);
    EXPECT_EQ(r->trajectory.qdd, first.trajectory.qdd);
    EXPECT_EQ(r->trajectory.qddd, first.trajectory.qddd);
  }
}

// ---------------------------------------------------------------------------------------------
// Ends other than convergence are statuses with messages, never NaN or a crash

// The boundary error is +∞ (never NaN, never a misleading 0) when no iterate reached t = 1.
void expect_reported_values_finite(const BvpResult& r) {
  EXPECT_FALSE(r.message.empty());
  EXPECT_FALSE(std::isnan(r.boundary_error)) << r.message;
  if (r.trajectory.empty()) {
    EXPECT_GT(r.boundary_error, 0.0) << r.message;
  } else {
    EXPECT_TRUE(std::isfinite(r.boundary_error)) << r.message;
  }
  EXPECT_TRUE(r.initial_velocity.allFinite()) << r.message;
  EXPECT_TRUE(all_finite(r.trajectory)) << r.message;
}

TEST(ShootingStatus, IterationCapIsReported) {
  const PaperCase c;
  const Eigen::VectorXd q_start = c.ik(kP1, "up"), q_goal = c.ik(kP2, "up");
  ShootingOptions o = paper_options();
  o.max_iterations = 0;
  const BvpResult r = solve(c, q_start, q_goal, o);
  EXPECT_EQ(r.status, SolveStatus::kMaxIterations);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_NE(r.message.find("iteration"), std::string::npos) << r.message;
  expect_reported_values_finite(r);
  // The last iterate is the joint-space line's velocity, and it is still sampled; its miss is
  // the reported boundary error.
  EXPECT_EQ(r.initial_velocity, q_goal - q_start);
  ASSERT_EQ(r.trajectory.q.rows(), kSamples);
  const double miss = (r.trajectory.q.row(kSamples - 1).transpose() - q_goal).cwiseAbs().maxCoeff();
  EXPECT_NEAR(r.boundary_error, miss, 1e-14);
  EXPECT_GT(r.boundary_error, 1e-3);
}

TEST(ShootingStatus, StartOnSingularSetIsReported) {
  // θ3 = 1e-9: det G ∝ sin²θ3 ≈ 1e-18, far below the rcond threshold.
  const PaperCase c;
  const Eigen::Vector3d q_start(0.2, 0.5, 1e-9), q_goal(0.3, 0.6, 0.8);
  const BvpResult r = solve(c, q_start, q_goal, paper_options());
  EXPECT_EQ(r.status, SolveStatus::kSingularMetric) << r.message;
  EXPECT_NE(r.message.find("singular"), std::string::npos) << r.message;
  expect_reported_values_finite(r);
}

TEST(ShootingStatus, PathThroughStretchedArmIsNotConverged) {
  // Elbow up to elbow down: every joint path crosses θ3 = 0, where G is singular. The initial
  // geodesic runs into the workspace boundary (a straight task line meets the sphere of radius
  // l2 + l3 there) and the solve must end with a non-converged status, not NaN.
  const PaperCase c;
  const Eigen::Vector3d q_start(0.2, 0.5, 0.6), q_goal(0.3, 0.9, -0.6);
  const BvpResult r = solve(c, q_start, q_goal, paper_options());
  EXPECT_NE(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_NE(r.status, SolveStatus::kNotRun) << r.message;
  ::testing::Test::RecordProperty("end_status", std::string(ToString(r.status)));
  expect_reported_values_finite(r);
}

TEST(ShootingStatus, UnresolvedPathNearSingularityIsInaccurateNotConverged) {
  // A straight task line passing 0.01 from the waist axis (r = l2 c2 + l3 c23 = 0, where G is
  // singular): θ1 turns through nearly π within a few steps. With 400 RK4 steps Newton still
  // meets the boundary condition, but the speed q̇ᵀGq̇, constant on an exact geodesic, drifts:
  // the run must say so. With 16 times the steps the same path is resolved (RK4's error falls
  // by 16⁴) and converges.
  const PaperCase c;
  const Eigen::VectorXd q_start = c.ik(Eigen::Vector3d(0.5, 0.01, 1.0), "up");
  const Eigen::VectorXd q_goal = c.ik(Eigen::Vector3d(-0.5, 0.01, 1.0), "up");
  ShootingOptions o = paper_options();
  o.max_iterations = 100;
  // Not the time limit under test: the fine solve takes 0.25 s in Release and over 60 s (the
  // default limit) in the sanitizer build (docs/hardening.md).
  o.max_time_s = 900.0;
  const BvpProblem problem{&c.metric, q_start, q_goal, {}};
  Shooting coarse(o, std::make_unique<Rk4>(400));
  const BvpResult r_coarse = coarse.solve(problem);
  EXPECT_EQ(r_coarse.status, SolveStatus::kInaccurate) << r_coarse.message;
  EXPECT_LE(r_coarse.boundary_error, o.tol);
  EXPECT_NE(r_coarse.message.find("speed"), std::string::npos) << r_coarse.message;
  Shooting fine(o, std::make_unique<Rk4>(6400));
  const BvpResult r_fine = fine.solve(problem);
  EXPECT_EQ(r_fine.status, SolveStatus::kConverged) << r_fine.message;
}

TEST(ShootingStatus, OverflowingStageIsReportedWithoutNaN) {
  // l3 = 0.5: the joint-line guess for a line through the inner hole of the workspace makes a
  // stage state overflow. The failure must name the time, not a NaN configuration.
  PaperMobile3rParams p{.d = 0.0, .h = 0.0};
  p.l3 = 0.5;
  const PaperMobile3r robot(p);
  const ArcLengthMetric metric(robot);
  const Eigen::VectorXd q_start = position_ik(robot, Eigen::Vector3d(0.8, 0.01, 0.0), {}).q;
  const Eigen::VectorXd q_goal = position_ik(robot, Eigen::Vector3d(-0.8, 0.01, 0.0), {}).q;
  Shooting shooting(paper_options(), std::make_unique<Rk4>(400));
  const BvpResult r = shooting.solve(BvpProblem{&metric, q_start, q_goal, sample_times(kSamples)});
  EXPECT_NE(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_EQ(r.message.find("nan"), std::string::npos) << r.message;
  expect_reported_values_finite(r);
}

TEST(ShootingStatus, InvalidInputIsReportedWithTheBrokenRule) {
  const PaperCase c;
  const Eigen::VectorXd q_start = c.ik(kP1, "up"), q_goal = c.ik(kP2, "up");
  const auto expect_invalid = [&](const BvpProblem& problem, const ShootingOptions& options,
                                  const std::string& field) {
    Shooting shooting(options, std::make_unique<Rk4>(400));
    const BvpResult r = shooting.solve(problem);
    EXPECT_EQ(r.status, SolveStatus::kInvalidInput) << r.message;
    EXPECT_NE(r.message.find(field), std::string::npos) << r.message;
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(r.rhs_evaluations, 0);
    EXPECT_TRUE(r.trajectory.empty());
  };
  const BvpProblem good{&c.metric, q_start, q_goal, sample_times(kSamples)};
  expect_invalid(BvpProblem{nullptr, q_start, q_goal, {}}, paper_options(), "metric");
  expect_invalid(BvpProblem{&c.metric, Eigen::Vector2d(0.1, 0.2), q_goal, {}}, paper_options(),
                 "q_start");
  Eigen::VectorXd nan_goal = q_goal;
  nan_goal[1] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(BvpProblem{&c.metric, q_start, nan_goal, {}}, paper_options(), "finite");
  expect_invalid(BvpProblem{&c.metric, q_start, q_goal, {0.0, 0.5}}, paper_options(), "t_samples");
  expect_invalid(BvpProblem{&c.metric, q_start, q_goal, {0.0, 0.7, 0.5, 1.0}}, paper_options(),
                 "t_samples");
  ShootingOptions o = paper_options();
  o.tol = 0.0;
  expect_invalid(good, o, "tol");
  o = paper_options();
  o.max_iterations = -1;
  expect_invalid(good, o, "max_iterations");
  o = paper_options();
  o.min_step = 1.0;
  expect_invalid(good, o, "min_step");
  o = paper_options();
  o.initial_velocity = Eigen::Vector2d(0.1, 0.2);
  expect_invalid(good, o, "initial_velocity");
}

// ---------------------------------------------------------------------------------------------
// The experiment driver on the shipped configs

std::filesystem::path config_path(const char* name) {
  return std::filesystem::path(__FILE__).parent_path().parent_path() / "experiments" / "configs" /
         name;
}

nlohmann::json read_config(const char* name) {
  std::ifstream in(config_path(name));
  EXPECT_TRUE(in.good()) << config_path(name);
  return nlohmann::json::parse(in);
}

TEST(PaperExperiment, ShippedConfigReproducesTheStraightLine) {
  Experiment ex = load_experiment(read_config("paper_3r.json"));
  const PaperCase c;
  EXPECT_LE((ex.q_start - c.ik(kP1, "up")).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE((ex.q_goal - c.ik(kP2, "up")).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(ex.runs.size(), 5u);  // RK4 shooting, CVODE shooting ×2, collocation ×2
  const RunOutcome out = run_one(ex, 0);
  ASSERT_EQ(out.bvp.status, SolveStatus::kConverged) << out.bvp.message;
  ASSERT_TRUE(out.has_measures);
  EXPECT_EQ(out.bvp.trajectory.q.rows(), ex.samples);
  EXPECT_LE(out.measures.straightness, 1e-9);
  EXPECT_NEAR(out.measures.length, (kP2 - kP1).norm(), 1e-9);
  EXPECT_LE(out.measures.speed_variation, 1e-8);
  EXPECT_LE(out.measures.boundary_error, 1e-12);
}

TEST(PaperExperiment, AsWrittenConfigIsRefusedAsOutOfReach) {
  try {
    load_experiment(read_config("paper_3r_as_written.json"));
    FAIL() << "the as-written config must be refused";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "start.position");
    const std::string what = e.what();
    EXPECT_NE(what.find("2.18947"), std::string::npos) << what;
    EXPECT_NE(what.find("reach"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace geo
