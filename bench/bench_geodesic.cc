// Benchmarks of the geodesic right-hand sides and of the BVP solves (Release build): every
// integrator and strategy on the paper case, the wheel metrics and the long motion.
// Set-up happens outside the timed loops; counters report the work done per solve.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "experiments/experiment.h"
#include "metrics/arc_length.h"
#include "metrics/christoffel.h"
#include "robots/paper_mobile_3r.h"

namespace {

/// Closed-form IK of a position (the paper arm's elbow-up branch).
Eigen::VectorXd position_ik(const geo::RobotModel& robot, const Eigen::Vector3d& p) {
  geo::IkTarget target;
  target.position = p;
  return robot.inverse_kinematics(target, Eigen::VectorXd::Zero(robot.dof())).q;
}

/// The paper's reachable reading (docs/theory.md §7, finding 1): arm base at the platform centroid.
struct PaperCase {
  geo::PaperMobile3r robot{[] {
    geo::PaperMobile3rParams params;  // no joint limits
    params.d = params.h = 0.0;
    return params;
  }()};
  geo::ArcLengthMetric metric{robot};
  Eigen::Vector3d p_start{1.1422, 0.0414, 1.4506}, p_goal{0.9327, 0.1968, 1.5304};
  Eigen::VectorXd q_start, q_goal;
  PaperCase() {
    q_start = position_ik(robot, p_start);
    q_goal = position_ik(robot, p_goal);
  }
};

const PaperCase& paper() {
  static const PaperCase c;
  return c;
}

void BM_AccelerationPullback(benchmark::State& state) {
  const PaperCase& c = paper();
  Eigen::VectorXd v = c.q_goal - c.q_start, a(3);
  const auto data = c.metric.make_data();
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.metric.acceleration(c.q_start, v, a, *data));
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
  const auto data = c.metric.make_data();
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.metric.acceleration_tangent(c.q_start, v, dq, dv, a, da, *data));
    benchmark::DoNotOptimize(da.data());
  }
}
BENCHMARK(BM_AccelerationTangent);

// ---------------------------------------------------------------------------------------------
// The BVP matrix. Each case is an experiment config (robot, metric, endpoints and one run with
// its integrator and strategy) built with geo::load_experiment before the benchmarks run. The
// timed loop is the run's solve of the experiment's endpoints (joint limits included) without
// samples, so shooting and collocation alike are timed without their sampling pass; the
// `-sampled` cases time the solve with the experiment's 201 samples (q, q̇, q̈ and the exact
// jerk), and the `-task_line` cases start from the task line's q̇(0) = J(q_start)⁻¹ Δp
// (docs/theory.md §11), computed inside the timed loop. The solves are timed without their
// discretisation-error estimate (`error_estimate: false`; docs/theory.md §14), except in the
// `-checked` cases, which time it too: that is what a default run costs.

/// A robot and its endpoints: the `robot`, `start` and `goal` members of a config.
struct Scene {
  const char* name;
  const char* json;
};

/// The paper case, experiments/configs/paper_3r.json: d = h = 0, P1 → P2, elbow up.
const Scene kPaper{"paper", R"(
  "robot": {"model": "paper_mobile_3r", "d": 0.0, "h": 0.0},
  "start": {"position": [1.1422, 0.0414, 1.4506], "elbow": "up"},
  "goal":  {"position": [0.9327, 0.1968, 1.5304], "elbow": "up"})"};
/// The paper's platform, eq (14) with r = b = 1, between two wheel-angle pairs.
const Scene kDrive{"drive", R"(
  "robot": {"model": "differential_drive", "r": 1.0, "b": 1.0},
  "start": {"joints": [1.0, 0.6]},
  "goal":  {"joints": [2.2, 1.1]})"};
/// experiments/configs/long_motion_3r.json: a line 8.5 times the paper's, on which single
/// shooting fails and multiple shooting converges.
const Scene kLong{"long", R"(
  "robot": {"model": "paper_mobile_3r", "d": 0.0, "h": 0.0},
  "start": {"position": [1.7, 0.4, -0.1], "elbow": "up"},
  "goal":  {"position": [-0.2, -0.85, -0.6], "elbow": "up"})"};

/// A config of one run, sampled at 201 times (for the accuracy pass; the timed solves take no
/// samples).
nlohmann::json config(const Scene& scene, const std::string& metric, const std::string& run) {
  return nlohmann::json::parse(std::string(R"({"name": "bench", "samples": 201, )") + scene.json +
                               R"(, "metric": {"type": ")" + metric + R"("}, "runs": [)" + run +
                               "]}");
}

