#include "metrics/penalty.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robots/robot_model.h"

namespace geo {

struct PenaltyMetric::Data final : public MetricData {
  Data(int n, std::unique_ptr<MetricData> base_data)
      : MetricData(n),
        base(std::move(base_data)),
        a(n),
        Fv(n),
        tau1(n),
        vd1(n),
        w(n),
        tau(n),
        vd(n),
        value(n) {}
  std::unique_ptr<MetricData> base;
  Eigen::VectorXd a, Fv, tau1, vd1, w, tau, vd, value;
  Eigen::MatrixXd dtau, dFv, P;
  double s = 0.0, sdot = 0.0;
};

PenaltyMetric::PenaltyMetric(std::unique_ptr<Metric> base, const DriveBase& drive, double weight)
    : base_(std::move(base)), drive_(drive), weight_(weight) {
  if (!base_ || !base_->has_forced_acceleration())
    throw std::invalid_argument("penalty metric: the base metric needs a forced acceleration");
  if (!(weight > 0.0) || !std::isfinite(weight))
    throw std::invalid_argument("penalty metric: the weight must be positive and finite");
  set_singular_rcond(base_->singular_rcond());
  name_ = "penalty(" + std::string(base_->name()) + ")";
}

std::unique_ptr<Metric> PenaltyMetric::from_params(Params& params, const RobotModel& robot) {
  if (robot.drive_base() == nullptr) {
    throw ConfigError(params.field("type"),
                      "the penalty metric needs a robot with a "
                      "differential-drive base (a mobile model); " +
                          std::string(robot.name()) + " has none");
  }
  const double w = params.number("penalty");
  if (!(w > 0.0) || !std::isfinite(w)) {
    std::ostringstream msg;
    msg << "expected a positive weight, got " << w;
    throw ConfigError(params.field("penalty"), msg.str());
  }
  std::unique_ptr<Metric> base;
  static const nlohmann::json kKineticEnergy = {{"type", "kinetic_energy"}};
  Params mp = params.object("metric", kKineticEnergy);
  const std::string type = mp.string("type");
  if (type == "penalty") throw ConfigError(mp.field("type"), "a penalty of a penalty metric");
  base = metric_registry().find(type, mp.field("type")).make(mp, robot);
  mp.finish();
  if (!base->has_forced_acceleration()) {
    throw ConfigError(params.field("metric"),
                      "metric " + std::string(base->name()) +
                          " has no forced acceleration (use a multibody metric)");
  }
  return std::make_unique<PenaltyMetric>(std::move(base), *robot.drive_base(), w);
}

std::unique_ptr<MetricData> PenaltyMetric::make_data() const {
  return std::make_unique<Data>(dimension(), base_->make_data());
}

void PenaltyMetric::compute_tensor(VecIn q, MatOut G, MetricData& data) const {
  Data& d = static_cast<Data&>(data);
  base_->tensor(q, G, *d.base);
  const Eigen::Vector2d l = drive_.lateral(q[drive_.phi]);
  const int ix[2] = {drive_.x, drive_.y};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) G(ix[i], ix[j]) += weight_ * l[i] * l[j];
}

void PenaltyMetric::compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                               MetricData& data) const {
  Data& d = static_cast<Data&>(data);
  base_->tensor_derivatives(q, G, dG, *d.base);
  const Eigen::Vector2d l = drive_.lateral(q[drive_.phi]), f = drive_.forward(q[drive_.phi]);
  const int ix[2] = {drive_.x, drive_.y};
  Eigen::MatrixXd& dPhi = dG[static_cast<size_t>(drive_.phi)];
  // ∂ℓ/∂Φ = f: ∂_Φ (w ℓℓᵀ) = w (f ℓᵀ + ℓ fᵀ).
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      G(ix[i], ix[j]) += weight_ * l[i] * l[j];
      dPhi(ix[i], ix[j]) += weight_ * (f[i] * l[j] + l[i] * f[j]);
    }
  }
}

bool PenaltyMetric::values(VecIn q, VecIn v, Data& d) const {
  const int Phi = drive_.phi;
  drive_.constraint_row(q, d.a);
  d.s = d.a.dot(v);
  drive_.curvature_velocity(q, v, d.Fv);
  d.tau1 = (weight_ * d.s) * d.Fv;
  if (!base_->forced_acceleration(q, v, d.tau1, d.vd1, *d.base)) return false;
  if (!base_->solve(q, d.a, d.w, *d.base)) return false;
  const double adot_v = v[Phi] * d.Fv[Phi];
  d.sdot = (d.a.dot(d.vd1) + adot_v) / (1.0 + weight_ * d.a.dot(d.w));
  d.tau = d.tau1 - (weight_ * d.sdot) * d.a;
  d.vd = d.vd1 - (weight_ * d.sdot) * d.w;
  return d.vd.allFinite();
}

bool PenaltyMetric::compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const {
  Data& d = static_cast<Data&>(data);
  if (!values(q, v, d)) return false;
  a = d.vd;
  return true;
}

bool PenaltyMetric::compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                                                 MatOut da, MetricData& data) const {
  Data& d = static_cast<Data&>(data);
  if (!values(q, v, d)) return false;
  const int X = drive_.x, Y = drive_.y, Phi = drive_.phi;
  const Eigen::Vector2d f = drive_.forward(q[Phi]), l = drive_.lateral(q[Phi]);
  const Eigen::Vector2d vxy(v[X], v[Y]), vdxy(d.vd[X], d.vd[Y]);
  const Eigen::Index m = dq.cols();
  const int n = dimension();
  if (d.dtau.cols() < m) {  // grown to the most directions asked for, then reused
    d.dtau.resize(n, m);
    d.dFv.resize(n, m);
    d.P.resize(n, m);
  }
  auto dtau = d.dtau.leftCols(m), dFv = d.dFv.leftCols(m), P = d.P.leftCols(m);
  const double w = weight_;
  for (Eigen::Index c = 0; c < m; ++c) {
    const double dPhi = dq(Phi, c);
    const Eigen::Vector2d dvxy(dv(X, c), dv(Y, c));
    // δs = δa·v + a·δv with δa = f δΦ; δ(F v) as in the no-slip flow.
    const double ds = f.dot(vxy) * dPhi + l.dot(dvxy);
    drive_.curvature_velocity_tangent(q, v, dPhi, dv.col(c), dFv.col(c));
    auto col = dtau.col(c);
    col = (w * ds) * d.Fv;
    col[X] += w * d.s * dFv(X, c) - w * d.sdot * f.x() * dPhi;
    col[Y] += w * d.s * dFv(Y, c) - w * d.sdot * f.y() * dPhi;
    col[Phi] += w * d.s * dFv(Phi, c);
  }
  if (!base_->forced_acceleration_tangent(q, v, d.tau, dq, dv, dtau, d.value, P, *d.base))
    return false;
  const double denominator = 1.0 + w * d.a.dot(d.w);
  for (Eigen::Index c = 0; c < m; ++c) {
    const double dPhi = dq(Phi, c);
    const double d_adot_v = dv(Phi, c) * d.Fv[Phi] + v[Phi] * dFv(Phi, c);
    const double dsdot = (f.dot(vdxy) * dPhi + d.a.dot(P.col(c)) + d_adot_v) / denominator;
    da.col(c) = P.col(c) - (w * dsdot) * d.w;
  }
  a = d.vd;
  return da.allFinite();
}

}  // namespace geo
