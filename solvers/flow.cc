#include "solvers/flow.h"

#include "solvers/bvp_solver.h"
#include "solvers/geodesic_ode.h"
#include "solvers/no_slip_flow.h"

namespace geo {

namespace {
int count(ShootingFlow::Sensitivity s, int n) {
  switch (s) {
    case ShootingFlow::Sensitivity::kNone:
      return 0;
    case ShootingFlow::Sensitivity::kVelocity:
      return n;
    case ShootingFlow::Sensitivity::kState:
      return 2 * n;
  }
  return 0;
}
}  // namespace

ShootingFlow::ShootingFlow(const Metric& metric, Sensitivity sensitivity)
    : metric_(metric),
      data_(metric.make_data()),
      n_(metric.dimension()),
      k_(count(sensitivity, n_)),
      dimension_(2 * n_ * (k_ + 1)),
      singular_q_(Eigen::VectorXd::Zero(n_)) {}

void ShootingFlow::initial_state(VecIn q0, VecIn w0, VecOut y) const {
  y.head(n_) = q0;
  y.segment(n_, n_) = w0;
  if (k_ == 0) return;
  Eigen::Map<Eigen::MatrixXd> S(y.data() + 2 * n_, 2 * n_, k_);
  S.setZero();
  if (k_ == n_) {
    S.bottomRows(n_).setIdentity();
  } else {
    S.setIdentity();
  }
}

Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> ShootingFlow::sensitivity_q(
    VecIn y) const {
  return {y.data() + 2 * n_, n_, k_, Eigen::OuterStride<>(2 * n_)};
}

Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> ShootingFlow::sensitivity_w(
    VecIn y) const {
  return {y.data() + 3 * n_, n_, k_, Eigen::OuterStride<>(2 * n_)};
}

int ShootingFlow::fail(double t, VecIn q) {
  if (!singular_) {
    singular_ = true;
    singular_t_ = t;
    singular_q_ = q;
  }
  return -1;
}

std::unique_ptr<ShootingFlow> make_flow(const BvpProblem& problem,
                                        ShootingFlow::Sensitivity sensitivity) {
  if (problem.no_slip != nullptr) {
    return std::make_unique<NoSlipFlow>(*problem.metric, *problem.no_slip, sensitivity);
  }
  return std::make_unique<GeodesicOde>(*problem.metric, sensitivity);
}

}  // namespace geo
