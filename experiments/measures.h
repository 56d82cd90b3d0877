#pragma once

#include <Eigen/Core>

#include "metrics/metric.h"
#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"

namespace geo {

/// The measures every run reports (docs/theory.md §8), from a sampled trajectory on t ∈ [0, 1].
struct Measures {
  double boundary_error = 0.0;   ///< max |q(1) − q_goal|
  double straightness = 0.0;     ///< max distance of the task path from its end-to-end segment
  double length = 0.0;           ///< ∫ sqrt(q̇ᵀ G q̇) dt
  double energy = 0.0;           ///< ∫ q̇ᵀ G q̇ dt
  double speed_variation = 0.0;  ///< (max − min) / mean of q̇ᵀ G q̇ over the samples
  double max_jerk = 0.0;         ///< max |d³q/dt³| over samples and joints
};

/// Composite Simpson's rule over equally spaced samples (Simpson's 3/8 closes an odd count of
/// intervals; the trapezoid rule is used for a single interval). Exact for cubics.
double integrate_samples(const Eigen::VectorXd& values, double t0, double t1);

/// The positions of `frame` (rows) at each sample of q (rows).
Eigen::MatrixXd task_points(const RobotModel& robot, int frame, const Eigen::MatrixXd& q);

/// Largest distance of the rows of `points` from the segment joining the first and last row.
double straightness(const Eigen::MatrixXd& points);

Measures compute_measures(const Metric& metric, const Trajectory& trajectory,
                          const Eigen::MatrixXd& task, const Eigen::VectorXd& q_goal);

}  // namespace geo
