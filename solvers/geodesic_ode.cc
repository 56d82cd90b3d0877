#include "solvers/geodesic_ode.h"

namespace geo {

GeodesicOde::GeodesicOde(const Metric& metric, bool with_sensitivities)
    : metric_(metric),
      n_(metric.dimension()),
      with_sensitivities_(with_sensitivities),
      dimension_(with_sensitivities ? 2 * n_ + 2 * n_ * n_ : 2 * n_) {}

void GeodesicOde::initial_state(VecIn q0, VecIn v0, VecOut y) const {
  y.head(n_) = q0;
  y.segment(n_, n_) = v0;
  if (with_sensitivities_) {
    y.segment(2 * n_, n_ * n_).setZero();
    Eigen::Map<Eigen::MatrixXd>(y.data() + 2 * n_ + n_ * n_, n_, n_).setIdentity();
  }
}

int GeodesicOde::rhs(double t, VecIn y, VecOut ydot) {
  const auto q = y.head(n_);
  const auto v = y.segment(n_, n_);
  ydot.head(n_) = v;
  bool ok;
  if (with_sensitivities_) {
    const int nn = n_ * n_;
    const Eigen::Map<const Eigen::MatrixXd> Sq(y.data() + 2 * n_, n_, n_);
    const Eigen::Map<const Eigen::MatrixXd> Sv(y.data() + 2 * n_ + nn, n_, n_);
    ydot.segment(2 * n_, nn) = y.segment(2 * n_ + nn, nn);
    Eigen::Map<Eigen::MatrixXd> dSv(ydot.data() + 2 * n_ + nn, n_, n_);
    ok = metric_.acceleration_tangent(q, v, Sq, Sv, ydot.segment(n_, n_), dSv);
  } else {
    ok = metric_.acceleration(q, v, ydot.segment(n_, n_));
  }
  if (!ok) {
    if (!singular_) {
      singular_ = true;
      singular_t_ = t;
      singular_q_ = q;
    }
    return -1;
  }
  return 0;
}

}  // namespace geo
