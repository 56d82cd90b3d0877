// The worked example of docs/extending.md: a new metric, end to end. It is a complete part — the
// Metric implementation, its factory and its registration entry — but registers nothing
// globally: the entry goes into a registry local to this test, so `geodesic list` and the
// conformance coverage test do not see it. Moved to metrics/exp_joint.{h,cc} with the entry in
// metrics/registry.cc, it would be a shipped metric.
//
// The metric. Each joint's length element is scaled by w_i e^{k_i q_i}:
//   G(q) = diag(w_i e^{2 k_i q_i}),   w_i > 0,
// a cost that grows exponentially towards one end of each joint's range (k_i = 0: a constant
// diagonal metric). It is flat: in s_i = e^{k_i q_i} / k_i (s_i = q_i where k_i = 0) it is
// Euclidean up to the constant weights, so its geodesics are the straight lines of s at constant
// speed, and in joint space
//   q_i(t) = log((1 − t) e^{k_i q_i(0)} + t e^{k_i q_i(1)}) / k_i   (k_i ≠ 0),
//   q_i(t) = (1 − t) q_i(0) + t q_i(1)                             (k_i = 0),
// the closed form the solvers are checked against. The only Christoffel symbols are
// Γⁱ_ii = ∂_i g_ii / (2 g_ii) = k_i, so the spray is a_i = −k_i v_i², and its directional
// derivative δa_i = −2 k_i v_i δv_i (no q dependence).
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include "core/params.h"
#include "metrics/christoffel.h"
#include "metrics/metric.h"
#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"
#include "solvers/collocation.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"

namespace geo {
namespace {

// --- the part: what metrics/exp_joint.{h,cc} would hold ---------------------------------------

/// G(q) = diag(w_i e^{2 k_i q_i}) (see the top of this file). Never singular: every diagonal
/// entry is positive, and its reciprocal condition number is min/max of them.
class ExpJointMetric final : public Metric {
 public:
  ExpJointMetric(Eigen::VectorXd k, Eigen::VectorXd w) : k_(std::move(k)), w_(std::move(w)) {}

  /// Reads `k` (n rates, default 0) and `weights` (n values > 0, default 1) for the robot's n
  /// joints.
  static std::unique_ptr<Metric> from_params(Params& params, const RobotModel& robot) {
    const int n = robot.dof();
    const Eigen::VectorXd k = params.has("k") ? params.vector("k", n) : Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd w =
        params.has("weights") ? params.vector("weights", n) : Eigen::VectorXd::Ones(n);
    if (!(w.array() > 0.0).all()) throw ConfigError(params.field("weights"), "expected values > 0");
    auto metric = std::make_unique<ExpJointMetric>(k, w);
    metric->set_singular_rcond(params.positive("singular_rcond", metric->singular_rcond()));
    return metric;
  }

  std::string_view name() const override { return "exp_joint"; }
  int dimension() const override { return static_cast<int>(k_.size()); }
  std::unique_ptr<MetricData> make_data() const override {
    return std::make_unique<MetricData>(dimension());
  }
  bool has_tensor_derivatives() const override { return true; }

 protected:
  void compute_tensor(VecIn q, MatOut G, MetricData& /*data*/) const override {
    G.setZero();
    G.diagonal() = w_.array() * (2.0 * k_.array() * q.array()).exp();
  }
  /// ∂G/∂q_j has the single entry (j, j) = 2 k_j g_jj.
  void compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                  MetricData& data) const override {
    compute_tensor(q, G, data);
    for (int j = 0; j < dimension(); ++j) {
      dG[j].setZero();
      dG[j](j, j) = 2.0 * k_[j] * G(j, j);
    }
  }
  bool compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& /*data*/) const override {
    if (!regular(q)) return false;
    a = -(k_.array() * v.array().square()).matrix();
    return true;
  }
  bool compute_acceleration_tangent(VecIn q, VecIn v, MatIn /*dq*/, MatIn dv, VecOut a, MatOut da,
                                    MetricData& data) const override {
    if (!compute_acceleration(q, v, a, data)) return false;
    da = (-2.0 * k_.array() * v.array()).matrix().asDiagonal() * dv;
    return true;
  }

