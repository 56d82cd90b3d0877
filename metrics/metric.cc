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

namespace {
[[noreturn]] void no_forced(std::string_view metric) {
  throw std::logic_error("metric " + std::string(metric) + " has no forced acceleration");
}
}  // namespace

bool Metric::forced_acceleration(VecIn q, VecIn v, VecIn tau, VecOut a, MetricData& data) const {
  if (!has_forced_acceleration()) no_forced(name());
  check_sizes(q, v, a);
  check(tau.size(), dimension(), name(), "tau");
  return compute_forced_acceleration(q, v, tau, a, data);
}

bool Metric::forced_acceleration_tangent(VecIn q, VecIn v, VecIn tau, MatIn dq, MatIn dv,
                                         MatIn dtau, VecOut a, MatOut da, MetricData& data) const {
  if (!has_forced_acceleration()) no_forced(name());
  check_sizes(q, v, a);
  check(tau.size(), dimension(), name(), "tau");
  check_directions(dq, dv, da);
  check(dtau.rows(), dimension(), name(), "dtau (rows)");
  check(dtau.cols(), dq.cols(), name(), "dtau (cols)");
  return compute_forced_acceleration_tangent(q, v, tau, dq, dv, dtau, a, da, data);
}

bool Metric::solve(VecIn q, VecIn b, VecOut x, MetricData& data) const {
  if (!has_forced_acceleration()) no_forced(name());
  check_sizes(q, b, x);
  return compute_solve(q, b, x, data);
}

void Metric::energy_gradient(VecIn q, VecIn v, VecOut g, MetricData& data) const {
  if (!has_forced_acceleration()) no_forced(name());
  check_sizes(q, v, g);
  compute_energy_gradient(q, v, g, data);
}

bool Metric::compute_forced_acceleration(VecIn, VecIn, VecIn, VecOut, MetricData&) const {
  no_forced(name());
}
bool Metric::compute_forced_acceleration_tangent(VecIn, VecIn, VecIn, MatIn, MatIn, MatIn, VecOut,
                                                 MatOut, MetricData&) const {
  no_forced(name());
}
bool Metric::compute_solve(VecIn, VecIn, VecOut, MetricData&) const { no_forced(name()); }
void Metric::compute_energy_gradient(VecIn, VecIn, VecOut, MetricData&) const { no_forced(name()); }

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
