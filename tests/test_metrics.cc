// The arc-length metric of the paper's 3R arm (eq 17-19) and its connection: closed forms of G
// and det G, exact task-map derivatives against finite differences and automatic
// differentiation, the Christoffel identities, and agreement of the pullback and generic routes
// to the geodesic acceleration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <numbers>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <unsupported/Eigen/AutoDiff>

#include "metrics/arc_length.h"
#include "metrics/christoffel.h"
#include "robots/paper_mobile_3r.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::away_from_singularities;
using tests::central_difference;
using tests::kEps;
using tests::kFdTol;
using tests::max_abs;
using tests::random_angles;
using tests::random_params;
using tests::random_regular_angles;
using tests::random_vector;
using tests::record;
using tests::wrist_radius;

constexpr int kTrials = 1000;

/// Eq (19) as printed: the metric for unit links.
Eigen::Matrix3d eq19(const Eigen::Vector3d& q) {
  const double c2 = std::cos(q[1]), c3 = std::cos(q[2]), c23 = std::cos(q[1] + q[2]);
  Eigen::Matrix3d G;
  G << (c2 + c23) * (c2 + c23), 0.0, 0.0,  //
      0.0, 2.0 + 2.0 * c3, 1.0 + c3,       //
      0.0, 1.0 + c3, 1.0;
  return G;
}

/// JᵀJ of eq (17) for link lengths l2, l3, in closed form; templated so that AutoDiff can
/// differentiate it independently of the task map's hand-written derivatives.
template <class T>
Eigen::Matrix<T, 3, 3> closed_form_metric(const Eigen::Matrix<T, 3, 1>& q, double l2, double l3) {
  using std::cos;
  const T c2 = cos(q[1]), c3 = cos(q[2]), c23 = cos(q[1] + q[2]);
  const T r = l2 * c2 + l3 * c23;
  Eigen::Matrix<T, 3, 3> G;
  G(0, 0) = r * r;
  G(0, 1) = G(1, 0) = G(0, 2) = G(2, 0) = T(0.0);
  G(1, 1) = T(l2 * l2 + l3 * l3) + (2.0 * l2 * l3) * c3;
  G(1, 2) = G(2, 1) = T(l3 * l3) + (l2 * l3) * c3;
  G(2, 2) = T(l3 * l3);
  return G;
}

Eigen::Matrix3d tensor(const Metric& metric, const Eigen::Vector3d& q) {
  Eigen::MatrixXd G(3, 3);
  metric.tensor(q, G);
  return G;
}

/// Scale of G's entries: |G_ij| <= (l2 + l3)².
double metric_scale(const PaperMobile3rParams& p) { return (p.l2 + p.l3) * (p.l2 + p.l3); }

// ---------------------------------------------------------------------------------------------
// G in closed form (eq 19)

TEST(ArcLengthMetric, Eq19EqualsPullbackForUnitLinks) {
  std::mt19937 rng(19);
  const PaperMobile3r robot{PaperMobile3rParams{}};  // the paper's values: d = h = 1, unit links
  const ArcLengthMetric metric(robot);
  double worst = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::Vector3d q = random_angles(rng);
    worst = std::max(worst, (tensor(metric, q) - eq19(q)).cwiseAbs().maxCoeff());
  }
  // Entries are at most 4 and each is a sum of three products: rounding is a few ε · 4.
  record("worst", worst);
  EXPECT_LE(worst, 1e-12);
}

TEST(ArcLengthMetric, ClosedFormForGeneralLinkLengthsAndPoses) {
  std::mt19937 rng(20);
  double worst = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::Vector3d q = random_angles(rng);
    const Eigen::Matrix3d error = tensor(metric, q) - closed_form_metric(q, p.l2, p.l3);
    worst = std::max(worst, error.cwiseAbs().maxCoeff() / metric_scale(p));
  }
  record("worst", worst);
  EXPECT_LE(worst, 1e-12);
}

