// Runs planned with different metrics in one experiment (`runs[i].metric`) and measured on
// common scales (`measure_metrics`), on the paper's reachable case (docs/theory.md §7, finding 1).
// The assertions are variational facts: a geodesic minimises its own metric's energy among curves
// with the same ends, and E ≥ L² on [0, 1] (Cauchy–Schwarz) with equality at constant speed.
#include <gtest/gtest.h>

#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/experiment.h"

namespace geo {
namespace {

using nlohmann::json;

json metrics_config() {
  return parse_config(R"({
    "name": "metrics",
    "robot": {"model": "paper_mobile_3r", "d": 0.0, "h": 0.0},
    "metric": {"type": "arc_length"},
    "measure_metrics": [{"type": "arc_length"}, {"type": "kinetic_energy"}],
    "start": {"position": [1.1422, 0.0414, 1.4506], "elbow": "up"},
    "goal":  {"position": [0.9327, 0.1968, 1.5304], "elbow": "up"},
    "runs": [
      {"label": "al", "bvp": {"type": "shooting", "tol": 1e-12},
       "integrator": {"type": "rk4", "steps": 400}},
      {"label": "ke", "metric": {"type": "kinetic_energy"},
       "bvp": {"type": "shooting", "tol": 1e-12}, "integrator": {"type": "rk4", "steps": 400}},
      {"label": "jl", "baseline": {"kind": "joint_linear"}},
      {"label": "quintic", "baseline": {"kind": "quintic"}},
      {"label": "ke-collocation", "metric": {"type": "kinetic_energy"},
       "bvp": {"type": "collocation", "nodes": 40}}
    ]})",
                      "test");
}

TEST(ExperimentMetrics, EachGeodesicMinimisesItsOwnEnergyAndRunsAreMeasuredUnderEachMetric) {
  Experiment ex = load_experiment(metrics_config());
  bool converged = false;
  const json doc = run_experiment(ex, {}, &converged);
  ASSERT_TRUE(converged);
  const json& runs = doc["runs"];
  ASSERT_EQ(runs.size(), 5u);
  EXPECT_EQ(runs[0]["metric"], "arc_length");
  EXPECT_EQ(runs[1]["metric"], "kinetic_energy");
  EXPECT_EQ(runs[2]["metric"], "arc_length");  // the experiment's, for the baselines

  for (const json& run : runs) {
    const json& m = run["measures"];
    SCOPED_TRACE(run["label"].get<std::string>());
    // The run's own measures are those under the metric it planned with.
    const std::string own = run["metric"];
    EXPECT_DOUBLE_EQ(m["length"].get<double>(), m[own + ".length"].get<double>());
    EXPECT_DOUBLE_EQ(m["energy"].get<double>(), m[own + ".energy"].get<double>());
    for (const char* metric : {"arc_length", "kinetic_energy"}) {
      const double length = m[std::string(metric) + ".length"];
      const double energy = m[std::string(metric) + ".energy"];
      EXPECT_GE(energy, length * length * (1.0 - 1e-12)) << metric;  // Cauchy–Schwarz
    }
  }
  // Each geodesic has constant speed in its own metric, not in the other one.
  EXPECT_LT(runs[0]["measures"]["arc_length.speed_variation"].get<double>(), 1e-12);
  EXPECT_LT(runs[1]["measures"]["kinetic_energy.speed_variation"].get<double>(), 1e-12);
  EXPECT_GT(runs[1]["measures"]["arc_length.speed_variation"].get<double>(), 1e-3);
  EXPECT_GT(runs[0]["measures"]["kinetic_energy.speed_variation"].get<double>(), 1e-3);
  // The minimising property: under each metric, its geodesic has the least energy of all runs.
  for (const auto& [metric, geodesic] : {std::pair{"arc_length", 0}, {"kinetic_energy", 1}}) {
    const std::string key = std::string(metric) + ".energy";
    const double best = runs[geodesic]["measures"][key];
    for (size_t i = 0; i < runs.size(); ++i) {
      if (runs[i]["metric"] == metric) continue;  // the same geodesic by another method
      EXPECT_LT(best, runs[i]["measures"][key].get<double>())
          << metric << " geodesic vs " << runs[i]["label"];
    }
  }
  // The closed-form reference is the arc-length geodesic: a run planned with another metric
  // gets its distance from it, not an "error".
  EXPECT_TRUE(runs[0]["measures"].contains("reference_error"));
  EXPECT_FALSE(runs[1]["measures"].contains("reference_error"));
  EXPECT_GT(runs[1]["measures"]["reference_distance"].get<double>(), 1e-3);
  EXPECT_TRUE(runs[2]["measures"].contains("reference_error"));  // a baseline: a plan to judge
  // Shooting and collocation find the same kinetic-energy geodesic (independent methods).
  const json &shot = runs[1]["trajectory"]["q"], &colloc = runs[4]["trajectory"]["q"];
  double worst = 0.0;
  for (size_t i = 0; i < shot.size(); ++i)
    for (size_t j = 0; j < 3; ++j)
      worst = std::max(worst, std::abs(shot[i][j].get<double>() - colloc[i][j].get<double>()));
  EXPECT_LT(worst, 1e-8);
  ::testing::Test::RecordProperty("ke_shooting_vs_collocation", std::to_string(worst));
}

