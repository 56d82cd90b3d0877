#include "metrics/arc_length.h"

#include <type_traits>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "metrics/inertial.h"
#include "metrics/pullback.h"
#include "robots/paper_mobile_3r.h"

namespace geo {

namespace {

using closed_form::TaskJet;
using closed_form::TaskMap;
using closed_form::TaskMat;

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

/// The pullback spray of a square N × N task map (the paper's arm, N = 3; its wheels, N = 2) at
/// fixed size. With J square, G a = −Jᵀ h is J a = −h, solved with J's closed-form inverse once
/// G's exact 1-norm rcond has passed; the tangent of every direction is then
///   δa = −J⁻¹ (K + T) δq − 2 J⁻¹ J̇ δv,  K = [∂_0 J a, …, ∂_{N−1} J a],
/// the same linear map as Pullback::tangent (δJ a = K δq), formed once for all directions (and
/// applied directly to a single one, the jerk of a sample).
template <int N>
struct SquareFixed {
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  closed_form::FixedJet<N> jet;
  MatN J_dot, J_inv;
  VecN v, a;

  /// Loads J, dJ (and T when `third`) of `task`, a Map: through its fixed_jet() when Map has
  /// one, else copied from evaluate().
  template <class Map>
  void load(const TaskMap& task, VecIn q, bool third) {
    if constexpr (std::is_same_v<Map, TaskMap>) {
      TaskJet dynamic;
      TaskMat T;
      if (third) {
        task.evaluate_with_third(q, v, dynamic, T);
        jet.T = T;
      } else {
        task.evaluate(q, dynamic);
      }
      jet.J = dynamic.J;
      for (int k = 0; k < N; ++k) jet.dJ[k] = dynamic.dJ[k];
    } else {
      static_cast<const Map&>(task).fixed_jet(q, third ? &v : nullptr, jet);
    }
  }

  /// G = JᵀJ is singular when its exact 1-norm reciprocal condition number 1 / (‖G‖₁ ‖G⁻¹‖₁),
  /// the quantity pullback::reciprocal_condition gives, is below singular_rcond; G⁻¹ = J⁻¹ J⁻ᵀ
  /// comes from the inverse of J that the solve needs anyway, not from an inverse of G
  /// (docs/theory.md eq T4, T5). Since ‖G‖₁ <= ‖Jᵀ‖₁ ‖J‖₁ = ‖J‖∞ ‖J‖₁ and likewise for J⁻¹,
  ///   rcond(G) >= 1 / (‖J‖₁ ‖J‖∞ ‖J⁻¹‖₁ ‖J⁻¹‖∞),
  /// so G and G⁻¹ are formed only when that lower bound is below the threshold: the decision is
  /// the exact test's (up to rounding within a few ulps of the threshold itself). J⁻¹ is J's
  /// closed-form inverse (cofactors over det J): at det J = 0 it is infinite or NaN, and so is the
  /// bound and the rcond, 0 or NaN, singular under
  /// `!(rcond >= threshold)`.
  bool solve(double singular_rcond) {
    J_dot = v[0] * jet.dJ[0];
    for (int k = 1; k < N; ++k) J_dot += v[k] * jet.dJ[k];
    const VecN h = J_dot * v;
    J_inv = jet.J.inverse();
    const auto norm1 = [](const MatN& A) { return A.cwiseAbs().colwise().sum().maxCoeff(); };
    const auto norm_inf = [](const MatN& A) { return A.cwiseAbs().rowwise().sum().maxCoeff(); };
    const double bound =
        1.0 / ((norm1(jet.J) * norm_inf(jet.J)) * (norm1(J_inv) * norm_inf(J_inv)));
    if (!(bound >= singular_rcond)) {
      const MatN G = jet.J.transpose() * jet.J;
      const MatN G_inv = J_inv * J_inv.transpose();
      const double rcond = 1.0 / (norm1(G) * norm1(G_inv));
      if (!(rcond >= singular_rcond)) return false;
    }
    a.noalias() = -(J_inv * h);
    return true;
  }

