// The homotopy metric G_s = (1 − s) I + s G (metrics/homotopy.h, docs/theory.md eq T17) and the
// continuation strategy on it (solvers/continuation.h): the spray against the Christoffel route
// of G_s's own ∂G, its tangent against central differences, its end points, and the long motion
// that single shooting from the joint line cannot solve.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiment_test_support.h"
#include "experiments/experiment.h"
#include "metrics/christoffel.h"
#include "metrics/homotopy.h"
#include "test_support.h"

namespace geo {
namespace {

using nlohmann::json;
using tests::error_path;
using tests::PaperCase;

TEST(HomotopyMetric, SprayIsTheChristoffelRouteOfItsTensorAndTheTangentIsExact) {
  const PaperCase c;
  std::mt19937 rng(17);
  for (const double s : {0.0, 0.3, 0.7, 1.0}) {
    const HomotopyMetric h(c.metric, s);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Vector3d q = tests::random_angles(rng), v = tests::random_vector(rng);
      if (metric_rcond(c.metric, q) < 1e-6) continue;
      Eigen::Vector3d a, a_ref;
      ASSERT_TRUE(h.acceleration(q, v, a));
      ASSERT_TRUE(christoffel_acceleration(h, q, v, a_ref));
      EXPECT_LT((a - a_ref).cwiseAbs().maxCoeff(), 1e-10 * std::max(1.0, a_ref.norm()));
      if (s == 1.0) {
        Eigen::Vector3d a_base;
        ASSERT_TRUE(c.metric.acceleration(q, v, a_base));
        // G⁻¹ (G a_G): round-off of order κ(G) ε (rcond >= 1e-6 here).
        EXPECT_LT((a - a_base).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, a_base.norm()));
      }
      if (s == 0.0) {
        EXPECT_EQ(a.norm(), 0.0);
      }
      // The tangent along (δq, δv) = unit directions against central differences of a.
      Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(3, 6), dv = Eigen::MatrixXd::Zero(3, 6), da(3, 6);
      dq.leftCols(3).setIdentity();
      dv.rightCols(3).setIdentity();
      Eigen::Vector3d a0;
      ASSERT_TRUE(h.acceleration_tangent(q, v, dq, dv, a0, da));
      for (int k = 0; k < 6; ++k) {
        Eigen::Vector3d qp = q, qm = q, vp = v, vm = v, ap, am;
        const double step = tests::kFdStep;
        (k < 3 ? qp[k] : vp[k - 3]) += step;
        (k < 3 ? qm[k] : vm[k - 3]) -= step;
        ASSERT_TRUE(h.acceleration(qp, vp, ap));
        ASSERT_TRUE(h.acceleration(qm, vm, am));
        const Eigen::Vector3d fd = (ap - am) / (2.0 * step);
        EXPECT_LT((fd - da.col(k)).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.norm()))
            << "s = " << s << ", direction " << k;
      }
    }
  }
}

json long_motion(const json& bvp) {
  return json{
      {"name", "t"},
      {"samples", 201},
      {"robot", {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}}},
      {"metric", {{"type", "arc_length"}}},
      {"start", {{"position", {1.7, 0.4, -0.1}}, {"elbow", "up"}}},
      {"goal", {{"position", {-0.2, -0.85, -0.6}}, {"elbow", "up"}}},
      {"runs",
       {{{"label", "r"}, {"bvp", bvp}, {"integrator", {{"type", "rk4"}, {"steps", 400}}}}}}};
}

TEST(Continuation, SolvesTheLongMotionThatSingleShootingCannot) {
  for (const std::string homotopy : {"metric", "goal"}) {
    Experiment ex =
        load_experiment(long_motion({{"type", "continuation"},
                                     {"homotopy", homotopy},
                                     {"inner", {{"type", "shooting"}, {"tol", 1e-11}}}}));
    const json run = run_experiment(ex, {}, nullptr)["runs"][0];
    ASSERT_EQ(run["status"], "converged") << homotopy << ": " << run["message"];
    EXPECT_EQ(run["statistics"]["final_s"], 1.0);
    EXPECT_GE(run["statistics"]["continuation_steps"].get<double>(), 2.0);
    EXPECT_LT(run["measures"]["reference_error"].get<double>(), 1e-9) << homotopy;
  }
}

TEST(Continuation, BadOptionsNameTheirField) {
  EXPECT_EQ(error_path(long_motion({{"type", "continuation"}, {"homotopy", "path"}})),
            "runs[0].bvp.homotopy");
  EXPECT_EQ(
      error_path(long_motion({{"type", "continuation"}, {"inner", {{"type", "continuation"}}}})),
      "runs[0].bvp.inner.type");
  EXPECT_EQ(error_path(long_motion({{"type", "continuation"}, {"initial_step", 2.0}})),
            "runs[0].bvp.initial_step");
  EXPECT_EQ(error_path(long_motion(
                {{"type", "continuation"}, {"inner", {{"type", "shooting"}, {"segmnets", 2}}}})),
            "runs[0].bvp.inner.segmnets");
}

}  // namespace
}  // namespace geo

namespace geo {
namespace {

TEST(ContinuationConfig, TheRecordedConfigRunsAgainAsRecorded) {
  // The default inner strategy is recorded under `inner`, not among continuation's own keys
  // (once, "type": "shooting" and shooting's min_step overwrote them, and the recorded config
  // was refused).
  const nlohmann::json config = {{"name", "t"},
                                 {"samples", 11},
                                 {"robot", {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}}},
                                 {"metric", {{"type", "arc_length"}}},
                                 {"start", {{"joints", {0.2, 0.6, 1.1}}}},
                                 {"goal", {{"joints", {0.5, 0.3, 1.4}}}},
                                 {"runs", {{{"label", "c"}, {"bvp", {{"type", "continuation"}}}}}}};
  Experiment first = load_experiment(config);
  const nlohmann::json& bvp = first.config["runs"][0]["bvp"];
  EXPECT_EQ(bvp["type"], "continuation");
  EXPECT_EQ(bvp["min_step"], 1e-3);
  EXPECT_EQ(bvp["inner"]["type"], "shooting");
  Experiment again = load_experiment(first.config);
  EXPECT_EQ(again.config, first.config);
}

}  // namespace
}  // namespace geo