TEST(ArcLengthMetric, InvariantToPlatformPoseAndArmOffset) {
  std::mt19937 rng(21);
  double worst_G = 0.0, worst_dG = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams moved = random_params(rng);
    PaperMobile3rParams home;
    home.l2 = moved.l2;
    home.l3 = moved.l3;
    home.d = home.h = 0.0;
    const PaperMobile3r robot_moved(moved), robot_home(home);
    const ArcLengthMetric metric_moved(robot_moved), metric_home(robot_home);
    const Eigen::Vector3d q = random_angles(rng);
    Eigen::MatrixXd G_moved(3, 3), G_home(3, 3);
    std::vector<Eigen::MatrixXd> dG_moved, dG_home;
    metric_moved.tensor_derivatives(q, G_moved, dG_moved);
    metric_home.tensor_derivatives(q, G_home, dG_home);
    const double scale = metric_scale(moved);
    worst_G = std::max(worst_G, max_abs(G_moved - G_home) / scale);
    for (int k = 0; k < 3; ++k) {
      worst_dG = std::max(worst_dG, max_abs(dG_moved[k] - dG_home[k]) / scale);
    }
  }
  // Rz(φ) is orthogonal, so JᵀRᵀRJ = JᵀJ up to the rounding of R (a few ε).
  record("worst_G", worst_G);
  EXPECT_LE(worst_G, 1e-12);
  record("worst_dG", worst_dG);
  EXPECT_LE(worst_dG, 1e-12);
}

TEST(ArcLengthMetric, SymmetricPositiveDefiniteWithClosedFormEigenvalues) {
  std::mt19937 rng(22);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::Vector3d q = random_regular_angles(rng, p, 0.05);
    const Eigen::Matrix3d G = tensor(metric, q);
    const double scale = metric_scale(p);
    ASSERT_LE(max_abs(G - G.transpose()), 1e-14 * scale);
    const Eigen::LLT<Eigen::Matrix3d> llt(G);
    ASSERT_EQ(llt.info(), Eigen::Success) << "q = " << q.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(G);
    ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0);
    // G is block diagonal: r² and the eigenvalues of the (θ2, θ3) block [[a, b], [b, c]].
    const double a = p.l2 * p.l2 + p.l3 * p.l3 + 2.0 * p.l2 * p.l3 * std::cos(q[2]);
    const double b = p.l3 * p.l3 + p.l2 * p.l3 * std::cos(q[2]), c = p.l3 * p.l3;
    const double r = wrist_radius(p, q);
    const double mean = 0.5 * (a + c), radius = std::hypot(0.5 * (a - c), b);
    // λ− = det / λ+ avoids the cancellation in mean − radius.
    const double det_block = std::pow(p.l2 * p.l3 * std::sin(q[2]), 2);
    Eigen::Vector3d expected(r * r, det_block / (mean + radius), mean + radius);
    std::sort(expected.begin(), expected.end());
    // Eigenvalues of a symmetric matrix are computed to an absolute accuracy of a few ε ‖G‖.
    EXPECT_LE((eig.eigenvalues() - expected).cwiseAbs().maxCoeff(), 1e-13 * scale)
        << "q = " << q.transpose();
  }
}

