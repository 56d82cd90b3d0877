// A program that uses the workbench as a library (docs/library.md, the worked example there):
// the paper's 3R arm with the arc-length metric, the geodesic between two configurations by
// single shooting, checked against its closed form. The arc-length metric is the pullback of the
// Euclidean metric of the tip, so its geodesics are the tip's straight lines at constant speed
// (docs/theory.md §7): p(q(t)) = P1 + t (P2 − P1). The same motion is then planned on the built-in
// multibody model of the same arm (robots/paper_arm.json, read from the installed
// share/geodesic/robots or from GEODESIC_ROBOTS_DIR). Exit status 0 when every check holds, 1
// otherwise.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "core/status.h"
#include "core/version.h"
#include "metrics/arc_length.h"
#include "metrics/metric.h"
#include "robots/paper_mobile_3r.h"
#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"

namespace {

// The paper's two tip positions (docs/theory.md §7), both within reach of the arm with
// d = h = 0.
const Eigen::Vector3d kP1(1.1422, 0.0414, 1.4506);
const Eigen::Vector3d kP2(0.9327, 0.1968, 1.5304);
constexpr int kSamples = 101;
// RK4 with 400 steps on this short, slow motion has a global error near 1e-11; the issue asks
// 1e-8 of the tip's path.
constexpr double kStraightness = 1e-8;

int failures = 0;

void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "ok:  " : "FAIL:", what.c_str());
  if (!ok) ++failures;
}

/// The geodesic from q_start to q_goal under `metric` by single shooting with RK4.
geo::BvpResult shoot(const geo::Metric& metric, const Eigen::VectorXd& q_start,
                     const Eigen::VectorXd& q_goal) {
  std::vector<double> t(kSamples);
  for (int i = 0; i < kSamples; ++i) t[static_cast<size_t>(i)] = i / double(kSamples - 1);
  geo::ShootingOptions options;
  options.tol = 1e-12;
  geo::Shooting shooting(options, std::make_unique<geo::Rk4>(400));
  const geo::BvpProblem problem{&metric, q_start, q_goal, std::move(t)};
  return shooting.solve(problem);
}

/// max over the samples of |p(q(t)) − (P1 + t (P2 − P1))| / |P2 − P1|: 0 on the closed form.
double straightness(const geo::RobotModel& robot, const geo::Trajectory& trajectory) {
  double worst = 0.0;
  for (size_t i = 0; i < trajectory.t.size(); ++i) {
    const Eigen::VectorXd q = trajectory.q.row(static_cast<Eigen::Index>(i)).transpose();
    const Eigen::Vector3d line = kP1 + trajectory.t[i] * (kP2 - kP1);
    worst = std::max(worst, (robot.frame_position(q, 0) - line).norm());
  }
  return worst / (kP2 - kP1).norm();
}

/// The closed-form model: solve, and compare the tip's path with the straight line.
geo::Trajectory closed_form_case(Eigen::VectorXd& q_start, Eigen::VectorXd& q_goal) {
  const geo::PaperMobile3r robot(geo::PaperMobile3rParams{.d = 0.0, .h = 0.0});
  const geo::ArcLengthMetric metric(robot);
  const geo::IkResult start =
      robot.inverse_kinematics({0, kP1, {}, {{"elbow", "up"}}}, robot.neutral());
  const geo::IkResult goal =
      robot.inverse_kinematics({0, kP2, {}, {{"elbow", "up"}}}, robot.neutral());
  check(start.ok && goal.ok, "closed form: inverse kinematics of P1 and P2 (elbow up)");
  if (!start.ok || !goal.ok) return {};
  q_start = start.q;
  q_goal = goal.q;

  const geo::BvpResult r = shoot(metric, q_start, q_goal);
  check(r.status == geo::SolveStatus::kConverged, "closed form: shooting converged (" +
                                                      std::string(geo::ToString(r.status)) + ": " +
                                                      r.message + ")");
  if (r.trajectory.empty()) return {};
  const double s = straightness(robot, r.trajectory);
  std::printf("      closed form: %d iterations, boundary error %.3g, straightness %.3g\n",
              r.iterations, r.boundary_error, s);
  check(r.boundary_error <= 1e-12, "closed form: q(1) = q_goal within 1e-12");
  check(s < kStraightness, "closed form: the tip moves on the line P1 P2 (straightness < 1e-8)");
  return r.trajectory;
}

/// The built-in multibody model of the same arm, by name through the registries, as a config
/// names it: the same endpoints give the same geodesic.
void builtin_case(const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_goal,
                  const geo::Trajectory& reference) {
  const nlohmann::json robot_config = {{"model", "paper_arm"}};
  geo::Params robot_params(robot_config, "robot", nullptr);
  const std::unique_ptr<geo::RobotModel> robot =
      geo::robot_registry().find("paper_arm", "robot.model").make(robot_params, "");
  const nlohmann::json metric_config = {{"type", "arc_length"}};
  geo::Params metric_params(metric_config, "metric", nullptr);
  const std::unique_ptr<geo::Metric> metric =
      geo::metric_registry().find("arc_length", "metric.type").make(metric_params, *robot);

  const geo::BvpResult r = shoot(*metric, q_start, q_goal);
  check(r.status == geo::SolveStatus::kConverged, "paper_arm: shooting converged (" +
                                                      std::string(geo::ToString(r.status)) + ": " +
                                                      r.message + ")");
  if (r.trajectory.empty() || reference.empty()) return;
  const double s = straightness(*robot, r.trajectory);
  const double gap = (r.trajectory.q - reference.q).cwiseAbs().maxCoeff();
  std::printf("      paper_arm: %d iterations, straightness %.3g, max |q - q_closed_form| %.3g\n",
              r.iterations, s, gap);
  check(s < kStraightness, "paper_arm: the tip moves on the line P1 P2 (straightness < 1e-8)");
  check(gap < 1e-8, "paper_arm: the same joint trajectory as the closed form within 1e-8");
}

}  // namespace

int main() {
  std::printf("geodesic library %s\n", geo::code_version());
  try {
    Eigen::VectorXd q_start, q_goal;
    const geo::Trajectory reference = closed_form_case(q_start, q_goal);
    if (q_start.size() == 3) builtin_case(q_start, q_goal, reference);
  } catch (const std::exception& e) {
    std::printf("FAIL: %s\n", e.what());
    return 1;
  }
  return failures == 0 ? 0 : 1;
}
