// Benchmarks of the geodesic right-hand sides and of the paper's BVP solve (Release build).
// Set-up happens outside the timed loops; counters report the work done per iteration.
#include <benchmark/benchmark.h>

#include <memory>

#include "metrics/arc_length.h"
#include "metrics/christoffel.h"
#include "robots/paper_mobile_3r.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"

namespace {

using geo::Vec;

/// The paper's reachable reading (model.md Finding 1): arm base at the platform centroid.
struct PaperCase {
  geo::PaperMobile3r robot{geo::PaperMobile3rParams{.d = 0.0, .h = 0.0}};
  geo::ArcLengthMetric metric{robot};
  Eigen::VectorXd q_start, q_goal;
  PaperCase() {
    q_start = robot.inverse_kinematics(Eigen::Vector3d(1.1422, 0.0414, 1.4506), {}).q;
    q_goal = robot.inverse_kinematics(Eigen::Vector3d(0.9327, 0.1968, 1.5304), {}).q;
  }
};

const PaperCase& paper() {
  static const PaperCase c;
  return c;
}

void BM_AccelerationPullback(benchmark::State& state) {
  const PaperCase& c = paper();
  Eigen::VectorXd v = c.q_goal - c.q_start, a(3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.metric.acceleration(c.q_start, v, a));
    benchmark::DoNotOptimize(a.data());
  }
}
BENCHMARK(BM_AccelerationPullback);

void BM_AccelerationChristoffel(benchmark::State& state) {
  const PaperCase& c = paper();
  Eigen::VectorXd v = c.q_goal - c.q_start, a(3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(geo::christoffel_acceleration(c.metric, c.q_start, v, a));
    benchmark::DoNotOptimize(a.data());
  }
}
BENCHMARK(BM_AccelerationChristoffel);

/// The right-hand side of the variational equations: a and its derivative along 3 directions.
void BM_AccelerationTangent(benchmark::State& state) {
  const PaperCase& c = paper();
  Eigen::VectorXd v = c.q_goal - c.q_start, a(3);
  Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(3, 3), dv = Eigen::MatrixXd::Identity(3, 3), da(3, 3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.metric.acceleration_tangent(c.q_start, v, dq, dv, a, da));
    benchmark::DoNotOptimize(da.data());
  }
}
BENCHMARK(BM_AccelerationTangent);

/// The whole paper BVP: RK4 shooting to tol 1e-10 with the given number of steps.
void BM_PaperBvp(benchmark::State& state, geo::ShootingOptions::Jacobian jacobian) {
  const PaperCase& c = paper();
  geo::ShootingOptions options;
  options.tol = 1e-10;
  options.jacobian = jacobian;
  geo::Shooting shooting(options, std::make_unique<geo::Rk4>(static_cast<int>(state.range(0))));
  geo::BvpProblem problem{&c.metric, c.q_start, c.q_goal, {}};
  geo::BvpResult result;
  for (auto _ : state) {
    result = shooting.solve(problem);
    benchmark::DoNotOptimize(result.boundary_error);
  }
  if (result.status != geo::SolveStatus::kConverged || !(result.boundary_error <= options.tol)) {
    state.SkipWithError(result.message.c_str());
  }
  state.counters["newton_iterations"] = result.iterations;
  state.counters["rhs_evaluations"] = static_cast<double>(result.rhs_evaluations);
}
BENCHMARK_CAPTURE(BM_PaperBvp, variational, geo::ShootingOptions::Jacobian::kVariational)
    ->Arg(8)
    ->Arg(10)
    ->Arg(25)
    ->Arg(50)
    ->Arg(100)
    ->Arg(400)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PaperBvp, finite_difference, geo::ShootingOptions::Jacobian::kFiniteDifference)
    ->Arg(50)
    ->Arg(400)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
