#include "experiments/paper_split.h"

#include <cmath>
#include <sstream>

#include "core/quadrature.h"
#include "metrics/arc_length.h"
#include "metrics/paper_wheel.h"
#include "robots/differential_drive.h"
#include "robots/paper_mobile_3r.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"

namespace geo {

bool PaperSplit::wheel_angles(double X, double Y, double Phi, Eigen::Vector2d* theta,
                              std::string* error) const {
  const double lateral = X * std::cos(Phi) + Y * std::sin(Phi);
  const double s = 2.0 * (-X * std::sin(Phi) + Y * std::cos(Phi)) / setup_.r;
  std::ostringstream msg;
  if (std::abs(lateral) > 1e-9) {
    msg << "the platform pose (" << X << ", " << Y << ", " << Phi
        << ") has no wheel angles under eq 14, which ties the heading to the position ((X, Y) "
           "along (−sin Φ, cos Φ)): X cos Φ + Y sin Φ = "
        << lateral;
  } else if (!(std::abs(s) > 1e-12)) {
    msg << "the platform pose (" << X << ", " << Y << ", " << Phi
        << ") is at θr + θl = 0, where eq 14 is singular";
  } else {
    const double diff = Phi * setup_.b / setup_.r;
    *theta = Eigen::Vector2d(0.5 * (s + diff), 0.5 * (s - diff));
    return true;
  }
  *error = msg.str();
  return false;
}

namespace {

BvpResult shoot(const Metric& metric, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                const std::vector<double>& t, int steps) {
  ShootingOptions o;
  o.tol = 1e-12;
  Shooting shooting(o, std::make_unique<Rk4>(steps));
  BvpProblem problem;
  problem.metric = &metric;
  problem.q_start = q0;
  problem.q_goal = q1;
  problem.t_samples = t;
  return shooting.solve(problem);
}

}  // namespace

BvpResult PaperSplit::solve(const BvpProblem& problem) {
  const Stopwatch clock;
  BvpResult result;
  const auto finish = [&](SolveStatus status, const std::string& message) {
    result.status = status;
    result.message = message;
    result.solve_time_s = clock.elapsed_s();
    return result;
  };
  std::string error;
  if (!problem.IsValid(&error)) return finish(SolveStatus::kInvalidInput, error);
  if (problem.q_start.size() != 6)
    return finish(SolveStatus::kInvalidInput, "paper_split plans q = (X, Y, Φ, θ1, θ2, θ3)");
  const std::vector<double>& t = problem.t_samples;
  const size_t m = t.size();
  if (m < 4) return finish(SolveStatus::kInvalidInput, "paper_split needs at least 4 samples");
  const double dt = t[1] - t[0];
  for (size_t i = 1; i < m; ++i) {
    if (std::abs(t[i] - t[i - 1] - dt) > 1e-12)
      return finish(SolveStatus::kInvalidInput, "paper_split needs equally spaced samples");
  }
  const Eigen::VectorXd &q0 = problem.q_start, &q1 = problem.q_goal;
  Eigen::Vector2d w0, w1;
  if (!wheel_angles(q0[0], q0[1], q0[2], &w0, &error))
    return finish(SolveStatus::kInvalidInput, "start: " + error);
  if (!wheel_angles(q1[0], q1[1], q1[2], &w1, &error))
    return finish(SolveStatus::kInvalidInput, "goal: " + error);

  // 1. The platform's geodesic on the wheel angles.
  const DifferentialDrive drive({setup_.r, setup_.b});
  std::unique_ptr<Metric> wheel_metric;
  if (setup_.wheel_metric == "paper_wheel") {
    wheel_metric = std::make_unique<PaperWheelMetric>(setup_.r, setup_.b);
  } else {
    wheel_metric = std::make_unique<ArcLengthMetric>(drive, "wheel_arc_length");
  }
  const BvpResult wheels = shoot(*wheel_metric, w0, w1, t, setup_.steps);
  if (wheels.status != SolveStatus::kConverged || wheels.trajectory.empty())
    return finish(wheels.status, "platform (eq 14) geodesic: " + wheels.message);
  // 2. The arm's arc-length geodesic on a fixed platform (eq 19).
  PaperMobile3rParams arm_params;
  arm_params.d = setup_.d;
  arm_params.h = setup_.h;
  arm_params.l2 = setup_.l2;
  arm_params.l3 = setup_.l3;
  const PaperMobile3r arm(arm_params);
  const ArcLengthMetric arm_metric(arm);
  const BvpResult arm_plan = shoot(arm_metric, q0.tail(3), q1.tail(3), t, setup_.steps);
  if (arm_plan.status != SolveStatus::kConverged || arm_plan.trajectory.empty())
    return finish(arm_plan.status, "arm geodesic (eq 19): " + arm_plan.message);

  // 3. The wheel plan driven by the real drive: v = (r/2)(θ̇r + θ̇l), Φ = (r/b)(θr − θl).
  const Trajectory& w = wheels.trajectory;
  const double r = setup_.r, k = setup_.r / setup_.b;
  Trajectory& out = result.trajectory;
  out.t = t;
  for (Eigen::MatrixXd* M : {&out.q, &out.qd, &out.qdd, &out.qddd}) M->resize(m, 6);
  Eigen::VectorXd vx(m), vy(m);
  double planned_slip_integrand_prev = 0.0, planned_slip = 0.0;
  for (size_t i = 0; i < m; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    const double Phi = q0[2] + k * ((w.q(row, 0) - w.q(row, 1)) - (w0[0] - w0[1]));
    const double Phid = k * (w.qd(row, 0) - w.qd(row, 1));
    const double Phidd = k * (w.qdd(row, 0) - w.qdd(row, 1));
    const double Phiddd = k * (w.qddd(row, 0) - w.qddd(row, 1));
    const double v = 0.5 * r * (w.qd(row, 0) + w.qd(row, 1));
    const double vd = 0.5 * r * (w.qdd(row, 0) + w.qdd(row, 1));
    const double vdd = 0.5 * r * (w.qddd(row, 0) + w.qddd(row, 1));
    const double s = std::sin(Phi), c = std::cos(Phi);
    vx[row] = -v * s;
    vy[row] = v * c;
    out.q(row, 2) = Phi;
    out.qd.row(row).head(3) << -v * s, v * c, Phid;
    out.qdd.row(row).head(3) << -vd * s - v * c * Phid, vd * c - v * s * Phid, Phidd;
    out.qddd.row(row).head(3) << -vdd * s - 2.0 * vd * c * Phid + v * s * Phid * Phid -
                                     v * c * Phidd,
        vdd * c - 2.0 * vd * s * Phid - v * c * Phid * Phid - v * s * Phidd, Phiddd;
    out.q.row(row).tail(3) = arm_plan.trajectory.q.row(row);
    out.qd.row(row).tail(3) = arm_plan.trajectory.qd.row(row);
    out.qdd.row(row).tail(3) = arm_plan.trajectory.qdd.row(row);
    out.qddd.row(row).tail(3) = arm_plan.trajectory.qddd.row(row);
    // The eq-14 plan's own sideways speed, −(r/2) s Φ̇ (trapezoid: a diagnostic).
    const double slip_integrand = 0.5 * r * std::abs((w.q(row, 0) + w.q(row, 1)) * Phid);
    if (i > 0) planned_slip += 0.5 * dt * (slip_integrand + planned_slip_integrand_prev);
    planned_slip_integrand_prev = slip_integrand;
  }
  out.q.col(0) = q0[0] + cumulative_integral(vx, dt).array();
  out.q.col(1) = q0[1] + cumulative_integral(vy, dt).array();

  const Eigen::VectorXd end = out.q.bottomRows(1).transpose();
  result.boundary_error = (end - q1).cwiseAbs().maxCoeff();
  result.iterations = wheels.iterations + arm_plan.iterations;
  result.rhs_evaluations = wheels.rhs_evaluations + arm_plan.rhs_evaluations;
  result.initial_velocity = out.qd.row(0).transpose();
  const double end_error = std::hypot(end[0] - q1[0], end[1] - q1[1]);
  result.statistics.paper_split = PaperSplitStatistics{
      .real_end_error = end_error,
      .real_heading_error = std::abs(end[2] - q1[2]),
      .planned_platform_slip = planned_slip,
      .wheel_iterations = wheels.iterations,
      .arm_iterations = arm_plan.iterations,
  };
  std::ostringstream msg;
  msg << "platform (eq 14, " << setup_.wheel_metric << ") and arm (eq 19) planned apart; the wheel "
      << "plan driven through the real kinematics ends " << end_error << " m from the goal";
  const SolveStatus status =
      result.boundary_error > 1e-6 ? SolveStatus::kMissesGoal : SolveStatus::kConverged;
  return finish(status, msg.str());
}

}  // namespace geo