TEST(ArcLengthMetric, DeterminantClosedForm) {
  std::mt19937 rng(23);
  double worst = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::Vector3d q = random_angles(rng);
    const Eigen::Matrix3d G = tensor(metric, q);
    const double r = wrist_radius(p, q);
    const double expected = r * r * std::pow(p.l2 * p.l3 * std::sin(q[2]), 2);
    // det G = G11 (G22 G33 − G23²) up to rounding; the cofactor expansion loses at most a few
    // ε of the magnitudes of the products it cancels, |G11| (|G22 G33| + G23²), plus the
    // rounding-level G12, G13 (≈ ε ‖G‖) times their cofactors, ≈ ε ‖G‖³.
    const double magnitude = std::abs(G(0, 0)) * (std::abs(G(1, 1) * G(2, 2)) + G(1, 2) * G(1, 2)) +
                             kEps * std::pow(metric_scale(p), 3);
    worst = std::max(worst, std::abs(G.determinant() - expected) / magnitude);
  }
  record("worst", worst);
  EXPECT_LE(worst, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// The task map's exact derivatives (eq 17)

TEST(PaperMobile3r, PositionMatchesEq17) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const Eigen::Vector3d q = random_angles(rng);
    TaskJet jet;
    robot.task_map().evaluate(q, jet);
    const double r = wrist_radius(p, q);
    const Eigen::Vector3d platform(std::cos(q[0]) * r - p.d, std::sin(q[0]) * r,
                                   p.l2 * std::sin(q[1]) + p.l3 * std::sin(q[1] + q[2]) + p.h);
    const Eigen::Vector3d expected =
        Eigen::Vector3d(p.x, p.y, p.z) +
        Eigen::AngleAxisd(p.phi, Eigen::Vector3d::UnitZ()).toRotationMatrix() * platform;
    ASSERT_EQ(jet.p.size(), 3);
    EXPECT_LE((Eigen::Vector3d(jet.p) - expected).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(PaperMobile3r, JacobianMatchesFiniteDifferencesOfPosition) {
  const double worst = tests::worst_jacobian_error(24, tests::end_effector);
  record("worst_relative_error", worst);
  EXPECT_LE(worst, kFdTol);
}

TEST(PaperMobile3r, SecondDerivativesMatchFiniteDifferencesOfJacobian) {
  const double worst = tests::worst_second_derivative_error(124, tests::end_effector);
  record("worst_relative_error", worst);
  EXPECT_LE(worst, kFdTol);
}

/// A robot constructed in zero-filled heap storage (calloc), so that a member the constructor
/// forgets to initialise reads as zero on every run rather than as whatever the memory held:
/// a test of the constructor then fails or passes deterministically.
std::unique_ptr<PaperMobile3r, void (*)(PaperMobile3r*)> robot_in_zeroed_storage(
    const PaperMobile3rParams& params) {
  void* storage = std::calloc(1, sizeof(PaperMobile3r));
  return {new (storage) PaperMobile3r(params), [](PaperMobile3r* r) {
            r->~PaperMobile3r();
            std::free(r);
          }};
}

// The task map is f_world = (x, y, z) + Rz(φ) f_platform, so every derivative of it is the
// platform-frame derivative rotated by Rz(φ).
TEST(PaperMobile3r, DerivativesRotateWithPlatformHeading) {
  std::mt19937 rng(224);
  double worst_p = 0.0, worst_J = 0.0, worst_dJ = 0.0, worst_T = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    PaperMobile3rParams moved = random_params(rng);
    moved.phi = std::uniform_real_distribution<double>(0.2, 3.0)(rng);
    PaperMobile3rParams home = moved;
    home.x = home.y = home.z = home.phi = 0.0;
    const auto moved_storage = robot_in_zeroed_storage(moved);
    const PaperMobile3r& robot_moved = *moved_storage;
    const PaperMobile3r robot_home(home);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(moved.phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d q = random_angles(rng), v = random_vector(rng);
    TaskJet jet_moved, jet_home;
    robot_moved.task_map().evaluate(q, jet_moved);
    robot_home.task_map().evaluate(q, jet_home);
    TaskMat T_moved, T_home;
    robot_moved.task_map().third_derivative_vv(q, v, T_moved);
    robot_home.task_map().third_derivative_vv(q, v, T_home);
    const Eigen::Vector3d offset(moved.x, moved.y, moved.z);
    worst_p = std::max(
        worst_p,
        (Eigen::Vector3d(jet_moved.p) - (offset + R * Eigen::Vector3d(jet_home.p))).norm());
    worst_J = std::max(worst_J, max_abs(jet_moved.J - R * jet_home.J));
    for (int k = 0; k < 3; ++k) {
      worst_dJ = std::max(worst_dJ, max_abs(jet_moved.dJ[k] - R * jet_home.dJ[k]));
    }
    worst_T = std::max(worst_T, max_abs(T_moved - R * T_home));
  }
  // Entries are O(l2 + l3) ≤ 3.2 (O(10) for T): a rotation adds a few ε of rounding.
  record("worst_p", worst_p);
  EXPECT_LE(worst_p, 1e-12);
  record("worst_J", worst_J);
  EXPECT_LE(worst_J, 1e-12) << "J is not rotated into the world frame";
  record("worst_dJ", worst_dJ);
  EXPECT_LE(worst_dJ, 1e-12) << "∂J/∂q is not rotated into the world frame";
  record("worst_T", worst_T);
  EXPECT_LE(worst_T, 1e-12) << "third_derivative_vv is not rotated into the world frame";
}

TEST(PaperMobile3r, SecondDerivativesSymmetric) {
  std::mt19937 rng(25);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3r robot(random_params(rng));
    TaskJet jet;
    robot.task_map().evaluate(random_angles(rng), jet);
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) {
        ASSERT_LE((jet.dJ[k].col(j) - jet.dJ[j].col(k)).cwiseAbs().maxCoeff(), 1e-14)
            << "k = " << k << ", j = " << j;
      }
    }
  }
}

