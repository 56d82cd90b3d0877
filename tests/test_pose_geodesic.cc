// The pose metric's closed-form geodesic (docs/theory.md eq T8): on a non-redundant 6-joint arm,
// IK along the straight position line combined with the constant-axis rotation (slerp) is the
// geodesic of G = J_vᵀJ_v + w² J_ωᵀJ_ω for every weight w. Shooting and collocation on the
// PUMA 560 and the UR5 must find it; and the arc-length and kinetic-energy geodesics must not.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "experiments/experiment.h"
#include "test_support.h"

namespace geo {
namespace {

using nlohmann::json;
using tests::record;

struct Case {
  const char* robot;
  Eigen::VectorXd start, goal;
};

Eigen::VectorXd vec(std::initializer_list<double> x) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(x.size()));
  Eigen::Index i = 0;
  for (double xi : x) v[i++] = xi;
  return v;
}

std::vector<double> values(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

/// An experiment with the pose metric of weight w and the given runs.
Experiment pose_experiment(const Case& c, double w, const json& runs) {
  const json config = {{"name", "pose_geodesic"},
                       {"robot", {{"model", c.robot}}},
                       {"metric", {{"type", "pose"}, {"orientation_weight", w}}},
                       {"start", {{"joints", values(c.start)}}},
                       {"goal", {{"joints", values(c.goal)}}},
                       {"samples", 101},
                       {"runs", runs}};
  return load_experiment(config);
}

TEST(PoseGeodesic, ShootingAndCollocationFindTheLerpSlerpLine) {
  // Endpoints inside the joint limits, away from the wrist and elbow singularities (the pose
  // metric's G is J6ᵀ W J6, singular where J6 is).
  const Case cases[] = {
      {"puma560", vec({-0.6, 0.5, 2.2, 0.4, 0.9, -0.3}), vec({0.5, 0.2, 2.0, -0.4, 1.1, 0.5})},
      {"ur5", vec({0.2, -1.2, 1.4, -1.6, -1.4, 0.3}), vec({0.9, -1.6, 1.8, -1.0, -1.2, 0.9})},
  };
  const json runs =
      json::array({{{"label", "rk4"},
                    {"bvp", {{"type", "shooting"}, {"tol", 1e-12}}},
                    {"integrator", {{"type", "rk4"}, {"steps", 200}}}},
                   {{"label", "collocation"},
                    {"bvp", {{"type", "collocation"}, {"nodes", 40}, {"tol", 1e-12}}}},
                   {{"label", "line"}, {"baseline", {{"kind", "pose_line"}}}}});
  for (const Case& c : cases) {
    for (const double w : {0.2, 1.0}) {
      SCOPED_TRACE(std::string(c.robot) + " w = " + std::to_string(w));
      Experiment ex = pose_experiment(c, w, runs);
      ASSERT_FALSE(ex.reference.empty()) << ex.reference_note;
      for (size_t i = 0; i < ex.runs.size(); ++i) {
        const RunOutcome out = run_one(ex, i);
        ASSERT_EQ(out.bvp.status, SolveStatus::kConverged) << out.label << ": " << out.bvp.message;
        ASSERT_TRUE(out.reference_error.has_value());
        // The reference is IK to 1e-12 per sample along T8, amplified by J⁻¹ (κ ≲ 1e3 here);
        // RK4 at 200 steps is O(h⁴) ≈ 1e-10 off; Hermite–Simpson at 40 nodes O(h⁴) ≈ 1e-7.
        const double tol = out.label == "collocation" ? 1e-6 : 1e-8;
        EXPECT_LE(*out.reference_error, tol) << out.label;
        record(std::string(c.robot) + "_w" + std::to_string(w) + "_" + out.label,
               *out.reference_error);
        // The line is straight in position and rotates about one axis at a constant rate.
        EXPECT_LE(out.measures.straightness, 1e-8) << out.label;
        EXPECT_LE(out.measures.speed_variation, 1e-6) << out.label;
      }
    }
  }
}

TEST(PoseGeodesic, OtherMetricsLeaveTheLine) {
  // The kinetic-energy geodesic is another curve: its distance from the pose line is O(1e-1),
  // not round-off, so the reference test above could not pass by accident.
  const Case c{"puma560", vec({-0.6, 0.5, 2.2, 0.4, 0.9, -0.3}),
               vec({0.5, 0.2, 2.0, -0.4, 1.1, 0.5})};
  const json runs = json::array({{{"label", "ke"},
                                  {"metric", {{"type", "kinetic_energy"}}},
                                  {"bvp", {{"type", "shooting"}, {"tol", 1e-12}}},
                                  {"integrator", {{"type", "rk4"}, {"steps", 200}}}}});
  Experiment ex = pose_experiment(c, 0.5, runs);
  const RunOutcome out = run_one(ex, 0);
  ASSERT_EQ(out.bvp.status, SolveStatus::kConverged) << out.bvp.message;
  ASSERT_TRUE(out.reference_error.has_value());
  EXPECT_FALSE(out.reference_is_own);
  EXPECT_GT(*out.reference_error, 1e-2);
  EXPECT_GT(out.measures.straightness, 1e-4);
}

}  // namespace
}  // namespace geo
