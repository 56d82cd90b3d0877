// Whole-body experiments (docs/theory.md §9, §10): the no-slip constraint and the penalty metric
// as run options, the paper's split plan, via points and timing, and their bad inputs.
#include <gtest/gtest.h>

#include <cmath>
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

/// The shipped whole-body case: the paper's robot, platform from (0, 0.5, 0) to 1.5 m along
/// heading 0.6 (eq 14's tie holds at both ends), arm (0.1, 0.5, 0.8) to (0.4, 0.6, 1.0).
json whole_body(json runs) {
  if (!runs.is_array()) runs = json::array({runs});  // a braced single run is the object itself
  return json{
      {"name", "t"},
      {"samples", 101},
      {"robot", {{"model", "paper_mobile_manipulator"}}},
      {"metric", {{"type", "kinetic_energy"}}},
      {"start", {{"joints", {0.0, 0.5, 0.0, 0.1, 0.5, 0.8}}}},
      {"goal", {{"joints", {-1.5 * std::sin(0.6), 1.5 * std::cos(0.6), 0.6, 0.4, 0.6, 1.0}}}},
      {"runs", runs}};
}

json shooting(int steps, const std::string& constraint) {
  return json{{"label", constraint + "-" + std::to_string(steps)},
              {"constraint", constraint},
              {"bvp", {{"type", "shooting"}, {"tol", 1e-11}}},
              {"integrator", {{"type", "rk4"}, {"steps", steps}}}};
}

double measure(const json& run, const std::string& key) { return run.at("measures").at(key); }

TEST(WholeBody, ConstrainedPlansDoNotSlipAndTheSlidingBaseDoes) {
  Experiment ex = load_experiment(
      whole_body({shooting(60, "no_slip"),
                  shooting(60, "none"),
                  {{"label", "coll"},
                   {"constraint", "no_slip"},
                   {"bvp", {{"type", "collocation"}, {"nodes", 60}, {"tol", 1e-11}}}}}));
  bool all = false;
  const json result = run_experiment(ex, {}, &all);
  ASSERT_TRUE(all);
  const json& no_slip = result["runs"][0];
  const json& sliding = result["runs"][1];
  const json& coll = result["runs"][2];
  EXPECT_EQ(no_slip["constraint"], "no_slip");
  EXPECT_EQ(sliding["constraint"], "none");
  // Constraint satisfied along every constrained plan; the sliding base slides.
  EXPECT_LT(measure(no_slip, "max_slip_speed"), 1e-12);
  EXPECT_LT(measure(coll, "max_slip_speed"), 1e-12);
  EXPECT_GT(measure(sliding, "slip"), 0.1);
  // A real drive given the constrained plan's speeds ends where the plan does (quadrature error
  // only); given the sliding plan's, it ends about the slip away.
  EXPECT_LT(measure(no_slip, "drive_end_error"), 1e-6);
  EXPECT_GT(measure(sliding, "drive_end_error"), 0.1);
  // Never below the sliding base's energy; the two strategies agree.
  EXPECT_GT(measure(no_slip, "energy"), measure(sliding, "energy"));
  const double e_shoot = measure(no_slip, "energy"), e_coll = measure(coll, "energy");
  tests::record("no-slip energy, shooting vs collocation (60 nodes), relative",
                std::abs(e_shoot - e_coll) / e_shoot);
  EXPECT_LT(std::abs(e_shoot - e_coll) / e_shoot, 1e-4);
  double worst = 0.0;
  for (size_t i = 0; i < no_slip["trajectory"]["q"].size(); ++i) {
    for (size_t j = 0; j < 6; ++j) {
      worst = std::max(worst, std::abs(no_slip["trajectory"]["q"][i][j].get<double>() -
                                       coll["trajectory"]["q"][i][j].get<double>()));
    }
  }
  tests::record("no-slip plan, shooting vs collocation (60 nodes), max |Δq|", worst);
  EXPECT_LT(worst, 1e-4);
  // The energy splits into platform, arm and coupling parts.
  EXPECT_NEAR(measure(no_slip, "base_energy") + measure(no_slip, "arm_energy") +
                  measure(no_slip, "coupling_energy"),
              measure(no_slip, "energy"), 1e-9);
  EXPECT_EQ(no_slip["trajectory"]["wheels"].size(), 101u);
}

