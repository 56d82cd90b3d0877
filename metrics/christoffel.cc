#include "metrics/christoffel.h"

#include <Eigen/Cholesky>

namespace geo {

namespace {

/// G, ∂G and the Cholesky factor of G at q; false where G is singular (reciprocal condition
/// number below the metric's threshold).
bool load(const Metric& metric, VecIn q, MatArray& dG, Eigen::LLT<Mat>& llt) {
  const int n = metric.dimension();
  Mat G(n, n);
  metric.tensor_derivatives(q, G, dG);
  llt.compute(G);
  return llt.info() == Eigen::Success && llt.rcond() >= metric.singular_rcond();
}

}  // namespace

double metric_rcond(const Metric& metric, VecIn q) {
  const int n = metric.dimension();
  Mat G(n, n);
  metric.tensor(q, G);
  const Eigen::LLT<Mat> llt(G);
  return llt.info() == Eigen::Success ? llt.rcond() : 0.0;
}

void christoffel_first_kind(int n, const MatArray& dG, MatArray& gamma) {
  for (int m = 0; m < n; ++m) {
    gamma[m].resize(n, n);
    for (int k = 0; k < n; ++k) {
      for (int j = 0; j < n; ++j) {
        gamma[m](k, j) = 0.5 * (dG[j](k, m) + dG[k](j, m) - dG[m](k, j));
      }
    }
  }
}

bool christoffel_second_kind(const Metric& metric, VecIn q, MatArray& gamma) {
  const int n = metric.dimension();
  MatArray dG;
  Eigen::LLT<Mat> llt(n);
  if (!load(metric, q, dG, llt)) return false;
  MatArray first;
  christoffel_first_kind(n, dG, first);
  for (int i = 0; i < n; ++i) gamma[i].resize(n, n);
  Vec column(n);
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int m = 0; m < n; ++m) column[m] = first[m](k, j);
      column = llt.solve(column);
      for (int i = 0; i < n; ++i) gamma[i](k, j) = column[i];
    }
  }
  return true;
}

bool christoffel_acceleration(const Metric& metric, VecIn q, VecIn v, VecOut a) {
  const int n = metric.dimension();
  MatArray dG;
  Eigen::LLT<Mat> llt(n);
  if (!load(metric, q, dG, llt)) return false;
  Mat G_dot = Mat::Zero(n, n);
  for (int k = 0; k < n; ++k) G_dot += v[k] * dG[k];
  Vec c = G_dot * v;
  for (int m = 0; m < n; ++m) c[m] -= 0.5 * v.dot(dG[m] * v);
  a = -llt.solve(c);
  return true;
}

}  // namespace geo