 private:
  /// rcond of the diagonal G = min/max of its entries, in logs so that nothing overflows.
  bool regular(VecIn q) const {
    const Eigen::ArrayXd log_g = w_.array().log() + 2.0 * k_.array() * q.array();
    return log_g.allFinite() && log_g.minCoeff() - log_g.maxCoeff() >= std::log(singular_rcond());
  }

  Eigen::VectorXd k_, w_;
};

/// The registration: in metrics/registry.cc, this entry goes into metric_registry()'s list.
const MetricRegistry::Entry kExpJointEntry{
    "exp_joint",
    "G = diag(w_i e^{2 k_i q_i}): joint i's length scaled by w_i e^{k_i q_i}; flat, with "
    "closed-form geodesics",
    &ExpJointMetric::from_params,
    {
        {"k", "the rates k_i, one per joint (0: a constant weight)", "0 for every joint"},
        {"weights", "the weights w_i > 0, one per joint", "1 for every joint"},
        {"singular_rcond", "G counts as singular below this reciprocal condition number", "1e-12"},
    }};

// --- the tests -------------------------------------------------------------------------------

/// The closed-form geodesic at time t.
Eigen::VectorXd closed_form(const Eigen::VectorXd& k, const Eigen::VectorXd& q0,
                            const Eigen::VectorXd& q1, double t) {
  Eigen::VectorXd q(q0.size());
  for (int i = 0; i < q0.size(); ++i) {
    q[i] = k[i] == 0.0
               ? (1.0 - t) * q0[i] + t * q1[i]
               : std::log((1.0 - t) * std::exp(k[i] * q0[i]) + t * std::exp(k[i] * q1[i])) / k[i];
  }
  return q;
}

std::vector<double> sample_times(int count) {
  std::vector<double> t(count);
  for (int i = 0; i < count; ++i) t[i] = static_cast<double>(i) / (count - 1);
  return t;
}

/// The metric as a config would build it: through the entry's factory, on a 3-joint robot.
struct ExampleCase {
  std::unique_ptr<RobotModel> robot;
  std::unique_ptr<Metric> metric;
  Eigen::VectorXd k;
};

ExampleCase make_case(const nlohmann::json& metric_node) {
  const MetricRegistry local("metric", {kExpJointEntry});
  const nlohmann::json robot_node = {{"model", "paper_mobile_3r"}};
  Params rp(robot_node, "robot", nullptr);
  ExampleCase c;
  c.robot = robot_registry().find(rp.string("model"), "robot.model").make(rp, "");
  Params mp(metric_node, "metric", nullptr);
  c.metric = local.find(mp.string("type"), "metric.type").make(mp, *c.robot);
  mp.finish();  // as the driver does: a key the factory did not read is an error
  c.k = Eigen::VectorXd::Zero(3);
  if (metric_node.contains("k")) {
    for (int i = 0; i < 3; ++i) c.k[i] = metric_node["k"][static_cast<size_t>(i)].get<double>();
  }
  return c;
}

const Eigen::Vector3d kStart(0.2, -0.4, 1.0), kGoal(1.1, 0.3, -0.5);

std::string scientific(double x) {
  std::ostringstream out;
  out << std::scientific << std::setprecision(2) << x;
  return out.str();
}

/// The BVP from kStart to kGoal under `metric`, sampled at `samples` times.
BvpProblem problem(const Metric& metric, int samples) {
  BvpProblem p;
  p.metric = &metric;
  p.q_start = kStart;
  p.q_goal = kGoal;
  p.t_samples = sample_times(samples);
  return p;
}

TEST(ExampleExtension, SprayIsTheChristoffelRoute) {
  // The hand-derived a = −k v² against Γ from ∂G (metrics/christoffel.h).
  const ExampleCase c = make_case({{"type", "exp_joint"}, {"k", {0.7, -1.3, 0.4}}});
  const Eigen::Vector3d v(0.5, -1.2, 2.0);
  Eigen::VectorXd a(3), a_ref(3);
  ASSERT_TRUE(c.metric->acceleration(kStart, v, a));
  ASSERT_TRUE(christoffel_acceleration(*c.metric, kStart, v, a_ref));
  EXPECT_LE((a - a_ref).norm(), 1e-14 * a_ref.norm());
}

