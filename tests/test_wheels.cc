// The differential-drive platform (eq 14) and its two metrics: eq (16) as printed
// (paper_wheel) and the exact pullback JᵀJ (wheel_arc_length), docs/theory.md §7. Closed forms of
// both metrics and of det JᵀJ, exact derivatives against finite differences, the generic
// Christoffel route against the closed-form sprays, geodesics by shooting against the closed-form
// straight line, the singular set s = θr + θl = 0, IK, and the nonholonomic report (Finding 3).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/measures.h"
#include "metrics/arc_length.h"
#include "metrics/christoffel.h"
#include "metrics/paper_wheel.h"
#include "robots/differential_drive.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::central_difference;
using tests::central_difference4;
using tests::kFdTol;
using tests::max_abs;
using tests::record;
using tests::uniform;

constexpr int kTrials = 200;

/// The paper's values r = b = 1, and a wheel with r ≠ b so that r/b and r² are told apart.
const DifferentialDriveParams kUnit{1.0, 1.0};
const DifferentialDriveParams kSmall{0.3, 0.5};

/// k = (r s / b)², s = θr + θl.
double k_of(const Eigen::Vector2d& q, const DifferentialDriveParams& p) {
  const double u = p.r * (q[0] + q[1]) / p.b;
  return u * u;
}

/// Eq (16) as printed: G = diag((r²/4)(1 + (θr + θl)² r²/b²), (r²/4)(1 + (θr + θl)² r²/b²)).
Eigen::Matrix2d eq16(const Eigen::Vector2d& q, const DifferentialDriveParams& p) {
  const double r = p.r, b = p.b, s = q[0] + q[1];
  const double g = (r * r / 4.0) * (1.0 + s * s * r * r / (b * b));
  Eigen::Matrix2d G;
  G << g, 0.0, 0.0, g;
  return G;
}

/// The exact pullback of eq (14) in closed form (docs/theory.md §7, finding 2).
Eigen::Matrix2d exact_pullback(const Eigen::Vector2d& q, const DifferentialDriveParams& p) {
  const double k = k_of(q, p);
  Eigen::Matrix2d G;
  G << 1.0 + k, 1.0 - k, 1.0 - k, 1.0 + k;
  return (p.r * p.r / 4.0) * G;
}

Eigen::Vector2d random_wheels(std::mt19937& rng) {
  return tests::uniform_vector<2>(rng, -3.0, 3.0);
}

/// A configuration with |s| >= 0.2, so that k >= (0.2 r / b)² keeps the exact metric regular.
Eigen::Vector2d random_regular_wheels(std::mt19937& rng) {
  for (;;) {
    const Eigen::Vector2d q = random_wheels(rng);
    if (std::abs(q[0] + q[1]) >= 0.2) return q;
  }
}

Eigen::Matrix2d tensor(const Metric& metric, const Eigen::Vector2d& q) {
  Eigen::MatrixXd G(2, 2);
  metric.tensor(q, G);
  return G;
}

/// Both metrics on one drive.
struct Wheels {
  explicit Wheels(const DifferentialDriveParams& p)
      : drive(p), paper(p.r, p.b), exact(drive, "wheel_arc_length") {}
  DifferentialDrive drive;
  PaperWheelMetric paper;
  ArcLengthMetric exact;
};

// ---------------------------------------------------------------------------------------------
// The task map, eq (14)

TEST(DifferentialDrive, PositionMatchesEq14) {
  std::mt19937 rng(14);
  for (const DifferentialDriveParams& p : {kUnit, kSmall}) {
    const DifferentialDrive drive(p);
    for (int trial = 0; trial < kTrials; ++trial) {
      const Eigen::Vector2d q = random_wheels(rng);
      TaskJet jet;
      drive.evaluate(q, jet);
      const double Phi = (p.r / p.b) * (q[0] - q[1]), s = q[0] + q[1];
      ASSERT_EQ(jet.p.size(), 2);
      EXPECT_NEAR(jet.p[0], -(p.r / 2.0) * std::sin(Phi) * s, 1e-14);
      EXPECT_NEAR(jet.p[1], (p.r / 2.0) * std::cos(Phi) * s, 1e-14);
      EXPECT_EQ(drive.heading(q), Phi);
    }
  }
}