TEST(PaperMobile3r, ThirdDerivativeMatchesFiniteDifferences) {
  const double worst = tests::worst_third_derivative_error(26, tests::end_effector);
  record("worst", worst);
  EXPECT_LE(worst, kFdTol);
}

// ---------------------------------------------------------------------------------------------
// ∂G/∂q

TEST(ArcLengthMetric, TensorDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(27);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::VectorXd q = random_angles(rng);
    Eigen::MatrixXd G(3, 3);
    std::vector<Eigen::MatrixXd> dG;
    metric.tensor_derivatives(q, G, dG);
    ASSERT_LE(max_abs(G - tensor(metric, q)), 0.0) << "tensor_derivatives and tensor differ";
    const auto g = [&](const Eigen::VectorXd& x) { return Eigen::MatrixXd(tensor(metric, x)); };
    for (int k = 0; k < 3; ++k) {
      const Eigen::MatrixXd fd = central_difference(g, q, Eigen::VectorXd::Unit(3, k));
      worst = std::max(worst, max_abs(fd - dG[k]) / metric_scale(p));
    }
  }
  record("worst", worst);
  EXPECT_LE(worst, kFdTol);
}

TEST(ArcLengthMetric, TensorDerivativesMatchAutoDiffOfClosedForm) {
  using Ad = Eigen::AutoDiffScalar<Eigen::Vector3d>;
  std::mt19937 rng(28);
  double worst = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::Vector3d q = random_angles(rng);
    Eigen::Matrix<Ad, 3, 1> q_ad;
    for (int k = 0; k < 3; ++k) q_ad[k] = Ad(q[k], 3, k);
    const Eigen::Matrix<Ad, 3, 3> G_ad = closed_form_metric(q_ad, p.l2, p.l3);
    Eigen::MatrixXd G(3, 3);
    std::vector<Eigen::MatrixXd> dG;
    metric.tensor_derivatives(q, G, dG);
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          const double expected = G_ad(i, j).derivatives()[k];
          worst = std::max(worst, std::abs(dG[k](i, j) - expected) / metric_scale(p));
        }
      }
    }
  }
  record("worst", worst);
  EXPECT_LE(worst, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Christoffel symbols (eq 5, 6)

TEST(Christoffel, FirstKindSymmetricAndEqualToPullbackFormula) {
  std::mt19937 rng(29);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::Vector3d q = random_angles(rng);
    Eigen::MatrixXd G(3, 3);
    std::vector<Eigen::MatrixXd> dG, gamma;
    metric.tensor_derivatives(q, G, dG);
    christoffel_first_kind(dG, gamma);
    TaskJet jet;
    robot.task_map().evaluate(q, jet);
    const double scale = metric_scale(p);
    for (int m = 0; m < 3; ++m) {
      ASSERT_EQ(gamma[m].rows(), 3);
      ASSERT_EQ(gamma[m].cols(), 3);
      ASSERT_LE(max_abs(gamma[m] - gamma[m].transpose()), 1e-14 * scale);
      // Γ_m,kj = Σ_a J_am ∂²f_a/∂q_k∂q_j (the pullback's first-kind symbols).
      for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 3; ++j) {
          const double expected = jet.J.col(m).dot(jet.dJ[k].col(j));
          ASSERT_NEAR(gamma[m](k, j), expected, 1e-12 * scale)
              << "m = " << m << ", k = " << k << ", j = " << j << ", q = " << q.transpose();
        }
      }
    }
  }
}