  /// da.col(c) for every column of (dq, dv), after solve() with T loaded.
  void tangent(MatIn dq, MatIn dv, MatOut da) const {
    if (dq.cols() == 1) {  // one direction (the jerk of a sample): applied, not formed
      const VecN dq_c = dq.col(0), dv_c = dv.col(0);
      MatN dJ_dir = dq_c[0] * jet.dJ[0];
      for (int k = 1; k < N; ++k) dJ_dir += dq_c[k] * jet.dJ[k];
      VecN task_rhs = jet.T * dq_c;
      task_rhs.noalias() += dJ_dir * a;
      task_rhs.noalias() += 2.0 * (J_dot * dv_c);
      da.col(0) = -(J_inv * task_rhs);
      return;
    }
    MatN K;
    for (int k = 0; k < N; ++k) K.col(k).noalias() = jet.dJ[k] * a;
    K += jet.T;
    const MatN A_q = -(J_inv * K);
    const MatN A_v = -2.0 * (J_inv * J_dot);
    for (Eigen::Index c = 0; c < dq.cols(); ++c) {
      const VecN dq_c = dq.col(c), dv_c = dv.col(c);
      VecN da_c = A_q * dq_c;
      da_c.noalias() += A_v * dv_c;
      da.col(c) = da_c;
    }
  }
};

template <int N, class Map>
bool square_acceleration(const TaskMap& task, double rcond, VecIn q, VecIn v, VecOut a) {
  SquareFixed<N> p;
  p.v = v;
  p.template load<Map>(task, q, false);
  if (!p.solve(rcond)) return false;
  a = p.a;
  return true;
}

template <int N, class Map>
bool square_tangent(const TaskMap& task, double rcond, VecIn q, VecIn v, MatIn dq, MatIn dv,
                    VecOut a, MatOut da) {
  SquareFixed<N> p;
  p.v = v;
  p.template load<Map>(task, q, true);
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

}  // namespace

ArcLengthMetric::ArcLengthMetric(const TaskMap& task, std::string name)
    : task_(task), name_(std::move(name)) {
  const bool square = task.task_dim() == task.dof();
  if (dynamic_cast<const PaperArmPoint*>(&task) != nullptr) {
    spray_ = &square_acceleration<3, PaperArmPoint>;
    tangent_ = &square_tangent<3, PaperArmPoint>;
  } else if (square && task.dof() == 3) {
    spray_ = &square_acceleration<3, TaskMap>;
    tangent_ = &square_tangent<3, TaskMap>;
  } else if (square && task.dof() == 2) {
    spray_ = &square_acceleration<2, TaskMap>;
    tangent_ = &square_tangent<2, TaskMap>;
  } else {
    spray_ = &pullback_acceleration<Eigen::Dynamic, Eigen::Dynamic>;
    tangent_ = &pullback_tangent<Eigen::Dynamic, Eigen::Dynamic>;
  }
}

std::unique_ptr<Metric> ArcLengthMetric::from_params(Params& params, const RobotModel& robot) {
  if (const auto* closed = dynamic_cast<const closed_form::ClosedFormRobot*>(&robot)) {
    return make(params, closed->task_map(), "arc_length");
  }
  return InertialMetric::arc_length_from_params(params, robot);
}

std::unique_ptr<ArcLengthMetric> ArcLengthMetric::make(Params& params, const TaskMap& task,
                                                       std::string name) {
  auto metric = std::make_unique<ArcLengthMetric>(task, std::move(name));
  metric->set_singular_rcond(params.positive("singular_rcond", metric->singular_rcond()));
  return metric;
}

std::unique_ptr<MetricData> ArcLengthMetric::make_data() const {
  return std::make_unique<MetricData>(dimension());
}

void ArcLengthMetric::compute_tensor(VecIn q, MatOut G, MetricData&) const {
  TaskJet jet;
  task_.evaluate(q, jet);
  G.noalias() = jet.J.transpose() * jet.J;
}

void ArcLengthMetric::compute_tensor_derivatives(VecIn q, MatOut G,
                                                 std::vector<Eigen::MatrixXd>& dG,
                                                 MetricData&) const {
  const int n = task_.dof();
  TaskJet jet;
  task_.evaluate(q, jet);
  G.setZero();
  for (int k = 0; k < n; ++k) dG[static_cast<size_t>(k)].setZero();
  pullback::add_pullback(jet, 1.0, n, G, &dG);
}

bool ArcLengthMetric::compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData&) const {
  return spray_(task_, singular_rcond(), q, v, a);
}

bool ArcLengthMetric::compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                                                   MatOut da, MetricData&) const {
  return tangent_(task_, singular_rcond(), q, v, dq, dv, a, da);
}

}  // namespace geo