TEST(DifferentialDrive, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(15);
  double worst_J = 0.0, worst_dJ = 0.0, worst_T = 0.0, worst_symmetry = 0.0;
  for (const DifferentialDriveParams& p : {kUnit, kSmall}) {
    const DifferentialDrive drive(p);
    for (int trial = 0; trial < kTrials; ++trial) {
      const Eigen::VectorXd q = random_wheels(rng);
      const Eigen::VectorXd v = tests::uniform_vector<2>(rng, -1.0, 1.0);
      TaskJet jet;
      drive.evaluate(q, jet);
      TaskMat T;
      drive.third_derivative_vv(q, v, T);
      ASSERT_EQ(T.rows(), 2);
      ASSERT_EQ(T.cols(), 2);
      const auto position = [&](const Eigen::VectorXd& x) {
        TaskJet j;
        drive.evaluate(x, j);
        return Eigen::VectorXd(j.p);
      };
      const auto jacobian = [&](const Eigen::VectorXd& x) {
        TaskJet j;
        drive.evaluate(x, j);
        return Eigen::MatrixXd(j.J);
      };
      // h(q) = Σ_ij ∂²f/∂q_i∂q_j v_i v_j, whose gradient is T.
      const auto h = [&](const Eigen::VectorXd& x) {
        TaskJet j;
        drive.evaluate(x, j);
        return Eigen::VectorXd(v[0] * (j.dJ[0] * v) + v[1] * (j.dJ[1] * v));
      };
      const double scale = 1.0 + jet.p.norm() + max_abs(jet.J) + h(q).norm();
      for (int k = 0; k < 2; ++k) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(2, k);
        worst_J =
            std::max(worst_J, (central_difference(position, q, e) - jet.J.col(k)).norm() / scale);
        worst_dJ =
            std::max(worst_dJ, max_abs(central_difference(jacobian, q, e) - jet.dJ[k]) / scale);
        worst_T = std::max(worst_T, (central_difference(h, q, e) - T.col(k)).norm() / scale);
        for (int j = 0; j < 2; ++j) {
          worst_symmetry = std::max(worst_symmetry, (jet.dJ[k].col(j) - jet.dJ[j].col(k)).norm());
        }
      }
    }
  }
  record("worst_J", worst_J);
  record("worst_dJ", worst_dJ);
  record("worst_T", worst_T);
  EXPECT_LE(worst_J, kFdTol);
  EXPECT_LE(worst_dJ, kFdTol);
  EXPECT_LE(worst_T, kFdTol);
  EXPECT_LE(worst_symmetry, 1e-14);
}

// ---------------------------------------------------------------------------------------------
// The metrics in closed form (eq 16 and docs/theory.md §7, finding 2)

