// The failure battery (issue 10), at the library level: endpoints on and near the singular sets of
// the paper's arm and of the PUMA's wrist, goals out of reach, plans across the joint limits, the
// bounds of steps, tolerances, repeats, samples and sweeps, integrators out of steps and robot
// parameters that overflow. Every case ends as the contract says (README "Bounds", "Result
// format"): a ConfigError naming the field at fault, or runs that end with a status and a message
// and write no non-finite number into the result document.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/experiment.h"

namespace geo {
namespace {

using nlohmann::json;

/// The paper's reachable case (d = h = 0, arc length) between joint endpoints, 21 samples, with
/// `runs`.
json paper_config(const std::vector<double>& start, const std::vector<double>& goal, json runs) {
  return {{"name", "battery"},
          {"robot", {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}}},
          {"metric", {{"type", "arc_length"}}},
          {"start", {{"joints", start}}},
          {"goal", {{"joints", goal}}},
          {"samples", 21},
          {"runs", std::move(runs)}};
}

/// The paper case's own endpoints (the IK of P1 and P2, elbow up).
const std::vector<double> kStart = {0.036230, 0.509484, 0.787968};
const std::vector<double> kGoal = {0.207950, 0.566151, 0.895163};

json rk4_shooting(const std::string& label, int steps = 200) {
  return {{"label", label},
          {"bvp", {{"type", "shooting"}, {"tol", 1e-10}}},
          {"integrator", {{"type", "rk4"}, {"steps", steps}}}};
}

/// One run of each kind the battery tries: RK4 and CVODE single shooting, multiple shooting,
/// collocation.
json every_strategy() {
  return json::array(
      {rk4_shooting("rk4"),
       {{"label", "cvode"},
        {"bvp", {{"type", "shooting"}, {"tol", 1e-10}}},
        {"integrator", {{"type", "cvode"}}}},
       {{"label", "multiple"},
        {"bvp", {{"type", "shooting"}, {"tol", 1e-10}, {"segments", 4}}},
        {"integrator", {{"type", "rk4"}, {"steps", 50}}}},
       {{"label", "collocation"}, {"bvp", {{"type", "collocation"}, {"nodes", 20}}}}});
}

/// The JSON pointer of the first non-finite number in `j`, or "" (nlohmann holds NaN and ±inf as
/// numbers, and dump() would write them as null: a measure silently lost).
std::string first_non_finite(const json& j, const std::string& at = "") {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) return at.empty() ? "/" : at;
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      const std::string found = first_non_finite(value, at + "/" + key);
      if (!found.empty()) return found;
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) {
      const std::string found = first_non_finite(j[i], at + "/" + std::to_string(i));
      if (!found.empty()) return found;
    }
  }
  return "";
}

/// Asserts that `config` is refused with a ConfigError at `path` whose message contains `says`.
void expect_refused(const json& config, const std::string& path, const std::string& says) {
  try {
    load_experiment(config);
    ADD_FAILURE() << "accepted; expected an error at " << path << ": " << says;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), path) << e.what();
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
  }
}

/// Runs every run of `config` and checks the contract on each: a status that is not not_run, a
/// message when it did not converge, and no non-finite number in the whole result document.
/// Returns the result document's runs.
json run_checked(const json& config) {
  Experiment ex = load_experiment(config);
  std::vector<RunOutcome> outcomes;
  for (size_t i = 0; i < ex.runs.size(); ++i) outcomes.push_back(run_one(ex, i));
  const json doc = result_document(ex, outcomes);
  for (const json& run : doc["runs"]) {
    const std::string status = run["status"];
    EXPECT_NE(status, "not_run") << run["label"];
    if (status != "converged") {
      EXPECT_FALSE(run["message"].get<std::string>().empty());
    }
    // A converged plan has every measure: null is how a non-finite one is written.
    if (status != "converged") continue;
    for (const auto& [key, value] : run["measures"].items())
      EXPECT_TRUE(value.is_number()) << run["label"] << ": measures." << key << " is " << value;
  }
  EXPECT_EQ(first_non_finite(doc), "") << "a non-finite number in the result document";
  return doc["runs"];
}

json run_labelled(const json& runs, const std::string& label) {
  for (const json& run : runs) {
    if (run["label"] == label) return run;
  }
  ADD_FAILURE() << "no run " << label;
  return json::object();
}

