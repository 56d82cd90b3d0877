// The hot paths (geodesic right-hand sides, RK4 steps, Newton iterations) must not touch the
// heap (README, "How it works"). This binary links tests/allocation_counter.cc, which replaces the
// global allocation functions with counting ones (operator new and the C allocator, which Eigen
// uses); they count only while a Counting scope is open, and the positive controls below show that
// both routes are seen.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "allocation_counter.h"
#include "metrics/arc_length.h"
#include "metrics/kinetic_energy.h"
#include "metrics/paper_wheel.h"
#include "robots/robot_model.h"
#include "solvers/arkode.h"
#include "solvers/collocation.h"
#include "solvers/geodesic_ode.h"
#include "solvers/no_slip_flow.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::Counting;
using tests::kP1;
using tests::kP2;
using tests::PaperCase;

/// Keeps a pointer observable so that the compiler cannot elide an allocation.
void* volatile g_sink = nullptr;

TEST(Allocation, CounterSeesOperatorNewAndMalloc) {
  long via_new = 0, via_eigen = 0, via_malloc = 0, none = 0;
  {
    Counting counting;
    int* p = new int(3);
    g_sink = p;
    via_new = counting.stop();
    delete p;
  }
  {
    Counting counting;
    Eigen::VectorXd x(7);  // Eigen's dynamic storage: std::malloc
    g_sink = x.data();
    via_eigen = counting.stop();
  }
  {
    Counting counting;
    void* p = std::malloc(24);
    g_sink = p;
    via_malloc = counting.stop();
    std::free(p);
  }
  {
    Counting counting;
    Eigen::Matrix<double, 7, 1> x;  // fixed size, on the stack
    g_sink = x.data();
    none = counting.stop();
  }
  EXPECT_EQ(via_new, 1);
  EXPECT_EQ(via_eigen, 1);
  EXPECT_EQ(via_malloc, 1);
  EXPECT_EQ(none, 0);
}

/// Inputs of the paper's case, allocated before any counting starts.
struct SprayInputs {
  PaperCase c;
  Eigen::VectorXd q = c.ik(kP1, "up");
  Eigen::VectorXd v = c.ik(kP2, "up") - q;
  Eigen::VectorXd a = Eigen::VectorXd::Zero(3);
  Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(3, 3), dv = Eigen::MatrixXd::Identity(3, 3);
  Eigen::MatrixXd da = Eigen::MatrixXd::Zero(3, 3), G = Eigen::MatrixXd::Zero(3, 3);
  std::vector<Eigen::MatrixXd> dG = std::vector<Eigen::MatrixXd>(3, Eigen::MatrixXd::Zero(3, 3));
  std::unique_ptr<MetricData> data = c.metric.make_data();
};

TEST(Allocation, MetricHotPathsDoNotAllocate) {
  SprayInputs in;
  ASSERT_EQ(in.q.size(), 3);
  MetricData& data = *in.data;
  bool ok = true;
  long tensor = 0, accel = 0, tangent = 0, speed = 0;
  double sink = 0.0;
  {
    Counting counting;
    for (int i = 0; i < 10; ++i) {
      in.c.metric.tensor(in.q, in.G, data);
      in.c.metric.tensor_derivatives(in.q, in.G, in.dG, data);
    }
    tensor = counting.stop();
  }
  {
    Counting counting;
    for (int i = 0; i < 10; ++i) ok = in.c.metric.acceleration(in.q, in.v, in.a, data) && ok;
    accel = counting.stop();
  }
  {
    Counting counting;
    for (int i = 0; i < 10; ++i) {
      ok = in.c.metric.acceleration_tangent(in.q, in.v, in.dq, in.dv, in.a, in.da, data) && ok;
    }
    tangent = counting.stop();
  }
  {
    Counting counting;
    for (int i = 0; i < 10; ++i) sink += in.c.metric.speed(in.q, in.v, data);
    speed = counting.stop();
  }
  EXPECT_TRUE(ok);
  EXPECT_GT(sink, 0.0);
  EXPECT_EQ(tensor, 0) << "tensor / tensor_derivatives";
  EXPECT_EQ(accel, 0) << "ArcLengthMetric::acceleration";
  EXPECT_EQ(tangent, 0) << "ArcLengthMetric::acceleration_tangent";
  EXPECT_EQ(speed, 0) << "Metric::speed";
}