/// The largest distance of a sampled trajectory from the closed form.
double closed_form_error(const ExampleCase& c, const Trajectory& trajectory) {
  double error = 0.0;
  for (size_t i = 0; i < trajectory.t.size(); ++i) {
    const Eigen::VectorXd q_ref = closed_form(c.k, kStart, kGoal, trajectory.t[i]);
    error = std::max(error, (trajectory.q.row(i).transpose() - q_ref).cwiseAbs().maxCoeff());
  }
  return error;
}

TEST(ExampleExtension, ShootingFindsTheClosedFormGeodesic) {
  const ExampleCase c = make_case({{"type", "exp_joint"}, {"k", {0.7, -1.3, 0.4}}});
  ShootingOptions o;
  o.tol = 1e-12;
  Shooting shooting(o, std::make_unique<Rk4>(400));
  const BvpResult r = shooting.solve(problem(*c.metric, 51));
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  const double error = closed_form_error(c, r.trajectory);  // max over samples and joints
  RecordProperty("max_error", scientific(error));
  // RK4 at h = 1/400: global error C h⁴ = 3.9e-11 C, C of order q's fifth derivative (here
  // O(1); measured 8.9e-13).
  EXPECT_LE(error, 1e-10);
  // The geodesic is not the joint line: the test could fail.
  const Eigen::VectorXd mid = closed_form(c.k, kStart, kGoal, 0.5);
  EXPECT_GE((mid - 0.5 * (kStart + kGoal)).cwiseAbs().maxCoeff(), 0.05);
}

TEST(ExampleExtension, CollocationFindsTheClosedFormGeodesic) {
  const ExampleCase c = make_case({{"type", "exp_joint"}, {"k", {0.7, -1.3, 0.4}}});
  CollocationOptions o;
  o.nodes = 50;
  o.tol = 1e-12;
  Collocation collocation(o);
  const BvpResult r = collocation.solve(problem(*c.metric, 51));
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  const double error = closed_form_error(c, r.trajectory);
  RecordProperty("max_error", scientific(error));
  // Hermite–Simpson is fourth order: at h = 1/49 the error is of order h⁴ = 1.7e-7 times q's
  // derivative scale, with the scheme's small constant (measured 8.8e-10).
  EXPECT_LE(error, 1e-8);
}

TEST(ExampleExtension, ConstantMetricGeodesicIsTheJointLine) {
  // k = 0: G = diag(w) is constant, every Christoffel symbol vanishes, and the geodesic is the
  // straight joint line at constant speed, whatever the weights.
  const ExampleCase c = make_case({{"type", "exp_joint"}, {"weights", {1.0, 4.0, 0.25}}});
  Shooting shooting(ShootingOptions{}, std::make_unique<Rk4>(20));
  const BvpResult r = shooting.solve(problem(*c.metric, 11));
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  for (size_t i = 0; i < r.trajectory.t.size(); ++i) {
    const double t = r.trajectory.t[i];
    const Eigen::Vector3d line = (1.0 - t) * kStart + t * kGoal;
    EXPECT_LE((r.trajectory.q.row(i).transpose() - line).cwiseAbs().maxCoeff(), 1e-14) << t;
  }
}

TEST(ExampleExtension, FactoryRefusesBadKeys) {
  EXPECT_THROW(make_case({{"type", "exp_joint"}, {"weights", {1.0, -1.0, 1.0}}}), ConfigError);
  EXPECT_THROW(make_case({{"type", "exp_joint"}, {"k", {1.0, 2.0}}}), ConfigError);
  EXPECT_THROW(make_case({{"type", "exp_joint"}, {"kk", {1.0, 2.0, 3.0}}}), ConfigError);
}

}  // namespace
}  // namespace geo
