// `bvp.type: "auto"` (solvers/auto_strategy.h): the cheapest strategy that converges, recorded.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiment_test_support.h"
#include "experiments/experiment.h"

namespace geo {
namespace {

using nlohmann::json;
using tests::solve_first_run;

json paper_arm(const json& start, const json& goal, const json& bvp) {
  return json{
      {"name", "t"},
      {"samples", 101},
      {"robot", {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}}},
      {"metric", {{"type", "arc_length"}}},
      {"start", {{"position", start}, {"elbow", "up"}}},
      {"goal", {{"position", goal}, {"elbow", "up"}}},
      {"runs",
       {{{"label", "r"}, {"bvp", bvp}, {"integrator", {{"type", "rk4"}, {"steps", 400}}}}}}};
}

TEST(AutoStrategy, StopsAtTheFirstStrategyThatConverges) {
  // The paper's line: single shooting converges (attempt 1).
  const json paper = solve_first_run(paper_arm({1.1422, 0.0414, 1.4506}, {0.9327, 0.1968, 1.5304},
                                               {{"type", "auto"}, {"tol", 1e-11}}));
  ASSERT_EQ(paper["status"], "converged") << paper["message"];
  EXPECT_EQ(paper["statistics"]["auto_attempt"], 1.0);
  EXPECT_LT(paper["measures"]["reference_error"].get<double>(), 1e-9);
  // The long motion, where single shooting fails: multiple shooting converges (attempt 2), to
  // the closed form.
  const json longer = solve_first_run(
      paper_arm({1.7, 0.4, -0.1}, {-0.2, -0.85, -0.6}, {{"type", "auto"}, {"tol", 1e-11}}));
  ASSERT_EQ(longer["status"], "converged") << longer["message"];
  EXPECT_EQ(longer["statistics"]["auto_attempt"], 2.0);
  EXPECT_NE(longer["message"].get<std::string>().find("multiple shooting"), std::string::npos);
  EXPECT_LT(longer["measures"]["reference_error"].get<double>(), 1e-9);
}

TEST(AutoStrategy, TakesOnlyTolAndMaxTime) {
  try {
    load_experiment(paper_arm({1.1422, 0.0414, 1.4506}, {0.9327, 0.1968, 1.5304},
                              {{"type", "auto"}, {"segments", 4}}));
    FAIL() << "auto accepted an option it does not take";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "runs[0].bvp.segments");
  }
}

}  // namespace
}  // namespace geo
