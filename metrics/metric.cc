#include "metrics/metric.h"

#include <stdexcept>
#include <string>

namespace geo {

void Metric::tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                MetricData& data) const {
  if (!has_tensor_derivatives()) {
    throw std::logic_error("metric " + std::string(name()) + " has no tensor_derivatives()");
  }
  compute_tensor_derivatives(q, G, dG, data);
}

void Metric::compute_tensor_derivatives(VecIn, MatOut, std::vector<Eigen::MatrixXd>&,
                                        MetricData&) const {
  throw std::logic_error("metric " + std::string(name()) + " has no tensor_derivatives()");
}

void Metric::tensor(VecIn q, MatOut G) const {
  const auto data = make_data();
  tensor(q, G, *data);
}

bool Metric::acceleration(VecIn q, VecIn v, VecOut a) const {
  const auto data = make_data();
  return acceleration(q, v, a, *data);
}

bool Metric::acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a, MatOut da) const {
  const auto data = make_data();
  return acceleration_tangent(q, v, dq, dv, a, da, *data);
}

void Metric::tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG) const {
  const int n = dimension();
  dG.assign(static_cast<size_t>(n), Eigen::MatrixXd::Zero(n, n));
  const auto data = make_data();
  tensor_derivatives(q, G, dG, *data);
}

double Metric::speed(VecIn q, VecIn v, MetricData& data) const {
  tensor(q, data.G, data);
  data.Gv.noalias() = data.G * v;
  return v.dot(data.Gv);
}

double Metric::speed(VecIn q, VecIn v) const {
  const auto data = make_data();
  return speed(q, v, *data);
}

}  // namespace geo