TEST(WheelMetrics, ClosedForms) {
  std::mt19937 rng(16);
  double worst_paper = 0.0, worst_exact = 0.0, worst_pullback = 0.0, worst_det = 0.0;
  double worst_diagonal = 0.0;
  for (const DifferentialDriveParams& p : {kUnit, kSmall}) {
    const Wheels w(p);
    for (int trial = 0; trial < kTrials; ++trial) {
      const Eigen::Vector2d q = random_wheels(rng);
      const double k = k_of(q, p), scale = p.r * p.r * (1.0 + k);
      const Eigen::Matrix2d G_exact = tensor(w.exact, q);
      worst_paper = std::max(worst_paper, max_abs(tensor(w.paper, q) - eq16(q, p)) / scale);
      worst_exact = std::max(worst_exact, max_abs(G_exact - exact_pullback(q, p)) / scale);
      // Eq (16) is the diagonal of the exact pullback, and nothing else.
      const Eigen::Matrix2d diagonal = exact_pullback(q, p).diagonal().asDiagonal();
      worst_diagonal = std::max(worst_diagonal, max_abs(eq16(q, p) - diagonal) / scale);
      TaskJet jet;
      w.drive.evaluate(q, jet);
      const Eigen::Matrix2d JtJ = jet.J.transpose() * jet.J;
      worst_pullback = std::max(worst_pullback, max_abs(JtJ - exact_pullback(q, p)) / scale);
      // det = (r⁴/16)((1 + k)² − (1 − k)²) = r⁴ k / 4; the cancellation costs ε (r² (1 + k))².
      worst_det = std::max(worst_det, std::abs(G_exact.determinant() - std::pow(p.r, 4) * k / 4.0) /
                                          (scale * scale));
    }
  }
  record("worst_paper", worst_paper);
  record("worst_exact", worst_exact);
  record("worst_det", worst_det);
  EXPECT_LE(worst_paper, 1e-14);
  EXPECT_LE(worst_exact, 1e-14);
  EXPECT_LE(worst_pullback, 1e-14);
  EXPECT_LE(worst_diagonal, 1e-15);
  EXPECT_LE(worst_det, 1e-14);
  EXPECT_EQ(Wheels(kUnit).paper.name(), "paper_wheel");
  EXPECT_EQ(Wheels(kUnit).exact.name(), "wheel_arc_length");
  EXPECT_TRUE(Wheels(kUnit).exact.straight_line_geodesics());
  EXPECT_FALSE(Wheels(kUnit).paper.straight_line_geodesics());
}

/// For one metric: ∂G against finite differences of G, the closed-form spray against the
/// generic Christoffel route, and the tangent map against fourth-order differences of the spray.
void check_connection(const Metric& metric, unsigned seed) {
  SCOPED_TRACE(std::string(metric.name()));
  std::mt19937 rng(seed);
  double worst_dG = 0.0, worst_routes = 0.0, worst_tangent = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::VectorXd q = random_regular_wheels(rng);
    const Eigen::VectorXd v = tests::uniform_vector<2>(rng, -1.0, 1.0);
    Eigen::MatrixXd G(2, 2);
    std::vector<Eigen::MatrixXd> dG;
    metric.tensor_derivatives(q, G, dG);
    ASSERT_EQ(Eigen::Matrix2d(G), tensor(metric, q));
    const auto g = [&](const Eigen::VectorXd& x) {
      Eigen::MatrixXd out(2, 2);
      metric.tensor(x, out);
      return out;
    };
    for (int k = 0; k < 2; ++k) {
      const Eigen::MatrixXd fd = central_difference(g, q, Eigen::VectorXd::Unit(2, k));
      worst_dG = std::max(worst_dG, max_abs(fd - dG[k]) / (1.0 + max_abs(G)));
    }

    Eigen::VectorXd a(2), a_generic(2);
    ASSERT_TRUE(metric.acceleration(q, v, a));
    ASSERT_TRUE(christoffel_acceleration(metric, q, v, a_generic));
    worst_routes = std::max(worst_routes, (a - a_generic).norm() / (1.0 + a.norm()));

    Eigen::MatrixXd dq(2, 5), dv(2, 5), da(2, 5);
    dq << Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Identity(), v;
    dv << Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Zero(), a;
    Eigen::VectorXd a_tangent(2);
    ASSERT_TRUE(metric.acceleration_tangent(q, v, dq, dv, a_tangent, da));
    ASSERT_LE((a_tangent - a).norm(), 1e-14 * (1.0 + a.norm()));
    const auto spray = [&](const Eigen::VectorXd& x) {
      Eigen::VectorXd out(2);
      EXPECT_TRUE(metric.acceleration(x.head(2), x.tail(2), out));
      return out;
    };
    Eigen::VectorXd x(4);
    x << q, v;
    for (int c = 0; c < 5; ++c) {
      Eigen::VectorXd dir(4);
      dir << dq.col(c), dv.col(c);
      const Eigen::VectorXd fd = central_difference4(spray, x, dir);
      worst_tangent =
          std::max(worst_tangent, (fd - da.col(c)).norm() / (1.0 + da.col(c).norm() + a.norm()));
    }
  }
  record("worst_dG", worst_dG);
  record("worst_routes", worst_routes);
  record("worst_tangent", worst_tangent);
  EXPECT_LE(worst_dG, kFdTol);
  // The generic route solves with G, of condition number up to 1/k = (b / (0.2 r))² ≈ 70.
  EXPECT_LE(worst_routes, 1e-12);
  EXPECT_LE(worst_tangent, kFdTol);
}

