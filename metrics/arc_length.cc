#include "metrics/arc_length.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "metrics/pullback.h"

namespace geo {

namespace {

/// The pullback geodesic spray for a task map with m outputs and n joints (pullback::Sizes).
/// When J is square, G a = −Jᵀ h is equivalent to J a = −h, which is solved directly: its
/// condition number is that of J, not of JᵀJ, the square of it.
template <int M, int N>
struct Pullback {
  using S = pullback::Sizes<M, N>;
  using VecN = typename S::VecN;
  using MatN = typename S::MatN;
  using VecM = typename S::VecM;
  using MatMN = typename S::MatMN;

  int n = 0;
  bool square = false;
  pullback::VelocityJet<M, N> jet_v;  // J, ∂J, J̇ = Σ_k v_k ∂_k J and h = J̇ v
  VecN a;
  VecM task_accel;  // J a + h: zero when J is square, kept otherwise
  Eigen::LLT<MatN> llt;
  Eigen::PartialPivLU<MatN> lu;

  /// Loads the jet and velocity, tests G = JᵀJ for singularity and solves G a = −Jᵀ h.
  /// False if G is singular.
  bool solve(const TaskJet& jet, VecIn v_in, double singular_rcond) {
    n = static_cast<int>(v_in.size());
    const VecN v = v_in;
    jet_v.load(jet, v);
    const MatMN& J = jet_v.J;
    square = J.rows() == J.cols();
    const MatN G = J.transpose() * J;
    if (!square || !S::kClosedFormRcond) {
      llt.compute(G);
      if (llt.info() != Eigen::Success) return false;
    }
    const double rcond = pullback::reciprocal_condition<N>(G, llt);
    if (!(rcond >= singular_rcond)) return false;
    if (square) {
      lu.compute(J);
      a = -lu.solve(jet_v.h);
      task_accel.setZero(J.rows());
    } else {
      a = -llt.solve(J.transpose() * jet_v.h);
      task_accel.noalias() = J * a + jet_v.h;
    }
    return true;
  }

  /// δa for one direction (δq, δv), after solve(): differentiating G a = −Jᵀ h,
  ///   G δa = −δJᵀ (J a + h) − Jᵀ (δJ a + T δq + 2 J̇ δv),  δJ = Σ_k δq_k ∂_k J,
  /// which for square J is J δa = −(δJ a + T δq + 2 J̇ δv).
  void tangent(const MatMN& T, const VecN& dq, const VecN& dv, VecN& da) const {
    const MatMN& J = jet_v.J;
    MatMN dJ_dir = dq[0] * jet_v.dJ[0];
    for (int k = 1; k < n; ++k) dJ_dir += dq[k] * jet_v.dJ[k];
    VecM task_rhs = T * dq;
    task_rhs.noalias() += 2.0 * (jet_v.J_dot * dv);
    task_rhs.noalias() += dJ_dir * a;
    if (square) {
      da = -lu.solve(task_rhs);
    } else {
      VecN rhs = -(dJ_dir.transpose() * task_accel);
      rhs.noalias() -= J.transpose() * task_rhs;
      da = llt.solve(rhs);
    }
  }
};

/// The pullback spray of a square 3 × 3 task map (the paper's arm) at fixed size, from the task
/// map's fixed-size jet. With J square, G a = −Jᵀ h is J a = −h, solved with J's closed-form
/// inverse once G's exact 1-norm rcond has passed; the tangent of every direction is then
///   δa = −J⁻¹ (K + T) δq − 2 J⁻¹ J̇ δv,  K = [∂_0 J a, ∂_1 J a, ∂_2 J a],
/// the same linear map as Pullback::tangent (δJ a = K δq), formed once for all directions.
struct Square3 {
  TaskJet3 jet;
  Eigen::Matrix3d J_dot, J_inv;
  Eigen::Vector3d v, a;

  bool solve(double singular_rcond) {
    J_dot = v[0] * jet.dJ[0] + v[1] * jet.dJ[1] + v[2] * jet.dJ[2];
    const Eigen::Vector3d h = J_dot * v;
    const Eigen::Matrix3d G = jet.J.transpose() * jet.J;
    const auto norm1 = [](const Eigen::Matrix3d& A) {
      return A.cwiseAbs().colwise().sum().maxCoeff();
    };
    // As pullback::reciprocal_condition; a NaN counts as singular.
    const double rcond = 1.0 / (norm1(G) * norm1(G.inverse()));
    if (!(rcond >= singular_rcond)) return false;
    J_inv = jet.J.inverse();
    a.noalias() = -(J_inv * h);
    return true;
  }