TEST(Allocation, GeneralTaskMapPathDoesNotAllocate) {
  // A 3 × 2 task map takes the metric's dynamically sized (bounded) code path.
  const PaperMobile3r arm{PaperMobile3rParams{}};
  const tests::FixedElbow sphere(arm.task_map(), 0.8);
  const ArcLengthMetric metric(sphere);
  const auto data = metric.make_data();
  const Eigen::VectorXd q = Eigen::Vector2d(0.3, 0.4), v = Eigen::Vector2d(0.2, -0.1);
  Eigen::VectorXd a(2);
  Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(2, 2), dv = Eigen::MatrixXd::Identity(2, 2), da(2, 2);
  bool ok = true;
  long count = 0;
  {
    Counting counting;
    ok = metric.acceleration(q, v, a, *data) && ok;
    ok = metric.acceleration_tangent(q, v, dq, dv, a, da, *data) && ok;
    count = counting.stop();
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(count, 0);
}

TEST(Allocation, KineticEnergyHotPathsDoNotAllocate) {
  // The paper's arm (the 3 × 3 path) and the arm with its elbow locked (the general path).
  const PaperCase c;
  const tests::LockedElbowArm locked(PaperMobile3rParams{}, 0.8);
  const KineticEnergyMetric paper(c.robot, Eigen::Vector3d::Ones());
  const KineticEnergyMetric general(locked, Eigen::Vector3d(0.5, 1.0, 2.0));
  const auto paper_data = paper.make_data(), general_data = general.make_data();
  SprayInputs in;
  const Eigen::VectorXd q2 = Eigen::Vector2d(0.3, 0.4), v2 = Eigen::Vector2d(0.2, -0.1);
  Eigen::VectorXd a2 = Eigen::VectorXd::Zero(2);
  Eigen::MatrixXd dq2 = Eigen::MatrixXd::Zero(2, 2), dv2 = Eigen::MatrixXd::Identity(2, 2),
                  da2(2, 2), G2(2, 2);
  std::vector<Eigen::MatrixXd> dG2(2, Eigen::MatrixXd::Zero(2, 2));
  bool ok = true;
  long count = 0;
  {
    Counting counting;
    paper.tensor_derivatives(in.q, in.G, in.dG, *paper_data);
    ok = paper.acceleration(in.q, in.v, in.a, *paper_data) && ok;
    ok = paper.acceleration_tangent(in.q, in.v, in.dq, in.dv, in.a, in.da, *paper_data) && ok;
    general.tensor_derivatives(q2, G2, dG2, *general_data);
    ok = general.acceleration(q2, v2, a2, *general_data) && ok;
    ok = general.acceleration_tangent(q2, v2, dq2, dv2, a2, da2, *general_data) && ok;
    count = counting.stop();
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(count, 0);
}

/// Copies each output into preallocated storage.
class Store final : public OdeObserver {
 public:
  explicit Store(Eigen::MatrixXd& rows) : rows_(rows) {}
  void at(int index, double, VecIn y, VecIn) override { rows_.row(index) = y.transpose(); }

 private:
  Eigen::MatrixXd& rows_;
};

TEST(Allocation, WheelMetricsDoNotAllocate) {
  const DifferentialDrive drive(DifferentialDriveParams{0.3, 0.5});
  const PaperWheelMetric paper(0.3, 0.5);
  const ArcLengthMetric exact(drive, "wheel_arc_length");
  const Eigen::VectorXd q = Eigen::Vector2d(1.0, 0.6), v = Eigen::Vector2d(0.2, -0.1);
  Eigen::VectorXd a(2);
  Eigen::MatrixXd G(2, 2), dq = Eigen::MatrixXd::Zero(2, 2), dv = Eigen::MatrixXd::Identity(2, 2),
                           da(2, 2);
  std::vector<Eigen::MatrixXd> dG(2, Eigen::MatrixXd::Zero(2, 2));
  const auto paper_data = paper.make_data(), exact_data = exact.make_data();
  bool ok = true;
  long count = 0;
  {
    Counting counting;
    for (const auto& [metric, data] :
         {std::pair{static_cast<const Metric*>(&paper), paper_data.get()},
          std::pair{static_cast<const Metric*>(&exact), exact_data.get()}}) {
      metric->tensor_derivatives(q, G, dG, *data);
      ok = metric->acceleration(q, v, a, *data) && ok;
      ok = metric->acceleration_tangent(q, v, dq, dv, a, da, *data) && ok;
    }
    count = counting.stop();
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(count, 0);
}

TEST(Allocation, Rk4GeodesicIntegrationDoesNotAllocateAfterWarmUp) {
  const PaperCase c;
  const Eigen::VectorXd q0 = c.ik(kP1, "up"), v0 = c.ik(kP2, "up") - q0;
  using S = GeodesicOde::Sensitivity;
  for (S sensitivities : {S::kVelocity, S::kState, S::kNone}) {
    SCOPED_TRACE(static_cast<int>(sensitivities));
    GeodesicOde ode(c.metric, sensitivities);
    Rk4 rk4(400);
    Eigen::VectorXd y(ode.dimension());
    const double ends[2] = {0.0, 1.0};
    // Output at nodes and between them (Hermite dense output), into preallocated rows.
    const std::vector<double> t_out{0.0, 0.1, 0.33333, 0.5, 0.9876, 1.0};
    Eigen::MatrixXd rows(static_cast<Eigen::Index>(t_out.size()), ode.dimension());
    Store store(rows);
    bool ok = false;

    long count_warm_up = 0, count = 0, count_observed = 0;
    {
      Counting counting;  // the first call sizes the workspace: the counter must see that
      ode.initial_state(q0, v0, y);
      ok = rk4.integrate(ode, ends, y, nullptr).ok();
      count_warm_up = counting.stop();
    }
    ASSERT_TRUE(ok);
    IntegrationResult r, r_observed;
    {
      Counting counting;
      ode.initial_state(q0, v0, y);
      r = rk4.integrate(ode, ends, y, nullptr);
      count = counting.stop();
    }
    {
      Counting counting;
      ode.initial_state(q0, v0, y);
      r_observed = rk4.integrate(ode, t_out, y, &store);
      count_observed = counting.stop();
    }
    EXPECT_TRUE(r.ok()) << r.message;
    EXPECT_TRUE(r_observed.ok()) << r_observed.message;
    EXPECT_EQ(r.steps, 400);
    EXPECT_GT(count_warm_up, 0);
    EXPECT_EQ(count, 0);
    EXPECT_EQ(count_observed, 0);
  }
}

/// The allocations of whole shooting solves capped at 1, 2 and 3 Newton iterations (tol 1e-300 is
/// never met). A solve sets up its workspace and writes a message once; if the iterations
/// allocate nothing, the three counts are equal. Records the count as `property`.
void expect_iterations_do_not_allocate(const BvpProblem& problem, int segments, int steps,
                                       const char* property) {
  std::vector<long> counts;
  for (int iterations = 1; iterations <= 3; ++iterations) {
    ShootingOptions o;
    o.tol = 1e-300;
    o.max_iterations = iterations;
    o.segments = segments;
    Shooting shooting(o, std::make_unique<Rk4>(steps));
    BvpResult r;
    long count = 0;
    {
      Counting counting;
      r = shooting.solve(problem);
      count = counting.stop();
    }
    ASSERT_EQ(r.status, SolveStatus::kMaxIterations) << r.message;
    ASSERT_EQ(r.iterations, iterations);
    counts.push_back(count);
  }
  ::testing::Test::RecordProperty(property, std::to_string(counts[0]));
  EXPECT_EQ(counts[1], counts[0]);
  EXPECT_EQ(counts[2], counts[0]);
}

TEST(Allocation, NewtonIterationsDoNotAllocate) {
  // Each iteration: a variational shot, an LU solve and a line search.
  const PaperCase c;
  const BvpProblem problem{&c.metric, c.ik(kP1, "up"), c.ik(kP2, "up"), {}};
  expect_iterations_do_not_allocate(problem, 1, 400, "allocations_per_solve");
}

TEST(Allocation, CollocationEvaluationsDoNotAllocateAfterWarmUp) {
  // What Ipopt's eval_g, eval_jac_g and eval_h run, at a non-trivial point.
  const PaperCase c;
  for (const CollocationScheme scheme :
       {CollocationScheme::kHermiteSimpson, CollocationScheme::kTrapezoidal}) {
    CollocationTranscription nlp(c.metric, 8, scheme);
    std::vector<double> x(static_cast<size_t>(nlp.variables()));
    std::vector<double> g(static_cast<size_t>(nlp.constraints()));
    std::vector<double> lambda(g.size());
    std::vector<double> jac(static_cast<size_t>(nlp.jacobian_nonzeros()));
    std::vector<double> hess(static_cast<size_t>(nlp.hessian_nonzeros()));
    for (size_t i = 0; i < x.size(); ++i) x[i] = 0.3 + 0.05 * std::sin(static_cast<double>(i));
    for (size_t i = 0; i < lambda.size(); ++i) lambda[i] = std::cos(static_cast<double>(i));
    bool ok = nlp.evaluate(x.data()) && nlp.hessian(x.data(), lambda.data(), hess.data());
    long allocations = 0;
    {
      Counting counting;
      for (int rep = 0; rep < 3; ++rep) {
        x[3] += 1e-3;
        ok = nlp.evaluate(x.data()) && ok;
        nlp.defects(g.data());
        nlp.jacobian(jac.data());
        ok = nlp.hessian(x.data(), lambda.data(), hess.data()) && ok;
      }
      allocations = counting.stop();
    }
    EXPECT_TRUE(ok);
    EXPECT_EQ(allocations, 0) << (scheme == CollocationScheme::kTrapezoidal ? "trapezoidal"
                                                                            : "hermite_simpson");
  }
}

TEST(Allocation, MultipleShootingNewtonIterationsDoNotAllocate) {
  // The same with 4 segments: the node states, the transition blocks and the elimination's
  // workspace are sized once per solve.
  const PaperCase c;
  const BvpProblem problem{&c.metric, c.ik(kP1, "up"), c.ik(kP2, "up"), {}};
  expect_iterations_do_not_allocate(problem, 4, 100, "allocations_per_solve");
}

// ---------------------------------------------------------------------------------------------
// Multibody robots: no joint cap, and still no allocation in the hot loops. The metrics' own
// evaluations on the Panda and the 50-link chain are checked by the conformance suite
// (tests/test_conformance.cc); here the integration and the Newton iterations over them.

/// A robot of the registry and a metric of it, from JSON objects.
struct Multibody {
  std::unique_ptr<RobotModel> robot;
  std::unique_ptr<Metric> metric;
  Multibody(const char* robot_json, const char* metric_json) {
    const nlohmann::json r = nlohmann::json::parse(robot_json),
                         m = nlohmann::json::parse(metric_json);
    Params rp(r, "robot", nullptr);
    robot = robot_registry().find(rp.string("model"), "robot.model").make(rp, "");
    Params mp(m, "metric", nullptr);
    metric = metric_registry().find(mp.string("type"), "metric.type").make(mp, *robot);
  }
};

TEST(Allocation, MultibodyIntegrationAndNewtonDoNotAllocate) {
  // RK4 over the variational system of the Panda's kinetic-energy geodesic, after warm-up; and
  // whole shooting solves whose allocation count does not grow with their iterations.
  const Multibody mb(R"({"model": "panda"})", R"({"type": "kinetic_energy"})");
  const Eigen::VectorXd q0 = (Eigen::VectorXd(7) << 0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8).finished();
  const Eigen::VectorXd q1 = (Eigen::VectorXd(7) << 0.8, 0.2, -0.3, -1.5, 0.4, 2.0, 0.2).finished();
  const Eigen::VectorXd v0 = q1 - q0;
  GeodesicOde ode(*mb.metric, GeodesicOde::Sensitivity::kVelocity);
  Rk4 rk4(50);
  Eigen::VectorXd y(ode.dimension());
  const double ends[2] = {0.0, 1.0};
  ode.initial_state(q0, v0, y);
  ASSERT_TRUE(rk4.integrate(ode, ends, y, nullptr).ok());
  long count = 0;
  IntegrationResult r;
  {
    Counting counting;
    ode.initial_state(q0, v0, y);
    r = rk4.integrate(ode, ends, y, nullptr);
    count = counting.stop();
  }
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(count, 0);

  const BvpProblem problem{mb.metric.get(), q0, q1, {}};
  expect_iterations_do_not_allocate(problem, 1, 50, "panda_allocations_per_solve");
}

TEST(Allocation, NoSlipFlowAndItsNewtonIterationsDoNotAllocate) {
  // The whole body's no-slip flow (solvers/no_slip_flow.h) with its sensitivities under RK4,
  // after warm-up; and single and multiple shooting on it, whose allocation counts do not grow
  // with their iterations.
  const Multibody mb(R"({"model": "paper_mobile_manipulator"})", R"({"type": "kinetic_energy"})");
  const Eigen::VectorXd q0 = (Eigen::VectorXd(6) << 0.0, 0.5, 0.0, 0.1, 0.5, 0.8).finished();
  const Eigen::VectorXd q1 = (Eigen::VectorXd(6) << -0.85, 1.24, 0.6, 0.4, 0.6, 1.0).finished();
  NoSlipFlow flow(*mb.metric, *mb.robot->drive_base(), ShootingFlow::Sensitivity::kState);
  Rk4 rk4(20);
  Eigen::VectorXd y(flow.dimension()), w(6);
  flow.unknowns_for_velocity(q0, q1 - q0, w);
  const double ends[2] = {0.0, 1.0};
  flow.initial_state(q0, w, y);
  ASSERT_TRUE(rk4.integrate(flow, ends, y, nullptr).ok());
  long count = 0;
  {
    Counting counting;
    flow.initial_state(q0, w, y);
    ASSERT_TRUE(rk4.integrate(flow, ends, y, nullptr).ok());
    count = counting.stop();
  }
  EXPECT_EQ(count, 0);
  BvpProblem problem{mb.metric.get(), q0, q1, {}};
  problem.no_slip = mb.robot->drive_base();
  expect_iterations_do_not_allocate(problem, 1, 20, "no_slip_allocations_per_solve");
  expect_iterations_do_not_allocate(problem, 3, 10, "no_slip_multiple_allocations_per_solve");
}

TEST(Allocation, ArkodeIntegrationAndNewtonIterationsDoNotAllocateAfterWarmUp) {
  // One ERKStep memory per state dimension, re-initialised on each call: after a first call with
  // each dimension, the variational (both kinds), plain and observed integrations allocate
  // nothing in any order; and whole shooting solves with it allocate as much whatever their
  // iteration count (tol 1e-300 is never met), at fixed and at adaptive steps.
  const PaperCase c;
  const Eigen::VectorXd q0 = c.ik(kP1, "up"), v0 = c.ik(kP2, "up") - q0;
  using S = GeodesicOde::Sensitivity;
  GeodesicOde velocity(c.metric, S::kVelocity), state(c.metric, S::kState),
      plain(c.metric, S::kNone);
  GeodesicOde* const systems[] = {&velocity, &plain, &state, &velocity, &plain};
  const std::vector<double> t_out{0.0, 0.1, 0.33333, 0.5, 0.9876, 1.0};
  const double ends[2] = {0.0, 1.0};
  ArkodeOptions fixed_steps;
  fixed_steps.steps = 10;
  for (const ArkodeOptions& options : {fixed_steps, ArkodeOptions{}}) {
    SCOPED_TRACE(options.steps > 0 ? "fixed" : "adaptive");
    Arkode arkode(options);
    std::vector<Eigen::VectorXd> y;
    std::vector<Eigen::MatrixXd> rows;
    for (GeodesicOde* ode : systems) {
      y.emplace_back(ode->dimension());
      rows.emplace_back(static_cast<Eigen::Index>(t_out.size()), ode->dimension());
    }
    bool ok = true;
    long count_warm_up = 0, count = 0;
    {
      Counting counting;  // the first call with each dimension creates its memory
      for (size_t i = 0; i < 3; ++i) {
        systems[i]->initial_state(q0, v0, y[i]);
        ok = arkode.integrate(*systems[i], ends, y[i], nullptr).ok() && ok;
      }
      count_warm_up = counting.stop();
    }
    ASSERT_TRUE(ok);
    {
      Counting counting;
      for (size_t i = 0; i < std::size(systems); ++i) {
        Store store(rows[i]);
        systems[i]->initial_state(q0, v0, y[i]);
        ok = arkode.integrate(*systems[i], ends, y[i], nullptr).ok() && ok;
        systems[i]->initial_state(q0, v0, y[i]);
        ok = arkode.integrate(*systems[i], t_out, y[i], &store).ok() && ok;
      }
      count = counting.stop();
    }
    EXPECT_TRUE(ok);
    EXPECT_GT(count_warm_up, 0);
    EXPECT_EQ(count, 0);

    const BvpProblem problem{&c.metric, c.ik(kP1, "up"), c.ik(kP2, "up"), {}};
    std::vector<long> counts;
    for (int iterations = 1; iterations <= 3; ++iterations) {
      ShootingOptions o;
      o.tol = 1e-300;
      o.max_iterations = iterations;
      Shooting shooting(o, std::make_unique<Arkode>(options));
      BvpResult r;
      long solve_count = 0;
      {
        Counting counting;
        r = shooting.solve(problem);
        solve_count = counting.stop();
      }
      ASSERT_EQ(r.status, SolveStatus::kMaxIterations) << r.message;
      ASSERT_EQ(r.iterations, iterations);
      counts.push_back(solve_count);
    }
    ::testing::Test::RecordProperty(
        options.steps > 0 ? "fixed_allocations_per_solve" : "adaptive_allocations_per_solve",
        std::to_string(counts[0]));
    EXPECT_EQ(counts[1], counts[0]);
    EXPECT_EQ(counts[2], counts[0]);
  }
}

}  // namespace
}  // namespace geo
