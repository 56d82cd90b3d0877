#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/registry.h"
#include "core/types.h"

namespace geo {

/// Derivatives of a task map f: Rⁿ → Rᵐ (end-effector position, platform position) at q.
struct TaskJet {
  TaskVec p;        ///< f(q)
  TaskMat J;        ///< ∂f/∂q, m × n
  TaskMatArray dJ;  ///< dJ[k] = ∂J/∂q_k; column j of dJ[k] is ∂²f/∂q_k∂q_j = column k of dJ[j]
};

/// The derivatives of a square 3 × 3 task map at fixed size, for the pullback kernels: J, dJ[k]
/// as in TaskJet and, when asked for, T as in TaskMap::third_derivative_vv().
struct TaskJet3 {
  Eigen::Matrix3d J, T;
  std::array<Eigen::Matrix3d, 3> dJ;
};

/// A smooth map from joint coordinates to a task space. Pullback metrics (G = JᵀJ) are built
/// from it, and the measures use it for straightness. Implementations give exact derivatives.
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
  /// For dof() == task_dim() == 3: J, dJ and, if `v` is not null, T(v) at fixed size. The
  /// default copies them from evaluate() and third_derivative_vv(); models override it to skip
  /// the dynamic-size jet.
  virtual void evaluate_3x3(VecIn q, const Eigen::Vector3d* v, TaskJet3& jet) const {
    TaskJet dynamic;
    evaluate(q, dynamic);
    jet.J = dynamic.J;
    for (int k = 0; k < 3; ++k) jet.dJ[k] = dynamic.dJ[k];
    if (v != nullptr) {
      TaskMat T;
      third_derivative_vv(q, *v, T);
      jet.T = T;
    }
  }
};

/// Outcome of inverse kinematics; `message` explains a failure (e.g. distance and reach).
struct IkResult {
  bool ok = false;
  Vec q;
  std::string message;
};

/// A kinematic model: its joint space and the task map its metrics pull back.
class RobotModel {
 public:
  virtual ~RobotModel() = default;
  virtual std::string_view name() const = 0;
  virtual int dof() const = 0;
  /// The task point reported in results and used by pullback metrics (end effector here).
  virtual const TaskMap& task_map() const = 0;
  /// Names of the IK branch selectors a position target may carry, with their allowed values
  /// (`{"elbow": {"up", "down"}}`); the first value is the default.
  virtual std::map<std::string, std::vector<std::string>> ik_branches() const = 0;
  /// Joint coordinates putting the task point at `position` on the selected branch.
  virtual IkResult inverse_kinematics(VecIn position,
                                      const std::map<std::string, std::string>& branch) const = 0;
  /// The coordinates of the same pose as q nearest to `reference`: revolute angles moved by
  /// multiples of 2π. IK goals go through it, so that a plan between two IK solutions does not
  /// sweep a joint the long way round. The default changes nothing.
  virtual Vec nearest_equivalent(VecIn q, VecIn /*reference*/) const { return q; }

  /// Joint limits (lower, upper), or empty vectors when the model has none.
  virtual std::pair<Eigen::VectorXd, Eigen::VectorXd> joint_limits() const { return {}; }

  /// Point masses of the model (paper assumption e): mass_point(i) is the map from q to the
  /// position of point i. The kinetic-energy metric is Σ mᵢ Jᵢᵀ Jᵢ over them.
  virtual int mass_point_count() const { return 0; }
  virtual const TaskMap& mass_point(int i) const;

  /// Model-specific figures about a planned trajectory (q and q̇ at equally spaced t on
  /// [0, 1]), by name, for the result's `measures` (e.g. where the real nonholonomic platform
  /// ends up). The default reports nothing.
  virtual std::map<std::string, double> trajectory_report(const Eigen::MatrixXd& /*q*/,
                                                          const Eigen::MatrixXd& /*qd*/) const {
    return {};
  }
};

using RobotRegistry = Registry<RobotModel, Params&>;
/// Every robot model, by name.
const RobotRegistry& robot_registry();

}  // namespace geo