  /// da.col(c) for every column of (dq, dv), after solve() with jet.T loaded.
  void tangent(MatIn dq, MatIn dv, MatOut da) const {
    Eigen::Matrix3d K;
    for (int k = 0; k < 3; ++k) K.col(k).noalias() = jet.dJ[k] * a;
    K += jet.T;
    const Eigen::Matrix3d A_q = -(J_inv * K);
    const Eigen::Matrix3d A_v = -2.0 * (J_inv * J_dot);
    for (Eigen::Index c = 0; c < dq.cols(); ++c) {
      const Eigen::Vector3d dq_c = dq.col(c), dv_c = dv.col(c);
      Eigen::Vector3d da_c = A_q * dq_c;
      da_c.noalias() += A_v * dv_c;
      da.col(c) = da_c;
    }
  }
};

bool square3_acceleration(const TaskMap& task, double rcond, VecIn q, VecIn v, VecOut a) {
  Square3 p;
  p.v = v;
  task.evaluate_3x3(q, nullptr, p.jet);
  if (!p.solve(rcond)) return false;
  a = p.a;
  return true;
}

bool square3_tangent(const TaskMap& task, double rcond, VecIn q, VecIn v, MatIn dq, MatIn dv,
                     VecOut a, MatOut da) {
  Square3 p;
  p.v = v;
  task.evaluate_3x3(q, &p.v, p.jet);
  if (!p.solve(rcond)) return false;
  p.tangent(dq, dv, da);
  a = p.a;
  return true;
}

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
  TaskMat T_dynamic;
  task.evaluate_with_third(q, v, jet, T_dynamic);
  Pullback<M, N> p;
  if (!p.solve(jet, v, rcond)) return false;
  using P = Pullback<M, N>;
  const typename P::MatMN T = T_dynamic;
  typename P::VecN dq_c, dv_c, da_c;
  for (Eigen::Index c = 0; c < dq.cols(); ++c) {
    dq_c = dq.col(c);
    dv_c = dv.col(c);
    p.tangent(T, dq_c, dv_c, da_c);
    da.col(c) = da_c;
  }
  a = p.a;
  return true;
}

bool is_3x3(const TaskMap& task) { return task.task_dim() == 3 && task.dof() == 3; }

}  // namespace

std::unique_ptr<Metric> ArcLengthMetric::from_params(Params& params, const RobotModel& robot) {
  return make(params, robot.task_map(), "arc_length");
}

std::unique_ptr<ArcLengthMetric> ArcLengthMetric::make(Params& params, const TaskMap& task,
                                                       std::string name) {
  auto metric = std::make_unique<ArcLengthMetric>(task, std::move(name));
  metric->set_singular_rcond(params.positive("singular_rcond", metric->singular_rcond()));
  return metric;
}

void ArcLengthMetric::tensor(VecIn q, MatOut G) const {
  TaskJet jet;
  task_.evaluate(q, jet);
  G.noalias() = jet.J.transpose() * jet.J;
}

void ArcLengthMetric::tensor_derivatives(VecIn q, MatOut G, MatArray& dG) const {
  const int n = task_.dof();
  TaskJet jet;
  task_.evaluate(q, jet);
  G.setZero();
  for (int k = 0; k < n; ++k) dG[k].setZero(n, n);
  pullback::add_pullback(jet, 1.0, n, G, &dG);
}

bool ArcLengthMetric::acceleration(VecIn q, VecIn v, VecOut a) const {
  return is_3x3(task_) ? square3_acceleration(task_, singular_rcond(), q, v, a)
                       : pullback_acceleration<Eigen::Dynamic, Eigen::Dynamic>(
                             task_, singular_rcond(), q, v, a);
}

bool ArcLengthMetric::acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                                           MatOut da) const {
  return is_3x3(task_) ? square3_tangent(task_, singular_rcond(), q, v, dq, dv, a, da)
                       : pullback_tangent<Eigen::Dynamic, Eigen::Dynamic>(task_, singular_rcond(),
                                                                          q, v, dq, dv, a, da);
}

}  // namespace geo