TEST(Christoffel, SecondKindIsMetricCompatible) {
  std::mt19937 rng(30);
  double worst = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::Vector3d q = random_regular_angles(rng, p, 0.1);
    Eigen::MatrixXd G(3, 3);
    std::vector<Eigen::MatrixXd> dG, gamma;
    metric.tensor_derivatives(q, G, dG);
    ASSERT_TRUE(christoffel_second_kind(metric, q, gamma)) << "q = " << q.transpose();
    // ∂_k g_ij = Γˡ_ki g_lj + Γˡ_kj g_il.
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          double rhs = 0.0;
          for (int l = 0; l < 3; ++l) rhs += gamma[l](k, i) * G(l, j) + gamma[l](k, j) * G(i, l);
          worst = std::max(worst, std::abs(dG[k](i, j) - rhs) / metric_scale(p));
        }
      }
    }
  }
  // Γ = G⁻¹ (first kind) then multiplied back by G: round-off grows with cond(G), which the
  // margin 0.1 keeps below ~1e4, so ε cond(G) ≈ 1e-12 and 1e-10 has two orders to spare.
  record("worst", worst);
  EXPECT_LE(worst, 1e-10);
}

TEST(Christoffel, GenericAccelerationMatchesPullback) {
  std::mt19937 rng(31);
  double worst_generic = 0.0, worst_contracted = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::Vector3d q = random_regular_angles(rng, p, 0.1);
    const Eigen::Vector3d v = random_vector(rng);
    Eigen::VectorXd a_pullback(3), a_generic(3);
    ASSERT_TRUE(metric.acceleration(q, v, a_pullback));
    ASSERT_TRUE(christoffel_acceleration(metric, q, v, a_generic));
    // An explicit −Γⁱ_kj v^k v^j from the second-kind symbols: a third route.
    std::vector<Eigen::MatrixXd> gamma;
    ASSERT_TRUE(christoffel_second_kind(metric, q, gamma));
    Eigen::VectorXd a_contracted(3);
    for (int i = 0; i < 3; ++i) a_contracted[i] = -v.dot(gamma[i] * v);
    const double scale = 1.0 + a_pullback.norm();
    worst_generic = std::max(worst_generic, (a_generic - a_pullback).norm() / scale);
    worst_contracted = std::max(worst_contracted, (a_contracted - a_pullback).norm() / scale);
  }
  record("worst_generic", worst_generic);
  EXPECT_LE(worst_generic, 1e-10);
  record("worst_contracted", worst_contracted);
  EXPECT_LE(worst_contracted, 1e-10);
}

// ---------------------------------------------------------------------------------------------
// The geodesic spray's tangent map

TEST(ArcLengthMetric, AccelerationTangentValueEqualsAcceleration) {
  std::mt19937 rng(32);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::Vector3d q = random_regular_angles(rng, p, 0.05);
    const Eigen::Vector3d v = random_vector(rng);
    Eigen::VectorXd a(3), a_tangent(3);
    Eigen::MatrixXd dq = Eigen::MatrixXd::Random(3, 2), dv = Eigen::MatrixXd::Random(3, 2);
    Eigen::MatrixXd da(3, 2);
    ASSERT_TRUE(metric.acceleration(q, v, a));
    ASSERT_TRUE(metric.acceleration_tangent(q, v, dq, dv, a_tangent, da));
    ASSERT_LE((a_tangent - a).norm(), 1e-14 * (1.0 + a.norm())) << "q = " << q.transpose();
  }
}

