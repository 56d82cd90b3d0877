// Shared helpers of the unit tests: random configurations of the paper's 3R arm and of any
// robot, sample times, robots and metrics built from config objects, the paper's reachable case
// (docs/theory.md §7, finding 1) with its closed-form geodesic, and central finite differences.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "core/finite_difference.h"
#include "core/params.h"
#include "metrics/arc_length.h"
#include "robots/paper_mobile_3r.h"

namespace geo {
// The closed-form oracles' types, by their short names in the tests.
using closed_form::Mat;
using closed_form::TaskJet;
using closed_form::TaskMap;
using closed_form::TaskMat;
using closed_form::Vec;
}  // namespace geo

namespace geo::tests {

inline constexpr double kEps = std::numeric_limits<double>::epsilon();
/// Step of central differences in a variable of unit scale: the library's rule at |x| <= 1,
/// h = ε^(1/3), where truncation (h²/6)|f'''| and round-off ε|f|/h are both ≈ ε^(2/3) ≈ 4e-11
/// relative to the scale of f and its derivatives (core/finite_difference.h).
inline const double kFdStep = central_difference_step(0.0);
/// Tolerance for central differences with kFdStep: √ε, some 400 times the ε^(2/3) error bound,
/// which leaves room for derivative scales of O(10) yet still exposes any mistake in a
/// derivative larger than ~1e-8 (a missing term or a wrong sign shows as O(1)).
inline constexpr double kFdTol = 1.5e-8;

/// The paper's end-effector targets (Section 5).
inline const Eigen::Vector3d kP1(1.1422, 0.0414, 1.4506);
inline const Eigen::Vector3d kP2(0.9327, 0.1968, 1.5304);

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

/// N draws of uniform(lo, hi), the last coordinate drawn first. The order is explicit because a
/// constructor's arguments are evaluated in an unspecified order (GCC last first, clang first
/// first): with Vector3d(uniform(rng, ...), ...) the two compilers tested different samples, and
/// a tolerance met by one sample set could fail on the other. Last first is the order the seeds
/// of these tests were chosen with (GCC's).
template <int N>
Eigen::Matrix<double, N, 1> uniform_vector(std::mt19937& rng, double lo, double hi) {
  Eigen::Matrix<double, N, 1> x;
  for (int i = N - 1; i >= 0; --i) x[i] = uniform(rng, lo, hi);
  return x;
}

inline Eigen::Vector3d random_angles(std::mt19937& rng) {
  return uniform_vector<3>(rng, -std::numbers::pi, std::numbers::pi);
}

inline Eigen::Vector3d random_vector(std::mt19937& rng, double scale = 1.0) {
  return uniform_vector<3>(rng, -scale, scale);
}

/// Arbitrary link lengths, arm offset and platform pose.
inline PaperMobile3rParams random_params(std::mt19937& rng) {
  PaperMobile3rParams p;
  p.l2 = uniform(rng, 0.4, 1.6);
  p.l3 = uniform(rng, 0.4, 1.6);
  p.d = uniform(rng, -1.5, 1.5);
  p.h = uniform(rng, -1.5, 1.5);
  p.x = uniform(rng, -2.0, 2.0);
  p.y = uniform(rng, -2.0, 2.0);
  p.z = uniform(rng, -2.0, 2.0);
  p.phi = uniform(rng, -std::numbers::pi, std::numbers::pi);
  return p;
}

/// r = l2 c2 + l3 c23, the wrist's distance from the waist axis; det G = r² (l2 l3 s3)².
inline double wrist_radius(const PaperMobile3rParams& p, const Eigen::Vector3d& q) {
  return p.l2 * std::cos(q[1]) + p.l3 * std::cos(q[1] + q[2]);
}

/// True when q keeps `margin` (relative to the link lengths) away from both singular sets of
/// the arc-length metric: θ3 ∈ {0, π} and the wrist on the waist axis.
inline bool away_from_singularities(const PaperMobile3rParams& p, const Eigen::Vector3d& q,
                                    double margin) {
  return std::abs(std::sin(q[2])) > margin && std::abs(wrist_radius(p, q)) > margin * (p.l2 + p.l3);
}

/// A configuration drawn until it is `margin` away from the singular sets (margin <= 0.25, so
/// that such configurations exist for any link lengths).
inline Eigen::Vector3d random_regular_angles(std::mt19937& rng, const PaperMobile3rParams& p,
                                             double margin) {
  for (;;) {
    const Eigen::Vector3d q = random_angles(rng);
    if (away_from_singularities(p, q, margin)) return q;
  }
}

/// A uniform random configuration of `robot` inside its joint limits, `margin` (rad or m) away
/// from the finite ones; [−π, π] where a joint is unbounded.
inline Eigen::VectorXd random_configuration(const RobotModel& robot, std::mt19937& rng,
                                            double margin = 0.0) {
  const double pi = std::numbers::pi;
  Eigen::VectorXd q(robot.dof());
  for (int i = 0; i < robot.dof(); ++i) {
    const JointInfo& j = robot.joints()[static_cast<size_t>(i)];
    q[i] = uniform(rng, std::isfinite(j.lower) ? j.lower + margin : -pi,
                   std::isfinite(j.upper) ? j.upper - margin : pi);
  }
  return q;
}

/// `count` equally spaced times i / (count − 1) on [0, 1], both ends included: the sample times
/// of a run, the node times of a uniform collocation grid.
inline std::vector<double> sample_times(int count) {
  std::vector<double> t(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) t[static_cast<size_t>(i)] = static_cast<double>(i) / (count - 1);
  return t;
}

/// The robot a config's `robot` object describes, built as load_experiment builds it (files
/// relative to `base_dir`); every key must be known.
inline std::unique_ptr<RobotModel> make_robot(const nlohmann::json& node,
                                              const std::string& base_dir = "") {
  Params params(node, "robot", nullptr);
  auto robot =
      robot_registry().find(params.string("model"), params.field("model")).make(params, base_dir);
  params.finish();
  return robot;
}

/// The metric of `type` on `robot`, with the parameters of `node` (none by default), built as a
/// config's `metric` object is.
inline std::unique_ptr<Metric> make_metric(const std::string& type, const RobotModel& robot,
                                           nlohmann::json node = nlohmann::json::object()) {
  node["type"] = type;
  Params params(node, "metric", nullptr);
  auto metric =
      metric_registry().find(params.string("type"), params.field("type")).make(params, robot);
  params.finish();
  return metric;
}

/// Central difference of a vector- or matrix-valued f along direction dir, step kFdStep.
template <class F>
auto central_difference(const F& f, const Eigen::VectorXd& x, const Eigen::VectorXd& dir)
    -> decltype(f(x)) {
  const Eigen::VectorXd plus = x + kFdStep * dir, minus = x - kFdStep * dir;
  return (f(plus) - f(minus)) / (2.0 * kFdStep);
}

/// Fourth-order central difference, step ε^(1/5): truncation (h⁴/30)|f⁽⁵⁾| and round-off
/// ~1.5 ε|f|/h are both ≈ ε^(4/5) ≈ 3e-13 relative, so functions whose higher derivatives are
/// large (the geodesic spray, which inverts G) keep a wide margin below kFdTol.
template <class F>
auto central_difference4(const F& f, const Eigen::VectorXd& x, const Eigen::VectorXd& dir)
    -> decltype(f(x)) {
  const double h = std::pow(kEps, 0.2);
  const Eigen::VectorXd p1 = x + h * dir, m1 = x - h * dir;
  const Eigen::VectorXd p2 = x + 2.0 * h * dir, m2 = x - 2.0 * h * dir;
  return (8.0 * (f(p1) - f(m1)) - (f(p2) - f(m2))) / (12.0 * h);
}

/// Selectors of a task map of the arm, for the derivative checks below.
inline const TaskMap& end_effector(const PaperMobile3r& robot) { return robot.task_map(); }

}  // namespace geo::tests

