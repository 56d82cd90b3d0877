#include "metrics/homotopy.h"

#include <stdexcept>

#include <Eigen/Cholesky>

namespace geo {

struct HomotopyMetric::Data final : public MetricData {
  Data(int n, std::unique_ptr<MetricData> base_data)
      : MetricData(n),
        base(std::move(base_data)),
        Gb(n, n),
        Gs(n, n),
        dG(static_cast<size_t>(n), Eigen::MatrixXd::Zero(n, n)),
        aG(n),
        as(n),
        rhs(n),
        dGq(n, n),
        llt(n) {}
  std::unique_ptr<MetricData> base;
  Eigen::MatrixXd Gb, Gs;
  std::vector<Eigen::MatrixXd> dG;
  Eigen::VectorXd aG, as, rhs;
  Eigen::MatrixXd daG, dGq;
  Eigen::LLT<Eigen::MatrixXd> llt;
};

HomotopyMetric::HomotopyMetric(const Metric& base, double s) : base_(base), s_(0.0) {
  if (!base.has_tensor_derivatives())
    throw std::invalid_argument("homotopy metric: the base metric needs tensor_derivatives()");
  set_s(s);
  set_singular_rcond(base.singular_rcond());
  name_ = "homotopy(" + std::string(base.name()) + ")";
}

void HomotopyMetric::set_s(double s) {
  if (!(s >= 0.0 && s <= 1.0)) throw std::invalid_argument("homotopy metric: s must be in [0, 1]");
  s_ = s;
}

std::unique_ptr<MetricData> HomotopyMetric::make_data() const {
  return std::make_unique<Data>(dimension(), base_.make_data());
}

void HomotopyMetric::compute_tensor(VecIn q, MatOut G, MetricData& data) const {
  Data& d = static_cast<Data&>(data);
  base_.tensor(q, d.Gb, *d.base);
  G = s_ * d.Gb;
  G.diagonal().array() += 1.0 - s_;
}

void HomotopyMetric::compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                                MetricData& data) const {
  Data& d = static_cast<Data&>(data);
  base_.tensor_derivatives(q, d.Gb, dG, *d.base);
  G = s_ * d.Gb;
  G.diagonal().array() += 1.0 - s_;
  for (Eigen::MatrixXd& M : dG) M *= s_;
}

bool HomotopyMetric::values(VecIn q, VecIn v, Data& d) const {
  if (s_ == 0.0) {  // the Euclidean metric: straight lines
    d.as.setZero();
    return true;
  }
  if (!base_.acceleration(q, v, d.aG, *d.base)) return false;
  base_.tensor(q, d.Gb, *d.base);
  return solve_homotopy(d);
}

bool HomotopyMetric::solve_homotopy(Data& d) const {
  d.Gs = s_ * d.Gb;
  d.Gs.diagonal().array() += 1.0 - s_;
  d.llt.compute(d.Gs);
  if (d.llt.info() != Eigen::Success) return false;
  d.rhs.noalias() = d.Gb * d.aG;
  d.rhs *= s_;
  d.as = d.llt.solve(d.rhs);
  return d.as.allFinite();
}

bool HomotopyMetric::compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const {
  Data& d = static_cast<Data&>(data);
  if (!values(q, v, d)) return false;
  a = d.as;
  return true;
}

bool HomotopyMetric::compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                                                  MatOut da, MetricData& data) const {
  Data& d = static_cast<Data&>(data);
  const int n = dimension();
  const Eigen::Index m = dq.cols();
  if (s_ == 0.0) {
    a.setZero();
    da.setZero();
    return true;
  }
  if (d.daG.cols() < m) d.daG.resize(n, m);  // grown to the most directions, then reused
  auto daG = d.daG.leftCols(m);
  if (!base_.acceleration_tangent(q, v, dq, dv, d.aG, daG, *d.base)) return false;
  base_.tensor_derivatives(q, d.Gb, d.dG, *d.base);
  if (!solve_homotopy(d)) return false;
  // δa_s = s G_s⁻¹ (δG (a_G − a_s) + G δa_G), column by column (T17).
  d.rhs = d.aG - d.as;
  for (Eigen::Index c = 0; c < m; ++c) {
    d.dGq.setZero();
    for (int k = 0; k < n; ++k) d.dGq += dq(k, c) * d.dG[static_cast<size_t>(k)];
    da.col(c).noalias() = d.dGq * d.rhs;
    da.col(c).noalias() += d.Gb * daG.col(c);
  }
  for (Eigen::Index c = 0; c < m; ++c) {
    auto col = da.col(c);
    d.llt.solveInPlace(col);
    col *= s_;
  }
  a = d.as;
  return da.allFinite() && a.allFinite();
}

}  // namespace geo
