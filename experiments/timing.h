#pragma once

#include <string>

#include <Eigen/Core>

#include "core/params.h"
#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"

namespace geo {

/// A run's time scaling (`"timing"` of a config): the plan q(s), s ∈ [0, 1], executed as
/// q(t / T) over a duration T (docs/theory.md §10). A geodesic keeps its path and its constant
/// speed under this linear scaling; its derivatives scale as q̇ = q'/T, q̈ = q''/T²,
/// q⃛ = q'''/T³. Either T is given (`duration`), or T is the least duration within per-joint
/// limits on |q̇| and |q̈|:
///   T = max( max_j max_s |q'_j| / v_j,  √(max_j max_s |q''_j| / a_j) )
/// over the samples, so the tightest limit is met with equality (at the samples).
struct TimingSpec {
  bool enabled = false;
  double duration = 0.0;             ///< > 0 when given
  Eigen::VectorXd max_velocity;      ///< per joint, +∞ where unlimited
  Eigen::VectorXd max_acceleration;  ///< per joint, +∞ where unlimited
};

/// Reads `timing`: {"duration": T} or {"max_velocity": [n], "max_acceleration": [n]} (either or
/// both; max_velocity defaults to the model's velocity limits). Limits must be positive (+∞ is
/// written as null), durations positive; a ConfigError names the field otherwise, and when no
/// limit is finite.
TimingSpec read_timing(Params& params, const RobotModel& robot);

/// The timed trajectory of a plan.
struct TimedPlan {
  double duration = 0.0;  ///< T (s)
  /// What set T: "duration", "velocity of joint <name>" or "acceleration of joint <name>".
  std::string limiting;
  Eigen::VectorXd time;                 ///< s_i T
  Eigen::MatrixXd qd, qdd, qddd;        ///< per second
  double max_velocity_ratio = 0.0;      ///< max_j,i |q̇_j| / v_j (1 when velocity-limited)
  double max_acceleration_ratio = 0.0;  ///< max_j,i |q̈_j| / a_j
};

/// Scales `plan` (samples on [0, 1]) by `spec`.
TimedPlan time_scale(const TimingSpec& spec, const RobotModel& robot, const Trajectory& plan);

}  // namespace geo
