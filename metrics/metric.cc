#include "metrics/metric.h"

#include <stdexcept>
#include <string>

namespace geo {

namespace {

void check(Eigen::Index got, Eigen::Index want, std::string_view metric, const char* what) {
  if (got != want) {
    throw std::invalid_argument("metric " + std::string(metric) + ": " + what + " has size " +
                                std::to_string(got) + ", expected " + std::to_string(want));
  }
}

}  // namespace

void Metric::check_sizes(VecIn q, MatOut G) const {
  const int n = dimension();
  check(q.size(), n, name(), "q");
  check(G.rows(), n, name(), "G (rows)");
  check(G.cols(), n, name(), "G (cols)");
}

void Metric::check_sizes(VecIn q, VecIn v, VecOut a) const {
  const int n = dimension();
  check(q.size(), n, name(), "q");
  check(v.size(), n, name(), "v");
  check(a.size(), n, name(), "a");
}

void Metric::check_directions(MatIn dq, MatIn dv, MatOut da) const {
  const int n = dimension();
  check(dq.rows(), n, name(), "dq (rows)");
  check(dv.rows(), n, name(), "dv (rows)");
  check(da.rows(), n, name(), "da (rows)");
  check(dv.cols(), dq.cols(), name(), "dv (cols)");
  check(da.cols(), dq.cols(), name(), "da (cols)");
}

void Metric::tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                MetricData& data) const {
  if (!has_tensor_derivatives()) {
    throw std::logic_error("metric " + std::string(name()) + " has no tensor_derivatives()");
  }
  check_sizes(q, G);
  const auto n = static_cast<std::size_t>(dimension());
  if (dG.size() != n) {
    throw std::invalid_argument("metric " + std::string(name()) + ": dG holds " +
                                std::to_string(dG.size()) + " matrices, expected " +
                                std::to_string(n));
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
