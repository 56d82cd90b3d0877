// Benchmarks of the geodesic right-hand sides and of the paper's BVP solve (Release build).
// Set-up happens outside the timed loops; counters report the work done per iteration.
#include <benchmark/benchmark.h>

#include <algorithm>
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
  Eigen::Vector3d p_start{1.1422, 0.0414, 1.4506}, p_goal{0.9327, 0.1968, 1.5304};
  Eigen::VectorXd q_start, q_goal;
  PaperCase() {
    q_start = robot.inverse_kinematics(p_start, {}).q;
    q_goal = robot.inverse_kinematics(p_goal, {}).q;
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
    // The whole struct, not a double member: benchmark 1.7.1's DoNotOptimize(double&) uses an
    // "+m,r" constraint that GCC 12 miscompiles here (the member read back was wrong).
    benchmark::DoNotOptimize(result);
  }
  if (result.status != geo::SolveStatus::kConverged || !(result.boundary_error <= options.tol)) {
    state.SkipWithError(result.message.c_str());
  }
  state.counters["newton_iterations"] = result.iterations;
  state.counters["rhs_evaluations"] = static_cast<double>(result.rhs_evaluations);
  // Accuracy of this step count, outside the timed loop: the largest joint error against the
  // closed form IK(P1 + t (P2 − P1)) over 201 samples (model.md §1), with Newton run to
  // 1e-13 so that what remains is the integrator's error, not the solve's tolerance.
  problem.t_samples.resize(201);
  for (size_t i = 0; i < problem.t_samples.size(); ++i) problem.t_samples[i] = i / 200.0;
  geo::ShootingOptions tight = options;
  tight.tol = 1e-13;
  geo::Shooting reference(tight, std::make_unique<geo::Rk4>(static_cast<int>(state.range(0))));
  const geo::BvpResult sampled = reference.solve(problem);
  double error = 0.0;
  for (size_t i = 0; i < sampled.trajectory.t.size(); ++i) {
    const double t = sampled.trajectory.t[i];
    const Eigen::Vector3d p = (1.0 - t) * c.p_start + t * c.p_goal;
    const Eigen::VectorXd q = c.robot.inverse_kinematics(p, {}).q;
    error = std::max(error, (sampled.trajectory.q.row(i).transpose() - q).cwiseAbs().maxCoeff());
  }
  state.counters["closed_form_error"] = error;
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
