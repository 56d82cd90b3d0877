#include "core/quadrature.h"

namespace geo {

Eigen::VectorXd cumulative_integral(const Eigen::VectorXd& g, double h) {
  const Eigen::Index n = g.size();
  Eigen::VectorXd out = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    double piece;
    if (n < 4) {
      piece = 0.5 * h * (g[i] + g[i + 1]);
    } else if (i == 0) {
      piece = h / 24.0 * (9.0 * g[0] + 19.0 * g[1] - 5.0 * g[2] + g[3]);
    } else if (i + 2 == n) {
      piece = h / 24.0 * (g[i - 2] - 5.0 * g[i - 1] + 19.0 * g[i] + 9.0 * g[i + 1]);
    } else {
      piece = h / 24.0 * (-g[i - 1] + 13.0 * g[i] + 13.0 * g[i + 1] - g[i + 2]);
    }
    out[i + 1] = out[i] + piece;
  }
  return out;
}

}  // namespace geo
