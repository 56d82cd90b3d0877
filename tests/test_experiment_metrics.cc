// Runs planned with different metrics in one experiment (`runs[i].metric`) and measured on
// common scales (`measure_metrics`), on the paper's reachable case (model.md Finding 1). The
// assertions are variational facts: a geodesic minimises its own metric's energy among curves
// with the same ends, and E ≥ L² on [0, 1] (Cauchy–Schwarz) with equality at constant speed.
#include <gtest/gtest.h>

#include <string>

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
  // Shooting and collocation find the same kinetic-energy geodesic (independent methods).
  const json &shot = runs[1]["trajectory"]["q"], &colloc = runs[4]["trajectory"]["q"];
  double worst = 0.0;
  for (size_t i = 0; i < shot.size(); ++i)
    for (size_t j = 0; j < 3; ++j)
      worst = std::max(worst, std::abs(shot[i][j].get<double>() - colloc[i][j].get<double>()));
  EXPECT_LT(worst, 1e-8);
  ::testing::Test::RecordProperty("ke_shooting_vs_collocation", std::to_string(worst));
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
