#include "metrics/paper_wheel.h"

#include <cmath>
#include <string>

#include "metrics/arc_length.h"

namespace geo {

const DifferentialDrive& require_differential_drive(const Params& params, const RobotModel& robot,
                                                    std::string_view metric) {
  const auto* drive = dynamic_cast<const DifferentialDrive*>(&robot);
  if (drive == nullptr) {
    throw ConfigError(params.field("type"), std::string(metric) +
                                                " needs robot model differential_drive, got " +
                                                std::string(robot.name()));
  }
  return *drive;
}

std::unique_ptr<Metric> PaperWheelMetric::from_params(Params& params, const RobotModel& robot) {
  const DifferentialDriveParams& p =
      require_differential_drive(params, robot, "paper_wheel").params();
  return std::make_unique<PaperWheelMetric>(p.r, p.b);
}

std::unique_ptr<Metric> wheel_arc_length_from_params(Params& params, const RobotModel& robot) {
  const DifferentialDrive& drive = require_differential_drive(params, robot, "wheel_arc_length");
  return ArcLengthMetric::make(params, drive, "wheel_arc_length");
}

namespace {

/// φ(s) = (r²/4)(1 + c s²), c = (r/b)², and its derivative; eq (16).
struct Conformal {
  double s, c, phi, dphi;
  Conformal(VecIn q, double r, double b)
      : s(q[0] + q[1]),
        c((r / b) * (r / b)),
        phi(0.25 * r * r * (1.0 + c * s * s)),
        dphi(0.5 * r * r * c * s) {}
  /// λ = φ' / (2φ) = c s / (1 + c s²).
  double lambda() const { return c * s / (1.0 + c * s * s); }
  /// λ'(s) = c (1 − c s²) / (1 + c s²)².
  double dlambda() const {
    const double u = 1.0 + c * s * s;
    return c * (1.0 - c * s * s) / (u * u);
  }
};

}  // namespace

bool PaperWheelMetric::regular(double phi) const {
  return std::isfinite(phi) && phi > 0.0 && singular_rcond() <= 1.0;
}

std::unique_ptr<MetricData> PaperWheelMetric::make_data() const {
  return std::make_unique<MetricData>(2);
}

void PaperWheelMetric::compute_tensor(VecIn q, MatOut G, MetricData&) const {
  const Conformal m(q, r_, b_);
  G.setIdentity();
  G *= m.phi;
}

void PaperWheelMetric::compute_tensor_derivatives(VecIn q, MatOut G,
                                                  std::vector<Eigen::MatrixXd>& dG,
                                                  MetricData&) const {
  const Conformal m(q, r_, b_);
  G.setIdentity();
  G *= m.phi;
  for (Eigen::MatrixXd& dG_k : dG) dG_k = m.dphi * Eigen::Matrix2d::Identity();
}

bool PaperWheelMetric::compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData&) const {
  const Conformal m(q, r_, b_);
  if (!regular(m.phi)) return false;
  const double wv = v[0] + v[1], vv = v.squaredNorm(), lambda = m.lambda();
  a[0] = lambda * (vv - 2.0 * wv * v[0]);
  a[1] = lambda * (vv - 2.0 * wv * v[1]);
  return true;
}

bool PaperWheelMetric::compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                                                    MatOut da, MetricData&) const {
  const Conformal m(q, r_, b_);
  if (!regular(m.phi)) return false;
  const double wv = v[0] + v[1], vv = v.squaredNorm();
  const double lambda = m.lambda(), dlambda = m.dlambda();
  const Eigen::Vector2d v2(v[0], v[1]), w(1.0, 1.0);
  const Eigen::Vector2d spray = vv * w - 2.0 * wv * v2;  // a / λ
  for (Eigen::Index c = 0; c < dq.cols(); ++c) {
    const Eigen::Vector2d dq_c = dq.col(c), dv_c = dv.col(c);
    const double w_dq = dq_c[0] + dq_c[1], w_dv = dv_c[0] + dv_c[1];
    da.col(c) = dlambda * w_dq * spray + 2.0 * lambda * (v2.dot(dv_c) * w - w_dv * v2 - wv * dv_c);
  }
  a = lambda * spray;
  return true;
}

}  // namespace geo