TEST(ArcLengthMetric, AccelerationTangentMatchesFiniteDifferences) {
  std::mt19937 rng(33);
  double worst = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::Vector3d q = random_regular_angles(rng, p, 0.2);
    const Eigen::Vector3d v = random_vector(rng);
    // The shooting's columns (Sq, Sv) = (0, I) and (I, 0), then random directions.
    constexpr int kColumns = 8;
    Eigen::MatrixXd dq(3, kColumns), dv(3, kColumns);
    dq << Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Identity(), random_vector(rng),
        random_vector(rng);
    dv << Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Zero(), random_vector(rng),
        random_vector(rng);
    worst = std::max(worst, tests::tangent_error(metric, q, v, dq, dv));
  }
  record("worst", worst);
  EXPECT_LE(worst, kFdTol);
}

TEST(ArcLengthMetric, PullbackGeodesicHasZeroTaskAcceleration) {
  std::mt19937 rng(34);
  double worst = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    const Eigen::Vector3d q = random_regular_angles(rng, p, 0.1);
    const Eigen::Vector3d v = random_vector(rng);
    Eigen::VectorXd a(3);
    ASSERT_TRUE(metric.acceleration(q, v, a));
    TaskJet jet;
    robot.task_map().evaluate(q, jet);
    Eigen::Vector3d h = Eigen::Vector3d::Zero();  // J̇ v
    for (int k = 0; k < 3; ++k) h += v[k] * (jet.dJ[k] * v);
    // d²f/dt² = J q̈ + J̇ q̇. Solving G a = −Jᵀ h leaves a residual of order ε cond(G) |h|.
    const Eigen::Matrix3d G = tensor(metric, q);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(G);
    const double cond = eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff();
    const Eigen::Vector3d task_accel = jet.J * a + h;
    worst = std::max(worst, task_accel.norm() / (kEps * cond * (1.0 + h.norm())));
  }
  // In units of ε cond(G) (1 + |h|): a small constant factor is all round-off can explain.
  record("worst", worst);
  EXPECT_LE(worst, 16.0);
}

// ---------------------------------------------------------------------------------------------
// A task map with more outputs than joints (the metric's general code path)

