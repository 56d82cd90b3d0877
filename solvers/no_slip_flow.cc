#include "solvers/no_slip_flow.h"

#include <algorithm>
#include <cmath>

namespace geo {

NoSlipFlow::NoSlipFlow(const Metric& metric, const DriveBase& drive, Sensitivity sensitivity)
    : ShootingFlow(metric, sensitivity),
      drive_(drive),
      v_(n_),
      a_(n_),
      Fv_(n_),
      tau1_(n_),
      vd1_(n_),
      w_(n_),
      tau_(n_),
      vd_(n_),
      xdot_(2 * n_),
      spare_(n_) {
  const int m = std::max(k_, 2 * n_);
  for (Eigen::MatrixXd* M : {&dq_, &dv_, &dtau_, &dFv_, &P_, &dvd_}) M->resize(n_, m);
  unit_ = Eigen::MatrixXd::Identity(2 * n_, 2 * n_);
}

bool NoSlipFlow::values(VecIn x) {
  const int Phi = drive_.phi;
  const auto q = x.head(n_);
  const auto u = x.segment(n_, n_ - 1);
  const double mu = x[2 * n_ - 1];
  drive_.velocity(q, u, v_);
  drive_.constraint_row(q, a_);
  drive_.curvature_velocity(q, v_, Fv_);  // F v (eq T13)
  tau1_ = mu * Fv_;
  if (!metric_.forced_acceleration(q, v_, tau1_, vd1_, *data_)) return false;
  if (!metric_.solve(q, a_, w_, *data_)) return false;
  const double aw = a_.dot(w_);
  if (!(aw > 0.0) || !std::isfinite(aw)) return false;
  const double adot_v = v_[Phi] * Fv_[Phi];  // ȧ·v
  mudot_ = (a_.dot(vd1_) + adot_v) / aw;
  tau_ = tau1_ - mudot_ * a_;
  vd_ = vd1_ - mudot_ * w_;
  // ẋ = (v, Bᵀ v̇, μ̇).
  xdot_.head(n_) = v_;
  drive_.controls(q, vd_, xdot_.segment(n_, n_ - 1));
  xdot_[2 * n_ - 1] = mudot_;
  return xdot_.allFinite();
}

bool NoSlipFlow::tangent(VecIn x, MatIn dx, MatOut dxdot) {
  const int X = drive_.x, Y = drive_.y, Phi = drive_.phi;
  const auto q = x.head(n_);
  const double mu = x[2 * n_ - 1];
  const double u0 = x[n_];
  const Eigen::Vector2d f = drive_.forward(q[Phi]), l = drive_.lateral(q[Phi]);
  const auto m = dx.cols();
  auto dq = dq_.leftCols(m), dv = dv_.leftCols(m), dtau = dtau_.leftCols(m);
  for (Eigen::Index c = 0; c < m; ++c) {
    const double dPhi = dx(Phi, c), dmu = dx(2 * n_ - 1, c);
    dq.col(c) = dx.col(c).head(n_);
    // δv = B δu + (∂B/∂Φ u) δΦ, ∂B/∂Φ u = −ℓ u₀ in the X, Y rows.
    drive_.velocity(q, dx.col(c).segment(n_, n_ - 1), dv.col(c));
    dv(X, c) -= l.x() * u0 * dPhi;
    dv(Y, c) -= l.y() * u0 * dPhi;
    // δτ without the δμ̇ aᵀ term: δμ F v + μ δ(F v) − μ̇ δa, δa = f δΦ.
    auto dFv = dFv_.col(c);
    drive_.curvature_velocity_tangent(q, v_, dPhi, dv.col(c), dFv);
    dtau.col(c) = dmu * Fv_;
    dtau(X, c) += mu * dFv[X] - mudot_ * f.x() * dPhi;
    dtau(Y, c) += mu * dFv[Y] - mudot_ * f.y() * dPhi;
    dtau(Phi, c) += mu * dFv[Phi];
  }
  auto P = P_.leftCols(m);
  if (!metric_.forced_acceleration_tangent(q, v_, tau_, dq, dv, dtau, spare_, P, *data_))
    return false;
  const double aw = a_.dot(w_);
  const Eigen::Vector2d vdxy(vd_[X], vd_[Y]);
  auto dvd = dvd_.leftCols(m);
  for (Eigen::Index c = 0; c < m; ++c) {
    const double dPhi = dx(Phi, c);
    // δμ̇ from the identity a·v̇ + ȧ·v = 0 (eq T13), differentiated.
    const double d_adot_v = dv(Phi, c) * Fv_[Phi] + v_[Phi] * dFv_(Phi, c);
    const double dmudot = (f.dot(vdxy) * dPhi + a_.dot(P.col(c)) + d_adot_v) / aw;
    dvd.col(c) = P.col(c) - dmudot * w_;
    dxdot.col(c).head(n_) = dv.col(c);
    // δu̇ = Bᵀ δv̇ + (∂B/∂Φ)ᵀ v̇ δΦ, the latter −ℓ·v̇_XY δΦ in row 0.
    drive_.controls(q, dvd.col(c), dxdot.col(c).segment(n_, n_ - 1));
    dxdot(n_, c) -= l.dot(vdxy) * dPhi;
    dxdot(2 * n_ - 1, c) = dmudot;
  }
  return dxdot.allFinite();
}

int NoSlipFlow::rhs(double t, VecIn y, VecOut ydot) {
  if (past_deadline()) return -1;
  const auto x = y.head(2 * n_);
  if (!values(x)) return fail(t, x.head(n_));
  ydot.head(2 * n_) = xdot_;
  if (k_ == 0) return 0;
  const Eigen::Map<const Eigen::MatrixXd> S(y.data() + 2 * n_, 2 * n_, k_);
  Eigen::Map<Eigen::MatrixXd> dS(ydot.data() + 2 * n_, 2 * n_, k_);
  return tangent(x, S, dS) ? 0 : fail(t, x.head(n_));
}

int NoSlipFlow::base_rhs(double t, VecIn x, VecOut xdot) {
  if (past_deadline()) return -1;
  if (!values(x)) return fail(t, x.head(n_));
  xdot = xdot_;
  return 0;
}

int NoSlipFlow::base_jacobian(double t, VecIn x, MatOut jac) {
  if (!values(x) || !tangent(x, unit_, jac)) return fail(t, x.head(n_));
  return 0;
}

void NoSlipFlow::unknowns_for_velocity(VecIn q, VecIn qd, VecOut w) {
  drive_.controls(q, qd, w.head(n_ - 1));
  w[n_ - 1] = 0.0;
}

void NoSlipFlow::velocity(VecIn x, VecOut qd) {
  drive_.velocity(x.head(n_), x.segment(n_, n_ - 1), qd);
}

double NoSlipFlow::invariant(VecIn x) {
  drive_.velocity(x.head(n_), x.segment(n_, n_ - 1), v_);
  return metric_.speed(x.head(n_), v_, *data_);
}

bool NoSlipFlow::kinematics(VecIn x, VecIn xdot, VecOut qd, VecOut qdd, VecOut qddd) {
  if (!values(x)) return false;
  qd = v_;
  qdd = vd_;
  // The jerk: the tangent of v̇ along the flow itself.
  Eigen::Map<const Eigen::MatrixXd> direction(xdot.data(), 2 * n_, 1);
  Eigen::Map<Eigen::MatrixXd> out(xdot_.data(), 2 * n_, 1);  // overwritten, not used
  if (!tangent(x, direction, out)) return false;
  qddd = dvd_.col(0);
  return true;
}

Eigen::VectorXd NoSlipFlow::costate(VecIn x) {
  const auto q = x.head(n_);
  drive_.velocity(q, x.segment(n_, n_ - 1), v_);
  drive_.constraint_row(q, a_);
  Eigen::MatrixXd G(n_, n_);
  metric_.tensor(q, G, *data_);
  return G * v_ + x[2 * n_ - 1] * a_;
}

}  // namespace geo
