// The drive measures of a whole-body plan (experiments/drive_measures.h) on trajectories with
// closed forms: a circular arc at constant speed and turn rate (no slip, wheel angles linear in t,
// the real drive on the plan up to the quadrature's derived error, observed order 4), a sliding
// sideways motion (slip = travel = the real drive's end error), varying speeds (wheel angles
// against their closed form and an independent finer trapezoid rule), and the energy split of a
// platform carrying a one-link arm against the point mass's velocity written out.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/drive_measures.h"
#include "metrics/metric.h"
#include "robots/drive_base.h"
#include "robots/robot_model.h"
#include "test_support.h"

namespace geo {
namespace {

using nlohmann::json;
using tests::make_robot;
using tests::record;

constexpr double kPi = std::numbers::pi;

std::unique_ptr<Metric> kinetic_energy(const RobotModel& robot) {
  const json node = {{"type", "kinetic_energy"}};
  Params params(node, "metric", nullptr);
  return metric_registry().find("kinetic_energy", "metric.type").make(params, robot);
}

/// The paper's whole body with non-unit parameters: platform mass and masses m1..m3 sum to
/// kTotalMass; r and b are the wheels' (eq 14).
constexpr double kR = 0.3, kB = 0.45;
constexpr double kPlatformMass = 2.5, kMasses[3] = {0.6, 1.4, 0.9};
constexpr double kTotalMass = kPlatformMass + kMasses[0] + kMasses[1] + kMasses[2];
json paper_config() {
  return {{"model", "paper_mobile_manipulator"},
          {"d", 0.7},
          {"h", 0.4},
          {"l2", 1.3},
          {"l3", 0.8},
          {"platform_mass", kPlatformMass},
          {"platform_inertia", 0.7},
          {"masses", {kMasses[0], kMasses[1], kMasses[2]}},
          {"r", kR},
          {"b", kB}};
}

struct Samples {
  std::vector<double> t;
  Eigen::MatrixXd q, qd;
};
using Curve = std::function<Eigen::VectorXd(double)>;

/// q and q̇ at n equally spaced t on [0, 1].
Samples sample(int n, const Curve& q, const Curve& qd) {
  Samples s;
  const Eigen::Index dof = q(0.0).size();
  s.q.resize(n, dof);
  s.qd.resize(n, dof);
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    s.t.push_back(t);
    s.q.row(i) = q(t).transpose();
    s.qd.row(i) = qd(t).transpose();
  }
  return s;
}

/// Composite Simpson over an even number of intervals of equally spaced samples on [0, 1],
/// written here independently of the product's quadratures.
double simpson(const Eigen::VectorXd& f) {
  const Eigen::Index intervals = f.size() - 1;
  EXPECT_EQ(intervals % 2, 0);
  const double h = 1.0 / static_cast<double>(intervals);
  double sum = f[0] + f[intervals];
  for (Eigen::Index i = 1; i < intervals; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * f[i];
  return sum * h / 3.0;
}

// ---------------------------------------------------------------------------------------------

/// The paper's platform drives along (−sin Φ, cos Φ) = (cos ψ, sin ψ), ψ = Φ + π/2 (eq 14). At
/// constant speed v and turn rate ω it follows the circle
///   X = X0 + (v/ω)(sin ψ − sin ψ0),  Y = Y0 − (v/ω)(cos ψ − cos ψ0),  ψ = ψ0 + ω t,
/// while the arm moves at constant rates.
struct Arc {
  double v = 0.8, omega = 2.0, X0 = 0.5, Y0 = -0.2, Phi0 = 0.4;
  Eigen::Vector3d theta0{0.3, 0.6, -0.9}, theta_rate{0.5, -0.4, 0.7};

  Eigen::VectorXd q(double t) const {
    const double psi0 = Phi0 + kPi / 2, psi = psi0 + omega * t;
    Eigen::VectorXd out(6);
    out << X0 + (v / omega) * (std::sin(psi) - std::sin(psi0)),
        Y0 - (v / omega) * (std::cos(psi) - std::cos(psi0)), Phi0 + omega * t,
        theta0 + t * theta_rate;
    return out;
  }
  Eigen::VectorXd qd(double t) const {
    const double psi = Phi0 + kPi / 2 + omega * t;
    Eigen::VectorXd out(6);
    out << v * std::cos(psi), v * std::sin(psi), omega, theta_rate;
    return out;
  }
  Samples samples(int n) const {
    return sample(
        n, [this](double t) { return q(t); }, [this](double t) { return qd(t); });
  }
};

TEST(DriveMeasures, ArcAtConstantSpeedAndTurnRate) {
  const auto robot = make_robot(paper_config());
  const auto metric = kinetic_energy(*robot);
  const DriveBase& drive = *robot->drive_base();
  const Arc arc;
  const int n = 101;
  const double h = 1.0 / (n - 1);
  const Samples s = arc.samples(n);
  const DriveMeasures m = compute_drive_measures(drive, *metric, s.t, s.q, s.qd);

  // No slip: the velocity is along the heading at every sample (round-off only).
  EXPECT_LE(m.slip, 1e-15);
  EXPECT_LE(m.max_slip_speed, 1e-15);
  EXPECT_LE(m.slip_per_travel, 1e-14);
  // The arc length, |v| · 1.
  EXPECT_NEAR(m.base_travel, arc.v, 1e-15);

  // Wheel rates ω_r, l = (2v ± b ω) / (2r), constant: the angles are linear in t, which the
  // fourth-order rule integrates exactly.
  const double wr = (2.0 * arc.v + kB * arc.omega) / (2.0 * kR);
  const double wl = (2.0 * arc.v - kB * arc.omega) / (2.0 * kR);
  ASSERT_EQ(m.wheel_right.size(), n);
  ASSERT_EQ(m.wheel_left.size(), n);
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(m.wheel_right[i], wr * s.t[i], 1e-14) << i;
    EXPECT_NEAR(m.wheel_left[i], wl * s.t[i], 1e-14) << i;
  }
  EXPECT_NEAR(m.max_wheel_speed, std::max(std::abs(wr), std::abs(wl)), 1e-14);

  // The real drive follows the plan: only the quadrature's error of ∫ v (cos ψ, sin ψ) dt is
  // left, at most (19/720) h⁴ max|g⁗| per component (core/quadrature.h), |g⁗| <= |v| ω⁴ (the
  // heading ψ0 + ∫ω is exact for constant ω).
  const double bound =
      std::sqrt(2.0) * (19.0 / 720.0) * std::pow(h, 4) * arc.v * std::pow(arc.omega, 4) + 1e-14;
  record("drive_end_error", m.drive_end_error);
  EXPECT_LE(m.drive_end_error, bound);
  EXPECT_LE(m.drive_max_deviation, bound);
  EXPECT_GE(m.drive_max_deviation, m.drive_end_error);

  // Fourth order: halving the spacing divides the end error by about 16.
  std::vector<double> errors;
  for (const int k : {21, 41, 81}) {
    const Samples sk = arc.samples(k);
    errors.push_back(compute_drive_measures(drive, *metric, sk.t, sk.q, sk.qd).drive_end_error);
  }
  const double order1 = std::log2(errors[0] / errors[1]), order2 = std::log2(errors[1] / errors[2]);
  record("order1", order1);
  record("order2", order2);
  EXPECT_NEAR(order1, 4.0, 0.3);
  EXPECT_NEAR(order2, 4.0, 0.3);

  // The named scalars are the fields.
  const std::map<std::string, double> scalars = m.scalars();
  EXPECT_EQ(scalars.size(), 11u);
  EXPECT_EQ(scalars.at("slip"), m.slip);
  EXPECT_EQ(scalars.at("drive_end_error"), m.drive_end_error);
  EXPECT_EQ(scalars.at("coupling_energy"), m.coupling_energy);
  EXPECT_EQ(scalars.at("max_wheel_speed"), m.max_wheel_speed);
}

TEST(DriveMeasures, SlidingSidewaysIsAllSlipAndTheRealDriveStays) {
  // Φ fixed, the platform moving at speed u along its lateral direction ℓ = (cos Φ, sin Φ)
  // (eq 14's platform), the arm still: every metre travelled is slip, the wheels do not turn,
  // and a real drive stays at q(0), |u| from the plan's end.
  const auto robot = make_robot(paper_config());
  const auto metric = kinetic_energy(*robot);
  const double u = -0.6, Phi = 0.9, X0 = 1.0, Y0 = 2.0;
  const Eigen::Vector3d theta(0.2, -0.5, 1.1);
  const Samples s = sample(
      51,
      [&](double t) {
        Eigen::VectorXd q(6);
        q << X0 + u * t * std::cos(Phi), Y0 + u * t * std::sin(Phi), Phi, theta;
        return q;
      },
      [&](double) {
        Eigen::VectorXd qd(6);
        qd << u * std::cos(Phi), u * std::sin(Phi), 0.0, 0.0, 0.0, 0.0;
        return qd;
      });
  const DriveMeasures m = compute_drive_measures(*robot->drive_base(), *metric, s.t, s.q, s.qd);
  EXPECT_NEAR(m.slip, std::abs(u), 1e-15);
  EXPECT_NEAR(m.max_slip_speed, std::abs(u), 1e-15);
  EXPECT_NEAR(m.base_travel, std::abs(u), 1e-15);
  EXPECT_NEAR(m.slip_per_travel, 1.0, 1e-15);
  EXPECT_LE(m.wheel_right.cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE(m.wheel_left.cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE(m.max_wheel_speed, 1e-15);
  EXPECT_NEAR(m.drive_end_error, std::abs(u), 1e-15);
  EXPECT_NEAR(m.drive_max_deviation, std::abs(u), 1e-15);
  // A pure translation: every mass moves at |u|, 2T = M u², all of it the platform block's.
  EXPECT_NEAR(m.energy, kTotalMass * u * u, 1e-14);
  EXPECT_NEAR(m.base_energy, m.energy, 1e-15);
  EXPECT_EQ(m.arm_energy, 0.0);
  EXPECT_NEAR(m.coupling_energy, 0.0, 1e-15);
}

TEST(DriveMeasures, WheelAnglesOfVaryingSpeedsAgainstClosedFormAndTrapezoid) {
  // v(t) = v0 + v1 cos 2t and Φ̇ = ω0 + ω1 t: the wheel angles are
  //   θ_r, l(t) = (V(t) ± (b/2)(Φ(t) − Φ0)) / r,  V = v0 t + (v1/2) sin 2t,
  //   Φ − Φ0 = ω0 t + ω1 t²/2,
  // and only the velocities enter them (X and Y are left at 0: the plan need not be consistent
  // for this measure).
  const auto robot = make_robot(paper_config());
  const auto metric = kinetic_energy(*robot);
  const DriveBase& drive = *robot->drive_base();
  const double v0 = 0.5, v1 = 0.7, w0 = -0.8, w1 = 2.4, Phi0 = 0.3;
  const auto Phi = [&](double t) { return Phi0 + w0 * t + 0.5 * w1 * t * t; };
  const auto v = [&](double t) { return v0 + v1 * std::cos(2.0 * t); };
  const auto w = [&](double t) { return w0 + w1 * t; };
  const auto q = [&](double t) {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(6);
    out[2] = Phi(t);
    return out;
  };
  const auto qd = [&](double t) {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(6);
    out[0] = -v(t) * std::sin(Phi(t));  // along (−sin Φ, cos Φ), eq (14)
    out[1] = v(t) * std::cos(Phi(t));
    out[2] = w(t);
    return out;
  };
  const auto exact = [&](double t, double sign) {
    return (v0 * t + 0.5 * v1 * std::sin(2.0 * t) + sign * 0.5 * kB * (Phi(t) - Phi0)) / kR;
  };
  // The rates' fourth and second derivatives: g⁗ = 16 v1 cos 2t / r, g'' = −4 v1 cos 2t / r.
  const double g4 = 16.0 * v1 / kR, g2 = 4.0 * v1 / kR;

  std::vector<double> errors, trapezoid_gaps;
  for (const int n : {41, 81, 161}) {
    const double h = 1.0 / (n - 1);
    const Samples s = sample(n, q, qd);
    const DriveMeasures m = compute_drive_measures(drive, *metric, s.t, s.q, s.qd);
    EXPECT_LE(m.slip, 1e-15);
    double error = 0.0;
    for (int i = 0; i < n; ++i) {
      error = std::max({error, std::abs(m.wheel_right[i] - exact(s.t[i], 1.0)),
                        std::abs(m.wheel_left[i] - exact(s.t[i], -1.0))});
    }
    // core/quadrature.h: |error| <= (19/720) h⁴ t max|g⁗|.
    EXPECT_LE(error, (19.0 / 720.0) * std::pow(h, 4) * g4 + 1e-14) << n;
    errors.push_back(error);

    // An independent quadrature: the trapezoid rule over 4× finer samples of the closed-form
    // rates, |error| <= (h_f²/12) t max|g''|.
    const int fine = 4 * (n - 1) + 1;
    const double hf = 1.0 / (fine - 1);
    double theta_r = 0.0, theta_l = 0.0, gap = 0.0;
    const auto rates = [&](double t) { return drive.wheel_rates(v(t), w(t)); };
    for (int j = 0; j + 1 < fine; ++j) {
      const Eigen::Vector2d a = rates(j * hf), b = rates((j + 1) * hf);
      theta_r += 0.5 * hf * (a[0] + b[0]);
      theta_l += 0.5 * hf * (a[1] + b[1]);
      if ((j + 1) % 4 == 0) {
        const int i = (j + 1) / 4;
        gap = std::max(
            {gap, std::abs(m.wheel_right[i] - theta_r), std::abs(m.wheel_left[i] - theta_l)});
      }
    }
    EXPECT_LE(gap, hf * hf / 12.0 * g2 + (19.0 / 720.0) * std::pow(h, 4) * g4 + 1e-14) << n;
    trapezoid_gaps.push_back(gap);
  }
  const double order1 = std::log2(errors[0] / errors[1]), order2 = std::log2(errors[1] / errors[2]);
  record("order1", order1);
  record("order2", order2);
  EXPECT_NEAR(order1, 4.0, 0.3);
  EXPECT_NEAR(order2, 4.0, 0.3);
  // The two quadratures converge to each other, at the trapezoid's second order.
  EXPECT_NEAR(std::log2(trapezoid_gaps[0] / trapezoid_gaps[1]), 2.0, 0.2);
  EXPECT_NEAR(std::log2(trapezoid_gaps[1] / trapezoid_gaps[2]), 2.0, 0.2);
}

TEST(DriveMeasures, EnergySplitOfAPlatformCarryingOneLink) {
  // A platform (mass m, yaw inertia I) carrying a one-link arm, revolute about the vertical at
  // the mount (c, 0, e) with a point mass m1 at distance L: the mass is at
  //   (X, Y) + Rz(Φ)(c, 0) + L (cos α, sin α),  α = Φ + θ,
  // with velocity V_b + V_a, V_b = (Ẋ, Ẏ) + Φ̇ (c n(Φ) + L n(α)) (the arm frozen),
  // V_a = θ̇ L n(α) (the platform still), n(β) = (−sin β, cos β). So
  //   q̇_bᵀ G_bb q̇_b = m (Ẋ² + Ẏ²) + I Φ̇² + m1 |V_b|²,  q̇_aᵀ G_aa q̇_a = m1 |V_a|²,
  //   coupling = 2 m1 V_b · V_a.
  const double m = 3.0, I = 0.4, m1 = 1.5, L = 0.7, c = 0.3, e = 0.2;
  const json config = {{"model", "mobile"},
                       {"base", {{"mass", m}, {"inertia", I}}},
                       {"arm",
                        {{"model", "dh"},
                         {"convention", "modified"},
                         {"links", {{{"name", "theta"}, {"mass", m1}, {"com", {L, 0.0, 0.0}}}}}}},
                       {"mount", {{"xyz", {c, 0.0, e}}}}};
  const auto robot = make_robot(config);
  ASSERT_EQ(robot->dof(), 4);
  const auto metric = kinetic_energy(*robot);
  // Any smooth motion (it slides: the split does not care).
  const auto q = [](double t) {
    Eigen::VectorXd out(4);
    out << 0.3 * t + 0.1 * std::sin(2.0 * t), -0.2 * t * t, 0.5 + 1.1 * t,
        -0.3 + 2.0 * t - 0.5 * t * t;
    return out;
  };
  const auto qd = [](double t) {
    Eigen::VectorXd out(4);
    out << 0.3 + 0.2 * std::cos(2.0 * t), -0.4 * t, 1.1, 2.0 - t;
    return out;
  };
  const int n = 101;
  const Samples s = sample(n, q, qd);
  const DriveMeasures measured =
      compute_drive_measures(*robot->drive_base(), *metric, s.t, s.q, s.qd);

  Eigen::VectorXd base(n), arm(n), coupling(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd qi = s.q.row(i).transpose(), qdi = s.qd.row(i).transpose();
    const double alpha = qi[2] + qi[3];
    const Eigen::Vector2d n_phi(-std::sin(qi[2]), std::cos(qi[2]));
    const Eigen::Vector2d n_alpha(-std::sin(alpha), std::cos(alpha));
    const Eigen::Vector2d Vb = Eigen::Vector2d(qdi[0], qdi[1]) + qdi[2] * (c * n_phi + L * n_alpha);
    const Eigen::Vector2d Va = qdi[3] * L * n_alpha;
    base[i] = m * (qdi[0] * qdi[0] + qdi[1] * qdi[1]) + I * qdi[2] * qdi[2] + m1 * Vb.squaredNorm();
    arm[i] = m1 * Va.squaredNorm();
    coupling[i] = 2.0 * m1 * Vb.dot(Va);
  }
  const double expected_base = simpson(base), expected_arm = simpson(arm);
  const double expected_coupling = simpson(coupling);
  ASSERT_GT(std::abs(expected_coupling), 0.1);  // a motion where the parts interact
  const double scale = expected_base + expected_arm + std::abs(expected_coupling);
  EXPECT_NEAR(measured.base_energy, expected_base, 1e-13 * scale);
  EXPECT_NEAR(measured.arm_energy, expected_arm, 1e-13 * scale);
  EXPECT_NEAR(measured.coupling_energy, expected_coupling, 1e-13 * scale);
  EXPECT_NEAR(measured.energy, expected_base + expected_arm + expected_coupling, 1e-13 * scale);
}

TEST(DriveMeasures, RefusesSamplesThatDoNotFit) {
  const auto robot = make_robot(paper_config());
  const auto metric = kinetic_energy(*robot);
  const DriveBase& drive = *robot->drive_base();
  const Samples s = Arc().samples(11);
  // Rows and widths.
  EXPECT_THROW(compute_drive_measures(drive, *metric, s.t, s.q.topRows(10), s.qd),
               std::invalid_argument);
  EXPECT_THROW(compute_drive_measures(drive, *metric, s.t, s.q, s.qd.leftCols(5)),
               std::invalid_argument);
  EXPECT_THROW(compute_drive_measures(drive, *metric, {0.0}, s.q.topRows(1), s.qd.topRows(1)),
               std::invalid_argument);
  // A metric of another robot, and a drive index beyond q.
  const auto platform = make_robot({{"model", "mobile"}});
  EXPECT_THROW(compute_drive_measures(drive, *kinetic_energy(*platform), s.t, s.q, s.qd),
               std::invalid_argument);
  DriveBase outside = drive;
  outside.phi = 6;
  EXPECT_THROW(compute_drive_measures(outside, *metric, s.t, s.q, s.qd), std::invalid_argument);
  // Unequal spacing.
  std::vector<double> t = s.t;
  t[3] += 0.01;
  EXPECT_THROW(compute_drive_measures(drive, *metric, t, s.q, s.qd), std::invalid_argument);
}

}  // namespace
}  // namespace geo
