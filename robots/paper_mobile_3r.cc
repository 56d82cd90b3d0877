#include "robots/paper_mobile_3r.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include <Eigen/Geometry>

namespace geo {

struct PaperArmPoint::Trig {
  // Derivative cycles: d^k cos(x) = C[k & 3] with C = (c, −s, −c, s), d^k sin(x) = C[(k + 3) & 3].
  double C1[4] = {}, C2[4] = {}, C23[4] = {};
  explicit Trig(VecIn q) {
    cycle(q[0], C1);
    cycle(q[1], C2);
    cycle(q[1] + q[2], C23);
  }
  static void cycle(double angle, double* C) {
    const double c = std::cos(angle), s = std::sin(angle);
    C[0] = c, C[1] = -s, C[2] = -c, C[3] = s;
  }
};

PaperArmPoint::PaperArmPoint(const PaperMobile3rParams& params, double l2, double l3)
    : l2_(l2),
      l3_(l3),
      world_R_platform_(Eigen::AngleAxisd(params.phi, Eigen::Vector3d::UnitZ()).toRotationMatrix()),
      shoulder_(Eigen::Vector3d(params.x, params.y, params.z) +
                world_R_platform_ * Eigen::Vector3d(-params.d, 0.0, params.h)),
      rotated_(params.phi != 0.0) {}

PaperMobile3r::PaperMobile3r(const PaperMobile3rParams& params)
    : params_(params),
      link1_end_(params, 0.0, 0.0),
      elbow_(params, params.l2, 0.0),
      end_effector_(params, params.l2, params.l3) {
  for (int i = 0; i < 3; ++i) {
    JointInfo joint{"theta" + std::to_string(i + 1)};
    if (params.lower.size() == 3) {
      joint.lower = params.lower[i];
      joint.upper = params.upper[i];
    }
    joints_.push_back(joint);
  }
}

std::vector<closed_form::PointMass> PaperMobile3r::point_masses() const {
  return {{&link1_end_, "link1_end"}, {&elbow_, "elbow"}, {&end_effector_, "end_effector"}};
}

std::unique_ptr<RobotModel> PaperMobile3r::from_params(Params& params,
                                                       const std::string& /*base_dir*/) {
  PaperMobile3rParams p;
  p.d = params.number("d", p.d);
  p.h = params.number("h", p.h);
  p.l2 = params.positive("l2", p.l2);
  p.l3 = params.positive("l3", p.l3);
  p.x = params.number("x", p.x);
  p.y = params.number("y", p.y);
  p.z = params.number("z", p.z);
  p.phi = params.number("phi", p.phi);
  if (params.has("lower") || params.has("upper")) {
    p.lower = params.vector("lower", 3);
    p.upper = params.vector("upper", 3);
    for (int i = 0; i < 3; ++i)
      if (!(p.lower[i] < p.upper[i]))
        throw ConfigError(params.field("upper"), "expected upper[" + std::to_string(i) +
                                                     "] > lower[" + std::to_string(i) + "], got " +
                                                     std::to_string(p.upper[i]) +
                                                     " <= " + std::to_string(p.lower[i]));
  }
  return std::make_unique<PaperMobile3r>(p);
}

// Every partial derivative of eq (17) has a closed form: with r = l2 c2 + l3 c23 and
// z = l2 s2 + l3 s23, p_x = c1 r, p_y = s1 r, p_z = z (platform frame), and the derivatives of
// cos and sin cycle with period 4.
Eigen::Vector3d PaperArmPoint::partial(const Trig& t, int a1, int a2, int a3) const {
  const double l2 = l2_, l3 = l3_;
  const int k23 = a2 + a3;
  const double r = (a3 == 0 ? l2 * t.C2[a2 & 3] : 0.0) + l3 * t.C23[k23 & 3];
  const double z = (a3 == 0 ? l2 * t.C2[(a2 + 3) & 3] : 0.0) + l3 * t.C23[(k23 + 3) & 3];
  return Eigen::Vector3d(t.C1[a1 & 3] * r, t.C1[(a1 + 3) & 3] * r, a1 == 0 ? z : 0.0);
}

void PaperArmPoint::to_world(TaskMat& M) const {
  if (rotated_) M = world_R_platform_ * M;
}

void PaperArmPoint::evaluate(VecIn q, TaskJet& jet) const { fill_jet(Trig(q), jet); }

Eigen::Vector3d PaperArmPoint::position(VecIn q) const {
  return shoulder_ + world_R_platform_ * partial(Trig(q), 0, 0, 0);
}

void PaperArmPoint::third_derivative_vv(VecIn q, VecIn v, TaskMat& T) const {
  fill_third(Trig(q), v, T);
}

void PaperArmPoint::evaluate_with_third(VecIn q, VecIn v, TaskJet& jet, TaskMat& T) const {
  const Trig t(q);
  fill_jet(t, jet);
  fill_third(t, v, T);
}

void PaperArmPoint::platform_jet(const Trig& t, Eigen::Matrix3d& J,
                                 std::array<Eigen::Matrix3d, 3>& dJ) const {
  J.col(0) = partial(t, 1, 0, 0);
  J.col(1) = partial(t, 0, 1, 0);
  J.col(2) = partial(t, 0, 0, 1);
  // The six distinct second partials, ∂²f/∂q_k∂q_j = column j of dJ[k].
  const Eigen::Vector3d f11 = partial(t, 2, 0, 0), f12 = partial(t, 1, 1, 0),
                        f13 = partial(t, 1, 0, 1), f22 = partial(t, 0, 2, 0),
                        f23 = partial(t, 0, 1, 1), f33 = partial(t, 0, 0, 2);
  dJ[0] << f11, f12, f13;
  dJ[1] << f12, f22, f23;
  dJ[2] << f13, f23, f33;
}

void PaperArmPoint::fill_jet(const Trig& t, TaskJet& jet) const {
  jet.p = shoulder_ + world_R_platform_ * partial(t, 0, 0, 0);
  Eigen::Matrix3d J;
  std::array<Eigen::Matrix3d, 3> dJ;
  platform_jet(t, J, dJ);
  jet.J = J;
  to_world(jet.J);
  for (int k = 0; k < 3; ++k) {
    jet.dJ[k] = dJ[k];
    to_world(jet.dJ[k]);
  }
}

Eigen::Matrix3d PaperArmPoint::platform_third(const Trig& t, double v0, double v1,
                                              double v2) const {
  // The ten distinct third partials D[a1][a2] = ∂^a1_θ1 ∂^a2_θ2 ∂^(3−a1−a2)_θ3 f, and
  // T(:, k) = Σ_ij v_i v_j ∂_k ∂_i ∂_j f.
  Eigen::Vector3d D[4][4];
  for (int a1 = 0; a1 <= 3; ++a1) {
    for (int a2 = 0; a1 + a2 <= 3; ++a2) D[a1][a2] = partial(t, a1, a2, 3 - a1 - a2);
  }
  const double w00 = v0 * v0, w11 = v1 * v1, w22 = v2 * v2;
  const double w01 = 2.0 * v0 * v1, w02 = 2.0 * v0 * v2, w12 = 2.0 * v1 * v2;
  // Σ_{i<=j} w_ij D(e_k + e_i + e_j), the off-diagonal weights doubled.
  const auto column = [&](int k) {
    const int b1 = k == 0, b2 = k == 1;  // e_k's contribution to (a1, a2)
    return Eigen::Vector3d(w00 * D[b1 + 2][b2] + w11 * D[b1][b2 + 2] + w22 * D[b1][b2] +
                           w01 * D[b1 + 1][b2 + 1] + w02 * D[b1 + 1][b2] + w12 * D[b1][b2 + 1]);
  };
  Eigen::Matrix3d sum;
  sum << column(0), column(1), column(2);
  return sum;
}

void PaperArmPoint::fill_third(const Trig& t, VecIn v, TaskMat& T) const {
  T = platform_third(t, v[0], v[1], v[2]);
  to_world(T);
}

void PaperArmPoint::fixed_jet(VecIn q, const Eigen::Vector3d* v,
                              closed_form::FixedJet<3>& jet) const {
  const Trig t(q);
  platform_jet(t, jet.J, jet.dJ);
  if (v != nullptr) jet.T = platform_third(t, (*v)[0], (*v)[1], (*v)[2]);
  if (rotated_) {
    jet.J = world_R_platform_ * jet.J;
    for (Eigen::Matrix3d& M : jet.dJ) M = world_R_platform_ * M;
    if (v != nullptr) jet.T = world_R_platform_ * jet.T;
  }
}

std::map<std::string, std::vector<std::string>> PaperMobile3r::ik_branches() const {
  return {{"elbow", {"up", "down"}}, {"shoulder", {"front", "back"}}};
}

Eigen::VectorXd PaperMobile3r::nearest_equivalent(VecIn q, VecIn reference) const {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  Eigen::VectorXd out = q;
  for (int i = 0; i < 2; ++i) out[i] -= kTwoPi * std::round((q[i] - reference[i]) / kTwoPi);
  return out;
}

IkResult PaperMobile3r::inverse_kinematics(const IkTarget& target, VecIn /*seed*/) const {
  IkResult out;
  if (target.rotation) {
    out.message = "paper_mobile_3r positions its end effector only (3 joints): no pose targets";
    return out;
  }
  const Eigen::VectorXd& position = target.position;
  const std::map<std::string, std::string>& branch = target.branch;
  const double l2 = params_.l2, l3 = params_.l3;
  const Eigen::Vector3d p = position.head<3>();
  const Eigen::Vector3d s = shoulder();
  // Target relative to the shoulder, in the platform frame.
  const Eigen::Vector3d a = end_effector_.world_R_platform().transpose() * (p - s);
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
  // The shoulder's two branches: the arm's plane facing the target (front, θ1 = atan2(y, x)) or
  // turned away from it (back, θ1 + π), reaching over the shoulder to the radius −ρ in its plane.
  const auto side = branch.find("shoulder");
  const bool back = side != branch.end() && side->second == "back";
  const double c3 = std::clamp((dist * dist - l2 * l2 - l3 * l3) / (2.0 * l2 * l3), -1.0, 1.0);
  const double q3 = (up ? 1.0 : -1.0) * std::acos(c3);
  const double radial = back ? -rho : rho;
  const double q2 = std::atan2(a.z(), radial) - std::atan2(l3 * std::sin(q3), l2 + l3 * c3);
  out.q.resize(3);
  out.q << std::atan2(a.y(), a.x()) + (back ? std::numbers::pi : 0.0), q2, q3;
  out.ok = true;
  out.residual = (end_effector_.position(out.q) - p).norm();
  return out;
}

}  // namespace geo