TEST(WheelMetrics, ConnectionUnitWheels) {
  const Wheels w(kUnit);
  check_connection(w.paper, 21);
  check_connection(w.exact, 22);
}

TEST(WheelMetrics, ConnectionSmallWheelsWideTrack) {
  const Wheels w(kSmall);
  check_connection(w.paper, 23);
  check_connection(w.exact, 24);
}

// Eq (16) is conformally flat, G = φ I: metric compatibility ∂_k g_ij = Γˡ_ki g_lj + Γˡ_kj g_il
// holds for the second-kind symbols the generic route builds from its ∂G.
TEST(WheelMetrics, PaperWheelMetricCompatibility) {
  std::mt19937 rng(25);
  const Wheels w(kSmall);
  double worst = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::Vector2d q = random_wheels(rng);
    Eigen::MatrixXd G(2, 2);
    std::vector<Eigen::MatrixXd> dG, gamma;
    w.paper.tensor_derivatives(q, G, dG);
    ASSERT_TRUE(christoffel_second_kind(w.paper, q, gamma));
    for (int k = 0; k < 2; ++k)
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
          double rhs = 0.0;
          for (int l = 0; l < 2; ++l) rhs += gamma[l](k, i) * G(l, j) + gamma[l](k, j) * G(i, l);
          worst = std::max(worst, std::abs(dG[k](i, j) - rhs) / (1.0 + max_abs(dG[k])));
        }
  }
  EXPECT_LE(worst, 1e-14);
}

// ---------------------------------------------------------------------------------------------
// Inverse kinematics

TEST(DifferentialDrive, InverseKinematicsRoundTrip) {
  std::mt19937 rng(30);
  for (const DifferentialDriveParams& p : {kUnit, kSmall}) {
    const DifferentialDrive drive(p);
    const double period = 2.0 * std::numbers::pi * p.b / p.r;
    for (int trial = 0; trial < kTrials; ++trial) {
      const Eigen::Vector2d q = random_regular_wheels(rng);
      TaskJet jet;
      drive.evaluate(q, jet);
      const bool forward = q[0] + q[1] > 0.0;
      const IkResult ik =
          position_ik(drive, jet.p, {{"direction", forward ? "forward" : "backward"}});
      ASSERT_TRUE(ik.ok) << ik.message;
      EXPECT_NEAR(ik.q[0] + ik.q[1], q[0] + q[1], 1e-13);
      // θr − θl is recovered modulo the period 2π b / r of Φ; nearest_equivalent restores it.
      const Vec back = drive.nearest_equivalent(ik.q, q);
      EXPECT_LE((Eigen::Vector2d(back) - q).norm(), 1e-12) << "q = " << q.transpose();
      const double shifts = ((ik.q[0] - ik.q[1]) - (q[0] - q[1])) / period;
      EXPECT_NEAR(shifts, std::round(shifts), 1e-12);
      // The other branch reaches the same point with the opposite s.
      const IkResult other =
          position_ik(drive, jet.p, {{"direction", forward ? "backward" : "forward"}});
      ASSERT_TRUE(other.ok);
      EXPECT_NEAR(other.q[0] + other.q[1], -(q[0] + q[1]), 1e-13);
      TaskJet jet_other;
      drive.evaluate(other.q, jet_other);
      EXPECT_LE((jet_other.p - jet.p).norm(), 1e-13);
    }
  }
  // The default branch is forward.
  const DifferentialDrive drive(kUnit);
  const IkResult ik = position_ik(drive, Eigen::Vector2d(0.3, -0.4), {});
  ASSERT_TRUE(ik.ok);
  EXPECT_NEAR(ik.q[0] + ik.q[1], 1.0, 1e-15);
  const IkResult origin = position_ik(drive, Eigen::Vector2d(0.0, 0.0), {});
  EXPECT_FALSE(origin.ok);
  EXPECT_NE(origin.message.find("heading"), std::string::npos) << origin.message;
  EXPECT_NE(origin.message.find("singular"), std::string::npos) << origin.message;
}