// ---------------------------------------------------------------------------------------------
// Singular sets. The paper arm's arc-length metric G = JᵀJ is singular where J loses rank: the
// stretched or folded elbow (θ3 = 0 or π) and the tip on the waist axis (l2 cos θ2 +
// l3 cos(θ2 + θ3) = 0; with l2 = l3 = 1, θ3 = π/2 and θ2 = π/4). On the set an endpoint is
// refused; near it (rcond above singular_rcond) it is planned and ends with a status.

TEST(FailureBattery, EndpointsOnThePaperArmsSingularSetsAreRefused) {
  const double pi = std::numbers::pi;
  for (const std::vector<double>& q :
       {std::vector<double>{0.2, 0.5, 0.0}, {0.2, 0.5, pi}, {0.2, pi / 4, pi / 2}}) {
    expect_refused(paper_config(kStart, q, json::array({rk4_shooting("rk4")})), "goal",
                   "the metric is singular at q = (");
    expect_refused(paper_config(q, kGoal, json::array({rk4_shooting("rk4")})), "start",
                   "no geodesic can start or end there");
  }
}

TEST(FailureBattery, EndpointsNearThePaperArmsSingularSetsEndWithAStatus) {
  const double pi = std::numbers::pi;
  int planned = 0;
  for (const double eps : {1e-2, 1e-4, 1e-6, 1e-8}) {
    for (const std::vector<double>& goal :
         {std::vector<double>{0.2, 0.5, eps}, {0.2, pi / 4 + eps, pi / 2}}) {
      const json config = paper_config(kStart, goal, every_strategy());
      try {
        load_experiment(config);
      } catch (const ConfigError& e) {
        // Refused only as singular: rcond(G) ~ eps² falls below singular_rcond (1e-12).
        EXPECT_EQ(e.path(), "goal") << e.what();
        EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
        EXPECT_LE(eps, 1e-6) << e.what();
        continue;
      }
      SCOPED_TRACE("eps " + std::to_string(eps) + ", goal θ2 " + std::to_string(goal[1]));
      run_checked(config);
      ++planned;
    }
  }
  EXPECT_GE(planned, 4);  // eps 1e-2 and 1e-4 at least, on both sets
}

TEST(FailureBattery, TheWaistAxisAsAPositionGoalIsRefusedByTheIk) {
  json config = paper_config(kStart, kGoal, json::array({rk4_shooting("rk4")}));
  config["goal"] = {{"position", {0.0, 0.0, 1.2}}};
  expect_refused(config, "goal.position", "lies on the waist axis");
}

/// The PUMA 560 under the pose metric: G = JᵀWJ is singular at the wrist singularity θ5 = 0
/// (joints 4 and 6 aligned).
json puma_config(const std::vector<double>& start, const std::vector<double>& goal) {
  return {{"name", "battery_puma"},
          {"robot", {{"model", "puma560"}}},
          {"metric", {{"type", "pose"}, {"orientation_weight", 0.5}}},
          {"start", {{"joints", start}}},
          {"goal", {{"joints", goal}}},
          {"samples", 21},
          {"runs", json::array({rk4_shooting("rk4", 100),
                                {{"label", "collocation"},
                                 {"bvp", {{"type", "collocation"}, {"nodes", 20}}}}})}};
}

TEST(FailureBattery, PumaWristSingularityIsRefusedOnItAndPlannedNearIt) {
  const std::vector<double> start = {-0.6, 0.5, 2.2, 0.4, 0.9, -0.3};
  expect_refused(puma_config(start, {0.5, 0.2, 2.0, -0.4, 0.0, 0.5}), "goal",
                 "the metric is singular at q = (");
  // Near the set, and a motion whose joint line crosses it (θ5 from 0.3 to -0.3).
  for (const std::vector<double>& goal : std::vector<std::vector<double>>{
           {0.5, 0.2, 2.0, -0.4, 1e-3, 0.5}, {0.5, 0.2, 2.0, -0.4, -0.3, 0.5}}) {
    std::vector<double> from = start;
    if (goal[4] < 0) from[4] = 0.3;
    SCOPED_TRACE("goal θ5 " + std::to_string(goal[4]));
    run_checked(puma_config(from, goal));
  }
}