json run_config(const std::string& text) {
  Experiment ex = load_experiment(parse_config(text, "test"));
  return run_experiment(ex, {}, nullptr);
}

TEST(ExperimentChecks, CollocationAcrossTheWheelsSingularSetIsNotConverged) {
  // The straight platform line from (θr, θl) = (1, 0.6) to (−1, −0.6) passes the origin, where
  // s = θr + θl = 0 and the exact wheel metric is singular: no geodesic exists. No trapezoidal
  // node lands on s = 0, and the defects vanish, but the speed jumps: not "converged". The
  // closed form's absence already says so (no_geodesic); "solve" runs the solver all the same,
  // and its own verdict must not be "converged" either.
  const json doc = run_config(R"({"name": "w", "samples": 51, "on_no_geodesic": "solve",
    "robot": {"model": "differential_drive"}, "metric": {"type": "wheel_arc_length"},
    "start": {"joints": [1.0, 0.6]}, "goal": {"joints": [-1.0, -0.6]},
    "runs": [{"label": "c", "bvp": {"type": "collocation", "scheme": "trapezoidal"}}]})");
  const json& run = doc["runs"][0];
  EXPECT_EQ(run["status"], "no_geodesic") << run["message"];
  const std::string message = run["message"];
  EXPECT_NE(message.find("no smooth geodesic joins the endpoints"), std::string::npos) << message;
  EXPECT_NE(message.find("; the solver ended "), std::string::npos) << message;
  EXPECT_EQ(message.find("; the solver ended converged"), std::string::npos) << message;
  EXPECT_GT(run["statistics"]["speed_drift"].get<double>(), 1e-3);
}

