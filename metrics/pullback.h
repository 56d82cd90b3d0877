// Pieces shared by the closed-form metrics that pull back Euclidean task metrics through the
// closed-form task maps of robots/closed_form.h, G = Σᵢ wᵢ Jᵢᵀ Jᵢ (arc length: one map; kinetic
// energy: one map per point mass). Internal to metrics/.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "core/types.h"
#include "robots/closed_form.h"

namespace geo::pullback {

using closed_form::kMaxDof;
using closed_form::kMaxTask;
using closed_form::TaskJet;

constexpr int bound(int size, int max) { return size == Eigen::Dynamic ? max : size; }

/// Stack types for a task map with M outputs and N joints, at compile-time sizes when known
/// (M = N = 3 for the paper's arm) so that Eigen unrolls the small products.
template <int M, int N>
struct Sizes {
  using VecN = Eigen::Matrix<double, N, 1, 0, bound(N, kMaxDof), 1>;
  using MatN = Eigen::Matrix<double, N, N, 0, bound(N, kMaxDof), bound(N, kMaxDof)>;
  using VecM = Eigen::Matrix<double, M, 1, 0, bound(M, kMaxTask), 1>;
  using MatMN = Eigen::Matrix<double, M, N, 0, bound(M, kMaxTask), bound(N, kMaxDof)>;
  using MatMNArray = std::array<MatMN, bound(N, kMaxDof)>;
  /// Small fixed sizes get the exact 1-norm reciprocal condition number of G from its
  /// closed-form inverse; others Eigen's LLT estimate of the same quantity.
  static constexpr bool kClosedFormRcond = N != Eigen::Dynamic && N <= 4;
};

/// The 1-norm reciprocal condition number of a symmetric G, exact from the closed-form inverse
/// for fixed sizes up to 4, otherwise Eigen's estimate from `llt`, which must then hold G's
/// Cholesky factor (it is not read for the small fixed sizes). Compare it with
/// Metric::singular_rcond() as `!(rcond >= threshold)`, so that a NaN counts as singular.
template <int N, class MatN>
double reciprocal_condition(const MatN& G, const Eigen::LLT<MatN>& llt) {
  if constexpr (Sizes<N, N>::kClosedFormRcond) {
    const auto norm1 = [](const MatN& A) { return A.cwiseAbs().colwise().sum().maxCoeff(); };
    return 1.0 / (norm1(G) * norm1(G.inverse()));
  } else {
    return llt.rcond();
  }
}

/// Loads a task map's derivatives at q contracted with the velocity v: J, ∂_k J (k < n),
/// J̇ = Σ_k v_k ∂_k J and h = J̇ v = Σ_ij ∂²f/∂q_i∂q_j v_i v_j, the task acceleration at q̈ = 0.
template <int M, int N>
struct VelocityJet {
  using S = Sizes<M, N>;
  typename S::MatMN J, J_dot;
  typename S::MatMNArray dJ;
  typename S::VecM h;

  void load(const TaskJet& jet, const typename S::VecN& v) {
    const int n = static_cast<int>(v.size());
    J = jet.J;
    J_dot.setZero(J.rows(), n);
    for (int k = 0; k < n; ++k) {
      dJ[k] = jet.dJ[k];
      J_dot += v[k] * dJ[k];
    }
    h.noalias() = J_dot * v;
  }
};

/// G += w Jᵀ J and, when dG is given, dG[k] += w ∂_k(Jᵀ J) = w ((∂_k J)ᵀ J + Jᵀ ∂_k J), exact
/// from the task map's second derivatives. G and dG[k < n] must be sized n × n.
inline void add_pullback(const TaskJet& jet, double w, int n, MatOut G,
                         std::vector<Eigen::MatrixXd>* dG) {
  G.noalias() += w * (jet.J.transpose() * jet.J);
  if (dG == nullptr) return;
  for (int k = 0; k < n; ++k) {
    const closed_form::Mat term = w * (jet.dJ[k].transpose() * jet.J);
    (*dG)[static_cast<size_t>(k)] += term + term.transpose();
  }
}

}  // namespace geo::pullback