TEST(ArcLengthMetric, NonSquareTaskMapIdentities) {
  std::mt19937 rng(35);
  double worst_G = 0.0, worst_routes = 0.0, worst_tangent = 0.0, worst_sphere = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    PaperMobile3rParams p = random_params(rng);
    p.phi = 0.0;
    const PaperMobile3r arm(p);
    double theta3 = tests::uniform(rng, -3.0, 3.0);
    while (std::abs(std::sin(theta3)) < 0.1) theta3 = tests::uniform(rng, -3.0, 3.0);
    const tests::FixedElbow sphere(arm.task_map(), theta3);
    const ArcLengthMetric metric(sphere);
    ASSERT_EQ(metric.dimension(), 2);
    // Away from the poles of the sphere, where r = l2 c2 + l3 c23 (in [−ρ, ρ]) vanishes.
    const double rho = std::hypot(p.l2 + p.l3 * std::cos(theta3), p.l3 * std::sin(theta3));
    Eigen::Vector3d q3;
    do {
      q3 << tests::uniform_vector<2>(rng, -3.0, 3.0), theta3;
    } while (std::abs(wrist_radius(p, q3)) < 0.2 * rho);
    const Eigen::Vector2d q = q3.head<2>();
    const Eigen::Vector2d v = tests::uniform_vector<2>(rng, -1.0, 1.0);

    // G is the (θ1, θ2) block of the 3R metric: diag(r², ρ²).
    Eigen::MatrixXd G(2, 2);
    metric.tensor(q, G);
    const Eigen::Matrix3d G3 = closed_form_metric(q3, p.l2, p.l3);
    worst_G = std::max(worst_G, max_abs(G - G3.topLeftCorner(2, 2)) / metric_scale(p));

    Eigen::VectorXd a(2), a_generic(2);
    ASSERT_TRUE(metric.acceleration(q, v, a));
    ASSERT_TRUE(christoffel_acceleration(metric, q, v, a_generic));
    worst_routes = std::max(worst_routes, (a - a_generic).norm() / (1.0 + a.norm()));

    Eigen::MatrixXd dq(2, 4), dv(2, 4), da(2, 4);
    dq << Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Identity();
    dv << Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Zero();
    Eigen::VectorXd a_tangent(2);
    ASSERT_TRUE(metric.acceleration_tangent(q, v, dq, dv, a_tangent, da));
    ASSERT_LE((a_tangent - a).norm(), 1e-14 * (1.0 + a.norm()));
    worst_tangent = std::max(worst_tangent, tests::tangent_error(metric, q, v, dq, dv));

    // Great circles: d²p/dt² = J a + J̇ v = −(|J v|² / ρ²) (p − shoulder).
    TaskJet jet;
    sphere.evaluate(q, jet);
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    for (int k = 0; k < 2; ++k) h += v[k] * (jet.dJ[k] * v);
    const Eigen::Vector3d task_accel = jet.J * a + h;
    const Eigen::Vector3d radial = Eigen::Vector3d(jet.p) - arm.shoulder();
    const Eigen::Vector3d centripetal = -(jet.J * v).squaredNorm() / radial.squaredNorm() * radial;
    worst_sphere = std::max(worst_sphere, (task_accel - centripetal).norm() / (1.0 + h.norm()));
  }
  record("worst_G", worst_G);
  record("worst_routes", worst_routes);
  record("worst_tangent", worst_tangent);
  record("worst_sphere", worst_sphere);
  EXPECT_LE(worst_G, 1e-12);
  EXPECT_LE(worst_routes, 1e-10);
  EXPECT_LE(worst_tangent, kFdTol);
  EXPECT_LE(worst_sphere, 1e-10);

  // The poles (wrist over the waist axis, r = 0) are singular for the sphere's coordinates.
  const PaperMobile3r arm{PaperMobile3rParams{}};
  const tests::FixedElbow sphere(arm.task_map(), std::numbers::pi - 2.0);
  const ArcLengthMetric metric(sphere);
  Eigen::VectorXd a(2);
  const Eigen::Vector2d pole(0.3, 1.0), v(0.1, 0.2);
  EXPECT_FALSE(metric.acceleration(pole, v, a));
  EXPECT_FALSE(christoffel_acceleration(metric, pole, v, a));
}

// ---------------------------------------------------------------------------------------------
// Singular configurations (docs/theory.md §7: det G = r² (l2 l3 s3)²)

/// Every route to the connection must refuse q.
void expect_singular(const Metric& metric, const Eigen::Vector3d& q) {
  const Eigen::Vector3d v(0.3, -0.2, 0.5);
  Eigen::VectorXd a(3);
  Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(3, 3), dv = Eigen::MatrixXd::Identity(3, 3), da(3, 3);
  std::vector<Eigen::MatrixXd> gamma;
  EXPECT_FALSE(metric.acceleration(q, v, a)) << "q = " << q.transpose();
  EXPECT_FALSE(metric.acceleration_tangent(q, v, dq, dv, a, da)) << "q = " << q.transpose();
  EXPECT_FALSE(christoffel_acceleration(metric, q, v, a)) << "q = " << q.transpose();
  EXPECT_FALSE(christoffel_second_kind(metric, q, gamma)) << "q = " << q.transpose();
}

void expect_regular(const Metric& metric, const Eigen::Vector3d& q) {
  const Eigen::Vector3d v(0.3, -0.2, 0.5);
  Eigen::VectorXd a(3);
  Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(3, 3), dv = Eigen::MatrixXd::Identity(3, 3), da(3, 3);
  std::vector<Eigen::MatrixXd> gamma;
  EXPECT_TRUE(metric.acceleration(q, v, a)) << "q = " << q.transpose();
  EXPECT_TRUE(metric.acceleration_tangent(q, v, dq, dv, a, da)) << "q = " << q.transpose();
  EXPECT_TRUE(christoffel_acceleration(metric, q, v, a)) << "q = " << q.transpose();
  EXPECT_TRUE(christoffel_second_kind(metric, q, gamma)) << "q = " << q.transpose();
}

