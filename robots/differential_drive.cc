#include "robots/differential_drive.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/quadrature.h"

namespace geo {

std::unique_ptr<RobotModel> DifferentialDrive::from_params(Params& params,
                                                           const std::string& /*base_dir*/) {
  DifferentialDriveParams p;
  p.r = params.positive("r", p.r);
  p.b = params.positive("b", p.b);
  return std::make_unique<DifferentialDrive>(p);
}

// With s = θr + θl and Φ = κ (θr − θl), κ = r/b, both linear in q, f = (r/2) s e(Φ) with
// e = (−sin Φ, cos Φ), e' = (−cos Φ, −sin Φ), e'' = −e. Writing σ = ∂s/∂q = (1, 1) and
// φ = ∂Φ/∂q = κ (1, −1):
//   ∂_j f       = (r/2) (σ_j e + s φ_j e'),
//   ∂_k ∂_j f   = (r/2) ((σ_j φ_k + σ_k φ_j) e' − s φ_j φ_k e),
//   ∂_m ∂_k ∂_j f = −(r/2) ((σ_j φ_k φ_m + σ_k φ_j φ_m + σ_m φ_j φ_k) e + s φ_j φ_k φ_m e').
void DifferentialDrive::evaluate(VecIn q, TaskJet& jet) const {
  const double r = params_.r, kappa = r / params_.b;
  const double s = q[0] + q[1], Phi = heading(q);
  const Eigen::Vector2d e(-std::sin(Phi), std::cos(Phi)), e1(-e.y(), e.x());
  const double sigma[2] = {1.0, 1.0}, phi[2] = {kappa, -kappa};
  jet.p = 0.5 * r * s * e;
  jet.J.resize(2, 2);
  for (int j = 0; j < 2; ++j) jet.J.col(j) = 0.5 * r * (sigma[j] * e + s * phi[j] * e1);
  for (int k = 0; k < 2; ++k) {
    jet.dJ[k].resize(2, 2);
    for (int j = 0; j < 2; ++j) {
      jet.dJ[k].col(j) =
          0.5 * r * ((sigma[j] * phi[k] + sigma[k] * phi[j]) * e1 - s * phi[j] * phi[k] * e);
    }
  }
}

void DifferentialDrive::third_derivative_vv(VecIn q, VecIn v, TaskMat& T) const {
  // Contracting ∂_m ∂_k ∂_j f with v_j v_k: with S = σ·v and P = φ·v,
  //   T(:, m) = −(r/2) ((2 S P φ_m + σ_m P²) e + s P² φ_m e').
  const double r = params_.r, kappa = r / params_.b;
  const double s = q[0] + q[1], Phi = heading(q);
  const Eigen::Vector2d e(-std::sin(Phi), std::cos(Phi)), e1(-e.y(), e.x());
  const double sigma[2] = {1.0, 1.0}, phi[2] = {kappa, -kappa};
  const double S = v[0] + v[1], P = kappa * (v[0] - v[1]);
  T.resize(2, 2);
  for (int m = 0; m < 2; ++m) {
    T.col(m) = -0.5 * r * ((2.0 * S * P * phi[m] + sigma[m] * P * P) * e + s * P * P * phi[m] * e1);
  }
}

std::map<std::string, std::vector<std::string>> DifferentialDrive::ik_branches() const {
  return {{"direction", {"forward", "backward"}}};
}

IkResult DifferentialDrive::inverse_kinematics(const IkTarget& target, VecIn /*seed*/) const {
  IkResult out;
  if (target.rotation) {
    out.message = "differential_drive places the platform point (X, Y) only: no pose targets";
    return out;
  }
  const std::map<std::string, std::string>& branch = target.branch;
  const double X = target.position[0], Y = target.position[1];
  const double rho = std::hypot(X, Y);
  if (!(rho > 0.0)) {
    std::ostringstream msg;
    msg << "(" << X << ", " << Y
        << ") is the origin, where θr + θl = 0 and the heading Φ is undetermined (the singular "
           "set of the exact wheel metric)";
    out.message = msg.str();
    return out;
  }
  const auto it = branch.find("direction");
  const bool forward = it == branch.end() || it->second == "forward";
  // (X, Y) = (r s / 2)(−sin Φ, cos Φ): forward s > 0 has (−X, Y) ∥ (sin Φ, cos Φ), backward the
  // opposite direction.
  const double s = (forward ? 2.0 : -2.0) * rho / params_.r;
  const double Phi = forward ? std::atan2(-X, Y) : std::atan2(X, -Y);
  const double d = Phi * params_.b / params_.r;  // θr − θl
  out.q.resize(2);
  out.q << 0.5 * (s + d), 0.5 * (s - d);
  out.ok = true;
  out.residual = (frame_position(out.q, 0) - target.position).norm();
  return out;
}

Eigen::VectorXd DifferentialDrive::nearest_equivalent(VecIn q, VecIn reference) const {
  const double period = 2.0 * std::numbers::pi * params_.b / params_.r;  // of θr − θl
  const double k = std::round(((q[0] - q[1]) - (reference[0] - reference[1])) / period);
  Eigen::VectorXd out = q;
  out[0] -= 0.5 * k * period;
  out[1] += 0.5 * k * period;
  return out;
}

std::map<std::string, double> DifferentialDrive::trajectory_report(
    const Eigen::MatrixXd& q, const Eigen::MatrixXd& qd) const {
  const Eigen::Index n = q.rows();
  if (n == 0 || q.cols() != 2 || qd.rows() != n || qd.cols() != 2) return {};
  // The real platform starts at the eq-14 pose of q(0) and moves with velocity (r/2) ṡ e(Φ),
  // e = (−sin Φ, cos Φ), e' = (−cos Φ, −sin Φ); the eq-14 point moves with
  // d/dt[(r/2) s e(Φ)] = (r/2)(ṡ e + s Φ̇ e'). Their difference integrates to
  //   real(t) − eq14(q(t)) = −(r/2) ∫₀ᵗ s Φ̇ e'(Φ) dt = (r/2) ∫₀ᵗ s Φ̇ (cos Φ, sin Φ) dt,
  // which is the quadrature of ∫ ṡ e(Φ) by parts: the same real pose, but the integrand is the
  // nonholonomic defect itself, so the error of the quadrature scales with the defect (and is
  // zero when the heading is constant).
  const double r = params_.r, kappa = r / params_.b;
  const Eigen::ArrayXd Phi = kappa * (q.col(0) - q.col(1)).array();
  const Eigen::ArrayXd defect_rate =
      0.5 * r * (q.col(0) + q.col(1)).array() * kappa * (qd.col(0) - qd.col(1)).array();
  const double h = n > 1 ? 1.0 / static_cast<double>(n - 1) : 0.0;
  const Eigen::VectorXd dX = cumulative_integral((defect_rate * Phi.cos()).matrix(), h);
  const Eigen::VectorXd dY = cumulative_integral((defect_rate * Phi.sin()).matrix(), h);
  double max_deviation = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double distance = std::hypot(dX[i], dY[i]);
    if (!(distance <= max_deviation)) max_deviation = distance;  // a NaN sample propagates
  }
  return {{"nonholonomic_end_error", std::hypot(dX[n - 1], dY[n - 1])},
          {"nonholonomic_max_deviation", max_deviation}};
}

}  // namespace geo