std::string rk4(int steps) {
  return R"("integrator": {"type": "rk4", "steps": )" + std::to_string(steps) + "}";
}

std::string cvode(const std::string& method, const std::string& rtol) {
  return R"("integrator": {"type": "cvode", "method": ")" + method + R"(", "rtol": )" + rtol + "}";
}

/// ARKODE's explicit Runge–Kutta with `table` at `steps` fixed steps per integration.
std::string arkode(const std::string& table, int steps) {
  return R"("integrator": {"type": "arkode", "table": ")" + table + R"(", "steps": )" +
         std::to_string(steps) + "}";
}

/// The same, adaptive at rtol (atol 1e-12).
std::string arkode(const std::string& table, const std::string& rtol) {
  return R"("integrator": {"type": "arkode", "table": ")" + table + R"(", "rtol": )" + rtol + "}";
}

std::string shooting(double tol, int segments, const std::string& jacobian) {
  std::ostringstream text;
  text << R"("bvp": {"type": "shooting", "tol": )" << tol
       << R"(, "max_iterations": 50, "segments": )" << segments << R"(, "jacobian": ")" << jacobian
       << R"(", "error_estimate": false})";
  return text.str();
}

std::string collocation(const std::string& scheme, const std::string& hessian) {
  return R"("bvp": {"type": "collocation", "nodes": 50, "tol": 1e-10, "scheme": ")" + scheme +
         R"(", "hessian": ")" + hessian + R"(", "error_estimate": false})";
}

std::string run(const std::string& bvp, const std::string& integrator = "") {
  return R"({"label": "case", )" + bvp + (integrator.empty() ? "" : ", " + integrator) + "}";
}

/// The tight reference of a metric without closed-form geodesics: RK4 at 1600 steps (per
/// segment) with Newton to 1e-13, whose own error is at round-off (RK4 at 400 steps is within
/// 2e-15 of the paper's closed form, results/BENCHMARKS.md). Solved once per scene, metric and
/// segment count; empty when it did not converge.
const geo::Trajectory& tight_reference(const Scene& scene, const std::string& metric,
                                       int segments) {
  static std::map<std::string, geo::Trajectory> cache;
  const std::string key = std::string(scene.name) + "/" + metric + "/" + std::to_string(segments);
  auto it = cache.find(key);
  if (it == cache.end()) {
    geo::Experiment ex = geo::load_experiment(
        config(scene, metric, run(shooting(1e-13, segments, "variational"), rk4(1600))));
    geo::RunOutcome out = geo::run_one(ex, 0);
    geo::Trajectory trajectory;
    if (out.bvp.status == geo::SolveStatus::kConverged) trajectory = std::move(out.bvp.trajectory);
    it = cache.emplace(key, std::move(trajectory)).first;
  }
  return it->second;
}

/// One benchmark case: the built experiment and, once measured, the accuracy of its run.
struct Case {
  std::string name;  ///< <scene>/<metric>/<discretisation>/<strategy>
  const Scene* scene = nullptr;
  std::string metric;
  double tol = 1e-10;      ///< the strategy's tol, which the boundary error must reach
  int segments = 1;        ///< shooting segments, for the tight reference
  bool sampled = false;    ///< the timed solve takes the experiment's samples
  bool task_line = false;  ///< the timed solve starts from the task line's q̇(0)
  geo::Experiment ex;
  /// The same run with the solver's tol tightened (shooting 1e-13, collocation 1e-12), so that
  /// the accuracy measured is the discretisation's own error, not the stopping tolerance's.
  geo::Experiment tight;

  /// reference_error: the tight run's largest joint error over the 201 samples against the
  /// closed form (RunOutcome::reference_error), when the experiment has one; otherwise
  /// agreement: the largest joint difference from the tight reference of the same metric at the
  /// same samples. Computed on the first call (outside any timed loop); NaN when there is no
  /// comparison.
  std::pair<const char*, double> accuracy() {
    if (!accuracy_) {
      const geo::RunOutcome out = geo::run_one(tight, 0);
      if (out.reference_error) {
        accuracy_ = {"reference_error", *out.reference_error};
      } else {
        const geo::Trajectory& ref = tight_reference(*scene, metric, segments);
        const geo::Trajectory& traj = out.bvp.trajectory;
        const bool comparable = !ref.empty() && ref.t == traj.t && ref.q.cols() == traj.q.cols();
        accuracy_ = {"agreement", comparable ? (traj.q - ref.q).cwiseAbs().maxCoeff()
                                             : std::numeric_limits<double>::quiet_NaN()};
      }
    }
    return *accuracy_;
  }

 private:
  std::optional<std::pair<const char*, double>> accuracy_;
};