TEST(DifferentialDrive, NearestEquivalentIsTheNearestSamePose) {
  std::mt19937 rng(31);
  const DifferentialDrive drive(kSmall);
  const double half = std::numbers::pi * kSmall.b / kSmall.r;  // shift of θr and of −θl
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::Vector2d q = random_wheels(rng) * 10.0, ref = random_wheels(rng);
    const Eigen::Vector2d near = drive.nearest_equivalent(q, ref);
    TaskJet a, b;
    drive.evaluate(q, a);
    drive.evaluate(near, b);
    EXPECT_LE((a.p - b.p).norm(), 1e-12);
    EXPECT_NEAR(near[0] + near[1], q[0] + q[1], 1e-12);
    for (const double step : {-1.0, 1.0}) {
      const Eigen::Vector2d neighbour = near + step * half * Eigen::Vector2d(1.0, -1.0);
      EXPECT_LE((near - ref).norm(), (neighbour - ref).norm() + 1e-12);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The nonholonomic report (docs/theory.md §7, finding 3)

/// Samples of q(t) and q̇(t) at n equally spaced t on [0, 1].
template <class Q, class Qd>
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> sampled(int n, const Q& q, const Qd& qd) {
  Eigen::MatrixXd Q_s(n, 2), Qd_s(n, 2);
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    Q_s.row(i) = q(t).transpose();
    Qd_s.row(i) = qd(t).transpose();
  }
  return {Q_s, Qd_s};
}

TEST(DifferentialDrive, NonholonomicReportAgreesWhenHeadingIsConstant) {
  // θr − θl = 0.7 throughout, s(t) = 0.6 + 2 (t² + sin 3t): the real platform drives straight
  // along the heading and ends where eq (14) puts it.
  for (const DifferentialDriveParams& p : {kUnit, kSmall}) {
    const DifferentialDrive drive(p);
    const auto q = [](double t) {
      const double theta_r = 0.65 + t * t + std::sin(3.0 * t);
      return Eigen::Vector2d(theta_r, theta_r - 0.7);
    };
    const auto qd = [](double t) {
      const double w = 2.0 * t + 3.0 * std::cos(3.0 * t);
      return Eigen::Vector2d(w, w);
    };
    const auto [Q, Qd] = sampled(201, q, qd);
    const auto report = drive.trajectory_report(Q, Qd);
    ASSERT_EQ(report.size(), 2u);
    // The two velocities differ by (r/2) s Φ̇ e'(Φ), zero here at every sample.
    EXPECT_LE(report.at("nonholonomic_end_error"), 1e-12);
    EXPECT_LE(report.at("nonholonomic_max_deviation"), 1e-12);
  }
}

TEST(DifferentialDrive, NonholonomicReportMatchesCircularArc) {
  // θr = θr0 + α t, θl = θl0 + β t: the real platform turns at Φ̇ = ω = (r/b)(α − β) with speed
  // u = (r/2)(α + β), along a circle: X(t) = X0 + (u/ω)(cos Φ(t) − cos Φ0),
  // Y(t) = Y0 + (u/ω)(sin Φ(t) − sin Φ0). Eq (14) instead puts it at (r s(t)/2) e(Φ(t)).
  const DifferentialDriveParams p = kSmall;
  const DifferentialDrive drive(p);
  const double alpha = 2.0, beta = -1.0, q0r = 0.8, q0l = 0.5;
  const double omega = (p.r / p.b) * (alpha - beta), u = 0.5 * p.r * (alpha + beta);
  const auto q = [&](double t) { return Eigen::Vector2d(q0r + alpha * t, q0l + beta * t); };
  const auto qd = [&](double) { return Eigen::Vector2d(alpha, beta); };
  TaskJet start;
  drive.evaluate(q(0.0), start);
  const double Phi0 = drive.heading(q(0.0));
  double expected_end = 0.0, expected_max = 0.0;
  const int n = 201;
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1), Phi = Phi0 + omega * t;
    const Eigen::Vector2d real(start.p[0] + (u / omega) * (std::cos(Phi) - std::cos(Phi0)),
                               start.p[1] + (u / omega) * (std::sin(Phi) - std::sin(Phi0)));
    TaskJet jet;
    drive.evaluate(q(t), jet);
    const double d = (real - Eigen::Vector2d(jet.p)).norm();
    expected_max = std::max(expected_max, d);
    if (i + 1 == n) expected_end = d;
  }
  ASSERT_GT(expected_end, 0.05);  // a case where the two models really differ
  const auto [Q, Qd] = sampled(n, q, qd);
  const auto report = drive.trajectory_report(Q, Qd);
  record("end_error", report.at("nonholonomic_end_error"));
  // The defect (r/2) s ω (cos Φ, sin Φ), s ≤ 2.3, ω = 1.8, has fourth derivative ≲ 15; the
  // local-cubic rule's global error is ≈ (11/720) h⁴ ≈ 1e-11 per unit of it at h = 1/200.
  EXPECT_NEAR(report.at("nonholonomic_end_error"), expected_end, 2e-10);
  EXPECT_NEAR(report.at("nonholonomic_max_deviation"), expected_max, 2e-10);

  // Fourth order: halving the spacing divides the quadrature error by about 16.
  std::vector<double> errors;
  for (const int m : {21, 41, 81}) {
    const auto [Qm, Qdm] = sampled(m, q, qd);
    errors.push_back(
        std::abs(drive.trajectory_report(Qm, Qdm).at("nonholonomic_end_error") - expected_end));
  }
  const double order1 = std::log2(errors[0] / errors[1]), order2 = std::log2(errors[1] / errors[2]);
  record("order1", order1);
  record("order2", order2);
  EXPECT_NEAR(order1, 4.0, 0.3);
  EXPECT_NEAR(order2, 4.0, 0.3);
}

