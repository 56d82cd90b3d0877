#include "solvers/geodesic_ode.h"

namespace geo {

namespace {
int count(GeodesicOde::Sensitivity s, int n) {
  switch (s) {
    case GeodesicOde::Sensitivity::kNone:
      return 0;
    case GeodesicOde::Sensitivity::kVelocity:
      return n;
    case GeodesicOde::Sensitivity::kState:
      return 2 * n;
  }
  return 0;
}
}  // namespace

GeodesicOde::GeodesicOde(const Metric& metric, Sensitivity sensitivity)
    : metric_(metric),
      data_(metric.make_data()),
      n_(metric.dimension()),
      k_(count(sensitivity, n_)),
      dimension_(2 * n_ * (k_ + 1)),
      unit_dq_(Eigen::MatrixXd::Identity(n_, 2 * n_)),
      unit_dv_(Eigen::MatrixXd::Zero(n_, 2 * n_)),
      a_(n_),
      singular_q_(Eigen::VectorXd::Zero(n_)) {
  unit_dv_.rightCols(n_).setIdentity();
}

void GeodesicOde::initial_state(VecIn q0, VecIn v0, VecOut y) const {
  y.head(n_) = q0;
  y.segment(n_, n_) = v0;
  if (k_ == 0) return;
  Eigen::Map<Eigen::MatrixXd> S(y.data() + 2 * n_, 2 * n_, k_);
  S.setZero();
  if (k_ == n_) {
    S.bottomRows(n_).setIdentity();
  } else {
    S.setIdentity();
  }
}

Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> GeodesicOde::sensitivity_q(
    VecIn y) const {
  return {y.data() + 2 * n_, n_, k_, Eigen::OuterStride<>(2 * n_)};
}

Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> GeodesicOde::sensitivity_v(
    VecIn y) const {
  return {y.data() + 3 * n_, n_, k_, Eigen::OuterStride<>(2 * n_)};
}

int GeodesicOde::fail(double t, VecIn q) {
  if (!singular_) {
    singular_ = true;
    singular_t_ = t;
    singular_q_ = q;
  }
  return -1;
}

int GeodesicOde::rhs(double t, VecIn y, VecOut ydot) {
  const auto q = y.head(n_);
  const auto v = y.segment(n_, n_);
  ydot.head(n_) = v;
  bool ok;
  if (k_ > 0) {
    // δq̇_i = δv_i, for every i at once; δv̇_i from the tangent map.
    Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> dSq(ydot.data() + 2 * n_, n_, k_,
                                                             Eigen::OuterStride<>(2 * n_));
    Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> dSv(ydot.data() + 3 * n_, n_, k_,
                                                             Eigen::OuterStride<>(2 * n_));
    dSq = sensitivity_v(y);
    ok = metric_.acceleration_tangent(q, v, sensitivity_q(y), sensitivity_v(y),
                                      ydot.segment(n_, n_), dSv, *data_);
  } else {
    ok = metric_.acceleration(q, v, ydot.segment(n_, n_), *data_);
  }
  return ok ? 0 : fail(t, q);
}

int GeodesicOde::base_rhs(double t, VecIn x, VecOut xdot) {
  xdot.head(n_) = x.segment(n_, n_);
  return metric_.acceleration(x.head(n_), x.segment(n_, n_), xdot.segment(n_, n_), *data_)
             ? 0
             : fail(t, x.head(n_));
}

int GeodesicOde::base_jacobian(double t, VecIn x, MatOut jac) {
  jac.topLeftCorner(n_, n_).setZero();
  jac.topRightCorner(n_, n_).setIdentity();
  // [∂a/∂q, ∂a/∂v] in one call: the tangents along the unit δq and the unit δv.
  if (!metric_.acceleration_tangent(x.head(n_), x.segment(n_, n_), unit_dq_, unit_dv_, a_,
                                    jac.bottomRows(n_), *data_))
    return fail(t, x.head(n_));
  return 0;
}

}  // namespace geo
