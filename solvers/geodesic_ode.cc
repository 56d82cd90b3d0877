#include "solvers/geodesic_ode.h"

namespace geo {

GeodesicOde::GeodesicOde(const Metric& metric, Sensitivity sensitivity)
    : ShootingFlow(metric, sensitivity),
      unit_dq_(Eigen::MatrixXd::Identity(n_, 2 * n_)),
      unit_dv_(Eigen::MatrixXd::Zero(n_, 2 * n_)),
      a_(n_) {
  unit_dv_.rightCols(n_).setIdentity();
}

int GeodesicOde::rhs(double t, VecIn y, VecOut ydot) {
  if (past_deadline()) return -1;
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
    dSq = sensitivity_w(y);
    ok = metric_.acceleration_tangent(q, v, sensitivity_q(y), sensitivity_w(y),
                                      ydot.segment(n_, n_), dSv, *data_);
  } else {
    ok = metric_.acceleration(q, v, ydot.segment(n_, n_), *data_);
  }
  return ok ? 0 : fail(t, q);
}

int GeodesicOde::base_rhs(double t, VecIn x, VecOut xdot) {
  if (past_deadline()) return -1;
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

void GeodesicOde::unknowns_for_velocity(VecIn /*q*/, VecIn qd, VecOut w) { w = qd; }

double GeodesicOde::invariant(VecIn x) {
  return metric_.speed(x.head(n_), x.segment(n_, n_), *data_);
}

bool GeodesicOde::kinematics(VecIn x, VecIn xdot, VecOut qd, VecOut qdd, VecOut qddd) {
  qd = x.segment(n_, n_);
  qdd = xdot.segment(n_, n_);
  return metric_.acceleration_tangent(x.head(n_), x.segment(n_, n_), x.segment(n_, n_),
                                      xdot.segment(n_, n_), a_, qddd, *data_);
}

}  // namespace geo
