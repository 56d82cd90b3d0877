#include "experiments/drive_measures.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/quadrature.h"
#include "experiments/measures.h"

namespace geo {

namespace {

/// Throws std::invalid_argument unless the samples and the drive fit together.
void check_inputs(const DriveBase& drive, const Metric& metric, const std::vector<double>& t,
                  const Eigen::MatrixXd& q, const Eigen::MatrixXd& qd) {
  const auto samples = static_cast<Eigen::Index>(t.size());
  const Eigen::Index n = q.cols();
  if (samples < 2 || q.rows() != samples || qd.rows() != samples || qd.cols() != n) {
    throw std::invalid_argument("drive measures: expected at least 2 samples with t, q and q̇ of " +
                                std::to_string(samples) + " rows and q, q̇ of equal width, got " +
                                std::to_string(q.rows()) + " × " + std::to_string(n) + " and " +
                                std::to_string(qd.rows()) + " × " + std::to_string(qd.cols()));
  }
  if (metric.dimension() != n) {
    throw std::invalid_argument("drive measures: the metric has dimension " +
                                std::to_string(metric.dimension()) + ", q has " +
                                std::to_string(n) + " coordinates");
  }
  const auto inside = [n](int i) { return i >= 0 && i < n; };
  if (!inside(drive.x) || !inside(drive.y) || !inside(drive.phi)) {
    throw std::invalid_argument("drive measures: the drive's X, Y, Φ indices are not in q");
  }
  const double h = (t.back() - t.front()) / static_cast<double>(samples - 1);
  for (Eigen::Index i = 0; i < samples; ++i) {
    const double expected = t.front() + static_cast<double>(i) * h;
    if (!(std::abs(t[static_cast<size_t>(i)] - expected) <= 1e-9 * (1.0 + std::abs(expected)))) {
      throw std::invalid_argument("drive measures: t is not equally spaced at sample " +
                                  std::to_string(i));
    }
  }
}

/// max over the entries of |v|, NaN propagating.
double max_abs(const Eigen::VectorXd& v) {
  double worst = 0.0;
  for (const double x : v)
    if (!(std::abs(x) <= worst)) worst = std::abs(x);
  return worst;
}

}  // namespace

std::map<std::string, double> DriveMeasures::scalars() const {
  return {{"slip", slip},
          {"max_slip_speed", max_slip_speed},
          {"base_travel", base_travel},
          {"slip_per_travel", slip_per_travel},
          {"energy", energy},
          {"base_energy", base_energy},
          {"arm_energy", arm_energy},
          {"coupling_energy", coupling_energy},
          {"max_wheel_speed", max_wheel_speed},
          {"drive_end_error", drive_end_error},
          {"drive_max_deviation", drive_max_deviation}};
}

DriveMeasures compute_drive_measures(const DriveBase& drive, const Metric& metric,
                                     const std::vector<double>& t, const Eigen::MatrixXd& q,
                                     const Eigen::MatrixXd& qd) {
  check_inputs(drive, metric, t, q, qd);
  const Eigen::Index samples = q.rows(), n = q.cols();
  const double t0 = t.front(), t1 = t.back();
  const double h = (t1 - t0) / static_cast<double>(samples - 1);

  // The integrands at every sample; the loop works in buffers sized here.
  Eigen::VectorXd slip_speed(samples), travel_speed(samples), forward_speed(samples);
  Eigen::VectorXd turn_rate(samples), omega_r(samples), omega_l(samples);
  Eigen::VectorXd total(samples), base(samples), arm(samples);
  Eigen::VectorXd qi(n), qdi(n);
  Eigen::MatrixXd G(n, n);
  const auto data = metric.make_data();
  const auto in_base = [&drive](Eigen::Index i) {
    return i == drive.x || i == drive.y || i == drive.phi;
  };
  for (Eigen::Index s = 0; s < samples; ++s) {
    qi = q.row(s).transpose();
    qdi = qd.row(s).transpose();
    slip_speed[s] = std::abs(drive.lateral_speed(qi, qdi));
    travel_speed[s] = std::hypot(qdi[drive.x], qdi[drive.y]);
    forward_speed[s] = drive.forward_speed(qi, qdi);
    turn_rate[s] = qdi[drive.phi];
    const Eigen::Vector2d wheels = drive.wheel_rates(forward_speed[s], turn_rate[s]);
    omega_r[s] = wheels[0];
    omega_l[s] = wheels[1];

    metric.tensor(qi, G, *data);
    double e = 0.0, e_base = 0.0, e_arm = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) {
        const double term = qdi[i] * G(i, j) * qdi[j];
        e += term;
        if (in_base(i) && in_base(j)) e_base += term;
        if (!in_base(i) && !in_base(j)) e_arm += term;
      }
    }
    total[s] = e;
    base[s] = e_base;
    arm[s] = e_arm;
  }

  DriveMeasures m;
  m.slip = integrate_samples(slip_speed, t0, t1);
  m.max_slip_speed = max_abs(slip_speed);
  m.base_travel = integrate_samples(travel_speed, t0, t1);
  m.slip_per_travel = m.base_travel > 0.0 ? m.slip / m.base_travel : 0.0;
  m.energy = integrate_samples(total, t0, t1);
  m.base_energy = integrate_samples(base, t0, t1);
  m.arm_energy = integrate_samples(arm, t0, t1);
  m.coupling_energy = m.energy - m.base_energy - m.arm_energy;
  m.wheel_right = cumulative_integral(omega_r, h);
  m.wheel_left = cumulative_integral(omega_l, h);
  m.max_wheel_speed = std::max(max_abs(omega_r), max_abs(omega_l));

  // The real drive: its heading from the turn rate, then its position from the forward speed
  // along its own heading, both from q(0).
  const Eigen::ArrayXd psi =
      cumulative_integral(turn_rate, h).array() + (q(0, drive.phi) + drive.heading_offset);
  const Eigen::VectorXd X =
      cumulative_integral((forward_speed.array() * psi.cos()).matrix(), h).array() + q(0, drive.x);
  const Eigen::VectorXd Y =
      cumulative_integral((forward_speed.array() * psi.sin()).matrix(), h).array() + q(0, drive.y);
  for (Eigen::Index s = 0; s < samples; ++s) {
    const double deviation = std::hypot(X[s] - q(s, drive.x), Y[s] - q(s, drive.y));
    if (!(deviation <= m.drive_max_deviation)) m.drive_max_deviation = deviation;
  }
  m.drive_end_error = std::hypot(X[samples - 1] - q(samples - 1, drive.x),
                                 Y[samples - 1] - q(samples - 1, drive.y));
  return m;
}

}  // namespace geo
