#pragma once

#include <array>

#include <Eigen/Core>

namespace geo {

/// Largest number of joints a model may have. Vectors and matrices below are dynamically sized
/// up to this bound but live on the stack, so the right-hand sides, RK4 steps and Newton
/// iterations built from them never touch the heap.
inline constexpr int kMaxDof = 12;
/// Largest task-space dimension (a pose: 3 position + 3 orientation).
inline constexpr int kMaxTask = 6;

using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;
using TaskVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTask, 1>;
using TaskMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTask, kMaxDof>;
/// One matrix per joint coordinate, e.g. dG[k] = ∂G/∂q_k.
using MatArray = std::array<Mat, kMaxDof>;
using TaskMatArray = std::array<TaskMat, kMaxDof>;

/// Parameter types: read-only inputs bind any contiguous vector or matrix (a segment of an ODE
/// state, a fixed-size vector) by const reference, as Eigen recommends for Ref<const T>;
/// writable outputs are Refs passed by value.
using VecIn = const Eigen::Ref<const Eigen::VectorXd>&;
using VecOut = Eigen::Ref<Eigen::VectorXd>;
using MatIn = const Eigen::Ref<const Eigen::MatrixXd>&;
using MatOut = Eigen::Ref<Eigen::MatrixXd>;

}  // namespace geo
