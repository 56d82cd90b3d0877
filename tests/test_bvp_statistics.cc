// The typed statistics of a solve (solvers/bvp_statistics.h): the keys of the result format
// (docs/reference.md, runs[i].statistics), the values as the result has always written them,
// and a multi-leg run's statistics as the per-key sum of its legs'.
#include "solvers/bvp_statistics.h"

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace geo {
namespace {

using nlohmann::json;

ShootingStatistics shooting(long k) {
  return {.segments = 1,
          .max_continuity_defect = 0.25 * static_cast<double>(k),
          .integrations = 5 * k,
          .integrator_steps = 2000 * k,
          .jacobian_evaluations = 3 * k,
          .error_test_failures = k,
          .nonlinear_solver_failures = 2 * k};
}

CollocationStatistics collocation(int k) {
  return {.nodes = 50 * k,
          .variables = 300 * k,
          .constraints = 294 * k,
          .jacobian_nonzeros = 3528 * k,
          .hessian_nonzeros = 2814 * k,
          .max_defect = 1e-16 * k,
          .objective = 0.5 * k,
          .ipopt_iterations = 3 * k,
          .ipopt_status = -k,
          .constraint_evaluations = 4L * k,
          .jacobian_evaluations = 7L * k,
          .hessian_evaluations = 3L * k,
          .speed_drift = 2e-11 * k,
          .singular_evaluations = 0,
          .refinements = k};
}

/// Every group and optional field set.
BvpStatistics everything() {
  BvpStatistics s;
  s.shooting = shooting(1);
  s.collocation = collocation(1);
  s.collocation->no_slip = NoSlipCollocationStatistics{.energy = 0.125,
                                                       .objective_evaluations = 9,
                                                       .gradient_evaluations = 8,
                                                       .nonfinite_evaluations = 1};
  s.continuation =
      ContinuationStatistics{.continuation_steps = 4, .rejected_steps = 1, .final_s = 1.0};
  s.paper_split = PaperSplitStatistics{.real_end_error = 0.3,
                                       .real_heading_error = 0.01,
                                       .planned_platform_slip = 0.2,
                                       .wheel_iterations = 4,
                                       .arm_iterations = 3};
  s.error_estimate = 2e-15;
  s.auto_attempt = 2;
  return s;
}

// The keys are the result format's: each field under its documented name, none twice but the
// one the integrator and Ipopt share.
TEST(BvpStatistics, KeysAreTheResultFormats) {
  const json j = statistics_json(everything());
  const std::set<std::string> expected = {
      // shooting
      "segments", "max_continuity_defect", "integrations", "integrator_steps",
      "jacobian_evaluations", "error_test_failures", "nonlinear_solver_failures",
      // collocation
      "nodes", "variables", "constraints", "jacobian_nonzeros", "hessian_nonzeros", "max_defect",
      "objective", "ipopt_iterations", "ipopt_status", "constraint_evaluations",
      "hessian_evaluations", "speed_drift", "singular_evaluations", "refinements",
      // no-slip collocation
      "energy", "objective_evaluations", "gradient_evaluations", "nonfinite_evaluations",
      // continuation, auto, paper_split, both estimates
      "continuation_steps", "rejected_steps", "final_s", "auto_attempt", "real_end_error",
      "real_heading_error", "planned_platform_slip", "wheel_iterations", "arm_iterations",
      "error_estimate"};
  std::set<std::string> keys;
  for (const auto& [key, value] : j.items()) keys.insert(key);
  EXPECT_EQ(keys, expected);
  // The shared key holds both groups' counts (3 + 7).
  EXPECT_EQ(j["jacobian_evaluations"], 10.0);
}

// Only what a solve set is written: a single-shooting run has its seven keys, no estimate.
TEST(BvpStatistics, AbsentGroupsAndFieldsAreNotWritten) {
  EXPECT_EQ(statistics_json(BvpStatistics{}), json::object());
  BvpStatistics s;
  s.shooting = shooting(1);
  EXPECT_EQ(statistics_json(s).size(), 7U);
  s.collocation = collocation(1);
  s.collocation->singular_evaluations.reset();
  s.collocation->refinements.reset();
  EXPECT_FALSE(statistics_json(s).contains("refinements"));
  EXPECT_FALSE(statistics_json(s).contains("singular_evaluations"));
  EXPECT_FALSE(statistics_json(s).contains("error_estimate"));
}

// Counters are written as the numbers with a fraction the result files hold ("5.0"), and a
// value that is not finite as null.
TEST(BvpStatistics, ValuesAreWrittenAsBefore) {
  BvpStatistics s;
  s.shooting = shooting(1);
  s.shooting->max_continuity_defect = std::numeric_limits<double>::infinity();
  s.auto_attempt = 1;
  const std::string text = statistics_json(s).dump();
  EXPECT_EQ(text,
            "{\"auto_attempt\":1.0,\"error_test_failures\":1.0,\"integrations\":5.0,"
            "\"integrator_steps\":2000.0,\"jacobian_evaluations\":3.0,"
            "\"max_continuity_defect\":null,\"nonlinear_solver_failures\":2.0,"
            "\"segments\":1.0}");
}

// A multi-leg run's statistics are the legs' summed key by key, a key missing from a leg
// counting 0: what the legs' maps summed to before the statistics were typed. The legs here
// ended in different strategies (auto), so the shared key sums shooting's and Ipopt's.
TEST(BvpStatistics, LegsSumKeyByKey) {
  BvpStatistics a, b, c;
  a.shooting = shooting(1);
  a.auto_attempt = 1;
  a.error_estimate = 1e-12;
  b.collocation = collocation(2);
  b.collocation->refinements.reset();
  c = everything();
  BvpStatistics total;
  for (const BvpStatistics* leg : {&a, &b, &c}) total += *leg;

  json expected = json::object();
  for (const BvpStatistics* leg : {&a, &b, &c}) {
    const json written = statistics_json(*leg);
    for (const auto& [key, value] : written.items())
      expected[key] = expected.value(key, 0.0) + value.get<double>();
  }
  const json summed = statistics_json(total);
  EXPECT_EQ(summed, expected) << summed.dump(1) << "\n" << expected.dump(1);
  EXPECT_EQ(summed["segments"], 2.0);
  EXPECT_EQ(summed["refinements"], 1.0);  // only the third leg's
  EXPECT_EQ(summed["auto_attempt"], 3.0);
}

// Equality, for the repeats of a run (experiments/experiment.cc, same_result), is value by value.
TEST(BvpStatistics, EqualityComparesEveryField) {
  const BvpStatistics a = everything();
  BvpStatistics b = a;
  EXPECT_EQ(a, b);
  b.collocation->no_slip->nonfinite_evaluations += 1;
  EXPECT_NE(a, b);
  b = a;
  b.error_estimate.reset();
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace geo
