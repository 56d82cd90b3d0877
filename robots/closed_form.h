// The paper's hand-derived models (its 3R arm, eq 17, and its wheels, eq 14) as closed-form task
// maps with every derivative written out. They are small (at most kMaxDof joints) and are kept
// as independent oracles: the multibody models on Pinocchio must reproduce them, and the
// closed-form pullback and point-mass metrics (metrics/closed_form_metrics.h) that work on them
// reproduce the paper's results exactly. Nothing outside robots/ and metrics/ depends on this
// header.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "robots/robot_model.h"

namespace geo::closed_form {

/// Largest number of joints of a closed-form model (the paper's arm has 3, its wheels 2).
/// Their jets live on the stack at this bound.
inline constexpr int kMaxDof = 3;
/// Largest task-space dimension of a closed-form map (a position).
inline constexpr int kMaxTask = 3;

using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;
using TaskVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTask, 1>;
using TaskMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTask, kMaxDof>;
/// One matrix per joint coordinate, e.g. dJ[k] = ∂J/∂q_k.
using TaskMatArray = std::array<TaskMat, kMaxDof>;

/// Derivatives of a task map f: Rⁿ → Rᵐ (end-effector position, platform position) at q.
struct TaskJet {
  TaskVec p;        ///< f(q)
  TaskMat J;        ///< ∂f/∂q, m × n
  TaskMatArray dJ;  ///< dJ[k] = ∂J/∂q_k; column j of dJ[k] is ∂²f/∂q_k∂q_j = column k of dJ[j]
};

/// A smooth map from joint coordinates to a task space, with exact derivatives up to the third.
class TaskMap {
 public:
  virtual ~TaskMap() = default;
  virtual int dof() const = 0;
  virtual int task_dim() const = 0;
  /// f, J and ∂J/∂q at q.
  virtual void evaluate(VecIn q, TaskJet& jet) const = 0;
  /// Third derivative contracted twice with v: column k of T is ∂_k Σ_ij (∂²f/∂q_i∂q_j) v_i v_j.
  /// The variational equations of pullback geodesics need it.
  virtual void third_derivative_vv(VecIn q, VecIn v, TaskMat& T) const = 0;
  /// evaluate() and third_derivative_vv() together; models override it to share work.
  virtual void evaluate_with_third(VecIn q, VecIn v, TaskJet& jet, TaskMat& T) const {
    evaluate(q, jet);
    third_derivative_vv(q, v, T);
  }
};

/// The derivatives of a square N × N closed-form map at fixed size: J, dJ[k] as in TaskJet and
/// T(v) as in TaskMap::third_derivative_vv(). The fixed-size pullback kernels
/// (metrics/arc_length.cc) are template instances on the map's type; a map with a non-virtual
/// `fixed_jet(q, v, jet)` (v null: no T) is read through it, any other through evaluate().
template <int N>
struct FixedJet {
  Eigen::Matrix<double, N, N> J, T;
  std::array<Eigen::Matrix<double, N, N>, N> dJ;
};

/// A point mass of a model (the paper's assumption e): the map from q to its position.
struct PointMass {
  const TaskMap* map;
  std::string name;
};

/// A closed-form model: one task map (the tip, frame 0) and, optionally, point masses for the
/// kinetic-energy metric. RobotModel's kinematics come from the task map; there are no frame
/// orientations.
class ClosedFormRobot : public RobotModel {
 public:
  virtual const TaskMap& task_map() const = 0;
  /// The model's point masses, for the kinetic-energy metric Σ mᵢ JᵢᵀJᵢ; empty when it has none.
  virtual std::vector<PointMass> point_masses() const { return {}; }

  int position_dim() const override { return task_map().task_dim(); }
  /// The tip is the only frame.
  Eigen::VectorXd frame_position(VecIn q, int frame) const override;
  Eigen::MatrixXd frame_jacobian(VecIn q, int frame) const override;
};

}  // namespace geo::closed_form