void BM_Bvp(benchmark::State& state, Case* c) {
  geo::BvpSolver& solver = *c->ex.runs.at(0).solver;
  geo::BvpProblem problem;
  problem.metric = c->ex.metric.get();
  problem.q_start = c->ex.q_start;
  problem.q_goal = c->ex.q_goal;
  std::tie(problem.lower, problem.upper) = c->ex.robot->joint_limits();
  if (c->sampled) problem.t_samples = geo::sample_times(c->ex.samples);
  const geo::RobotModel& robot = *c->ex.robot;
  geo::Trajectory guess;  // the task line's q̇(0) at t = 0 and 1, filled in the timed loop
  guess.t = {0.0, 1.0};
  guess.q.resize(2, problem.q_start.size());
  guess.q << problem.q_start.transpose(), problem.q_goal.transpose();
  guess.qd.resize(2, problem.q_start.size());
  geo::BvpResult result;
  for (auto _ : state) {
    if (c->task_line) {
      // q̇(0) = J⁺(q_start) Δp, as bvp.initial_guess "task_line" starts single shooting (J is
      // square here: J⁻¹).
      const Eigen::MatrixXd J = robot.frame_jacobian(problem.q_start, 0);
      const Eigen::VectorXd dp =
          robot.frame_position(problem.q_goal, 0) - robot.frame_position(problem.q_start, 0);
      guess.qd.row(0) = J.partialPivLu().solve(dp).transpose();
      guess.qd.row(1) = guess.qd.row(0);
      problem.initial_guess = &guess;
    }
    result = solver.solve(problem);
    // The whole struct, not a double member: benchmark 1.7.1's DoNotOptimize(double&) uses an
    // "+m,r" constraint that GCC 12 miscompiles here (the member read back was wrong).
    benchmark::DoNotOptimize(result);
  }
  if (result.status != geo::SolveStatus::kConverged || !(result.boundary_error <= c->tol)) {
    state.SkipWithError(result.message.c_str());
    return;
  }
  // Not "iterations": Google Benchmark's JSON has a field of that name (its loop count).
  state.counters["solver_iterations"] = result.iterations;
  state.counters["rhs_evaluations"] = static_cast<double>(result.rhs_evaluations);
  if (const auto& shooting = result.statistics.shooting)
    state.counters["integrator_steps"] = static_cast<double>(shooting->integrator_steps);
  state.counters["boundary_error"] = result.boundary_error;
  const auto [name, error] = c->accuracy();
  state.counters[name] = error;
  // A sampled case's own samples (at its tol, not the tight run's) against the closed form, or
  // without one against the tight reference.
  if (c->sampled) {
    const bool closed = !c->ex.reference.empty();
    const geo::Trajectory& ref =
        closed ? c->ex.reference : tight_reference(*c->scene, c->metric, c->segments);
    const geo::Trajectory& traj = result.trajectory;
    if (!ref.empty() && ref.t == traj.t && ref.q.cols() == traj.q.cols()) {
      state.counters[closed ? "sampled_reference_error" : "sampled_agreement"] =
          (traj.q - ref.q).cwiseAbs().maxCoeff();
    }
  }
}