TEST(WholeBody, PenaltySlipFallsAsTheWeightGrows) {
  json runs = json::array();
  for (const double w : {1.0, 3.0, 10.0}) {
    json run = shooting(200, "none");
    run["label"] = "penalty-" + std::to_string(w);
    run["metric"] = {{"type", "penalty"}, {"penalty", w}};
    runs.push_back(run);
  }
  Experiment ex = load_experiment(whole_body(runs));
  bool all = false;
  const json result = run_experiment(ex, {}, &all);
  ASSERT_TRUE(all);
  for (size_t k = 0; k + 1 < result["runs"].size(); ++k) {
    EXPECT_GT(measure(result["runs"][k], "slip"), measure(result["runs"][k + 1], "slip"));
  }
}

TEST(WholeBody, PaperSplitEndsWhereTheRealDriveTakesIt) {
  Experiment ex =
      load_experiment(whole_body({{{"label", "split"}, {"baseline", {{"kind", "paper_split"}}}}}));
  const json result = run_experiment(ex, {}, nullptr);
  const json& run = result["runs"][0];
  EXPECT_EQ(run["status"], "misses_goal");
  // Executed by a real drive, the plan cannot slip; it ends away from the goal.
  EXPECT_LT(measure(run, "max_slip_speed"), 1e-12);
  EXPECT_GT(run["statistics"]["real_end_error"].get<double>(), 0.1);
  EXPECT_GT(run["statistics"]["planned_platform_slip"].get<double>(), 0.1);
}

json paper_arm(const json& extra) {
  json c{{"name", "t"},
         {"samples", 201},
         {"robot", {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}}},
         {"metric", {{"type", "arc_length"}}},
         {"start", {{"joints", {0.036230, 0.509484, 0.787968}}}},
         {"goal", {{"joints", {0.207950, 0.566151, 0.895163}}}},
         {"runs",
          {{{"label", "s"},
            {"bvp", {{"type", "shooting"}, {"tol", 1e-12}}},
            {"integrator", {{"type", "rk4"}, {"steps", 200}}}}}}};
  if (extra.is_object()) c.update(extra);
  return c;
}

TEST(ViaPoints, LegsMeetAtTheViaPointsAndTheTimingIsByLength) {
  Experiment ex = load_experiment(paper_arm({{"via", {{{"joints", {0.3, 0.6, 0.7}}}}}}));
  bool all = false;
  const json result = run_experiment(ex, {}, &all);
  ASSERT_TRUE(all);
  const json& run = result["runs"][0];
  ASSERT_EQ(run["legs"].size(), 2u);
  const double L0 = run["legs"][0]["length"], L1 = run["legs"][1]["length"];
  // T15: τ₁ = L₀ / (L₀ + L₁), total energy (L₀ + L₁)², constant speed across the join.
  EXPECT_NEAR(run["legs"][0]["t_end"].get<double>(), L0 / (L0 + L1), 1e-14);
  EXPECT_NEAR(measure(run, "energy"), (L0 + L1) * (L0 + L1), 1e-8);
  EXPECT_NEAR(measure(run, "length"), L0 + L1, 1e-8);
  EXPECT_LT(measure(run, "speed_variation"), 1e-8);
  // The legs meet at the via point: the samples either side of τ₁ are within one sample's
  // travel of it, and each leg hits its end.
  const json& q = run["trajectory"]["q"];
  const double tau = run["legs"][0]["t_end"];
  const auto i = static_cast<size_t>(std::floor(tau * 200.0));
  const double speed = L0 + L1, h = 1.0 / 200.0;
  for (const size_t row : {i, i + 1}) {
    double d = 0.0;
    const double via[3] = {0.3, 0.6, 0.7};
    for (size_t j = 0; j < 3; ++j) d = std::max(d, std::abs(q[row][j].get<double>() - via[j]));
    EXPECT_LT(d, 10.0 * speed * h);
  }
  EXPECT_LT(run["legs"][0]["boundary_error"].get<double>(), 1e-12);
  EXPECT_GT(run["legs"][0]["velocity_jump"].get<double>(), 1e-3);  // a corner, C0
}

TEST(Timing, ScalingKeepsThePathAndMeetsTheTightestLimit) {
  Experiment ex = load_experiment(paper_arm(
      {{"timing",
        {{"max_velocity", {0.5, 0.2, nullptr}}, {"max_acceleration", {1.0, 1.0, 1.0}}}}}));
  const json result = run_experiment(ex, {}, nullptr);
  const json& run = result["runs"][0];
  const double T = run["timing"]["duration_s"];
  EXPECT_GT(T, 0.0);
  EXPECT_NEAR(std::max(run["timing"]["max_velocity_ratio"].get<double>(),
                       run["timing"]["max_acceleration_ratio"].get<double>()),
              1.0, 1e-12);
  const json& qd = run["trajectory"]["qd"];
  const json& timed = run["trajectory"]["timed"];
  for (size_t i = 0; i < qd.size(); i += 20) {
    EXPECT_NEAR(timed["time_s"][i].get<double>(), T * run["trajectory"]["t"][i].get<double>(),
                1e-14);
    for (size_t j = 0; j < 3; ++j) {
      EXPECT_NEAR(timed["qd"][i][j].get<double>(), qd[i][j].get<double>() / T, 1e-13);
      EXPECT_LE(std::abs(timed["qd"][i][j].get<double>()), j == 0   ? 0.5 + 1e-12
                                                           : j == 1 ? 0.2 + 1e-12
                                                                    : 1e9);
    }
  }
  Experiment fixed = load_experiment(paper_arm({{"timing", {{"duration", 2.5}}}}));
  const json r2 = run_experiment(fixed, {}, nullptr);
  EXPECT_EQ(r2["runs"][0]["timing"]["duration_s"], 2.5);
}