namespace geo {
/// Closed-form IK of a position on the given branch (no seed: closed-form models ignore it).
inline IkResult position_ik(const RobotModel& robot, const Eigen::VectorXd& p,
                            const std::map<std::string, std::string>& branch = {}) {
  IkTarget target;
  target.position = p;
  target.branch = branch;
  return robot.inverse_kinematics(target, Eigen::VectorXd::Zero(robot.dof()));
}
}  // namespace geo

namespace geo::tests {

/// The worst error, over 200 random arms and configurations, of an exact derivative of the task
/// map `select(robot)` against the central difference of `value(map, q)` along each joint;
/// `error(fd, jet, k)` scores joint k.
template <class Select, class Value, class Error>
double worst_derivative_error(unsigned seed, const Select& select, const Value& value,
                              const Error& error) {
  std::mt19937 rng(seed);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const PaperMobile3r robot(random_params(rng));
    const TaskMap& map = select(robot);
    const Eigen::VectorXd q = random_angles(rng);
    TaskJet jet;
    map.evaluate(q, jet);
    const auto f = [&](const Eigen::VectorXd& x) { return value(map, x); };
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, error(central_difference(f, q, Eigen::VectorXd::Unit(3, k)), jet, k));
    }
  }
  return worst;
}

/// J against central differences of f, relative to 1 + |f| (the round-off of differencing f is
/// ε |f| / h).
template <class Select>
double worst_jacobian_error(unsigned seed, const Select& select) {
  return worst_derivative_error(
      seed, select,
      [](const TaskMap& map, const Eigen::VectorXd& x) {
        TaskJet j;
        map.evaluate(x, j);
        return Eigen::VectorXd(j.p);
      },
      [](const Eigen::VectorXd& fd, const TaskJet& jet, int k) {
        return (fd - jet.J.col(k)).norm() / (1.0 + jet.p.norm());
      });
}