// ---------------------------------------------------------------------------------------------
// Geodesics by shooting

constexpr int kSamples = 201;

BvpResult shoot(const Metric& metric, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1) {
  ShootingOptions options;
  options.tol = 1e-12;
  Shooting shooting(options, std::make_unique<Rk4>(400));
  std::vector<double> t(kSamples);
  for (int i = 0; i < kSamples; ++i)
    t[static_cast<size_t>(i)] = static_cast<double>(i) / (kSamples - 1);
  return shooting.solve(BvpProblem{&metric, q0, q1, std::move(t)});
}

/// The exact metric's geodesic: the platform point moves along p0 + t (p1 − p0) at constant
/// speed, and q(t) is its IK on the forward branch, kept continuous in θr − θl.
void check_straight_drive(const DifferentialDriveParams& p, const Eigen::Vector2d& q0,
                          const Eigen::Vector2d& q1) {
  const Wheels w(p);
  TaskJet j0, j1;
  w.drive.evaluate(q0, j0);
  w.drive.evaluate(q1, j1);
  const Eigen::Vector2d p0 = j0.p, p1 = j1.p;
  // The segment keeps away from the origin, the singular set.
  const double t_near = std::clamp(-p0.dot(p1 - p0) / (p1 - p0).squaredNorm(), 0.0, 1.0);
  ASSERT_GT((p0 + t_near * (p1 - p0)).norm(), 0.1 * p.r);

  const BvpResult exact = shoot(w.exact, q0, q1);
  ASSERT_EQ(exact.status, SolveStatus::kConverged) << exact.message;
  double worst_q = 0.0;
  Eigen::VectorXd previous = q0;
  for (int i = 0; i < kSamples; ++i) {
    const double t = exact.trajectory.t[static_cast<size_t>(i)];
    const IkResult ik = position_ik(w.drive, p0 + t * (p1 - p0), {{"direction", "forward"}});
    ASSERT_TRUE(ik.ok) << ik.message;
    previous = w.drive.nearest_equivalent(ik.q, previous);
    worst_q =
        std::max(worst_q, (exact.trajectory.q.row(i).transpose() - previous).cwiseAbs().maxCoeff());
  }
  const Measures m_exact =
      compute_measures(w.exact, exact.trajectory, task_points(w.drive, 0, exact.trajectory.q), q1);
  record("exact_worst_q", worst_q);
  record("exact_straightness", m_exact.straightness);
  EXPECT_LE(worst_q, 1e-8);
  EXPECT_LE(m_exact.straightness, 1e-9);
  EXPECT_NEAR(m_exact.length, (p1 - p0).norm(), 1e-9);

  // Eq (16)'s geodesic between the same wheel angles bends the platform path.
  const BvpResult paper = shoot(w.paper, q0, q1);
  ASSERT_EQ(paper.status, SolveStatus::kConverged) << paper.message;
  const Measures m_paper =
      compute_measures(w.paper, paper.trajectory, task_points(w.drive, 0, paper.trajectory.q), q1);
  record("paper_straightness", m_paper.straightness);
  record("paper_speed_variation", m_paper.speed_variation);
  EXPECT_LE(m_paper.speed_variation, 1e-6);  // still a geodesic of its own metric
  EXPECT_GT(m_paper.straightness, 1e-2 * (p1 - p0).norm());

  const auto report_exact = w.drive.trajectory_report(exact.trajectory.q, exact.trajectory.qd);
  const auto report_paper = w.drive.trajectory_report(paper.trajectory.q, paper.trajectory.qd);
  record("exact_nonholonomic_end_error", report_exact.at("nonholonomic_end_error"));
  record("exact_nonholonomic_max_deviation", report_exact.at("nonholonomic_max_deviation"));
  record("paper_nonholonomic_end_error", report_paper.at("nonholonomic_end_error"));
  record("paper_nonholonomic_max_deviation", report_paper.at("nonholonomic_max_deviation"));
}

