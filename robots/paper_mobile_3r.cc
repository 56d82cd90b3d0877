#include "robots/paper_mobile_3r.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

namespace geo {

namespace {

/// The k-th derivative of cos and sin at an angle with cosine c and sine s.
double dcos(double c, double s, int k) {
  switch (k & 3) {
    case 0:
      return c;
    case 1:
      return -s;
    case 2:
      return -c;
    default:
      return s;
  }
}
double dsin(double c, double s, int k) { return dcos(c, s, k + 3); }

}  // namespace

struct PaperMobile3r::Trig {
  double c1, s1, c2, s2, c23, s23;
  explicit Trig(VecIn q)
      : c1(std::cos(q[0])),
        s1(std::sin(q[0])),
        c2(std::cos(q[1])),
        s2(std::sin(q[1])),
        c23(std::cos(q[1] + q[2])),
        s23(std::sin(q[1] + q[2])) {}
};

PaperMobile3r::PaperMobile3r(const PaperMobile3rParams& params)
    : params_(params),
      world_R_platform_(
          Eigen::AngleAxisd(params.phi, Eigen::Vector3d::UnitZ()).toRotationMatrix()) {}

std::unique_ptr<RobotModel> PaperMobile3r::from_params(Params& params) {
  PaperMobile3rParams p;
  p.d = params.number("d", p.d);
  p.h = params.number("h", p.h);
  p.l2 = params.positive("l2", p.l2);
  p.l3 = params.positive("l3", p.l3);
  p.x = params.number("x", p.x);
  p.y = params.number("y", p.y);
  p.z = params.number("z", p.z);
  p.phi = params.number("phi", p.phi);
  return std::make_unique<PaperMobile3r>(p);
}

Eigen::Vector3d PaperMobile3r::shoulder() const {
  return Eigen::Vector3d(params_.x, params_.y, params_.z) +
         world_R_platform_ * Eigen::Vector3d(-params_.d, 0.0, params_.h);
}

// Every partial derivative of eq (17) has a closed form: with r = l2 c2 + l3 c23 and
// z = l2 s2 + l3 s23, p_x = c1 r, p_y = s1 r, p_z = z, and derivatives of c and s cycle.
Eigen::Vector3d PaperMobile3r::partial(const Trig& t, int a1, int a2, int a3) const {
  const double l2 = params_.l2, l3 = params_.l3;
  const double r = (a3 == 0 ? l2 * dcos(t.c2, t.s2, a2) : 0.0) + l3 * dcos(t.c23, t.s23, a2 + a3);
  const double z = (a3 == 0 ? l2 * dsin(t.c2, t.s2, a2) : 0.0) + l3 * dsin(t.c23, t.s23, a2 + a3);
  const Eigen::Vector3d platform(dcos(t.c1, t.s1, a1) * r, dsin(t.c1, t.s1, a1) * r,
                                 a1 == 0 ? z : 0.0);
  return world_R_platform_ * platform;
}

void PaperMobile3r::evaluate(VecIn q, TaskJet& jet) const {
  const Trig t(q);
  jet.p = shoulder() + partial(t, 0, 0, 0);
  jet.J.resize(3, 3);
  for (int j = 0; j < 3; ++j) {
    int a[3] = {0, 0, 0};
    ++a[j];
    jet.J.col(j) = partial(t, a[0], a[1], a[2]);
  }
  for (int k = 0; k < 3; ++k) {
    jet.dJ[k].resize(3, 3);
    for (int j = 0; j < 3; ++j) {
      int a[3] = {0, 0, 0};
      ++a[k];
      ++a[j];
      jet.dJ[k].col(j) = partial(t, a[0], a[1], a[2]);
    }
  }
}

void PaperMobile3r::third_derivative_vv(VecIn q, VecIn v, TaskMat& T) const {
  const Trig t(q);
  T.setZero(3, 3);
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        int a[3] = {0, 0, 0};
        ++a[k];
        ++a[i];
        ++a[j];
        T.col(k) += (v[i] * v[j]) * partial(t, a[0], a[1], a[2]);
      }
    }
  }
}

std::map<std::string, std::vector<std::string>> PaperMobile3r::ik_branches() const {
  return {{"elbow", {"up", "down"}}};
}

IkResult PaperMobile3r::inverse_kinematics(VecIn position,
                                           const std::map<std::string, std::string>& branch) const {
  IkResult out;
  const double l2 = params_.l2, l3 = params_.l3;
  const Eigen::Vector3d p = position.head<3>();
  const Eigen::Vector3d s = shoulder();
  // Target relative to the shoulder, in the platform frame.
  const Eigen::Vector3d a = world_R_platform_.transpose() * (p - s);
  const double rho = std::hypot(a.x(), a.y());
  const double dist = a.norm();
  std::ostringstream msg;
  msg.precision(6);
  if (dist > l2 + l3 || dist < std::abs(l2 - l3)) {
    msg << "(" << p.x() << ", " << p.y() << ", " << p.z() << ") is " << dist
        << " from the shoulder at (" << s.x() << ", " << s.y() << ", " << s.z() << "), "
        << (dist > l2 + l3 ? "beyond the reach l2 + l3 = " : "inside the inner reach |l2 - l3| = ")
        << (dist > l2 + l3 ? l2 + l3 : std::abs(l2 - l3)) << ": out of reach";
    out.message = msg.str();
    return out;
  }
  if (rho < 1e-12 * (l2 + l3)) {
    msg << "(" << p.x() << ", " << p.y() << ", " << p.z()
        << ") lies on the waist axis, where θ1 is undetermined (a singularity of the metric)";
    out.message = msg.str();
    return out;
  }
  const auto it = branch.find("elbow");
  const bool up = it == branch.end() || it->second == "up";
  const double c3 = std::clamp((dist * dist - l2 * l2 - l3 * l3) / (2.0 * l2 * l3), -1.0, 1.0);
  const double q3 = (up ? 1.0 : -1.0) * std::acos(c3);
  const double q2 = std::atan2(a.z(), rho) - std::atan2(l3 * std::sin(q3), l2 + l3 * c3);
  out.q.resize(3);
  out.q << std::atan2(a.y(), a.x()), q2, q3;
  out.ok = true;
  return out;
}

}  // namespace geo
