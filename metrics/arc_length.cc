#include "metrics/arc_length.h"

#include <Eigen/Cholesky>

namespace geo {

namespace {

constexpr int bound(int size, int max) { return size == Eigen::Dynamic ? max : size; }

/// The pullback geodesic spray for a task map with m outputs and n joints, at compile-time
/// sizes when known (M = N = 3 for the paper's arm) so that Eigen unrolls the small products.
template <int M, int N>
struct Pullback {
  using VecN = Eigen::Matrix<double, N, 1, 0, bound(N, kMaxDof), 1>;
  using MatN = Eigen::Matrix<double, N, N, 0, bound(N, kMaxDof), bound(N, kMaxDof)>;
  using VecM = Eigen::Matrix<double, M, 1, 0, bound(M, kMaxTask), 1>;
  using MatMN = Eigen::Matrix<double, M, N, 0, bound(M, kMaxTask), bound(N, kMaxDof)>;

  int n;
  MatMN J, J_dot;  // J̇ = Σ_k v_k ∂_k J
  std::array<MatMN, bound(N, kMaxDof)> dJ;
  VecN v, a;
  VecM h;  // J̇ v
  Eigen::LLT<MatN> llt;

  /// Loads the jet and velocity, factors G = JᵀJ and solves G a = −Jᵀ h. False if G is singular.
  bool solve(const TaskJet& jet, VecIn v_in, double singular_rcond) {
    n = static_cast<int>(v_in.size());
    J = jet.J;
    v = v_in;
    J_dot.setZero(J.rows(), n);
    for (int k = 0; k < n; ++k) {
      dJ[k] = jet.dJ[k];
      J_dot += v[k] * dJ[k];
    }
    h.noalias() = J_dot * v;
    llt.compute(J.transpose() * J);
    if (llt.info() != Eigen::Success || !(llt.rcond() >= singular_rcond)) return false;
    a = -llt.solve(J.transpose() * h);
    return true;
  }

  /// δa for one direction (δq, δv), after solve():
  ///   G δa = −δJᵀ (J a + h) − Jᵀ (δJ a + T δq + 2 J̇ δv),  δJ = Σ_k δq_k ∂_k J.
  template <class In, class Out>
  void tangent(const TaskMat& T, const VecM& task_accel, const In& dq, const In& dv, Out&& da) const {
    MatMN dJ_dir = dq[0] * dJ[0];
    for (int k = 1; k < n; ++k) dJ_dir += dq[k] * dJ[k];
    const VecM dh = T * dq + 2.0 * (J_dot * dv);
    VecN rhs = -(dJ_dir.transpose() * task_accel);
    rhs.noalias() -= J.transpose() * (dJ_dir * a + dh);
    da = llt.solve(rhs);
  }
};

template <int M, int N>
bool pullback_acceleration(const TaskMap& task, double rcond, VecIn q, VecIn v, VecOut a) {
  TaskJet jet;
  task.evaluate(q, jet);
  Pullback<M, N> p;
  if (!p.solve(jet, v, rcond)) return false;
  a = p.a;
  return true;
}

template <int M, int N>
bool pullback_tangent(const TaskMap& task, double rcond, VecIn q, VecIn v, MatIn dq, MatIn dv,
                      VecOut a, MatOut da) {
  TaskJet jet;
  task.evaluate(q, jet);
  Pullback<M, N> p;
  if (!p.solve(jet, v, rcond)) return false;
  TaskMat T;
  task.third_derivative_vv(q, v, T);
  using VecM = typename Pullback<M, N>::VecM;
  const VecM task_accel = p.J * p.a + p.h;  // zero when J is square and invertible
  for (Eigen::Index c = 0; c < dq.cols(); ++c) p.tangent(T, task_accel, dq.col(c), dv.col(c), da.col(c));
  a = p.a;
  return true;
}

bool is_3x3(const TaskMap& task) { return task.task_dim() == 3 && task.dof() == 3; }

}  // namespace

std::unique_ptr<Metric> ArcLengthMetric::from_params(Params& params, const RobotModel& robot) {
  auto metric = std::make_unique<ArcLengthMetric>(robot.task_map());
  metric->set_singular_rcond(params.positive("singular_rcond", metric->singular_rcond()));
  return metric;
}

void ArcLengthMetric::tensor(VecIn q, MatOut G) const {
  TaskJet jet;
  task_.evaluate(q, jet);
  G.noalias() = jet.J.transpose() * jet.J;
}

void ArcLengthMetric::tensor_derivatives(VecIn q, MatOut G, MatArray& dG) const {
  TaskJet jet;
  task_.evaluate(q, jet);
  G.noalias() = jet.J.transpose() * jet.J;
  for (int k = 0; k < task_.dof(); ++k) {
    dG[k].noalias() = jet.dJ[k].transpose() * jet.J;
    dG[k] += dG[k].transpose().eval();
  }
}

bool ArcLengthMetric::acceleration(VecIn q, VecIn v, VecOut a) const {
  return is_3x3(task_) ? pullback_acceleration<3, 3>(task_, singular_rcond(), q, v, a)
                       : pullback_acceleration<Eigen::Dynamic, Eigen::Dynamic>(
                             task_, singular_rcond(), q, v, a);
}

bool ArcLengthMetric::acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                                           MatOut da) const {
  return is_3x3(task_) ? pullback_tangent<3, 3>(task_, singular_rcond(), q, v, dq, dv, a, da)
                       : pullback_tangent<Eigen::Dynamic, Eigen::Dynamic>(
                             task_, singular_rcond(), q, v, dq, dv, a, da);
}

}  // namespace geo
