// Benchmarks of the multibody metrics (robots on Pinocchio, metrics/inertial.h), Release build:
//  - mb_rhs/<robot>/<metric>/<kernel>: the geodesic right-hand sides at one state, through the
//    metrics' data-taking methods (no allocation): `spray` (acceleration), `tensor` (G),
//    `partials` (acceleration_tangent with no direction: ABA's derivatives [∂a/∂q ∂a/∂v] alone),
//    `tangent-n` (the single-shooting load: n directions, dq = 0, dv = I) and `tangent-2n` (the
//    variational load: 2n directions, dq = [I 0], dv = [0 I]);
//  - chain_scaling/<kernel>/<n>: spray, tensor, partials and tangent-2n of kinetic_energy on the
//    generated chain, n = 10..400, for the fitted exponent of time ∝ n^p (scripts/bench_table.py);
//  - mb_setup/panda/kinetic_energy/shooting-system: what every shooting solve builds before its
//    first step (ShootingSystem: three metric workspaces, G(q_start), the Newton workspace);
//  - mb_bvp/<robot>/<metric>/<discretisation>/<strategy>: BVP solves (the Panda's kinetic
//    energy; the paper case on paper_arm against the closed-form paper_mobile_3r), with counters:
//    status (the label), Newton iterations, RHS evaluations, boundary error, accuracy of the
//    trajectory, speed drift, and the metric calls per solve by kind, counted on an untimed
//    replay of the solve through a counting wrapper of the metric.
// Set-up (experiments, references, replays) happens outside the timed loops, lazily, so that a
// --benchmark_filter that excludes a case pays nothing for it. Every benchmark reports
// heap_allocations: calls of malloc (and calloc, realloc, the aligned allocators) per iteration of
// its timed loop, counted by interposing them in this binary (glibc only).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/experiment.h"
#include "solvers/geodesic_ode.h"
#include "solvers/no_slip_flow.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"