TEST(WheelGeodesics, ExactMetricDrivesStraightPaperMetricDoesNot) {
  check_straight_drive(kUnit, Eigen::Vector2d(1.0, 0.6), Eigen::Vector2d(2.2, 1.1));
}

TEST(WheelGeodesics, ExactMetricDrivesStraightSmallWheels) {
  check_straight_drive(kSmall, Eigen::Vector2d(1.0, 0.6), Eigen::Vector2d(2.2, 1.1));
}

TEST(WheelGeodesics, LineThroughTheOriginIsSingularForTheExactMetricOnly) {
  const Wheels w(kUnit);
  const Eigen::Vector2d q0(1.0, 1.0), q1(-1.0, -1.0);
  TaskJet j0, j1;
  w.drive.evaluate(q0, j0);
  w.drive.evaluate(q1, j1);
  // (0, 1) to (0, −1): the segment passes through the origin at t = 1/2.
  EXPECT_LE((Eigen::Vector2d(j0.p) - Eigen::Vector2d(0.0, 1.0)).norm(), 1e-15);
  EXPECT_LE((Eigen::Vector2d(j1.p) - Eigen::Vector2d(0.0, -1.0)).norm(), 1e-15);
  EXPECT_LE((0.5 * (j0.p + j1.p)).norm(), 1e-15);

  const BvpResult exact = shoot(w.exact, q0, q1);
  EXPECT_EQ(exact.status, SolveStatus::kSingularMetric) << exact.message;
  EXPECT_NE(exact.message.find("singular"), std::string::npos) << exact.message;
  EXPECT_TRUE(exact.initial_velocity.allFinite());
  EXPECT_LE(metric_rcond(w.exact, Eigen::Vector2d(0.4, -0.4)), 1e-15);

  // Eq (16) is regular at s = 0 (1 + k >= 1): its geodesic passes through the origin.
  Eigen::VectorXd a(2);
  EXPECT_TRUE(w.paper.acceleration(Eigen::Vector2d(0.4, -0.4), Eigen::Vector2d(0.3, 0.1), a));
  EXPECT_TRUE(
      christoffel_acceleration(w.paper, Eigen::Vector2d(0.4, -0.4), Eigen::Vector2d(0.3, 0.1), a));
  EXPECT_NEAR(metric_rcond(w.paper, Eigen::Vector2d(0.4, -0.4)), 1.0, 1e-15);
  const BvpResult paper = shoot(w.paper, q0, q1);
  ASSERT_EQ(paper.status, SolveStatus::kConverged) << paper.message;
  ASSERT_TRUE(paper.trajectory.q.allFinite());
  // By symmetry θr = θl throughout, so the platform stays on the Y axis.
  EXPECT_LE(max_abs(paper.trajectory.q.col(0) - paper.trajectory.q.col(1)), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Configuration

nlohmann::json parse(const char* text) { return parse_config(text, "test"); }

TEST(WheelConfig, RejectsNonPositiveRadiusAndTrack) {
  for (const auto& [text, field] :
       {std::pair{R"({"model": "differential_drive", "r": 0})", "robot.r"},
        std::pair{R"({"model": "differential_drive", "b": -1})", "robot.b"}}) {
    const nlohmann::json node = parse(text);
    Params params(node, "robot", nullptr);
    params.string("model");
    try {
      robot_registry().find("differential_drive", "robot.model").make(params, "");
      ADD_FAILURE() << "accepted " << text;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.path(), field) << e.what();
    }
  }
}

TEST(WheelConfig, WheelMetricsNeedTheDifferentialDrive) {
  const PaperMobile3r arm{PaperMobile3rParams{}};
  for (const char* type : {"paper_wheel", "wheel_arc_length"}) {
    const nlohmann::json node = {{"type", type}};
    Params params(node, "metric", nullptr);
    params.string("type");
    try {
      metric_registry().find(type, "metric.type").make(params, arm);
      ADD_FAILURE() << type << " accepted paper_mobile_3r";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.path(), "metric.type");
      EXPECT_EQ(std::string(e.what()),
                "metric.type: " + std::string(type) +
                    " needs robot model differential_drive, got paper_mobile_3r");
    }
  }
  // On the drive they take r and b from it.
  const DifferentialDrive drive(kSmall);
  const nlohmann::json node = {{"type", "paper_wheel"}};
  Params params(node, "metric", nullptr);
  const std::unique_ptr<Metric> metric =
      metric_registry().find("paper_wheel", "metric.type").make(params, drive);
  const Eigen::Vector2d q(0.4, 0.9);
  EXPECT_LE(max_abs(tensor(*metric, q) - eq16(q, kSmall)), 1e-15);
  const nlohmann::json exact_node = {{"type", "wheel_arc_length"}, {"singular_rcond", 1e-9}};
  Params exact_params(exact_node, "metric", nullptr);
  const std::unique_ptr<Metric> exact =
      metric_registry().find("wheel_arc_length", "metric.type").make(exact_params, drive);
  EXPECT_EQ(exact->name(), "wheel_arc_length");
  EXPECT_EQ(exact->singular_rcond(), 1e-9);
  EXPECT_LE(max_abs(tensor(*exact, q) - exact_pullback(q, kSmall)), 1e-15);
}

}  // namespace
}  // namespace geo