/// ∂J/∂q_k against central differences of J, relative to 1 + max |J|.
template <class Select>
double worst_second_derivative_error(unsigned seed, const Select& select) {
  return worst_derivative_error(
      seed, select,
      [](const TaskMap& map, const Eigen::VectorXd& x) {
        TaskJet j;
        map.evaluate(x, j);
        return Eigen::MatrixXd(j.J);
      },
      [](const Eigen::MatrixXd& fd, const TaskJet& jet, int k) {
        return (fd - jet.dJ[k]).cwiseAbs().maxCoeff() / (1.0 + jet.J.cwiseAbs().maxCoeff());
      });
}

/// third_derivative_vv against central differences of h(q) = Σ_ij ∂²f/∂q_i∂q_j v_i v_j, over
/// 200 random arms, configurations and velocities, relative to 1 + |h|.
template <class Select>
double worst_third_derivative_error(unsigned seed, const Select& select) {
  std::mt19937 rng(seed);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const PaperMobile3r robot(random_params(rng));
    const TaskMap& map = select(robot);
    const Eigen::VectorXd q = random_angles(rng);
    const Eigen::VectorXd v = random_vector(rng);
    const auto h = [&](const Eigen::VectorXd& x) {
      TaskJet j;
      map.evaluate(x, j);
      Eigen::VectorXd out = Eigen::VectorXd::Zero(3);
      for (int k = 0; k < 3; ++k) out += v[k] * (j.dJ[k] * v);
      return out;
    };
    TaskMat T;
    map.third_derivative_vv(q, v, T);
    if (T.rows() != 3 || T.cols() != 3) return std::numeric_limits<double>::infinity();
    const double scale = 1.0 + h(q).norm();
    for (int k = 0; k < 3; ++k) {
      const Eigen::VectorXd fd = central_difference(h, q, Eigen::VectorXd::Unit(3, k));
      worst = std::max(worst, (fd - T.col(k)).norm() / scale);
    }
  }
  return worst;
}

/// The worst error of metric.acceleration_tangent() at (q, v) along the columns of (dq, dv)
/// against fourth-order central differences of acceleration() in the state x = (q, v),
/// relative to 1 + |δa| + |a|; infinite where the metric refuses (q, v).
inline double tangent_error(const Metric& metric, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& v, const Eigen::MatrixXd& dq,
                            const Eigen::MatrixXd& dv) {
  const auto n = q.size();
  Eigen::VectorXd a(n);
  Eigen::MatrixXd da(n, dq.cols());
  if (!metric.acceleration_tangent(q, v, dq, dv, a, da)) {
    return std::numeric_limits<double>::infinity();
  }
  bool ok = true;
  const auto accel = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd out(n);
    ok = metric.acceleration(x.head(n), x.tail(n), out) && ok;
    return out;
  };
  Eigen::VectorXd x(2 * n);
  x << q, v;
  double worst = 0.0;
  for (Eigen::Index c = 0; c < dq.cols(); ++c) {
    Eigen::VectorXd dir(2 * n);
    dir << dq.col(c), dv.col(c);
    const Eigen::VectorXd fd = central_difference4(accel, x, dir);
    worst = std::max(worst, (fd - da.col(c)).norm() / (1.0 + da.col(c).norm() + a.norm()));
  }
  return ok ? worst : std::numeric_limits<double>::infinity();
}

/// The paper's reachable reading: arm base at the platform centroid (d = h = 0), unit links.
struct PaperCase {
  PaperMobile3r robot{PaperMobile3rParams{.d = 0.0, .h = 0.0}};
  ArcLengthMetric metric{robot};

  Eigen::VectorXd ik(const Eigen::Vector3d& p, const char* elbow) const {
    const IkResult r = position_ik(robot, p, {{"elbow", elbow}});
    return r.ok ? Eigen::VectorXd(r.q) : Eigen::VectorXd();
  }
};