/// Every case of the matrix.
std::vector<std::unique_ptr<Case>> make_cases() {
  std::vector<std::unique_ptr<Case>> cases;
  const auto add = [&cases](const Scene& scene, const std::string& metric,
                            const std::string& discretisation, const std::string& strategy,
                            const std::string& run_json, int segments = 1,
                            const std::string& variant = "") {
    auto c = std::make_unique<Case>();
    c->name = std::string(scene.name) + "/" + metric + "/" + discretisation + "/" + strategy +
              (variant.empty() ? "" : "-" + variant);
    c->scene = &scene;
    c->metric = metric;
    c->segments = segments;
    c->sampled = variant.find("sampled") != std::string::npos;
    c->task_line = variant.find("task_line") != std::string::npos;
    try {
      nlohmann::json cfg = config(scene, metric, run_json);
      // The accuracy pass starts where the timed solve does.
      if (c->task_line) cfg["runs"][0]["bvp"]["initial_guess"] = "task_line";
      if (variant.find("checked") != std::string::npos)
        cfg["runs"][0]["bvp"]["error_estimate"] = true;
      c->ex = geo::load_experiment(cfg);
      nlohmann::json& bvp = cfg["runs"][0]["bvp"];
      bvp["tol"] = bvp["type"] == "collocation" ? 1e-12 : 1e-13;
      c->tight = geo::load_experiment(cfg);
    } catch (const std::exception& e) {
      throw std::runtime_error(c->name + ": " + e.what());
    }
    cases.push_back(std::move(c));
  };
  const std::string single = shooting(1e-10, 1, "variational");
  for (const std::string metric : {"arc_length", "kinetic_energy"}) {
    const bool arc = metric == "arc_length";
    // The RK4 step series; on arc length also the short steps and the finite-difference Newton
    // Jacobian (one integration per unknown and per iteration on top of the shot).
    const std::vector<int> steps =
        arc ? std::vector<int>{8, 10, 25, 50, 100, 400} : std::vector<int>{25, 100, 400};
    for (const int n : steps)
      add(kPaper, metric, "rk4-" + std::to_string(n), "shooting", run(single, rk4(n)));
    if (arc) {
      for (const int n : {50, 400}) {
        add(kPaper, metric, "rk4-" + std::to_string(n), "shooting-fd",
            run(shooting(1e-10, 1, "finite_difference"), rk4(n)));
      }
    }
    // ARKODE's Verner 6(5) pair: fixed steps (on arc length down to the fewest whose samples,
    // dense output between the steps, are within 1e-10 of the closed form: 18) and adaptive.
    const std::vector<int> verner_steps =
        arc ? std::vector<int>{4, 5, 8, 10, 16, 18, 20} : std::vector<int>{5, 10, 18};
    for (const int n : verner_steps) {
      add(kPaper, metric, "arkode-verner-" + std::to_string(n), "shooting",
          run(single, arkode("verner_8_5_6", n)));
    }
    add(kPaper, metric, "arkode-verner-1e-10", "shooting",
        run(single, arkode("verner_8_5_6", "1e-10")));
    add(kPaper, metric, "cvode-adams-1e-8", "shooting", run(single, cvode("adams", "1e-8")));
    add(kPaper, metric, "cvode-adams-1e-10", "shooting", run(single, cvode("adams", "1e-10")));
    add(kPaper, metric, "cvode-bdf-1e-10", "shooting", run(single, cvode("bdf", "1e-10")));
    // The solve with its 201 samples, from the joint line and from the task line's q̇(0).
    for (const int n : arc ? std::vector<int>{25, 40, 50} : std::vector<int>{25, 100}) {
      for (const char* variant : {"sampled", "task_line-sampled", "task_line"})
        add(kPaper, metric, "rk4-" + std::to_string(n), "shooting", run(single, rk4(n)), 1,
            variant);
    }
    for (const int n : arc ? std::vector<int>{18} : std::vector<int>{10}) {
      for (const char* variant : {"sampled", "task_line-sampled"})
        add(kPaper, metric, "arkode-verner-" + std::to_string(n), "shooting",
            run(single, arkode("verner_8_5_6", n)), 1, variant);
    }
    add(kPaper, metric, "rk4-100", "shooting-4", run(shooting(1e-10, 4, "variational"), rk4(100)),
        4);
    // What the error estimate costs (docs/theory.md eq T19, T20).
    for (const char* variant : {"sampled-checked", "task_line-sampled-checked"})
      add(kPaper, metric, "rk4-100", "shooting", run(single, rk4(100)), 1, variant);
    add(kPaper, metric, "hs-50", "collocation", run(collocation("hermite_simpson", "exact")), 1,
        "checked");
    add(kPaper, metric, "hs-50", "collocation", run(collocation("hermite_simpson", "exact")));
    add(kPaper, metric, "hs-50-lm", "collocation",
        run(collocation("hermite_simpson", "limited-memory")));
    add(kPaper, metric, "trap-50", "collocation", run(collocation("trapezoidal", "exact")));
  }
  for (const std::string metric : {"wheel_arc_length", "paper_wheel"}) {
    add(kDrive, metric, "rk4-400", "shooting", run(single, rk4(400)));
    add(kDrive, metric, "cvode-adams-1e-10", "shooting", run(single, cvode("adams", "1e-10")));
    add(kDrive, metric, "hs-50", "collocation", run(collocation("hermite_simpson", "exact")));
  }
  add(kLong, "arc_length", "rk4-400", "shooting-4",
      run(shooting(1e-10, 4, "variational"), rk4(400)), 4);
  return cases;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::vector<std::unique_ptr<Case>> cases;
  try {
    cases = make_cases();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "geo_bench: %s\n", e.what());
    return 1;
  }
  // No MinTime here: it would override --benchmark_min_time, which scripts/bench.sh sets (0.2 s
  // per repetition keeps the whole matrix, 5 repetitions, within minutes) and smoke runs lower.
  for (const auto& c : cases)
    benchmark::RegisterBenchmark(c->name.c_str(), BM_Bvp, c.get())->Unit(benchmark::kMicrosecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