TEST(ExperimentChecks, PlansThatLeaveTheJointLimitsAreFlagged) {
  // θ2 ≥ 0.2, but the straight task line between these configurations dips to θ2 = 0.033: the
  // shooting geodesic (multiple shooting: single shooting's first shot fails here) and the
  // cartesian line leave the limits; collocation, which bounds its nodes, cannot satisfy both
  // the defects and the bounds.
  const json doc = run_config(R"({"name": "lim",
    "robot": {"model": "paper_mobile_3r", "d": 0.0, "h": 0.0,
              "lower": [-3, 0.2, -3], "upper": [3, 3, 3]},
    "metric": {"type": "arc_length"},
    "start": {"joints": [0.1, 0.3, 0.5]}, "goal": {"joints": [1.5, 0.4, 2.0]},
    "runs": [{"label": "shooting", "bvp": {"type": "shooting", "segments": 4}},
             {"label": "line", "baseline": {"kind": "cartesian_line"}},
             {"label": "jl", "baseline": {"kind": "joint_linear"}},
             {"label": "collocation", "bvp": {"type": "collocation", "nodes": 30}}]})");
  const json& runs = doc["runs"];
  EXPECT_EQ(runs[0]["status"], "joint_limits_violated") << runs[0]["message"];
  EXPECT_NE(runs[0]["message"].get<std::string>().find("joint 1 (theta2) leaves its limits by"),
            std::string::npos)
      << runs[0]["message"];
  EXPECT_EQ(runs[1]["status"], "joint_limits_violated") << runs[1]["message"];
  EXPECT_EQ(runs[2]["status"], "converged") << runs[2]["message"];  // θ2 from 0.3 to 0.4
  EXPECT_NE(runs[3]["status"], "converged") << runs[3]["message"];

  // An endpoint outside the limits is invalid input, named.
  try {
    load_experiment(parse_config(R"({"name": "lim",
      "robot": {"model": "paper_mobile_3r", "d": 0.0, "h": 0.0,
                "lower": [-1, -1, -1], "upper": [1, 1, 0.8]},
      "metric": {"type": "arc_length"},
      "start": {"position": [1.1422, 0.0414, 1.4506], "elbow": "up"},
      "goal":  {"position": [0.9327, 0.1968, 1.5304], "elbow": "up"},
      "runs": [{"label": "s", "bvp": {"type": "shooting"}}]})",
                                 "test"));
    FAIL() << "the goal is outside the limits";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "goal");
    EXPECT_NE(
        std::string(e.what()).find("joint 2 (theta3) = 0.895163 is outside the robot's limits"),
        std::string::npos)
        << e.what();
  }
}

TEST(ExperimentChecks, CvodeSamplesLieOnTheConvergedShot) {
  // The samples come from the same system as Newton's shots, so the sampled end meets the
  // shooting tolerance, not only the integrator's.
  const json doc = run_config(R"({"name": "cv",
    "robot": {"model": "paper_mobile_3r", "d": 0.0, "h": 0.0}, "metric": {"type": "arc_length"},
    "start": {"position": [1.1422, 0.0414, 1.4506], "elbow": "up"},
    "goal":  {"position": [0.9327, 0.1968, 1.5304], "elbow": "up"},
    "runs": [{"label": "adams", "bvp": {"type": "shooting", "tol": 1e-12},
              "integrator": {"type": "cvode", "method": "adams", "rtol": 1e-10}},
             {"label": "bdf", "bvp": {"type": "shooting", "tol": 1e-12},
              "integrator": {"type": "cvode", "method": "bdf", "rtol": 1e-10}},
             {"label": "adams-4", "bvp": {"type": "shooting", "tol": 1e-12, "segments": 4},
              "integrator": {"type": "cvode", "method": "adams", "rtol": 1e-10}}]})");
  for (const json& run : doc["runs"]) {
    ASSERT_EQ(run["status"], "converged") << run["message"];
    EXPECT_LE(run["measures"]["boundary_error"].get<double>(), 1e-12) << run["label"];
  }
}

TEST(ExperimentMetrics, ConfigErrorsNameTheField) {
  const auto error_of = [](const std::string& pointer, const json& value) {
    json config = metrics_config();
    config[json::json_pointer(pointer)] = value;
    try {
      load_experiment(config);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("/measure_metrics", json{{{"type", "arc_length"}}, {{"type", "arc_length"}}}),
            "measure_metrics[1].type: duplicate metric \"arc_length\"");
  EXPECT_EQ(error_of("/measure_metrics", 3),
            "measure_metrics: expected an array of metric objects, got number");
  EXPECT_TRUE(error_of("/runs/1/metric/type", "riemann")
                  .starts_with("runs[1].metric.type: unknown "
                               "metric \"riemann\""))
      << error_of("/runs/1/metric/type", "riemann");
  EXPECT_EQ(error_of("/runs/4/integrator", {{"type", "rk4"}}),
            "runs[4].integrator: collocation does not use an integrator");
}

}  // namespace
}  // namespace geo