/// The closed-form geodesic of the paper's case on one IK branch: q(t) = IK(P1 + t (P2 − P1))
/// and q̇(t) = J(q(t))⁻¹ (P2 − P1), since the task point moves at the constant velocity P2 − P1.
struct StraightLine {
  const PaperCase& c;
  const char* elbow = "up";
  Eigen::VectorXd q(double t) const { return c.ik(kP1 + t * (kP2 - kP1), elbow); }
  Eigen::VectorXd qd(double t) const {
    TaskJet jet;
    c.robot.task_map().evaluate(q(t), jet);
    return Eigen::Matrix3d(jet.J).partialPivLu().solve(kP2 - kP1);
  }
  /// q̈ by central differences of the analytic q̇ (error ~ε^(2/3), independent of the metric).
  Eigen::VectorXd qdd(double t) const {
    const double h = kFdStep;
    return (qd(t + h) - qd(t - h)) / (2.0 * h);
  }
};

/// The largest joint error of the sampled q (row i at t[i]) against the closed form
/// StraightLine on the `elbow` branch.
inline double paper_line_error(const PaperCase& c, const Eigen::MatrixXd& q,
                               std::span<const double> t, const char* elbow) {
  const StraightLine line{c, elbow};
  double worst = 0.0;
  for (size_t i = 0; i < t.size(); ++i) {
    worst = std::max(
        worst,
        (q.row(static_cast<Eigen::Index>(i)).transpose() - line.q(t[i])).cwiseAbs().maxCoeff());
  }
  return worst;
}

/// The paper's arm with the elbow locked at θ3: a task map R² → R³ (m > n), so that the
/// arc-length metric takes its general (non-3×3) code path. Its image is the sphere of radius
/// ρ = |l2 + l3 e^{iθ3}| about the shoulder, so pullback geodesics are great circles: their task
/// acceleration is centripetal, −(|ṗ|² / ρ²) (p − shoulder).
class FixedElbow final : public TaskMap {
 public:
  /// `arm` (the arm's end effector, or another of its points) must outlive this map.
  FixedElbow(const TaskMap& arm, double theta3) : arm_(arm), theta3_(theta3) {}
  int dof() const override { return 2; }
  int task_dim() const override { return 3; }
  void evaluate(VecIn q, TaskJet& jet) const override {
    TaskJet full;
    arm_.evaluate(Eigen::Vector3d(q[0], q[1], theta3_), full);
    jet.p = full.p;
    jet.J = full.J.leftCols(2);
    for (int k = 0; k < 2; ++k) jet.dJ[k] = full.dJ[k].leftCols(2);
  }
  void third_derivative_vv(VecIn q, VecIn v, TaskMat& T) const override {
    TaskMat full;
    arm_.third_derivative_vv(Eigen::Vector3d(q[0], q[1], theta3_), Eigen::Vector3d(v[0], v[1], 0.0),
                             full);
    T = full.leftCols(2);
  }
  double theta3() const { return theta3_; }

 private:
  const TaskMap& arm_;
  double theta3_;
};

/// The paper's arm with the elbow locked at θ3 as a two-joint robot carrying the arm's point
/// masses (link 1's end, elbow, end effector), so that the kinetic-energy metric takes its
/// general (not 3×3) code path; its G is the (θ1, θ2) block of the 3R arm's. No IK.
class LockedElbowArm final : public closed_form::ClosedFormRobot {
 public:
  LockedElbowArm(const PaperMobile3rParams& params, double theta3)
      : arm_(params),
        points_{FixedElbow(*arm_.point_masses()[0].map, theta3),
                FixedElbow(*arm_.point_masses()[1].map, theta3),
                FixedElbow(arm_.task_map(), theta3)} {}
  LockedElbowArm(const LockedElbowArm&) = delete;
  LockedElbowArm& operator=(const LockedElbowArm&) = delete;

  std::string_view name() const override { return "locked_elbow_arm"; }
  const std::vector<JointInfo>& joints() const override { return joints_; }
  const std::vector<std::string>& frames() const override { return frames_; }
  const TaskMap& task_map() const override { return points_[2]; }
  IkResult inverse_kinematics(const IkTarget&, VecIn) const override {
    return {false, {}, 0.0, "no IK"};
  }
  std::vector<closed_form::PointMass> point_masses() const override {
    return {{&points_[0], "link1_end"}, {&points_[1], "elbow"}, {&points_[2], "end_effector"}};
  }

 private:
  PaperMobile3r arm_;
  std::array<FixedElbow, 3> points_;
  std::vector<JointInfo> joints_{{"theta1"}, {"theta2"}};
  std::vector<std::string> frames_{"end_effector"};
};

inline double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

/// Largest entry of |A − B|.
inline double max_abs_diff(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return (A - B).cwiseAbs().maxCoeff();
}

/// Records a measured worst-case error in the test's XML report (--gtest_output=xml), so the
/// margin between an observed error and its tolerance stays visible.
inline void record(const std::string& key, double value) {
  std::ostringstream text;
  text.precision(3);
  text << value;
  ::testing::Test::RecordProperty(key, text.str());
}

}  // namespace geo::tests
