#include "robots/drive_base.h"

#include <cmath>

namespace geo {

Eigen::Vector2d DriveBase::forward(double Phi) const {
  const double psi = Phi + heading_offset;
  return {std::cos(psi), std::sin(psi)};
}

Eigen::Vector2d DriveBase::lateral(double Phi) const {
  const double psi = Phi + heading_offset;
  return {std::sin(psi), -std::cos(psi)};
}

double DriveBase::lateral_speed(VecIn q, VecIn qd) const {
  return lateral(q[phi]).dot(Eigen::Vector2d(qd[x], qd[y]));
}

double DriveBase::forward_speed(VecIn q, VecIn qd) const {
  return forward(q[phi]).dot(Eigen::Vector2d(qd[x], qd[y]));
}

void DriveBase::constraint_row(VecIn q, VecOut a) const {
  const Eigen::Vector2d l = lateral(q[phi]);
  a.setZero();
  a[x] = l.x();
  a[y] = l.y();
}

int DriveBase::control_index(int i) const { return 1 + i - (i > x ? 1 : 0) - (i > y ? 1 : 0); }

void DriveBase::velocity(VecIn q, VecIn u, VecOut qd) const {
  const Eigen::Vector2d f = forward(q[phi]);
  for (int i = 0; i < qd.size(); ++i) {
    if (i != x && i != y) qd[i] = u[control_index(i)];
  }
  qd[x] = f.x() * u[0];
  qd[y] = f.y() * u[0];
}

void DriveBase::controls(VecIn q, VecIn qd, VecOut u) const {
  for (int i = 0; i < qd.size(); ++i) {
    if (i != x && i != y) u[control_index(i)] = qd[i];
  }
  u[0] = forward_speed(q, qd);
}

void DriveBase::allowed_velocities(VecIn q, MatOut B) const {
  const Eigen::Vector2d f = forward(q[phi]);
  B.setZero();
  B(x, 0) = f.x();
  B(y, 0) = f.y();
  for (int i = 0; i < B.rows(); ++i) {
    if (i != x && i != y) B(i, control_index(i)) = 1.0;
  }
}

void DriveBase::curvature_velocity(VecIn q, VecIn v, VecOut Fv) const {
  const Eigen::Vector2d f = forward(q[phi]);
  Fv.setZero();
  Fv[x] = -f.x() * v[phi];
  Fv[y] = -f.y() * v[phi];
  Fv[phi] = f.dot(Eigen::Vector2d(v[x], v[y]));
}

void DriveBase::curvature_velocity_tangent(VecIn q, VecIn v, double dPhi, VecIn dv,
                                           VecOut dFv) const {
  const Eigen::Vector2d f = forward(q[phi]), l = lateral(q[phi]);
  dFv.setZero();
  dFv[x] = l.x() * dPhi * v[phi] - f.x() * dv[phi];
  dFv[y] = l.y() * dPhi * v[phi] - f.y() * dv[phi];
  dFv[phi] = -l.dot(Eigen::Vector2d(v[x], v[y])) * dPhi + f.dot(Eigen::Vector2d(dv[x], dv[y]));
}

Eigen::Vector2d DriveBase::wheel_rates(double forward_speed, double turn_rate) const {
  const double sum = 2.0 * forward_speed / wheel_radius;  // ω_r + ω_l
  const double diff = track * turn_rate / wheel_radius;   // ω_r − ω_l
  return {0.5 * (sum + diff), 0.5 * (sum - diff)};
}

}  // namespace geo
