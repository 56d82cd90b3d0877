#include "experiments/measures.h"

#include <algorithm>
#include <cmath>

namespace geo {

double integrate_samples(const Eigen::VectorXd& f, double t0, double t1) {
  const Eigen::Index intervals = f.size() - 1;
  if (intervals < 1) return 0.0;
  const double h = (t1 - t0) / static_cast<double>(intervals);
  if (intervals == 1) return 0.5 * h * (f[0] + f[1]);
  // Simpson over the first even number of intervals, 3/8 over a trailing three.
  const Eigen::Index simpson = (intervals % 2 == 0) ? intervals : intervals - 3;
  double sum = 0.0;
  for (Eigen::Index i = 0; i + 2 <= simpson; i += 2) sum += f[i] + 4.0 * f[i + 1] + f[i + 2];
  sum *= h / 3.0;
  if (simpson != intervals) {
    const Eigen::Index i = simpson;
    sum += 3.0 * h / 8.0 * (f[i] + 3.0 * f[i + 1] + 3.0 * f[i + 2] + f[i + 3]);
  }
  return sum;
}

Eigen::MatrixXd task_points(const RobotModel& robot, int frame, const Eigen::MatrixXd& q) {
  Eigen::MatrixXd points(q.rows(), robot.position_dim());
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    points.row(i) = robot.frame_position(q.row(i).transpose(), frame).transpose();
  }
  return points;
}

double straightness(const Eigen::MatrixXd& points) {
  const Eigen::VectorXd a = points.row(0).transpose();
  const Eigen::VectorXd b = points.row(points.rows() - 1).transpose();
  const Eigen::VectorXd ab = b - a;
  const double ab2 = ab.squaredNorm();
  double worst = 0.0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::VectorXd ap = points.row(i).transpose() - a;
    const double s = ab2 > 0.0 ? std::clamp(ap.dot(ab) / ab2, 0.0, 1.0) : 0.0;
    worst = std::max(worst, (ap - s * ab).norm());
  }
  return worst;
}

Measures compute_measures(const Metric& metric, const Trajectory& traj, const Eigen::MatrixXd& task,
                          const Eigen::VectorXd& q_goal) {
  Measures m;
  const Eigen::Index samples = traj.q.rows();
  m.boundary_error = (traj.q.row(samples - 1).transpose() - q_goal).cwiseAbs().maxCoeff();
  m.straightness = straightness(task);
  Eigen::VectorXd speed2(samples), speed(samples);
  const auto data = metric.make_data();
  for (Eigen::Index i = 0; i < samples; ++i) {
    speed2[i] = metric.speed(traj.q.row(i).transpose(), traj.qd.row(i).transpose(), *data);
    speed[i] = std::sqrt(std::max(speed2[i], 0.0));
  }
  const double t0 = traj.t.front(), t1 = traj.t.back();
  m.length = integrate_samples(speed, t0, t1);
  m.energy = integrate_samples(speed2, t0, t1);
  const double mean = speed2.mean();
  m.speed_variation = mean > 0.0 ? (speed2.maxCoeff() - speed2.minCoeff()) / mean : 0.0;
  m.max_jerk = traj.qddd.cwiseAbs().maxCoeff();
  return m;
}

}  // namespace geo
