// "Converged" means accurate (docs/theory.md §14): the step-doubling estimate of fixed-step
// shooting (eq T19), the grid-doubling estimate and mesh refinement of collocation (eq T20),
// each against the closed form of the paper arm's arc-length geodesic (the task line through
// IK, eq T6), and the time limit every strategy honours (status time_limit).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment_test_support.h"
#include "experiments/experiment.h"

namespace geo {
namespace {

using nlohmann::json;
using tests::solve_first_run;

/// The paper's arm (d = h = 0) between two joint configurations, arc length, one run.
json arm_config(const json& start, const json& goal, const json& bvp, const json& integrator,
                int samples = 101) {
  json run = {{"label", "r"}, {"bvp", bvp}};
  if (!integrator.is_null()) run["integrator"] = integrator;
  return json{{"name", "t"},
              {"samples", samples},
              {"robot", {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}}},
              {"metric", {{"type", "arc_length"}}},
              {"start", {{"joints", start}}},
              {"goal", {{"joints", goal}}},
              {"runs", json::array({run})}};
}

double reference_error(const json& run) { return run["measures"]["reference_error"].get<double>(); }
double estimate(const json& run) { return run["statistics"]["error_estimate"].get<double>(); }

// A curved lift (the task line bends in joint space), problem 2 of results/paper_3r_batch: from
// the task line, RK4-100 shooting reported "converged" 2.7e-5 away from the closed form, its
// speed check (drift 4e-6 over the samples, below 1e-6 between the ends) passed.
const json kStart = {-0.24016776709969623, 0.28590547885694795, 2.174874074386768};
const json kGoal = {2.359299357252051, -0.27029890717160177, 3.0559106474697826};
// The hostile pair of issue 10: 50-node Hermite–Simpson converged 6.3e-4 away.
const json kHostileStart = {1.5277676, -0.9698204, 1.5031975};
const json kHostileGoal = {4.4803786, -0.7422914, 1.1322907};

TEST(ShootingErrorEstimate, TracksTheTrueErrorAtOrderFour) {
  // Eq T19 against the closed form: within a factor 2 of the true error at every step count
  // of the asymptotic range, and both fall by about 2⁴ per doubling.
  std::vector<double> truth, estimates;
  for (const int steps : {100, 200, 400, 800}) {
    const json run = solve_first_run(arm_config(kStart, kGoal,
                                                {{"type", "shooting"},
                                                 {"tol", 1e-13},
                                                 {"path_tol", 1.0},
                                                 {"speed_tol", 1.0},
                                                 {"initial_guess", "task_line"}},
                                                {{"type", "rk4"}, {"steps", steps}}));
    ASSERT_EQ(run["status"], "converged") << steps << ": " << run["message"];
    truth.push_back(reference_error(run));
    estimates.push_back(estimate(run));
    EXPECT_GT(estimates.back(), 0.5 * truth.back()) << steps << " steps";
    EXPECT_LT(estimates.back(), 2.0 * truth.back()) << steps << " steps";
  }
  for (size_t i = 1; i < truth.size(); ++i) {
    EXPECT_NEAR(std::log2(estimates[i - 1] / estimates[i]), 4.0, 0.5) << i;
    EXPECT_NEAR(std::log2(truth[i - 1] / truth[i]), 4.0, 0.5) << i;
  }
}

TEST(ShootingErrorEstimate, AConvergedButCoarseShotIsInaccurate) {
  // RK4 with 100 steps solves its discrete equations to 1e-12, and its speed is constant to
  // 1e-6, but it is 2.7e-5 from the geodesic.
  const json bvp = {{"type", "shooting"}, {"tol", 1e-12}, {"initial_guess", "task_line"}};
  const json rk4 = {{"type", "rk4"}, {"steps", 100}};
  json unchecked_bvp = bvp;
  unchecked_bvp["error_estimate"] = false;
  const json unchecked = solve_first_run(arm_config(kStart, kGoal, unchecked_bvp, rk4));
  ASSERT_EQ(unchecked["status"], "converged") << unchecked["message"];
  ASSERT_GT(reference_error(unchecked), 1e-6);  // the false "converged" the estimate is for
  const json checked = solve_first_run(arm_config(kStart, kGoal, bvp, rk4));
  EXPECT_EQ(checked["status"], "inaccurate") << checked["message"];
  EXPECT_NE(checked["message"].get<std::string>().find("path_tol"), std::string::npos);
  EXPECT_GT(estimate(checked), 1e-6);
  // With only the two pinned end samples the estimate compares the curves inside all the same.
  const json two_samples = solve_first_run(arm_config(kStart, kGoal, bvp, rk4, 2));
  EXPECT_EQ(two_samples["status"], "inaccurate") << two_samples["message"];
  EXPECT_NEAR(estimate(two_samples), estimate(checked), 0.2 * estimate(checked));
  // Multiple shooting is checked the same way.
  json segments = bvp;
  segments["segments"] = 4;
  const json multiple =
      solve_first_run(arm_config(kStart, kGoal, segments, {{"type", "rk4"}, {"steps", 25}}));
  EXPECT_EQ(multiple["status"], "inaccurate") << multiple["message"];
  EXPECT_GT(estimate(multiple), 0.5 * reference_error(multiple));
}

TEST(ShootingErrorEstimate, FixedStepArkodeUsesItsTablesOrder) {
  // Heun–Euler (order 2) with fixed steps: the estimate follows the true error at order 2.
  std::vector<double> truth, estimates;
  for (const int steps : {2000, 4000}) {
    const json run = solve_first_run(
        arm_config(kStart, kGoal,
                   {{"type", "shooting"},
                    {"tol", 1e-13},
                    {"path_tol", 1.0},
                    {"speed_tol", 1.0},
                    {"initial_guess", "task_line"}},
                   {{"type", "arkode"}, {"table", "heun_euler_2_1_2"}, {"steps", steps}}));
    ASSERT_EQ(run["status"], "converged") << run["message"];
    truth.push_back(reference_error(run));
    estimates.push_back(estimate(run));
    EXPECT_GT(estimates.back(), 0.5 * truth.back());
    EXPECT_LT(estimates.back(), 2.0 * truth.back());
  }
  EXPECT_NEAR(std::log2(truth[0] / truth[1]), 2.0, 0.3);
}

TEST(ShootingErrorEstimate, AdaptiveIntegratorsAreNotStepDoubled) {
  const json run =
      solve_first_run(arm_config(kStart, kGoal, {{"type", "shooting"}, {"tol", 1e-11}},
                                 {{"type", "cvode"}, {"rtol", 1e-12}, {"atol", 1e-13}}));
  ASSERT_EQ(run["status"], "converged") << run["message"];
  EXPECT_FALSE(run["statistics"].contains("error_estimate"));
  EXPECT_LT(reference_error(run), 1e-8);
}

TEST(CollocationErrorEstimate, TracksTheTrueErrorOfEachScheme) {
  // Eq T20 on fixed grids (no refinement): within a factor 2 of the true error.
  for (const auto& [scheme, nodes] :
       std::vector<std::pair<std::string, int>>{{"hermite_simpson", 20},
                                                {"hermite_simpson", 40},
                                                {"trapezoidal", 80},
                                                {"trapezoidal", 160}}) {
    const json run = solve_first_run(arm_config(kStart, kGoal,
                                                {{"type", "collocation"},
                                                 {"scheme", scheme},
                                                 {"nodes", nodes},
                                                 {"tol", 1e-12},
                                                 {"speed_tol", 1.0},
                                                 {"path_tol", 1.0},
                                                 {"mesh_refinement", false}},
                                                nullptr));
    ASSERT_EQ(run["status"], "converged") << scheme << nodes << ": " << run["message"];
    EXPECT_EQ(run["statistics"]["nodes"], nodes);
    EXPECT_GT(estimate(run), 0.5 * reference_error(run)) << scheme << " " << nodes;
    EXPECT_LT(estimate(run), 2.0 * reference_error(run)) << scheme << " " << nodes;
  }
}

TEST(CollocationErrorEstimate, RefinesTheHostilePairToPathTol) {
  const json base = {{"type", "collocation"}, {"nodes", 50}, {"tol", 1e-12}};
  // Without refinement the 50-node answer is reported inaccurate, with its estimate.
  json fixed = base;
  fixed["mesh_refinement"] = false;
  const json coarse = solve_first_run(arm_config(kHostileStart, kHostileGoal, fixed, nullptr));
  EXPECT_EQ(coarse["status"], "inaccurate") << coarse["message"];
  EXPECT_GT(reference_error(coarse), 1e-6);
  EXPECT_GT(estimate(coarse), 1e-6);
  // With it (the default) the grid is doubled until the estimate is within path_tol, and the
  // answer is: within 1e-6 of the closed form.
  const json refined = solve_first_run(arm_config(kHostileStart, kHostileGoal, base, nullptr));
  ASSERT_EQ(refined["status"], "converged") << refined["message"];
  EXPECT_GT(refined["statistics"]["nodes"].get<double>(), 50.0);
  EXPECT_GE(refined["statistics"]["refinements"].get<double>(), 1.0);
  EXPECT_LE(estimate(refined), 1e-6);
  EXPECT_LT(reference_error(refined), 1e-6);
  // A node cap below what the path needs: inaccurate, saying so.
  json capped = base;
  capped["max_nodes"] = 120;
  const json stopped = solve_first_run(arm_config(kHostileStart, kHostileGoal, capped, nullptr));
  EXPECT_EQ(stopped["status"], "inaccurate") << stopped["message"];
  EXPECT_NE(stopped["message"].get<std::string>().find("max_nodes"), std::string::npos);
}

TEST(TimeLimit, EndsAShootingInsideItsIntegration) {
  // One RK4 shot of 10⁷ steps takes seconds; the limit ends it within its first integration.
  const json run =
      solve_first_run(arm_config(kStart, kGoal, {{"type", "shooting"}, {"max_time_s", 0.01}},
                                 {{"type", "rk4"}, {"steps", 10000000}}, 3));
  EXPECT_EQ(run["status"], "time_limit") << run["message"];
  EXPECT_LT(run["runtime_s"].get<double>(), 2.0);
}

TEST(TimeLimit, AutoHandsItsLimitToEveryAttempt) {
  const json run =
      solve_first_run(arm_config(kStart, kGoal, {{"type", "auto"}, {"max_time_s", 0.01}},
                                 {{"type", "rk4"}, {"steps", 10000000}}, 3));
  EXPECT_EQ(run["status"], "time_limit") << run["message"];
  EXPECT_LT(run["runtime_s"].get<double>(), 2.0);
}

TEST(TimeLimit, ContinuationStopsWithTheTimeLimitStatus) {
  const json run =
      solve_first_run(arm_config(kStart, kGoal, {{"type", "continuation"}, {"max_time_s", 0.01}},
                                 {{"type", "rk4"}, {"steps", 10000000}}, 3));
  EXPECT_EQ(run["status"], "time_limit") << run["message"];
  EXPECT_LT(run["runtime_s"].get<double>(), 2.0);
}

TEST(TimeLimit, CollocationSaysTimeLimitNotMaxIterations) {
  const json run = solve_first_run(arm_config(
      kHostileStart, kHostileGoal,
      {{"type", "collocation"}, {"nodes", 4000}, {"max_time_s", 0.001}, {"max_iterations", 1000}},
      nullptr, 3));
  EXPECT_EQ(run["status"], "time_limit") << run["message"];
}

}  // namespace
}  // namespace geo
