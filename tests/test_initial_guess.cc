// `bvp.initial_guess` (docs/theory.md §11): the joint line, the task line, or a given q̇(0).
// For the arc-length metric of a square arm the task line is the geodesic (eq T6), so shooting
// from it starts at the solution; on a redundant robot it is only a guess and must lead to the
// same geodesic as the joint line.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiment_test_support.h"
#include "experiments/experiment.h"
#include "test_support.h"

namespace geo {
namespace {

using nlohmann::json;
using tests::error_path;
using tests::solve_first_run;

/// The long motion of long_motion_3r.json, which single shooting from the joint line fails.
json long_motion(const json& bvp, int steps = 400) {
  json run{{"label", "r"}, {"bvp", bvp}};
  if (bvp.value("type", "") == "shooting") run["integrator"] = {{"type", "rk4"}, {"steps", steps}};
  return json{{"name", "t"},
              {"samples", 201},
              {"robot", {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}}},
              {"metric", {{"type", "arc_length"}}},
              {"start", {{"position", {1.7, 0.4, -0.1}}, {"elbow", "up"}}},
              {"goal", {{"position", {-0.2, -0.85, -0.6}}, {"elbow", "up"}}},
              {"runs", json::array({run})}};
}

TEST(InitialGuess, TaskLineStartsSingleShootingAtTheStraightLineGeodesic) {
  const json joint = solve_first_run(long_motion({{"type", "shooting"}, {"tol", 1e-11}}));
  EXPECT_NE(joint["status"], "converged");  // the documented failure from the joint line
  const json task = solve_first_run(
      long_motion({{"type", "shooting"}, {"tol", 1e-11}, {"initial_guess", "task_line"}}));
  ASSERT_EQ(task["status"], "converged") << task["message"];
  EXPECT_LE(task["iterations"].get<int>(), 2);
  EXPECT_LT(task["measures"]["reference_error"].get<double>(), 1e-9);
}

TEST(InitialGuess, TaskLineNodesStartCollocationAndMultipleShootingNearTheSolution) {
  const json coll_joint = solve_first_run(long_motion({{"type", "collocation"}, {"nodes", 60}}));
  const json coll_task = solve_first_run(
      long_motion({{"type", "collocation"}, {"nodes", 60}, {"initial_guess", "task_line"}}));
  ASSERT_EQ(coll_task["status"], "converged") << coll_task["message"];
  ASSERT_EQ(coll_joint["status"], "converged") << coll_joint["message"];
  EXPECT_LT(coll_task["iterations"].get<int>(), coll_joint["iterations"].get<int>());
  const json ms = solve_first_run(long_motion(
      {{"type", "shooting"}, {"segments", 4}, {"tol", 1e-11}, {"initial_guess", "task_line"}},
      100));
  ASSERT_EQ(ms["status"], "converged") << ms["message"];
  EXPECT_LE(ms["iterations"].get<int>(), 2);
}

TEST(InitialGuess, RedundantRobotReachesTheSameGeodesicFromTheTaskLine) {
  const auto panda = [](const json& bvp) {
    return json{
        {"name", "t"},
        {"samples", 51},
        {"robot", {{"model", "panda"}}},
        {"metric", {{"type", "kinetic_energy"}}},
        {"start", {{"joints", {0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8}}}},
        {"goal", {{"joints", {0.8, 0.2, -0.3, -1.5, 0.4, 2.0, 0.2}}}},
        {"runs",
         {{{"label", "r"}, {"bvp", bvp}, {"integrator", {{"type", "rk4"}, {"steps", 50}}}}}}};
  };
  const json a = solve_first_run(panda({{"type", "shooting"}, {"tol", 1e-11}}));
  const json b = solve_first_run(
      panda({{"type", "shooting"}, {"tol", 1e-11}, {"initial_guess", "task_line"}}));
  ASSERT_EQ(a["status"], "converged");
  ASSERT_EQ(b["status"], "converged") << b["message"];
  double worst = 0.0;
  for (size_t j = 0; j < 7; ++j) {
    worst = std::max(worst, std::abs(a["initial_velocity"][j].get<double>() -
                                     b["initial_velocity"][j].get<double>()));
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(InitialGuess, AGivenVelocityAndBadGuessesAreChecked) {
  const json given = solve_first_run(
      long_motion({{"type", "shooting"}, {"tol", 1e-11}, {"initial_guess", {1.0, 2.0, 3.0}}}));
  EXPECT_NE(given["status"], "invalid_input");
  EXPECT_EQ(error_path(long_motion({{"type", "shooting"}, {"initial_guess", "straight"}})),
            "runs[0].bvp.initial_guess");
  EXPECT_EQ(error_path(long_motion({{"type", "shooting"}, {"initial_guess", {1.0, 2.0}}})),
            "runs[0].bvp.initial_guess");
  json via = long_motion({{"type", "shooting"}, {"initial_guess", "task_line"}});
  via["via"] = {{{"joints", {0.3, 0.6, 0.7}}}};
  EXPECT_EQ(error_path(via), "runs[0].bvp.initial_guess");
}

}  // namespace
}  // namespace geo
