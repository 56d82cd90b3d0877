#include "metrics/christoffel.h"

#include <Eigen/Cholesky>

namespace geo {

namespace {

/// G, ∂G and the Cholesky factor of G at q; false where G is singular (reciprocal condition
/// number below the metric's threshold).
bool load(const Metric& metric, VecIn q, std::vector<Eigen::MatrixXd>& dG,
          Eigen::LLT<Eigen::MatrixXd>& llt) {
  const int n = metric.dimension();
  Eigen::MatrixXd G(n, n);
  metric.tensor_derivatives(q, G, dG);
  llt.compute(G);
  return llt.info() == Eigen::Success && llt.rcond() >= metric.singular_rcond();
}

}  // namespace

double metric_rcond(const Metric& metric, VecIn q) {
  const int n = metric.dimension();
  Eigen::MatrixXd G(n, n);
  metric.tensor(q, G);
  const Eigen::LLT<Eigen::MatrixXd> llt(G);
  return llt.info() == Eigen::Success ? llt.rcond() : 0.0;
}

void christoffel_first_kind(const std::vector<Eigen::MatrixXd>& dG,
                            std::vector<Eigen::MatrixXd>& gamma) {
  const auto n = static_cast<Eigen::Index>(dG.size());
  gamma.assign(dG.size(), Eigen::MatrixXd(n, n));
  for (Eigen::Index m = 0; m < n; ++m) {
    for (Eigen::Index k = 0; k < n; ++k) {
      for (Eigen::Index j = 0; j < n; ++j) {
        gamma[static_cast<size_t>(m)](k, j) =
            0.5 * (dG[static_cast<size_t>(j)](k, m) + dG[static_cast<size_t>(k)](j, m) -
                   dG[static_cast<size_t>(m)](k, j));
      }
    }
  }
}

bool christoffel_second_kind(const Metric& metric, VecIn q, std::vector<Eigen::MatrixXd>& gamma) {
  const int n = metric.dimension();
  std::vector<Eigen::MatrixXd> dG;
  Eigen::LLT<Eigen::MatrixXd> llt(n);
  if (!load(metric, q, dG, llt)) return false;
  std::vector<Eigen::MatrixXd> first;
  christoffel_first_kind(dG, first);
  gamma.assign(static_cast<size_t>(n), Eigen::MatrixXd(n, n));
  Eigen::VectorXd column(n);
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int m = 0; m < n; ++m) column[m] = first[static_cast<size_t>(m)](k, j);
      column = llt.solve(column);
      for (int i = 0; i < n; ++i) gamma[static_cast<size_t>(i)](k, j) = column[i];
    }
  }
  return true;
}

bool christoffel_acceleration(const Metric& metric, VecIn q, VecIn v, VecOut a) {
  const int n = metric.dimension();
  std::vector<Eigen::MatrixXd> dG;
  Eigen::LLT<Eigen::MatrixXd> llt(n);
  if (!load(metric, q, dG, llt)) return false;
  Eigen::MatrixXd G_dot = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) G_dot += v[k] * dG[static_cast<size_t>(k)];
  Eigen::VectorXd c = G_dot * v;
  for (int m = 0; m < n; ++m) c[m] -= 0.5 * v.dot(dG[static_cast<size_t>(m)] * v);
  a = -llt.solve(c);
  return true;
}

}  // namespace geo