TEST(ArcLengthMetric, SingularMetricReported) {
  const double pi = std::numbers::pi;
  {
    const PaperMobile3r robot{PaperMobile3rParams{}};
    const ArcLengthMetric metric(robot);
    expect_singular(metric, Eigen::Vector3d(0.3, 0.4, 0.0));  // arm stretched, θ3 = 0
    expect_singular(metric, Eigen::Vector3d(0.3, 0.4, pi));   // arm folded, θ3 = π
    // Wrist over the base axis: c2 + c23 = 0 with θ2 = 1, θ3 = π − 2.
    expect_singular(metric, Eigen::Vector3d(0.3, 1.0, pi - 2.0));
    // A step away from each singular set the metric is regular again.
    expect_regular(metric, Eigen::Vector3d(0.3, 0.4, 0.1));
    expect_regular(metric, Eigen::Vector3d(0.3, 1.0, pi - 2.2));
  }
  {
    PaperMobile3rParams p;
    p.l2 = 1.3;
    p.l3 = 0.7;
    p.phi = 0.4;
    const PaperMobile3r robot(p);
    const ArcLengthMetric metric(robot);
    expect_singular(metric, Eigen::Vector3d(-1.0, 0.2, 0.0));
    // l2 c2 + l3 c23 = 0: θ2 = 1.2, θ2 + θ3 = acos(−l2 c2 / l3).
    const double q2 = 1.2, q3 = std::acos(-p.l2 * std::cos(q2) / p.l3) - q2;
    ASSERT_LE(std::abs(wrist_radius(p, Eigen::Vector3d(0.0, q2, q3))), 1e-15);
    expect_singular(metric, Eigen::Vector3d(2.0, q2, q3));
    expect_regular(metric, Eigen::Vector3d(2.0, q2, q3 + 0.2));
  }
}

TEST(ArcLengthMetric, SingularDecisionIsTheExactRcondOfG) {
  // The square kernel decides from J (metrics/arc_length.cc: a lower bound on rcond(G) from J
  // and J⁻¹, then G⁻¹ = J⁻¹ J⁻ᵀ): its decision must be the exact 1-norm rcond of G = JᵀJ,
  // 1 / (‖G‖₁ ‖G⁻¹‖₁) with G⁻¹ formed from G here, against thresholds on either side of it,
  // along θ3 → 0, where rcond(G) falls as θ3² (det G ∝ sin² θ3, docs/theory.md §7); not so
  // close to it that G's own inverse, the reference, loses the digits that tell 0.9 from 1.1.
  const PaperMobile3r robot{PaperMobile3rParams{}};
  const Eigen::Vector3d v(0.3, -0.2, 0.5);
  Eigen::VectorXd a(3);
  Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(3, 3), dv = Eigen::MatrixXd::Identity(3, 3), da(3, 3);
  const auto norm1 = [](const Eigen::Matrix3d& A) {
    return A.cwiseAbs().colwise().sum().maxCoeff();
  };
  int checked = 0;
  for (const double q3 : {1.0, 0.3, 1e-2, 1e-3, 1e-4}) {
    const Eigen::Vector3d q(0.3, 0.4, q3);
    ArcLengthMetric metric(robot);
    Eigen::MatrixXd G_dynamic(3, 3);
    metric.tensor(q, G_dynamic);
    const Eigen::Matrix3d G = G_dynamic;
    const double rcond = 1.0 / (norm1(G) * norm1(G.inverse()));
    for (const double factor : {0.5, 0.9, 1.1, 2.0}) {
      const double threshold = factor * rcond;
      SCOPED_TRACE("q3 = " + std::to_string(q3) + ", threshold " + std::to_string(factor) +
                   " rcond(G)");
      metric.set_singular_rcond(threshold);
      const bool regular = rcond >= threshold;
      EXPECT_EQ(metric.acceleration(q, v, a), regular);
      EXPECT_EQ(metric.acceleration_tangent(q, v, dq, dv, a, da), regular);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 20);
}

}  // namespace
}  // namespace geo
