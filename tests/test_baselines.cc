// Baseline planners and the experiment driver's closed-form reference, sweeps and repeats, on
// the paper's reachable case (docs/theory.md §7, finding 1: d = h = 0). The arc-length geodesic
// between two IK solutions on one branch is the cartesian line, a theorem (docs/theory.md §2): the
// baseline of that name is the closed form every solver is measured against.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/baselines.h"
#include "experiments/experiment.h"
#include "experiments/measures.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"
#include "test_support.h"

namespace geo {
namespace {

using nlohmann::json;
using tests::central_difference;
using tests::kFdStep;
using tests::kFdTol;
using tests::kP1;
using tests::kP2;
using tests::max_abs;
using tests::PaperCase;
using tests::record;

/// One derivative of a trajectory, picked by order (0 = q, 1 = q̇, ...).
Eigen::MatrixXd derivative(const Trajectory& t, int order) {
  const Eigen::MatrixXd* m[] = {&t.q, &t.qd, &t.qdd, &t.qddd};
  return *m[order];
}

/// Checks each derivative of a sampled plan against the central difference of the one below
/// it: `plan(ts)` samples the plan at times ts; the differences use steps ±kFdStep about t.
template <class Plan>
void expect_derivatives_match_differences(const Plan& plan, const std::vector<double>& times,
                                          const char* name) {
  double worst = 0.0;
  for (const double t : times) {
    const Trajectory around = plan({t - kFdStep, t, t + kFdStep});
    for (int order = 1; order <= 3; ++order) {
      const Eigen::MatrixXd lower = derivative(around, order - 1);
      const Eigen::VectorXd fd = (lower.row(2) - lower.row(0)).transpose() / (2.0 * kFdStep);
      const Eigen::VectorXd exact = derivative(around, order).row(1).transpose();
      const double err = max_abs(fd - exact);
      worst = std::max(worst, err);
      EXPECT_LE(err, kFdTol * std::max(1.0, max_abs(exact)))
          << name << " derivative " << order << " at t = " << t;
    }
  }
  record(std::string(name) + "_fd_error", worst);
}

const std::vector<double> kInterior = {0.013, 0.25, 0.5, 0.71, 0.987};

TEST(Baselines, JointInterpolationDerivativesMatchFiniteDifferences) {
  const Eigen::Vector3d q0(0.3, -1.2, 2.0), q1(-0.7, 0.4, 0.9);
  for (const BaselineKind kind : {BaselineKind::kJointLinear, BaselineKind::kQuintic}) {
    expect_derivatives_match_differences(
        [&](const std::vector<double>& t) { return interpolate_joints(kind, q0, q1, t); },
        kInterior, std::string(ToString(kind)).c_str());
  }
}

TEST(Baselines, QuinticHasZeroBoundaryVelocityAndAcceleration) {
  const Eigen::Vector3d q0(0.3, -1.2, 2.0), q1(-0.7, 0.4, 0.9);
  const Trajectory t = interpolate_joints(BaselineKind::kQuintic, q0, q1, {0.0, 0.5, 1.0});
  EXPECT_EQ(max_abs(t.q.row(0).transpose() - q0), 0.0);
  EXPECT_EQ(max_abs(t.q.row(2).transpose() - q1), 0.0);
  for (const int i : {0, 2}) {
    EXPECT_EQ(max_abs(t.qd.row(i)), 0.0) << i;
    EXPECT_EQ(max_abs(t.qdd.row(i)), 0.0) << i;
  }
  // s(1/2) = 1/2 by symmetry, with the peak velocity s'(1/2) = 15/8 and s''(1/2) = 0.
  EXPECT_NEAR(max_abs(t.q.row(1).transpose() - 0.5 * (q0 + q1)), 0.0, 1e-15);
  EXPECT_NEAR(max_abs(t.qd.row(1).transpose() - 15.0 / 8.0 * (q1 - q0)), 0.0, 1e-14);
  EXPECT_NEAR(max_abs(t.qdd.row(1)), 0.0, 1e-14);
}

TEST(Baselines, BranchOfAnIkSolutionIsFound) {
  const PaperCase c;
  std::string why;
  for (const char* elbow : {"up", "down"}) {
    const auto branch = ik_branch_of(c.robot, c.ik(kP1, elbow), &why);
    ASSERT_TRUE(branch) << why;
    EXPECT_EQ(branch->at("elbow"), elbow);
  }
  // A configuration with the arm's plane turned away from its tip (θ2 past π/2: reaching over
  // the shoulder) is on a shoulder=back branch, whose IK reproduces it up to whole turns.
  for (const Eigen::Vector3d& q :
       {Eigen::Vector3d(0.2, 2.5, 0.8), Eigen::Vector3d(-1.0, 2.0, -0.7)}) {
    const auto branch = ik_branch_of(c.robot, q, &why);
    ASSERT_TRUE(branch) << why;
    EXPECT_EQ(branch->at("shoulder"), "back");
    EXPECT_EQ(branch->at("elbow"), q[2] > 0 ? "up" : "down");
    IkTarget target;
    target.position = c.robot.frame_position(q, 0);
    target.branch = *branch;
    const IkResult ik = c.robot.inverse_kinematics(target, q);
    ASSERT_TRUE(ik.ok) << ik.message;
    EXPECT_LT((c.robot.nearest_equivalent(ik.q, q) - q).cwiseAbs().maxCoeff(), 1e-12);
  }
}

std::vector<double> times(int samples) { return sample_times(samples); }

/// The cartesian line of a closed-form robot, its q̈ and q⃛ from the arc-length spray.
CartesianLineResult cartesian_line(const closed_form::ClosedFormRobot& robot,
                                   const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                   const std::vector<double>& t) {
  const ArcLengthMetric metric(robot);
  return task_line(robot, metric, false, q0, q1, t);
}

BvpResult shooting_geodesic(const PaperCase& c, const Eigen::VectorXd& q0,
                            const Eigen::VectorXd& q1, int samples) {
  ShootingOptions o;
  o.tol = 1e-12;
  Shooting shooting(o, std::make_unique<Rk4>(400));
  return shooting.solve(BvpProblem{&c.metric, q0, q1, times(samples)});
}

TEST(Baselines, CartesianLineIsTheShootingGeodesic) {
  const PaperCase c;
  for (const char* elbow : {"up", "down"}) {
    const Eigen::VectorXd q0 = c.ik(kP1, elbow), q1 = c.ik(kP2, elbow);
    const CartesianLineResult line = cartesian_line(c.robot, q0, q1, times(201));
    ASSERT_TRUE(line.ok) << line.message;
    const BvpResult geodesic = shooting_geodesic(c, q0, q1, 201);
    ASSERT_EQ(geodesic.status, SolveStatus::kConverged) << geodesic.message;
    const Trajectory &a = line.trajectory, &b = geodesic.trajectory;
    // RK4 at 400 steps is O(h⁴) ≈ 1e-12 from the exact geodesic (observed ~2e-15).
    EXPECT_LE(max_abs(a.q - b.q), 1e-12) << elbow;
    EXPECT_LE(max_abs(a.qd - b.qd), 1e-12) << elbow;
    EXPECT_LE(max_abs(a.qdd - b.qdd), 1e-12) << elbow;
    // The line's q and q̇ come from IK and J alone, its q̈ and q⃛ from the spray at them; the
    // geodesic's from integrating the spray.
    EXPECT_LE(max_abs(a.qddd - b.qddd), 1e-11) << elbow;
    record(std::string("line_vs_shooting_q_") + elbow, max_abs(a.q - b.q));
    record(std::string("line_vs_shooting_qddd_") + elbow, max_abs(a.qddd - b.qddd));
    EXPECT_LE(max_abs(a.q.bottomRows(1).transpose() - q1), 1e-13);
    const Eigen::MatrixXd task = task_points(c.robot, 0, a.q);
    EXPECT_LE(straightness(task), 1e-14);
    // Constant task velocity: every row of J q̇ is P2 − P1, so the speed is |P2 − P1|.
    const Measures m = compute_measures(c.metric, a, task, q1);
    EXPECT_NEAR(m.length, (kP2 - kP1).norm(), 1e-14);
    EXPECT_LE(m.speed_variation, 1e-13);
  }
}

TEST(Baselines, CartesianLineDerivativesMatchFiniteDifferences) {
  const PaperCase c;
  const Eigen::VectorXd q0 = c.ik(kP1, "up"), q1 = c.ik(kP2, "up");
  expect_derivatives_match_differences(
      [&](const std::vector<double>& t) {
        const CartesianLineResult line = cartesian_line(c.robot, q0, q1, t);
        EXPECT_TRUE(line.ok) << line.message;
        return line.trajectory;
      },
      kInterior, "cartesian_line");
}

TEST(Baselines, CartesianLineReportsWhereIkFails) {
  // An arm with l3 = 0.5 cannot reach within |l2 − l3| = 0.5 of its shoulder (the origin):
  // the segment from (1, 0, 0.2) to (−1, 0.1, 0.2) enters that ball at t = 0.2715, where
  // θ3 = π and J is singular. With samples 0.01 apart the line is refused at the last sample
  // before it (q̇ blows up as 1/√(distance to the boundary)); with a sample just past it, there.
  const PaperMobile3r arm(PaperMobile3rParams{.d = 0.0, .h = 0.0, .l2 = 1.0, .l3 = 0.5});
  const Eigen::VectorXd q0 = position_ik(arm, Eigen::Vector3d(1.0, 0.0, 0.2), {}).q;
  const Eigen::VectorXd q1 = position_ik(arm, Eigen::Vector3d(-1.0, 0.1, 0.2), {}).q;
  const CartesianLineResult line = cartesian_line(arm, q0, q1, times(101));
  EXPECT_FALSE(line.ok);
  EXPECT_EQ(line.failure, SolveStatus::kInvalidInput);
  EXPECT_TRUE(line.message.starts_with("cartesian line at t = 0.27: ")) << line.message;
  EXPECT_NE(line.message.find("or a singularity of J"), std::string::npos) << line.message;
  EXPECT_TRUE(line.trajectory.empty());
  const CartesianLineResult past = cartesian_line(arm, q0, q1, {0.0, 0.1, 0.2, 0.272});
  EXPECT_TRUE(past.message.starts_with("cartesian line at t = 0.272: IK fails: ")) << past.message;
  EXPECT_NE(past.message.find("inside the inner reach"), std::string::npos) << past.message;
}

// ---------------------------------------------------------------------------------------------
// Through the driver

json paper_config() {
  return json::parse(R"({
    "name": "baselines_test",
    "robot": {"model": "paper_mobile_3r", "d": 0.0, "h": 0.0},
    "metric": {"type": "arc_length"},
    "start": {"position": [1.1422, 0.0414, 1.4506], "elbow": "up"},
    "goal":  {"position": [0.9327, 0.1968, 1.5304], "elbow": "up"},
    "samples": 201,
    "runs": [
      {"label": "geodesic", "bvp": {"type": "shooting", "tol": 1e-12},
       "integrator": {"type": "rk4", "steps": 400}},
      {"label": "jl", "baseline": {"kind": "joint_linear"}},
      {"label": "quintic", "baseline": {"kind": "quintic"}},
      {"label": "line", "baseline": {"kind": "cartesian_line"}}
    ]
  })");
}

TEST(BaselineRuns, MeasuredLikeSolvesAndNeverShorterThanTheGeodesic) {
  Experiment ex = load_experiment(paper_config());
  EXPECT_EQ(ex.reference_note, "cartesian_line (closed form IK along the task segment)");
  ASSERT_FALSE(ex.reference.empty());
  std::vector<RunOutcome> out;
  for (size_t i = 0; i < ex.runs.size(); ++i) out.push_back(run_one(ex, i));
  for (const RunOutcome& o : out) {
    ASSERT_EQ(o.bvp.status, SolveStatus::kConverged) << o.label << ": " << o.bvp.message;
    ASSERT_TRUE(o.has_measures) << o.label;
    ASSERT_TRUE(o.reference_error) << o.label;
    EXPECT_LE(o.measures.boundary_error, 1e-12) << o.label;
  }
  const Measures& geodesic = out[0].measures;
  // At 400 RK4 steps the shooting geodesic is the closed form to ~1e-12.
  EXPECT_LE(*out[0].reference_error, 1e-11);
  EXPECT_LE(*out[0].reference_qd_error, 1e-10);
  record("shooting_reference_error", *out[0].reference_error);
  // The cartesian_line baseline is the reference itself.
  EXPECT_EQ(*out[3].reference_error, 0.0);
  EXPECT_EQ(out[3].baseline, "cartesian_line");
  for (size_t i = 1; i < out.size(); ++i) {
    EXPECT_EQ(out[i].bvp.iterations, 0);
    EXPECT_EQ(out[i].bvp.rhs_evaluations, 0);
    // Length ∫|ṗ| dt ≥ |P2 − P1| and energy ∫|ṗ|² dt ≥ |P2 − P1|² (Cauchy–Schwarz), with
    // equality only for the constant-speed straight line: no plan beats the geodesic.
    EXPECT_GE(out[i].measures.length, geodesic.length - 1e-12) << out[i].label;
    EXPECT_GE(out[i].measures.energy, geodesic.energy - 1e-12) << out[i].label;
  }
  // The joint-space plans leave the line and vary in speed; the quintic, which starts and
  // stops at rest, most.
  EXPECT_GT(out[1].measures.straightness, 1e-4);
  // The quintic retimes the joint-linear path: the same task path, so the same length and
  // straightness (length is invariant under reparametrisation, up to Simpson's O(h⁴); the
  // largest sampled distance, up to sampling the same path at other points, O(h²)).
  EXPECT_NEAR(out[2].measures.length, out[1].measures.length, 1e-8);
  EXPECT_NEAR(out[2].measures.straightness, out[1].measures.straightness, 1e-6);
  EXPECT_GT(out[2].measures.speed_variation, out[1].measures.speed_variation);
  EXPECT_GT(out[2].measures.energy, out[1].measures.energy);
  EXPECT_LE(out[3].measures.straightness, 1e-14);
}

TEST(BaselineRuns, NoReferenceWhenTheGoalIsOnAnotherBranch) {
  json config = paper_config();
  config["goal"]["elbow"] = "down";
  Experiment ex = load_experiment(config);
  EXPECT_TRUE(ex.reference.empty());
  EXPECT_TRUE(ex.reference_note.starts_with(
      "none: the cartesian line on IK branch elbow=up, shoulder=front ends"))
      << ex.reference_note;
  const RunOutcome line = run_one(ex, 3);
  EXPECT_EQ(line.bvp.status, SolveStatus::kInvalidInput);
  EXPECT_NE(line.bvp.message.find("the goal is on another IK branch"), std::string::npos)
      << line.bvp.message;
  EXPECT_FALSE(line.reference_error);
  const json doc = result_document(ex, {line});
  EXPECT_TRUE(doc["reference"].get<std::string>().starts_with("none: ")) << doc["reference"];
  EXPECT_FALSE(doc["runs"][0]["measures"].contains("reference_error"));
}

std::string config_error(const json& config) {
  try {
    load_experiment(config);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(BaselineRuns, ConfigErrorsNameTheField) {
  json config = paper_config();
  config["runs"][1]["bvp"] = {{"type", "shooting"}};
  EXPECT_EQ(config_error(config), "runs[1]: give either bvp or baseline, not both");
  config = paper_config();
  config["runs"][2]["integrator"] = {{"type", "rk4"}};
  EXPECT_EQ(config_error(config), "runs[2].integrator: a baseline does not use an integrator");
  config = paper_config();
  config["runs"][1]["baseline"]["kind"] = "spline";
  EXPECT_NE(config_error(config).find("runs[1].baseline.kind: unknown baseline \"spline\""),
            std::string::npos);
  config = paper_config();
  config["runs"][1]["baseline"]["order"] = 5;
  EXPECT_NE(config_error(config).find("runs[1].baseline.order: unknown field"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Sweeps

json sweep_config(const json& sweep) {
  json config = paper_config();
  config["runs"] = json::array(
      {{{"label", "rk4"}, {"bvp", {{"type", "shooting"}, {"tol", 1e-12}}}, {"sweep", sweep}}});
  return config;
}

TEST(Sweeps, ExpandIntoOneRunPerValueAndShowRk4sOrder) {
  Experiment ex = load_experiment(sweep_config({{"integrator.steps", {25, 50, 100}}}));
  ASSERT_EQ(ex.runs.size(), 3u);
  const int steps[] = {25, 50, 100};
  double error[3];
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(ex.runs[k].label, "rk4 steps=" + std::to_string(steps[k]));
    EXPECT_EQ(ex.runs[k].sweep_of, "rk4");
    EXPECT_EQ(ex.runs[k].sweep, json({{"steps", steps[k]}}));
    // The recorded config shows each expanded run with its defaults filled.
    const json& filled = ex.config["runs"][k];
    EXPECT_EQ(filled["label"], ex.runs[k].label);
    EXPECT_EQ(filled["integrator"], json({{"type", "rk4"}, {"steps", steps[k]}}));
    EXPECT_EQ(filled["bvp"]["jacobian"], "variational");
    EXPECT_FALSE(filled.contains("sweep"));
    const RunOutcome o = run_one(ex, k);
    ASSERT_EQ(o.bvp.status, SolveStatus::kConverged) << o.bvp.message;
    error[k] = *o.reference_error;
  }
  // RK4 is fourth order: halving the step divides the error by ≈ 16.
  for (int k = 0; k < 2; ++k) {
    const double order = std::log2(error[k] / error[k + 1]);
    record("rk4_observed_order_" + std::to_string(k), order);
    EXPECT_NEAR(order, 4.0, 0.3) << error[k] << " vs " << error[k + 1];
  }
  const json doc = result_document(ex, {run_one(ex, 0)});
  EXPECT_EQ(doc["runs"][0]["sweep_of"], "rk4");
  EXPECT_EQ(doc["runs"][0]["sweep"], json({{"steps", 25}}));
}

TEST(Sweeps, ZipsSeveralPathsAndLabelsWithEach) {
  Experiment ex = load_experiment(sweep_config(
      {{"integrator.steps", {50, 100}}, {"bvp.jacobian", {"variational", "finite_difference"}}}));
  ASSERT_EQ(ex.runs.size(), 2u);
  EXPECT_EQ(ex.runs[1].label, "rk4 jacobian=finite_difference, steps=100");
  EXPECT_EQ(ex.config["runs"][1]["bvp"]["jacobian"], "finite_difference");
  EXPECT_EQ(ex.config["runs"][1]["integrator"]["steps"], 100);
}

TEST(Sweeps, InvalidSweepsNameTheField) {
  EXPECT_NE(config_error(sweep_config({{"solver.steps", {1, 2}}}))
                .find("runs[0].sweep.solver.steps: expected a dotted path starting with bvp. or "
                      "integrator."),
            std::string::npos);
  EXPECT_NE(config_error(sweep_config({{"integrator.steps", json::array()}}))
                .find("runs[0].sweep.integrator.steps: expected a non-empty array"),
            std::string::npos);
  EXPECT_NE(config_error(sweep_config({{"bvp.tol", {1e-9, 1e-10}}, {"integrator.steps", {4}}}))
                .find("runs[0].sweep.integrator.steps: expected as many values as bvp.tol (2), "
                      "got 1"),
            std::string::npos);
  EXPECT_NE(config_error(sweep_config(json::object())).find("runs[0].sweep: expected an object"),
            std::string::npos);
  // A bad swept value is named where it was written.
  EXPECT_NE(config_error(sweep_config({{"integrator.steps", {4, 0}}}))
                .find("runs[0].sweep.integrator.steps[1]: expected an integer in [1, "),
            std::string::npos);
  json config = paper_config();
  config["runs"][1]["sweep"] = {{"bvp.tol", {1e-9}}};
  EXPECT_NE(config_error(config).find("runs[1].sweep: a baseline run has no bvp or integrator"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Repeats

TEST(Repeats, EveryRepeatGivesTheSameResultAndRuntimeIsTheirMedian) {
  json config = paper_config();
  config["runs"][0]["repeat"] = 3;
  config["runs"][3]["repeat"] = 4;
  Experiment ex = load_experiment(config);
  EXPECT_EQ(ex.config["runs"][0]["repeat"], 3);
  EXPECT_EQ(ex.config["runs"][1]["repeat"], 1);
  for (const size_t i : {size_t{0}, size_t{3}}) {
    int repeats_seen = 0;
    Progress progress;
    progress.repeat = [&](size_t, int, int, double) { ++repeats_seen; };
    const RunOutcome o = run_one(ex, i, progress);
    const size_t n = i == 0 ? 3 : 4;
    EXPECT_EQ(repeats_seen, static_cast<int>(n));
    ASSERT_EQ(o.runtime_samples_s.size(), n);
    EXPECT_TRUE(o.repeats_identical) << o.bvp.message;
    std::vector<double> sorted = o.runtime_samples_s;
    std::sort(sorted.begin(), sorted.end());
    const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    EXPECT_EQ(o.bvp.solve_time_s, median);
    // And the same as a single solve.
    Experiment single = load_experiment(paper_config());
    const RunOutcome one = run_one(single, i);
    EXPECT_TRUE(o.bvp.trajectory.q == one.bvp.trajectory.q);
    EXPECT_TRUE(o.bvp.trajectory.qddd == one.bvp.trajectory.qddd);
    EXPECT_EQ(o.bvp.iterations, one.bvp.iterations);
    EXPECT_EQ(o.bvp.message, one.bvp.message);
  }
}

}  // namespace
}  // namespace geo