// ---------------------------------------------------------------------------------------------
// Heap-allocation counter. The executable's definitions of the allocation functions take
// precedence over libc's for every library loaded (Pinocchio, Eigen's aligned_malloc, operator
// new), and forward to glibc's own implementations. A relaxed load and store, not a locked
// increment: the count is only read by this thread between timed loops.
namespace {
constinit std::atomic<long> g_heap_allocations{0};
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
constexpr bool kCountsAllocations = true;
inline void count_allocation() {
  g_heap_allocations.store(g_heap_allocations.load(std::memory_order_relaxed) + 1,
                           std::memory_order_relaxed);
}
#else
constexpr bool kCountsAllocations = false;
#endif
}  // namespace

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) noexcept {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  count_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  count_allocation();
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  count_allocation();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  count_allocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"
#endif

namespace {

using nlohmann::json;

/// Counts the allocations of a timed loop: construct before it, report() after it.
class AllocationCount {
 public:
  AllocationCount() : start_(g_heap_allocations.load(std::memory_order_relaxed)) {}
  /// heap_allocations per iteration of the loop.
  void report(benchmark::State& state) const {
    if (!kCountsAllocations) return;
    const long n = g_heap_allocations.load(std::memory_order_relaxed) - start_;
    state.counters["heap_allocations"] =
        benchmark::Counter(static_cast<double>(n), benchmark::Counter::kAvgIterations);
  }

 private:
  long start_;
};

// ---------------------------------------------------------------------------------------------
// Scenes: a robot and its endpoints (joint coordinates within the limits).

struct Scene {
  std::string name;
  json robot;
  std::vector<double> start, goal;
};

/// The Panda between two configurations within its limits (q4 < 0, q6 > 0): a 0.8 rad waist
/// swing with the elbow opening and the wrist turning.
const Scene& panda() {
  static const Scene s{"panda",
                       {{"model", "panda"}},
                       {0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8},
                       {0.8, 0.2, -0.3, -1.5, 0.4, 2.0, 0.2}};
  return s;
}

const Scene& ur5() {
  static const Scene s{"ur5",
                       {{"model", "ur5"}},
                       {0.0, -1.3, 1.6, -1.9, -1.57, 0.3},
                       {0.9, -1.0, 1.2, -1.6, -1.2, 0.9}};
  return s;
}

/// Within the PUMA's limits (|q3| < 135°) and away from its wrist singularity (q5 = 0).
const Scene& puma() {
  static const Scene s{"puma560",
                       {{"model", "puma560"}},
                       {0.1, 0.6, -1.2, 0.4, 0.9, 0.2},
                       {0.7, 0.2, -0.6, -0.3, 1.3, 0.8}};
  return s;
}

/// The generated chain of n links at q_i = 0.5 sin(0.9 i + 0.4), q̇_i = 0.6 cos(1.7 i + 0.2).
Scene chain(int n) {
  Scene s{"chain" + std::to_string(n), {{"model", "chain"}, {"n", n}}, {}, {}};
  for (int i = 0; i < n; ++i) {
    const double q = 0.5 * std::sin(0.9 * i + 0.4), v = 0.6 * std::cos(1.7 * i + 0.2);
    s.start.push_back(q);
    s.goal.push_back(q + v);
  }
  return s;
}

json experiment_config(const Scene& scene, const json& metric, const json& run, int samples) {
  return json{{"name", "bench"},
              {"samples", samples},
              {"robot", scene.robot},
              {"metric", metric},
              {"start", {{"joints", scene.start}}},
              {"goal", {{"joints", scene.goal}}},
              {"runs", json::array({run})}};
}

json metric_config(const std::string& type, double regularization = 0.0) {
  json m{{"type", type}};
  if (regularization > 0.0) m["regularization"] = regularization;
  return m;
}

json rk4_run(int steps, double tol) {
  return json{{"label", "case"},
              {"bvp", {{"type", "shooting"}, {"tol", tol}, {"max_iterations", 50}}},
              {"integrator", {{"type", "rk4"}, {"steps", steps}}}};
}

json cvode_run(const std::string& method, double rtol, double atol, double tol) {
  return json{
      {"label", "case"},
      {"bvp", {{"type", "shooting"}, {"tol", tol}, {"max_iterations", 50}}},
      {"integrator", {{"type", "cvode"}, {"method", method}, {"rtol", rtol}, {"atol", atol}}}};
}

// ---------------------------------------------------------------------------------------------
// Right-hand sides at one state: q = start, v = goal − start.

/// An experiment's metric with its workspace and a state, built once per (scene, metric).
struct RhsSetup {
  geo::Experiment ex;
  std::unique_ptr<geo::MetricData> data;
  Eigen::VectorXd q, v, a;
  int n = 0;
};

RhsSetup& rhs_setup(const Scene& scene, const json& metric) {
  static std::map<std::string, std::unique_ptr<RhsSetup>> cache;
  const std::string key = scene.name + "/" + metric.dump();
  auto it = cache.find(key);
  if (it == cache.end()) {
    auto s = std::make_unique<RhsSetup>();
    s->ex = geo::load_experiment(experiment_config(scene, metric, rk4_run(10, 1e-10), 2));
    s->data = s->ex.metric->make_data();
    s->q = s->ex.q_start;
    s->v = s->ex.q_goal - s->ex.q_start;
    s->n = s->ex.metric->dimension();
    s->a = Eigen::VectorXd::Zero(s->n);
    it = cache.emplace(key, std::move(s)).first;
  }
  return *it->second;
}

enum class Kernel { kSpray, kTensor, kPartials, kTangentN, kTangent2N };

const char* kernel_name(Kernel k) {
  switch (k) {
    case Kernel::kSpray:
      return "spray";
    case Kernel::kTensor:
      return "tensor";
    case Kernel::kPartials:
      return "partials";
    case Kernel::kTangentN:
      return "tangent-n";
    case Kernel::kTangent2N:
      return "tangent-2n";
  }
  return "?";
}

/// Times one kernel of `metric` on `scene` (built on the first call, outside the timed loop).
void BM_Rhs(benchmark::State& state, const Scene& scene, const json& metric_json, Kernel kernel) {
  RhsSetup* setup = nullptr;
  try {
    setup = &rhs_setup(scene, metric_json);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const geo::Metric& metric = *setup->ex.metric;
  geo::MetricData& data = *setup->data;
  const Eigen::VectorXd& q = setup->q;
  const Eigen::VectorXd& v = setup->v;
  Eigen::VectorXd& a = setup->a;
  const int n = setup->n;
  state.counters["n"] = n;

  if (kernel == Kernel::kSpray || kernel == Kernel::kTensor) {
    Eigen::MatrixXd G(n, n);
    if (kernel == Kernel::kSpray && !metric.acceleration(q, v, a, data)) {
      state.SkipWithError("the metric is singular at the benchmark state");
      return;
    }
    metric.tensor(q, G, data);  // warm-up: the first calls may size internal buffers
    const AllocationCount allocations;
    if (kernel == Kernel::kSpray) {
      for (auto _ : state) {
        benchmark::DoNotOptimize(metric.acceleration(q, v, a, data));
        benchmark::ClobberMemory();
      }
    } else {
      for (auto _ : state) {
        metric.tensor(q, G, data);
        benchmark::DoNotOptimize(G.data());
        benchmark::ClobberMemory();
      }
    }
    allocations.report(state);
    state.counters["directions"] = 0;
    return;
  }

  const int m = kernel == Kernel::kPartials ? 0 : kernel == Kernel::kTangentN ? n : 2 * n;
  Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(n, m), dv = Eigen::MatrixXd::Zero(n, m), da(n, m);
  if (kernel == Kernel::kTangentN) {
    dv.setIdentity();
  } else if (kernel == Kernel::kTangent2N) {
    dq.leftCols(n).setIdentity();
    dv.rightCols(n).setIdentity();
  }
  if (!metric.acceleration_tangent(q, v, dq, dv, a, da, data)) {
    state.SkipWithError("the metric is singular at the benchmark state");
    return;
  }
  const AllocationCount allocations;
  for (auto _ : state) {
    benchmark::DoNotOptimize(metric.acceleration_tangent(q, v, dq, dv, a, da, data));
    benchmark::ClobberMemory();
  }
  allocations.report(state);
  state.counters["directions"] = m;
}

/// The whole-body flows' right-hand sides at the start state of the shipped case (q = start,
/// q̇ = the projection of goal − start on the allowed velocities, μ = 0.3): `no_slip` the
/// no-slip flow (solvers/no_slip_flow.h), `geodesic` the sliding base's geodesic flow; with no
/// sensitivities (`rhs`), the n of single shooting (`rhs-n`), and the exact Jacobian
/// (`jacobian`).
enum class FlowLoad { kPlain, kSensitivities, kJacobian };

void BM_FlowRhs(benchmark::State& state, bool no_slip, FlowLoad load);

/// The per-solve set-up of shooting on the Panda's kinetic energy: one ShootingSystem.
void BM_ShootingSetup(benchmark::State& state) {
  RhsSetup* setup = nullptr;
  try {
    setup = &rhs_setup(panda(), metric_config("kinetic_energy"));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  geo::BvpProblem problem;
  problem.metric = setup->ex.metric.get();
  problem.q_start = setup->ex.q_start;
  problem.q_goal = setup->ex.q_goal;
  geo::Rk4 rk4(10);
  const AllocationCount allocations;
  for (auto _ : state) {
    geo::ShootingSystem system(problem, rk4, 1, geo::ShootingOptions::Jacobian::kVariational);
    benchmark::DoNotOptimize(&system);
    benchmark::ClobberMemory();
  }
  allocations.report(state);
}

Scene paper_mobile_manipulator();

void BM_FlowRhs(benchmark::State& state, bool no_slip, FlowLoad load) {
  RhsSetup* setup = nullptr;
  try {
    setup = &rhs_setup(paper_mobile_manipulator(), metric_config("kinetic_energy"));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const geo::Metric& metric = *setup->ex.metric;
  const geo::DriveBase& drive = *setup->ex.robot->drive_base();
  const int n = setup->n;
  using S = geo::ShootingFlow::Sensitivity;
  const S s = load == FlowLoad::kSensitivities ? S::kVelocity : S::kNone;
  std::unique_ptr<geo::ShootingFlow> flow;
  if (no_slip) {
    flow = std::make_unique<geo::NoSlipFlow>(metric, drive, s);
  } else {
    flow = std::make_unique<geo::GeodesicOde>(metric, s);
  }
  Eigen::VectorXd w(n), y(flow->dimension()), ydot(flow->dimension());
  flow->unknowns_for_velocity(setup->q, setup->v, w);
  if (no_slip) w[n - 1] = 0.3;
  flow->initial_state(setup->q, w, y);
  Eigen::MatrixXd J(2 * n, 2 * n);
  const auto call = [&] {
    return load == FlowLoad::kJacobian ? flow->base_jacobian(0.0, y.head(2 * n), J)
                                       : flow->rhs(0.0, y, ydot);
  };
  if (call() != 0) {
    state.SkipWithError("the flow failed at the benchmark state");
    return;
  }
  const AllocationCount allocations;
  for (auto _ : state) {
    benchmark::DoNotOptimize(call());
    benchmark::ClobberMemory();
  }
  allocations.report(state);
  state.counters["n"] = n;
}

// ---------------------------------------------------------------------------------------------
// BVP solves.

/// A metric that forwards to another and counts the calls by kind: the untimed replay of a
/// solve through it says how many sprays and tangents (by number of directions) the solve made.
class CountingMetric final : public geo::Metric {
 public:
  explicit CountingMetric(const geo::Metric& inner) : inner_(inner) {
    set_singular_rcond(inner.singular_rcond());
  }
  std::string_view name() const override { return inner_.name(); }
  int dimension() const override { return inner_.dimension(); }
  std::unique_ptr<geo::MetricData> make_data() const override { return inner_.make_data(); }
  bool has_tensor_derivatives() const override { return inner_.has_tensor_derivatives(); }
  bool has_forced_acceleration() const override { return inner_.has_forced_acceleration(); }

  mutable long sprays = 0, tensors = 0, tangents_n = 0, tangents_2n = 0, tangents_other = 0,
               forced = 0, forced_tangents = 0, solves = 0, energy_gradients = 0;

 protected:
  void compute_tensor(geo::VecIn q, geo::MatOut G, geo::MetricData& data) const override {
    ++tensors;
    inner_.tensor(q, G, data);
  }
  bool compute_acceleration(geo::VecIn q, geo::VecIn v, geo::VecOut a,
                            geo::MetricData& data) const override {
    ++sprays;
    return inner_.acceleration(q, v, a, data);
  }
  bool compute_acceleration_tangent(geo::VecIn q, geo::VecIn v, geo::MatIn dq, geo::MatIn dv,
                                    geo::VecOut a, geo::MatOut da,
                                    geo::MetricData& data) const override {
    const Eigen::Index m = dq.cols(), n = dq.rows();
    ++(m == n ? tangents_n : m == 2 * n ? tangents_2n : tangents_other);
    return inner_.acceleration_tangent(q, v, dq, dv, a, da, data);
  }
  void compute_tensor_derivatives(geo::VecIn q, geo::MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                  geo::MetricData& data) const override {
    inner_.tensor_derivatives(q, G, dG, data);
  }
  bool compute_forced_acceleration(geo::VecIn q, geo::VecIn v, geo::VecIn tau, geo::VecOut a,
                                   geo::MetricData& data) const override {
    ++forced;
    return inner_.forced_acceleration(q, v, tau, a, data);
  }
  bool compute_forced_acceleration_tangent(geo::VecIn q, geo::VecIn v, geo::VecIn tau,
                                           geo::MatIn dq, geo::MatIn dv, geo::MatIn dtau,
                                           geo::VecOut a, geo::MatOut da,
                                           geo::MetricData& data) const override {
    ++forced_tangents;
    return inner_.forced_acceleration_tangent(q, v, tau, dq, dv, dtau, a, da, data);
  }
  bool compute_solve(geo::VecIn q, geo::VecIn b, geo::VecOut x,
                     geo::MetricData& data) const override {
    ++solves;
    return inner_.solve(q, b, x, data);
  }
  void compute_energy_gradient(geo::VecIn q, geo::VecIn v, geo::VecOut g,
                               geo::MetricData& data) const override {
    ++energy_gradients;
    inner_.energy_gradient(q, v, g, data);
  }

 private:
  const geo::Metric& inner_;
};

/// What a case's trajectory is compared with.
enum class Accuracy {
  kTightReference,  ///< "agreement": RK4 at 1600 steps, tol 1e-13, same scene and metric
  kClosedForm,      ///< "reference_error": the paper case's straight line, IK(p0 + t (p1 − p0))
};

struct BvpCase {
  std::string name;  ///< mb_bvp/<robot>/<metric>/<discretisation>/<strategy>
  std::function<json()> config;
  Accuracy accuracy = Accuracy::kTightReference;
  /// The tight reference's config (kTightReference).
  std::function<json()> reference_config;
  /// The closed-form reference's source: the paper case's experiment (kClosedForm).
  std::function<const geo::Trajectory&()> closed_form;

  // Built on the first run of the case.
  std::unique_ptr<geo::Experiment> ex;
  geo::BvpProblem problem;
  std::string build_error;
  // Measured once, after the first timed loop.
  bool measured = false;
  std::map<std::string, double> counters;
};

/// The tight reference trajectory of a config (solved once per config; empty when it did not
/// converge).
const geo::Trajectory& tight_reference(const json& config) {
  static std::map<std::string, geo::Trajectory> cache;
  const std::string key = config.dump();
  auto it = cache.find(key);
  if (it == cache.end()) {
    geo::Experiment ex = geo::load_experiment(config);
    geo::RunOutcome out = geo::run_one(ex, 0);
    geo::Trajectory trajectory;
    if (out.bvp.status == geo::SolveStatus::kConverged) trajectory = std::move(out.bvp.trajectory);
    it = cache.emplace(key, std::move(trajectory)).first;
  }
  return it->second;
}

/// The untimed measurements of a case: accuracy and speed drift of its sampled trajectory, and
/// the metric calls of one solve.
void measure(BvpCase& c) {
  const geo::Metric& metric = *c.ex->metric;
  geo::BvpSolver& solver = *c.ex->runs.at(0).solver;
  const double nan = std::numeric_limits<double>::quiet_NaN();

  geo::BvpProblem sampled = c.problem;
  sampled.t_samples = geo::sample_times(c.ex->samples);
  const geo::BvpResult out = solver.solve(sampled);
  const geo::Trajectory& traj = out.trajectory;
  const geo::Trajectory* ref = nullptr;
  const char* key = c.accuracy == Accuracy::kClosedForm ? "reference_error" : "agreement";
  try {
    ref = c.accuracy == Accuracy::kClosedForm ? &c.closed_form()
                                              : &tight_reference(c.reference_config());
  } catch (const std::exception&) {
    ref = nullptr;
  }
  const bool comparable = ref != nullptr && !ref->empty() && !traj.empty() && ref->t == traj.t &&
                          ref->q.cols() == traj.q.cols();
  c.counters[key] = comparable ? (traj.q - ref->q).cwiseAbs().maxCoeff() : nan;

  // The speed q̇ᵀGq̇ relative to its value at t = 0: at t = 1 (speed_drift, the solver's own
  // invariant check, against speed_tol), and the largest over the samples (speed_drift_max;
  // between RK4's nodes the samples are its cubic Hermite dense output, whose own error adds).
  double drift = nan, drift_max = nan;
  if (!traj.empty()) {
    const auto data = metric.make_data();
    const auto speed_at = [&](Eigen::Index i) {
      const Eigen::VectorXd q = traj.q.row(i).transpose(), qd = traj.qd.row(i).transpose();
      return metric.speed(q, qd, *data);
    };
    const double s0 = speed_at(0);
    drift = geo::relative_speed_change(speed_at(traj.q.rows() - 1), s0);
    drift_max = 0.0;
    for (Eigen::Index i = 0; i < traj.q.rows(); ++i)
      drift_max = std::max(drift_max, geo::relative_speed_change(speed_at(i), s0));
  }
  c.counters["speed_drift"] = drift;
  c.counters["speed_drift_max"] = drift_max;

  // The same solve through the counting metric: its iterates are the same bit for bit.
  CountingMetric counting(metric);
  geo::BvpProblem counted = c.problem;
  counted.metric = &counting;
  solver.solve(counted);
  c.counters["spray_calls"] = static_cast<double>(counting.sprays);
  c.counters["tangent_n_calls"] = static_cast<double>(counting.tangents_n);
  c.counters["tangent_2n_calls"] = static_cast<double>(counting.tangents_2n);
  c.counters["tensor_calls"] = static_cast<double>(counting.tensors);
  if (counting.tangents_other != 0)
    c.counters["tangent_other_calls"] = static_cast<double>(counting.tangents_other);
  if (counting.forced + counting.forced_tangents + counting.solves + counting.energy_gradients >
      0) {
    c.counters["forced_calls"] = static_cast<double>(counting.forced);
    c.counters["forced_tangent_calls"] = static_cast<double>(counting.forced_tangents);
    c.counters["solve_calls"] = static_cast<double>(counting.solves);
    c.counters["energy_gradient_calls"] = static_cast<double>(counting.energy_gradients);
  }
}

void BM_MbBvp(benchmark::State& state, BvpCase* c) {
  if (!c->ex && c->build_error.empty()) {
    try {
      c->ex = std::make_unique<geo::Experiment>(geo::load_experiment(c->config()));
      c->problem.metric = c->ex->metric.get();
      c->problem.q_start = c->ex->q_start;
      c->problem.q_goal = c->ex->q_goal;
      std::tie(c->problem.lower, c->problem.upper) = c->ex->robot->joint_limits();
      if (c->ex->runs.at(0).no_slip) c->problem.no_slip = c->ex->robot->drive_base();
    } catch (const std::exception& e) {
      c->build_error = c->name + ": " + e.what();
    }
  }
  if (!c->ex) {
    state.SkipWithError(c->build_error.c_str());
    return;
  }
  geo::BvpSolver& solver = *c->ex->runs.at(0).solver;
  geo::BvpResult result;
  const AllocationCount allocations;
  for (auto _ : state) {
    result = solver.solve(c->problem);
    // The whole struct (bench_geodesic.cc: GCC 12 and DoNotOptimize(double&)).
    benchmark::DoNotOptimize(result);
  }
  allocations.report(state);
  const bool usable = result.status == geo::SolveStatus::kConverged ||
                      result.status == geo::SolveStatus::kInaccurate;
  // The status is the label: an inaccurate run (speed drift above speed_tol) is shown as such.
  state.SetLabel(std::string(geo::ToString(result.status)));
  if (!usable) {
    state.SkipWithError(
        (std::string(geo::ToString(result.status)) + ": " + result.message).c_str());
    return;
  }
  if (!c->measured) {
    measure(*c);
    c->measured = true;
  }
  state.counters["converged"] = result.status == geo::SolveStatus::kConverged ? 1.0 : 0.0;
  state.counters["solver_iterations"] = result.iterations;
  state.counters["rhs_evaluations"] = static_cast<double>(result.rhs_evaluations);
  const geo::BvpStatistics& statistics = result.statistics;
  if (statistics.shooting)
    state.counters["integrator_steps"] = static_cast<double>(statistics.shooting->integrator_steps);
  // The integrator's Jacobians (CVODE BDF), or Ipopt's.
  const long jacobians = statistics.shooting      ? statistics.shooting->jacobian_evaluations
                         : statistics.collocation ? statistics.collocation->jacobian_evaluations
                                                  : 0;
  if (jacobians > 0) state.counters["jacobian_evaluations"] = static_cast<double>(jacobians);
  state.counters["boundary_error"] = result.boundary_error;
  for (const auto& [name, value] : c->counters) state.counters[name] = value;
}

/// The paper case (bench_geodesic.cc's kPaper, experiments/configs/paper_3r.json) on the
/// closed-form model; its q_start, q_goal and closed-form reference are those of the paper_arm
/// cases too (paper_arm is the same arm as a Pinocchio model).
const geo::Experiment& paper_closed_form() {
  static const geo::Experiment ex = geo::load_experiment(json::parse(R"({
    "name": "bench", "samples": 201,
    "robot": {"model": "paper_mobile_3r", "d": 0.0, "h": 0.0},
    "metric": {"type": "arc_length"},
    "start": {"position": [1.1422, 0.0414, 1.4506], "elbow": "up"},
    "goal":  {"position": [0.9327, 0.1968, 1.5304], "elbow": "up"},
    "runs": [{"label": "case", "bvp": {"type": "shooting"}, "integrator": {"type": "rk4"}}]})"));
  return ex;
}

json paper_config(const std::string& model, const json& run) {
  const geo::Experiment& paper = paper_closed_form();
  json config{{"name", "bench"},
              {"samples", 201},
              {"metric", {{"type", "arc_length"}}},
              {"runs", json::array({run})}};
  if (model == "paper_mobile_3r") {
    config["robot"] = {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}};
  } else {
    config["robot"] = {{"model", model}};
  }
  const auto joints = [](const Eigen::VectorXd& q) {
    return std::vector<double>(q.data(), q.data() + q.size());
  };
  config["start"] = {{"joints", joints(paper.q_start)}};
  config["goal"] = {{"joints", joints(paper.q_goal)}};
  return config;
}

std::vector<std::unique_ptr<BvpCase>>& bvp_cases() {
  static std::vector<std::unique_ptr<BvpCase>> cases;
  return cases;
}

void add_panda_case(const std::string& discretisation, const json& run) {
  auto c = std::make_unique<BvpCase>();
  c->name = "mb_bvp/panda/kinetic_energy/" + discretisation + "/shooting";
  const json metric = metric_config("kinetic_energy");
  c->config = [metric, run] { return experiment_config(panda(), metric, run, 201); };
  c->accuracy = Accuracy::kTightReference;
  c->reference_config = [metric] {
    return experiment_config(panda(), metric, rk4_run(1600, 1e-13), 201);
  };
  bvp_cases().push_back(std::move(c));
}

/// The whole-body case of experiments/configs/mobile_3r_whole_body.json: the paper's mobile
/// manipulator, kinetic energy, under the no-slip constraint (or sliding); the tight reference is
/// RK4-1600 shooting under the same constraint.
Scene paper_mobile_manipulator() {
  return Scene{"paper_mobile_manipulator",
               {{"model", "paper_mobile_manipulator"}},
               {0.0, 0.5, 0.0, 0.1, 0.5, 0.8},
               {-0.8469637100925531, 1.2380034223645175, 0.6, 0.4, 0.6, 1.0}};
}

void add_mobile_case(const std::string& constraint, const std::string& discretisation,
                     const std::string& strategy, json run) {
  auto c = std::make_unique<BvpCase>();
  c->name = "mb_bvp/paper_mobile_manipulator/kinetic_energy/" + constraint + "-" + discretisation +
            "/" + strategy;
  run["constraint"] = constraint;
  const json metric = metric_config("kinetic_energy");
  c->config = [metric, run] {
    return experiment_config(paper_mobile_manipulator(), metric, run, 201);
  };
  c->accuracy = Accuracy::kTightReference;
  c->reference_config = [metric, constraint] {
    json reference = rk4_run(1600, 1e-13);
    reference["constraint"] = constraint;
    return experiment_config(paper_mobile_manipulator(), metric, reference, 201);
  };
  bvp_cases().push_back(std::move(c));
}

void add_paper_case(const std::string& model, const std::string& discretisation, const json& run) {
  auto c = std::make_unique<BvpCase>();
  c->name = "mb_bvp/" + model + "/arc_length/" + discretisation + "/shooting";
  c->config = [model, run] { return paper_config(model, run); };
  c->accuracy = Accuracy::kClosedForm;
  c->closed_form = []() -> const geo::Trajectory& { return paper_closed_form().reference; };
  bvp_cases().push_back(std::move(c));
}

bool register_multibody_benchmarks() {
  // Right-hand sides on the built-in arms.
  struct RhsCase {
    const Scene& scene;
    json metric;
    std::vector<Kernel> kernels;
  };
  const std::vector<Kernel> loads{Kernel::kSpray, Kernel::kTangentN, Kernel::kTangent2N};
  const std::vector<Kernel> all{Kernel::kSpray, Kernel::kTensor, Kernel::kPartials,
                                Kernel::kTangentN, Kernel::kTangent2N};
  const std::vector<RhsCase> rhs{
      {panda(), metric_config("kinetic_energy"), all},
      {panda(), metric_config("arc_length", 1e-3), loads},
      {panda(), metric_config("pose", 1e-3), loads},
      {ur5(), metric_config("pose"), loads},
      {puma(), metric_config("pose"), loads},
  };
  for (const RhsCase& r : rhs) {
    for (const Kernel k : r.kernels) {
      const std::string name = "mb_rhs/" + r.scene.name + "/" +
                               r.metric["type"].get<std::string>() + "/" + kernel_name(k);
      benchmark::RegisterBenchmark(
          name.c_str(), [&scene = r.scene, metric = r.metric, k](benchmark::State& state) {
            BM_Rhs(state, scene, metric, k);
          });
    }
  }
  for (const bool no_slip : {true, false}) {
    for (const auto& [load, name] :
         {std::pair{FlowLoad::kPlain, "rhs"}, std::pair{FlowLoad::kSensitivities, "rhs-n"},
          std::pair{FlowLoad::kJacobian, "jacobian"}}) {
      const std::string label = std::string("mb_flow/paper_mobile_manipulator/kinetic_energy/") +
                                (no_slip ? "no_slip/" : "geodesic/") + name;
      benchmark::RegisterBenchmark(label.c_str(), [no_slip, load = load](benchmark::State& st) {
        BM_FlowRhs(st, no_slip, load);
      });
    }
  }
  benchmark::RegisterBenchmark("mb_setup/panda/kinetic_energy/shooting-system", BM_ShootingSetup)
      ->Unit(benchmark::kMicrosecond);

  // Scaling on the generated chain: n = 10..100 for the fit, and two larger n.
  static std::vector<std::unique_ptr<Scene>> chains;
  for (const int n : {10, 20, 30, 50, 70, 100, 200, 400}) {
    chains.push_back(std::make_unique<Scene>(chain(n)));
    const Scene& scene = *chains.back();
    // The tangent map alone and with the variational load (the n-direction load lies between).
    for (const Kernel k :
         {Kernel::kSpray, Kernel::kTensor, Kernel::kPartials, Kernel::kTangent2N}) {
      const std::string name =
          std::string("chain_scaling/") + kernel_name(k) + "/" + std::to_string(n);
      benchmark::RegisterBenchmark(name.c_str(), [&scene, k](benchmark::State& state) {
        BM_Rhs(state, scene, metric_config("kinetic_energy"), k);
      })->Unit(n >= 100 ? benchmark::kMicrosecond : benchmark::kNanosecond);
    }
  }

  // The Panda's kinetic-energy BVP to boundary error 1e-10.
  // 21 steps: the fewest whose speed drift at t = 1 stays within speed_tol (20 steps drift by
  // 1.0e-6, just above it: status inaccurate).
  for (const int steps : {5, 10, 20, 21, 25, 50, 100})
    add_panda_case("rk4-" + std::to_string(steps), rk4_run(steps, 1e-10));
  // CVODE (Adams) at three tolerances, atol = rtol / 100 (CVODE's default atol 1e-12 costs
  // 1.5 to 2 times the steps at rtol 1e-6 and 1e-8).
  add_panda_case("cvode-adams-1e-6", cvode_run("adams", 1e-6, 1e-8, 1e-10));
  add_panda_case("cvode-adams-1e-8", cvode_run("adams", 1e-8, 1e-10, 1e-10));
  add_panda_case("cvode-adams-1e-10", cvode_run("adams", 1e-10, 1e-12, 1e-10));
  // The paper case, arc length: Pinocchio's generic kernels against the closed form.
  for (const std::string model : {"paper_mobile_3r", "paper_arm"}) {
    for (const int steps : {10, 50}) {
      add_paper_case(model, "rk4-" + std::to_string(steps), rk4_run(steps, 1e-10));
    }
    add_paper_case(model, "cvode-adams-1e-10", cvode_run("adams", 1e-10, 1e-12, 1e-10));
  }
  // The whole body under the no-slip constraint (issue targets: shooting <= 5 ms, collocation
  // with 100 nodes <= 50 ms), and the sliding base for comparison.
  for (const int steps : {20, 30, 50, 100})
    add_mobile_case("no_slip", "rk4-" + std::to_string(steps), "shooting", rk4_run(steps, 1e-10));
  add_mobile_case("no_slip", "cvode-adams-1e-8", "shooting",
                  cvode_run("adams", 1e-8, 1e-10, 1e-10));
  for (const int nodes : {50, 100}) {
    add_mobile_case("no_slip", "hs-" + std::to_string(nodes), "collocation",
                    json{{"label", "case"},
                         {"bvp", {{"type", "collocation"}, {"nodes", nodes}, {"tol", 1e-10}}}});
  }
  add_mobile_case("none", "rk4-50", "shooting", rk4_run(50, 1e-10));
  for (const auto& c : bvp_cases()) {
    benchmark::RegisterBenchmark(c->name.c_str(), BM_MbBvp, c.get())->Unit(benchmark::kMicrosecond);
  }
  return true;
}

[[maybe_unused]] const bool kRegistered = register_multibody_benchmarks();

}  // namespace