/// The path of the ConfigError that loading `config` throws ("" when none).
TEST(WholeBodyBadInput, ErrorsNameTheField) {
  // no_slip on a robot without a drive base.
  json c = paper_arm({});
  c["runs"][0]["constraint"] = "no_slip";
  EXPECT_EQ(error_path(c), "runs[0].constraint");
  // A penalty <= 0; a penalty metric on a robot without a drive base.
  c = whole_body({shooting(20, "none")});
  c["runs"][0]["metric"] = {{"type", "penalty"}, {"penalty", 0.0}};
  EXPECT_EQ(error_path(c), "runs[0].metric.penalty");
  c = paper_arm({});
  c["metric"] = {{"type", "penalty"}, {"penalty", 10.0}};
  EXPECT_EQ(error_path(c), "metric.type");
  // no_slip with the penalty metric; a baseline under no_slip.
  c = whole_body({shooting(20, "no_slip")});
  c["runs"][0]["metric"] = {{"type", "penalty"}, {"penalty", 10.0}};
  EXPECT_EQ(error_path(c), "runs[0].constraint");
  c = whole_body(
      {{{"label", "b"}, {"constraint", "no_slip"}, {"baseline", {{"kind", "quintic"}}}}});
  EXPECT_EQ(error_path(c), "runs[0].constraint");
  // The paper's split on another robot, and with an endpoint eq 14 cannot represent.
  c = paper_arm({});
  c["runs"][0] = {{"label", "b"}, {"baseline", {{"kind", "paper_split"}}}};
  EXPECT_EQ(error_path(c), "runs[0].baseline.kind");
  c = whole_body({{{"label", "b"}, {"baseline", {{"kind", "paper_split"}}}}});
  c["start"]["joints"][0] = 0.3;
  EXPECT_EQ(error_path(c), "runs[0].baseline.kind");
  // Via points: repeated, out of reach, outside limits; C1.
  EXPECT_EQ(error_path(paper_arm({{"via", {{{"joints", {0.036230, 0.509484, 0.787968}}}}}})),
            "via[0]");
  EXPECT_EQ(error_path(paper_arm(
                {{"via", {{{"joints", {0.3, 0.6, 0.7}}}, {{"joints", {0.3, 0.6, 0.7}}}}}})),
            "via[1]");
  EXPECT_EQ(error_path(paper_arm({{"via", {{{"position", {5.0, 0.0, 0.0}}}}}})), "via[0].position");
  json limited = paper_arm({{"via", {{{"joints", {0.3, 0.6, 2.0}}}}}});
  limited["robot"]["lower"] = {-3.0, -3.0, -1.5};
  limited["robot"]["upper"] = {3.0, 3.0, 1.5};
  EXPECT_EQ(error_path(limited), "via[0]");
  EXPECT_EQ(error_path(paper_arm({{"via", {{{"joints", {0.3, 0.6, 0.7}}}}}, {"join", "C1"}})),
            "join");
  // Timing: limits <= 0, wrong length, no finite limit, duration <= 0, both.
  EXPECT_EQ(error_path(paper_arm({{"timing", {{"max_velocity", {1.0, 0.0, 1.0}}}}})),
            "timing.max_velocity[1]");
  EXPECT_EQ(error_path(paper_arm({{"timing", {{"max_velocity", {1.0, 1.0}}}}})),
            "timing.max_velocity");
  EXPECT_EQ(error_path(paper_arm({{"timing", json::object()}})), "timing");
  EXPECT_EQ(error_path(paper_arm({{"timing", {{"duration", -1.0}}}})), "timing.duration");
  EXPECT_EQ(error_path(paper_arm({{"timing", {{"duration", 1.0}, {"max_velocity", {1, 1, 1}}}}})),
            "timing");
}

}  // namespace
}  // namespace geo