TEST(FailureBattery, PumaGoalOutOfReachIsRefusedByTheIk) {
  json config = puma_config({-0.6, 0.5, 2.2, 0.4, 0.9, -0.3}, {0.5, 0.2, 2.0, -0.4, 1.1, 0.5});
  config["goal"] = {{"position", {3.0, 0.0, 0.5}}};
  try {
    load_experiment(config);
    FAIL() << "a goal 3 m away from a 1 m arm was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "goal.position") << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Joint limits.

TEST(FailureBattery, EndpointBeyondTheLimitsIsRefused) {
  json config = paper_config(kStart, kGoal, json::array({rk4_shooting("rk4")}));
  config["robot"]["lower"] = {-3.0, -3.0, -3.0};
  config["robot"]["upper"] = {3.0, 3.0, 0.8};
  expect_refused(config, "goal", "joint 2 (");
}

TEST(FailureBattery, PlanAcrossTheLimitsIsReportedNotReturnedAsAPlan) {
  // The tip line from (1.5, -0.5, 0.5) to (1.5, 0.5, 0.5) passes nearer the shoulder in its middle
  // than at its ends, so the elbow bends further there: |θ3| peaks inside. With the limit θ3 ≤
  // max(θ3 at the ends) + 0.01 both endpoints are inside and the geodesic (the line) is not.
  json found = paper_config(kStart, kGoal, json::array({rk4_shooting("rk4")}));
  found["start"] = {{"position", {1.5, -0.5, 0.5}}};
  found["goal"] = {{"position", {1.5, 0.5, 0.5}}};
  const Experiment unlimited = load_experiment(found);
  const double top = std::max(unlimited.q_start[2], unlimited.q_goal[2]) + 0.01;
  ASSERT_GT(top, 0.0);
  json config = paper_config(
      std::vector<double>(unlimited.q_start.data(), unlimited.q_start.data() + 3),
      std::vector<double>(unlimited.q_goal.data(), unlimited.q_goal.data() + 3), every_strategy());
  config["robot"]["lower"] = {-3.2, -3.2, -3.2};
  config["robot"]["upper"] = {3.2, 3.2, top};
  const json runs = run_checked(config);
  for (const char* label : {"rk4", "multiple"}) {
    // Shooting cannot impose the limits: its geodesic is refused as a plan.
    const json run = run_labelled(runs, label);
    EXPECT_EQ(run["status"], "joint_limits_violated") << label << ": " << run["message"];
    EXPECT_NE(run["message"].get<std::string>().find("joint 2"), std::string::npos)
        << run["message"];
  }
  // Whatever a strategy reports as converged stays within the limits.
  for (const json& run : runs) {
    if (run["status"] != "converged") continue;
    for (const json& q : run["trajectory"]["q"]) EXPECT_LE(q[2].get<double>(), top + 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------
// Steps, tolerances and the other bounds (README "Bounds").

TEST(FailureBattery, OneRk4StepStillEndsWithAStatusAndFiniteMeasures) {
  const json runs = run_checked(paper_config(kStart, kGoal, json::array({rk4_shooting("rk4", 1)})));
  ASSERT_EQ(runs.size(), 1u);
  // One step of h = 1 cannot follow the curved joint path of the straight tip line: the plan's
  // error against the closed form is far above the 200-step run's round-off, and the step
  // doubling of a converged shot (docs/theory.md eq T19) says so.
  EXPECT_NE(runs[0]["status"], "converged") << runs[0]["message"];
  if (runs[0]["status"] == "inaccurate") {
    EXPECT_GT(runs[0]["measures"]["reference_error"].get<double>(), 1e-6);
  }
}

TEST(FailureBattery, StepBoundsAreAcceptedAtTheBoundAndRefusedBeyond) {
  const auto with_integrator = [](const json& integrator) {
    json run = rk4_shooting("run");
    run["integrator"] = integrator;
    return paper_config(kStart, kGoal, json::array({run}));
  };
  // At the bound: accepted (not run: 10⁷ steps take seconds per integration).
  EXPECT_NO_THROW(load_experiment(with_integrator({{"type", "rk4"}, {"steps", 10000000}})));
  EXPECT_NO_THROW(load_experiment(with_integrator({{"type", "arkode"}, {"max_steps", 10000000}})));
  expect_refused(with_integrator({{"type", "rk4"}, {"steps", 10000001}}),
                 "runs[0].integrator.steps", "expected an integer in [1, 10000000], got 10000001");
  expect_refused(with_integrator({{"type", "rk4"}, {"steps", 100000000}}),
                 "runs[0].integrator.steps", "got 100000000");
  expect_refused(with_integrator({{"type", "arkode"}, {"steps", 10000001}}),
                 "runs[0].integrator.steps", "expected an integer in [0, 10000000]");
  expect_refused(with_integrator({{"type", "arkode"}, {"max_steps", 10000001}}),
                 "runs[0].integrator.max_steps", "expected an integer in [1, 10000000]");
  expect_refused(with_integrator({{"type", "cvode"}, {"max_steps", 1000000000}}),
                 "runs[0].integrator.max_steps", "expected an integer in [1, 10000000]");
}

TEST(FailureBattery, TolerancesOutsideTheirMeaningfulRangeAreRefused) {
  for (const double tol : {1e-300, 1.0}) {
    SCOPED_TRACE(tol);
    json run = rk4_shooting("run");
    run["bvp"]["tol"] = tol;
    expect_refused(paper_config(kStart, kGoal, json::array({run})), "runs[0].bvp.tol",
                   "expected a number in [1e-15, 0.01]");
    for (const char* type : {"cvode", "arkode"}) {
      for (const char* key : {"rtol", "atol"}) {
        json adaptive = rk4_shooting("run");
        adaptive["integrator"] = {{"type", type}, {key, tol}};
        expect_refused(paper_config(kStart, kGoal, json::array({adaptive})),
                       std::string("runs[0].integrator.") + key,
                       "expected a number in [1e-15, 0.01]");
      }
    }
  }
}

TEST(FailureBattery, IntegratorsOutOfStepsNameTheirFlag) {
  json cvode = rk4_shooting("cvode");
  cvode["integrator"] = {{"type", "cvode"}, {"max_steps", 10}};
  json arkode = rk4_shooting("arkode");
  arkode["integrator"] = {{"type", "arkode"}, {"max_steps", 10}};
  const json runs = run_checked(paper_config(kStart, kGoal, json::array({cvode, arkode})));
  for (const auto& [label, flag] :
       {std::pair{"cvode", "CV_TOO_MUCH_WORK"}, std::pair{"arkode", "ARK_TOO_MUCH_WORK"}}) {
    const json run = run_labelled(runs, label);
    EXPECT_EQ(run["status"], "integration_failed") << label << ": " << run["message"];
    EXPECT_NE(run["message"].get<std::string>().find(flag), std::string::npos) << run["message"];
  }
}

TEST(FailureBattery, RepeatSamplesAndSweepSizesAreBounded) {
  json run = rk4_shooting("run");
  run["repeat"] = 1001;
  expect_refused(paper_config(kStart, kGoal, json::array({run})), "runs[0].repeat",
                 "expected an integer in [1, 1000], got 1001");
  run["repeat"] = 100000;
  expect_refused(paper_config(kStart, kGoal, json::array({run})), "runs[0].repeat", "got 100000");

  json many = paper_config(kStart, kGoal, json::array({rk4_shooting("run")}));
  many["samples"] = 100002;
  expect_refused(many, "samples", "expected an integer in [2, 100001], got 100002");
  many["samples"] = 1000000;
  expect_refused(many, "samples", "got 1000000");

  // 2000 values in one sweep list.
  json swept = rk4_shooting("run");
  std::vector<int> steps(2000);
  for (size_t i = 0; i < steps.size(); ++i) steps[i] = static_cast<int>(i) + 1;
  swept["sweep"] = {{"integrator.steps", steps}};
  expect_refused(paper_config(kStart, kGoal, json::array({swept})),
                 "runs[0].sweep.integrator.steps", "expected at most 1000 values, got 2000");
  // Eleven sweeps of 1000 values: 11000 runs in all.
  steps.resize(1000);
  swept["sweep"] = {{"integrator.steps", steps}};
  json runs = json::array();
  for (int i = 0; i < 11; ++i) {
    swept["label"] = "run " + std::to_string(i);
    runs.push_back(swept);
  }
  expect_refused(
      paper_config(kStart, kGoal, runs), "runs[10].sweep",
      "expected at most 10000 runs once the sweeps are expanded; with this entry, 11000");
}

TEST(FailureBattery, StoredTrajectoriesAreBoundedBySamplesTimesRunsTimesValues) {
  // The paper arm stores 4·3 + 3 = 15 values per sample (q, q̇, q̈, q⃛ and the task point): two
  // runs at 100001 samples would store 3000030 > 3·10⁶ values, refused; with one of them not
  // storing its trajectory, 1500015, accepted.
  json config =
      paper_config(kStart, kGoal, json::array({rk4_shooting("one"), rk4_shooting("two")}));
  config["samples"] = 100001;
  expect_refused(config, "samples",
                 "expected at most 3000000 stored trajectory values (samples × runs storing a "
                 "trajectory × values per sample), got 100001 × 2 × 15");
  config["runs"][0]["trajectory"] = false;
  const Experiment ex = load_experiment(config);
  EXPECT_FALSE(ex.runs[0].trajectory);
  EXPECT_TRUE(ex.runs[1].trajectory);
  EXPECT_EQ(stored_values_per_sample(*ex.robot, false), 15);
  EXPECT_EQ(stored_values_per_sample(*ex.robot, true), 15 + 3 * 3 + 1);
}

// ---------------------------------------------------------------------------------------------
// Results that stay small: a sweep's runs store their measures, not their trajectories.

TEST(FailureBattery, SweptRunsOmitTheirTrajectoriesUnlessAsked) {
  json swept = rk4_shooting("swept");
  swept["sweep"] = {{"integrator.steps", {50, 100}}};
  json kept = rk4_shooting("kept");
  kept["sweep"] = {{"integrator.steps", {50, 100}}};
  kept["trajectory"] = true;
  json plain = rk4_shooting("plain");
  json dropped = rk4_shooting("dropped");
  dropped["trajectory"] = false;
  Experiment ex = load_experiment(paper_config(kStart, kGoal, {swept, kept, plain, dropped}));
  bool converged = false;
  const json doc = run_experiment(ex, {}, &converged);
  EXPECT_TRUE(converged);
  ASSERT_EQ(doc["runs"].size(), 6u);
  for (const json& run : doc["runs"]) {
    const std::string label = run["label"];
    const bool stores = label.starts_with("kept") || label == "plain";
    EXPECT_EQ(run.contains("trajectory"), stores) << label;
    // The measures are there either way, and the same as the stored runs' (same solve).
    ASSERT_TRUE(run["measures"].is_object()) << label;
    EXPECT_LE(run["measures"]["reference_error"].get<double>(), 1e-6) << label;
    if (stores) {
      EXPECT_EQ(run["trajectory"]["q"].size(), 21u) << label;
    }
  }
  // The recorded config says what was stored.
  EXPECT_EQ(doc["config"]["runs"][0]["trajectory"], false);
  EXPECT_EQ(doc["config"]["runs"][2]["trajectory"], true);
  EXPECT_EQ(doc["config"]["runs"][4]["trajectory"], true);
  EXPECT_EQ(doc["config"]["runs"][5]["trajectory"], false);
  EXPECT_EQ(doc["runs"][1]["measures"], doc["runs"][3]["measures"]);  // steps=100 both ways
}

// ---------------------------------------------------------------------------------------------
// Robot parameters that overflow. JSON has no NaN; 1e308 and 1e300 are the nearest a config gets:
// a clear error naming the field, or runs with a status and no NaN in the result.

TEST(FailureBattery, OverflowingRobotParametersGiveAnErrorOrAStatusNeverANaN) {
  for (const char* key : {"l2", "d", "h"}) {
    SCOPED_TRACE(key);
    json config = paper_config(kStart, kGoal, every_strategy());
    config["robot"][key] = 1e308;
    try {
      load_experiment(config);
    } catch (const ConfigError& e) {
      // Refused: at the parameter, or at an endpoint (the metric is not finite there).
      const std::string path = e.path();
      EXPECT_TRUE(path == std::string("robot.") + key || path == "start" || path == "goal")
          << e.what();
      continue;
    }
    run_checked(config);
  }
}

TEST(FailureBattery, HugeDhLinkLengthGivesAnErrorOrAStatusNeverANaN) {
  // The paper's arm as a DH table (robots/paper_arm.json's kinematics) with a = 1e300 on one link:
  // J has entries of 1e300 and G = JᵀJ overflows.
  json link = {{"a", 1.0}, {"alpha", 0.0}, {"d", 0.0}};
  json config = paper_config(kStart, kGoal, json::array({rk4_shooting("rk4")}));
  config["robot"] = {{"model", "dh"},
                     {"links",
                      {{{"a", 0.0}, {"alpha", std::numbers::pi / 2}, {"d", 0.0}},
                       {{"a", 1e300}, {"alpha", 0.0}, {"d", 0.0}},
                       link}}};
  try {
    load_experiment(config);
  } catch (const ConfigError& e) {
    const std::string path = e.path();
    EXPECT_TRUE(path.starts_with("robot.links[1]") || path == "start" || path == "goal")
        << e.what();
    return;
  }
  run_checked(config);
}

}  // namespace
}  // namespace geo
