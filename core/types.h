#pragma once

#include <Eigen/Core>

namespace geo {

/// Parameter types: read-only inputs bind any contiguous vector or matrix (a segment of an ODE
/// state, a fixed-size vector) by const reference, as Eigen recommends for Ref<const T>;
/// writable outputs are Refs passed by value.
///
/// There is no compile-time cap on the number of joints: vectors and matrices are dynamically
/// sized, and every hot loop (right-hand sides, RK4 steps, Newton iterations, collocation
/// callbacks) works in a workspace sized once per solver (MetricData, the solvers' own buffers),
/// so it does not touch the heap.
using VecIn = const Eigen::Ref<const Eigen::VectorXd>&;
using VecOut = Eigen::Ref<Eigen::VectorXd>;
using MatIn = const Eigen::Ref<const Eigen::MatrixXd>&;
using MatOut = Eigen::Ref<Eigen::MatrixXd>;

}  // namespace geo
