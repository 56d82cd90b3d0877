// The batch's problems (seeded, inside their box, regular) and the certificate that no smooth
// geodesic exists (docs/theory.md §13).
#include <gtest/gtest.h>

#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/batch.h"
#include "experiments/experiment.h"

namespace geo {
namespace {

using nlohmann::json;

json paper_batch(json problems) {
  return {{"name", "b"},
          {"robot", {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}}},
          {"metric", {{"type", "arc_length"}}},
          {"problems", problems},
          {"samples", 11},
          {"runs", json::array({{{"label", "s"},
                                 {"bvp", {{"type", "shooting"}, {"tol", 1e-11}}},
                                 {"integrator", {{"type", "rk4"}, {"steps", 200}}}}})}};
}

TEST(BatchProblems, RandomPairsAreSeededInsideTheirBoxAndApart) {
  const json random = {{"count", 300},
                       {"seed", 11},
                       {"min_distance", 0.5},
                       {"within", {{"lower", {-1.0, -0.5, 0.2}}, {"upper", {1.0, 0.5, 2.0}}}}};
  const Batch a = load_batch(paper_batch({{"random", random}}), "");
  const Batch b = load_batch(paper_batch({{"random", random}}), "");
  json other = random;
  other["seed"] = 12;
  const Batch c = load_batch(paper_batch({{"random", other}}), "");
  ASSERT_EQ(a.problems.size(), 300u);
  const Eigen::Vector3d lo(-1.0, -0.5, 0.2), hi(1.0, 0.5, 2.0);
  int differ = 0;
  for (size_t i = 0; i < a.problems.size(); ++i) {
    const BatchProblem& p = a.problems[i];
    EXPECT_EQ(p.q_start, b.problems[i].q_start);  // bit for bit
    EXPECT_EQ(p.q_goal, b.problems[i].q_goal);
    differ += p.q_start != c.problems[i].q_start;
    for (const Eigen::VectorXd* q : {&p.q_start, &p.q_goal}) {
      EXPECT_TRUE(((q->array() >= lo.array()) && (q->array() <= hi.array())).all());
    }
    EXPECT_GE((p.q_goal - p.q_start).cwiseAbs().maxCoeff(), 0.5);
  }
  EXPECT_EQ(differ, 300);
  EXPECT_NE(a.digest, c.digest);
  EXPECT_EQ(a.digest, b.digest);
}

TEST(BatchProblems, CrossingTheWaistAxisHasNoSmoothGeodesic) {
  // The tip from (0.6, 0.2, 0.9) to (−0.6, −0.2, 0.9) passes the waist axis x = y = 0, where
  // the arc-length metric is singular: the straight segment, the only candidate, is not
  // smooth there, so no smooth geodesic exists — and the run is not solved.
  json config = paper_batch(nullptr);
  config.erase("problems");
  config["start"] = {{"position", {0.6, 0.2, 0.9}}};
  config["goal"] = {{"position", {-0.6, -0.2, 0.9}}};
  Experiment ex = load_experiment(config);
  EXPECT_TRUE(ex.closed_form_applies);
  EXPECT_TRUE(ex.reference.empty());
  ASSERT_FALSE(ex.no_geodesic.empty());
  const RunOutcome skipped = run_one(ex, 0);
  EXPECT_EQ(skipped.bvp.status, SolveStatus::kNoGeodesic) << skipped.bvp.message;
  EXPECT_EQ(skipped.bvp.iterations, 0);
  // Solved all the same, it is no_geodesic whatever the solver says.
  ex.no_geodesic_policy = "solve";
  const RunOutcome solved = run_one(ex, 0);
  EXPECT_EQ(solved.bvp.status, SolveStatus::kNoGeodesic);
  EXPECT_NE(solved.bvp.message.find("; the solver ended "), std::string::npos);

  // Beside the axis, the same kind of motion has its closed form, and shooting finds it.
  Eigen::VectorXd q0 = ex.q_start, q1 = ex.q_start;
  q1[0] += 1.0;
  set_endpoints(ex, q0, q1);
  EXPECT_EQ(ex.runs[0].unusable, "");
  ASSERT_FALSE(ex.reference.empty()) << ex.reference_note;
  EXPECT_TRUE(ex.no_geodesic.empty());
  const RunOutcome found = run_one(ex, 0);
  ASSERT_EQ(found.bvp.status, SolveStatus::kConverged) << found.bvp.message;
  ASSERT_TRUE(found.reference_error.has_value());
  EXPECT_LT(*found.reference_error, 1e-9);
}

TEST(BatchProblems, CoarseSamplesDoNotMisjudgeACurvedLift) {
  // Two pairs whose lifts bend hard near an endpoint close to the singular set (θ3 small):
  // at 21 samples, and for the second also at 2001, the IK solution moves more between two
  // samples than the trapezoid rule on its velocities explains, yet the lift is smooth. The
  // verdict is taken on finer grids, so the closed form is found — the same at 21 samples as at
  // 20001, and its rows are the fine line's at the sample times.
  const std::pair<Eigen::Vector3d, Eigen::Vector3d> pairs[] = {
      {{-1.918649675470224, -2.0625967669341083, -0.11757794202508842},
       {-1.8047611106523906, -3.0614651158962944, -0.8115798550530533}},
      {{-1.3732272086999184, 0.4403213359103848, -2.3153800262200255},
       {-2.58986299422962, -0.585311408092724, -0.018161800102688197}}};
  for (const auto& [q0, q1] : pairs) {
    json config = paper_batch(nullptr);
    config.erase("problems");
    config["start"] = {{"joints", {q0[0], q0[1], q0[2]}}};
    config["goal"] = {{"joints", {q1[0], q1[1], q1[2]}}};
    config["samples"] = 21;
    const Experiment coarse = load_experiment(config);
    ASSERT_FALSE(coarse.reference.empty()) << coarse.reference_note;
    config["samples"] = 20001;
    const Experiment fine = load_experiment(config);
    ASSERT_FALSE(fine.reference.empty()) << fine.reference_note;
    for (Eigen::Index i = 0; i < 21; ++i) {
      EXPECT_LT((coarse.reference.q.row(i) - fine.reference.q.row(i * 1000)).cwiseAbs().maxCoeff(),
                1e-12);
    }
  }
}

}  // namespace
}  // namespace geo
