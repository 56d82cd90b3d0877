// Collocation of the no-slip (sub-Riemannian) problem of a differential-drive base
// (docs/theory.md §9; solvers/no_slip_collocation.h): the transcription's derivatives against
// finite differences, closed-form motions of a bare platform (straight drive, turn in place),
// the constraint along the plan, the lateral move (which the drive can only make by a
// manoeuvre), the schemes' orders and the Hessian modes.
//
// The whole-body models are built here with Pinocchio: a planar base (prismatic X, prismatic
// Y, revolute Φ about z) whose yaw body carries the platform's mass m and yaw inertia I, and
// optionally an arm of point masses (a waist about z, then joints about y). Its kinetic energy
// is the metric, so for the bare platform G = diag(m, m, I).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Core>
#include <pinocchio/multibody/model.hpp>

#include "collocation_test_support.h"
#include "metrics/inertial.h"
#include "robots/drive_base.h"
#include "robots/multibody.h"
#include "solvers/bvp_solver.h"
#include "solvers/collocation.h"
#include "solvers/no_slip_collocation.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::collocation_options;
using tests::dense_jacobian;
using tests::record;
using tests::sample_times;

constexpr double kMass = 20.0;       // platform mass m (kg)
constexpr double kYawInertia = 1.5;  // platform yaw inertia I (kg m²)

/// A mobile manipulator built with Pinocchio, its drive and its kinetic-energy metric.
struct MobileCase {
  std::unique_ptr<MultibodyRobot> robot;
  std::unique_ptr<InertialMetric> metric;
  const DriveBase* drive = nullptr;
  int dof() const { return metric->dimension(); }
};

/// The planar base with `arm_links` (0..3) point-mass links: a waist about z at (0.2, 0, 0.3)
/// on the platform, then shoulder and elbow about y; link lengths 0.5, 0.4, 0.3 and masses 2,
/// 1, 0.5 at the links' ends.
MobileCase make_case(int arm_links, double heading_offset = 0.0) {
  pinocchio::Model model;
  const auto add = [&](pinocchio::JointIndex parent, const pinocchio::JointModel& joint,
                       const pinocchio::SE3& placement, const std::string& name) {
    const pinocchio::JointIndex id = model.addJoint(parent, joint, placement, name);
    model.addJointFrame(id);
    return id;
  };
  const pinocchio::SE3 identity = pinocchio::SE3::Identity();
  const auto x = add(0, pinocchio::JointModelPX(), identity, "base_x");
  const auto y = add(x, pinocchio::JointModelPY(), identity, "base_y");
  auto last = add(y, pinocchio::JointModelRZ(), identity, "base_yaw");
  const Eigen::Matrix3d platform_inertia =
      Eigen::Vector3d(0.5 * kYawInertia, 0.5 * kYawInertia, kYawInertia).asDiagonal();
  model.appendBodyToJoint(last,
                          pinocchio::Inertia(kMass, Eigen::Vector3d::Zero(), platform_inertia));
  const double lengths[] = {0.5, 0.4, 0.3}, masses[] = {2.0, 1.0, 0.5};
  pinocchio::SE3 placement(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.2, 0.0, 0.3));
  for (int i = 0; i < arm_links; ++i) {
    const std::string name = "arm" + std::to_string(i + 1);
    last = i == 0 ? add(last, pinocchio::JointModelRZ(), placement, name)
                  : add(last, pinocchio::JointModelRY(), placement, name);
    const Eigen::Vector3d end(lengths[i], 0.0, 0.0);
    model.appendBodyToJoint(last, pinocchio::Inertia(masses[i], end, Eigen::Matrix3d::Zero()));
    placement = pinocchio::SE3(Eigen::Matrix3d::Identity(), end);
  }
  model.addFrame(pinocchio::Frame("tip", last, model.getFrameId(model.names[last]), placement,
                                  pinocchio::OP_FRAME));
  MobileCase c;
  c.robot = std::make_unique<MultibodyRobot>("test_mobile", model, "tip");
  c.robot->set_drive_base(DriveBase{0, 1, 2, heading_offset, 0.1, 0.5});
  c.drive = c.robot->drive_base();
  c.metric =
      std::make_unique<InertialMetric>(*c.robot, InertialMetric::Kind::kKineticEnergy, 0, 0.0, 0.0);
  return c;
}

BvpResult solve(const MobileCase& c, const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_goal,
                const CollocationOptions& o, std::vector<double> t_samples = {}) {
  BvpProblem problem{c.metric.get(), q_start, q_goal, std::move(t_samples)};
  problem.no_slip = c.drive;
  return Collocation(o).solve(problem);
}

/// The largest |a(q) q̇| over the samples: the platform's sideways speed.
double worst_lateral_speed(const DriveBase& drive, const Trajectory& traj) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < traj.q.rows(); ++i) {
    const Eigen::VectorXd q = traj.q.row(i).transpose(), qd = traj.qd.row(i).transpose();
    worst = std::max(worst, std::abs(drive.lateral_speed(q, qd)));
  }
  return worst;
}

// A non-trivial goal of the arm cases: drive, turn and move the arm.
Eigen::VectorXd arm_start(int n) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  q.tail(n - 3) = Eigen::VectorXd::LinSpaced(n - 3, 0.2, -0.3);
  return q;
}
Eigen::VectorXd arm_goal(int n) {
  Eigen::VectorXd q(n);
  q.head(3) << 1.0, 0.6, 0.9;
  q.tail(n - 3) = Eigen::VectorXd::LinSpaced(n - 3, 1.2, 0.5);
  return q;
}

// ---------------------------------------------------------------------------------------------
// Derivatives of the transcription

/// Nodes near the arm case's joint line with random controls (so that F, the midpoints and
/// every coupling are exercised).
Eigen::VectorXd random_point(const NoSlipTranscription& nlp, std::mt19937& rng) {
  const int n = nlp.dof();
  Eigen::VectorXd x(nlp.variables());
  nlp.initial_guess(arm_start(n), arm_goal(n), nullptr, x.data());
  for (int i = 0; i < x.size(); ++i) x[i] += tests::uniform(rng, -0.5, 0.5);
  return x;
}

struct Evaluation {
  double E;
  Eigen::VectorXd d;
};

Evaluation evaluate(NoSlipTranscription& nlp, const Eigen::VectorXd& x) {
  Evaluation e{0.0, Eigen::VectorXd(nlp.constraints())};
  EXPECT_TRUE(nlp.evaluate(x.data()));
  e.E = nlp.objective();
  nlp.defects(e.d.data());
  return e;
}

/// A no-slip collocation solve's statistics (bad_optional_access, a test failure, without).
const CollocationStatistics& statistics_of(const BvpResult& r) {
  return r.statistics.collocation.value();
}
/// Its discrete energy E.
double energy_of(const BvpResult& r) { return statistics_of(r).no_slip.value().energy; }

Eigen::MatrixXd dense_hessian(NoSlipTranscription& nlp, const Eigen::VectorXd& x, double sigma,
                              const Eigen::VectorXd& lambda) {
  EXPECT_TRUE(nlp.evaluate(x.data()));
  return tests::dense_hessian(
      nlp, [&](double* values) { return nlp.hessian(sigma, lambda.data(), values); });
}

class NoSlipTranscriptionTest : public ::testing::TestWithParam<CollocationScheme> {};

TEST_P(NoSlipTranscriptionTest, SizesFollowTheLayout) {
  const MobileCase c = make_case(2);
  const int n = 5, N = 6;
  NoSlipTranscription nlp(*c.metric, *c.drive, N, GetParam());
  const bool hs = GetParam() == CollocationScheme::kHermiteSimpson;
  EXPECT_EQ(nlp.controls(), n - 1);
  EXPECT_EQ(nlp.variables(), N * (2 * n - 1) + (hs ? (N - 1) * (n - 1) : 0));
  EXPECT_EQ(nlp.constraints(), n * (N - 1));
  EXPECT_EQ(nlp.node_offset(N - 1) + 2 * n - 1, nlp.variables());
}

TEST_P(NoSlipTranscriptionTest, JacobianAndGradientMatchCentralDifferences) {
  const MobileCase c = make_case(2);
  std::mt19937 rng(11);
  NoSlipTranscription nlp(*c.metric, *c.drive, 4, GetParam());
  const int nv = nlp.variables();
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd x = random_point(nlp, rng);
    const Eigen::MatrixXd J = dense_jacobian(nlp, x);
    Eigen::VectorXd grad(nv);
    ASSERT_TRUE(nlp.evaluate(x.data()));
    nlp.gradient(grad.data());
    double worst_J = 0.0, worst_g = 0.0;
    for (int j = 0; j < nv; ++j) {
      const Eigen::VectorXd e = Eigen::VectorXd::Unit(nv, j);
      const Eigen::VectorXd fd_d = tests::central_difference4(
          [&](const Eigen::VectorXd& y) { return evaluate(nlp, y).d; }, x, e);
      const double fd_E = tests::central_difference4(
          [&](const Eigen::VectorXd& y) { return evaluate(nlp, y).E; }, x, e);
      worst_J = std::max(worst_J, (fd_d - J.col(j)).cwiseAbs().maxCoeff());
      worst_g = std::max(worst_g, std::abs(fd_E - grad[j]));
    }
    record("worst_jacobian_error", worst_J);
    record("worst_gradient_error", worst_g);
    EXPECT_LE(worst_J, tests::kFdTol * (1.0 + J.cwiseAbs().maxCoeff())) << "trial " << trial;
    EXPECT_LE(worst_g, tests::kFdTol * (1.0 + grad.cwiseAbs().maxCoeff())) << "trial " << trial;
  }
  // Block banded: interval 0's rows touch only nodes 0 and 1 (and its midpoint control), the
  // last interval's only the last two nodes.
  const Eigen::MatrixXd J = dense_jacobian(nlp, random_point(nlp, rng));
  const int n = nlp.dof(), end0 = nlp.node_offset(1) + 2 * n - 1, start2 = nlp.node_offset(2);
  EXPECT_EQ(J.block(0, end0, n, nv - end0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(J.block(2 * n, 0, n, start2).cwiseAbs().maxCoeff(), 0.0);
}

TEST_P(NoSlipTranscriptionTest, HessianMatchesSecondDifferencesOfTheLagrangian) {
  // wᵀ H u against the polarised second difference of σ E(x) + λᵀ d(x).
  const MobileCase c = make_case(2);
  std::mt19937 rng(12);
  NoSlipTranscription nlp(*c.metric, *c.drive, 4, GetParam());
  const Eigen::VectorXd x = random_point(nlp, rng);
  Eigen::VectorXd lambda(nlp.constraints());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = tests::uniform(rng, -1.0, 1.0);
  const double sigma = 0.7;
  const Eigen::MatrixXd H = dense_hessian(nlp, x, sigma, lambda);
  const auto L = [&](const Eigen::VectorXd& y) {
    const Evaluation e = evaluate(nlp, y);
    return sigma * e.E + lambda.dot(e.d);
  };
  const double worst = tests::worst_hessian_error(L, H, x, rng);
  record("worst_hessian_error", worst);
  EXPECT_LE(worst, 1e-5);
  // No objective and no multipliers: exactly zero.
  EXPECT_EQ(tests::max_abs(dense_hessian(nlp, x, 0.0, Eigen::VectorXd::Zero(nlp.constraints()))),
            0.0);
}

INSTANTIATE_TEST_SUITE_P(Schemes, NoSlipTranscriptionTest,
                         ::testing::Values(CollocationScheme::kHermiteSimpson,
                                           CollocationScheme::kTrapezoidal),
                         [](const auto& test) { return tests::scheme_name(test.param); });

// ---------------------------------------------------------------------------------------------
// Closed forms of the bare platform, G = diag(m, m, I)

class BarePlatform : public ::testing::TestWithParam<std::tuple<CollocationScheme, double>> {};

TEST_P(BarePlatform, StraightDriveIsTheJointLineWithEnergyML2) {
  // Driving along the heading is allowed, and the joint line at constant speed is the
  // unconstrained geodesic of the flat metric: the constrained minimiser, energy m L². On the
  // grid it is also the discrete minimiser (by Jensen's inequality the quadrature of |u|² over
  // weights summing to 1 is at least the square of the mean), and its defects vanish exactly.
  const auto [scheme, heading_offset] = GetParam();
  const MobileCase c = make_case(0, heading_offset);
  const double psi = 0.3, L = 1.7;
  const Eigen::Vector3d q0(0.4, -0.2, psi);
  const Eigen::Vector3d q1 = q0 + Eigen::Vector3d(L * std::cos(psi + heading_offset),
                                                  L * std::sin(psi + heading_offset), 0.0);
  const std::vector<double> t = sample_times(41);
  const BvpResult r = solve(c, q0, q1, collocation_options(100, scheme), t);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_EQ(r.boundary_error, 0.0);
  EXPECT_NEAR(energy_of(r), kMass * L * L, 1e-12 * kMass * L * L);
  EXPECT_LE((r.initial_velocity - (q1 - q0)).cwiseAbs().maxCoeff(), 1e-12);
  for (size_t i = 0; i < t.size(); ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    EXPECT_LE((r.trajectory.q.row(row).transpose() - (q0 + t[i] * (q1 - q0))).cwiseAbs().maxCoeff(),
              1e-12);
    EXPECT_LE((r.trajectory.qd.row(row).transpose() - (q1 - q0)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE(r.trajectory.qdd.row(row).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST_P(BarePlatform, TurnInPlaceHasEnergyIDeltaPhi2) {
  const auto [scheme, heading_offset] = GetParam();
  const MobileCase c = make_case(0, heading_offset);
  const double dphi = 1.3;
  const Eigen::Vector3d q0(0.4, -0.2, 0.3), q1(0.4, -0.2, 0.3 + dphi);
  const BvpResult r = solve(c, q0, q1, collocation_options(100, scheme), sample_times(41));
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_NEAR(energy_of(r), kYawInertia * dphi * dphi, 1e-12 * kYawInertia * dphi * dphi);
  EXPECT_LE((r.trajectory.q.col(0).array() - q0[0]).abs().maxCoeff(), 1e-12);
  EXPECT_LE((r.trajectory.q.col(1).array() - q0[1]).abs().maxCoeff(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(SchemesAndHeadings, BarePlatform,
                         ::testing::Combine(::testing::Values(CollocationScheme::kHermiteSimpson,
                                                              CollocationScheme::kTrapezoidal),
                                            ::testing::Values(0.0, std::numbers::pi / 2)),
                         [](const auto& test) {
                           return tests::scheme_name(std::get<0>(test.param)) +
                                  (std::get<1>(test.param) == 0.0 ? "_AlongX" : "_PaperHeading");
                         });

// ---------------------------------------------------------------------------------------------
// A lateral move: the drive cannot translate sideways, so it must manoeuvre

TEST(NoSlipCollocation, SidewaysMoveManoeuvresAtMoreEnergyThanSliding) {
  // From (0, 0, 0) to (0, d, 0), the drive heading along X. The sliding base's least energy is
  // the straight line's m d²; every no-slip motion must turn, so its energy is strictly larger.
  const MobileCase c = make_case(0);
  const double d = 0.5;
  const Eigen::Vector3d q0(0.0, 0.0, 0.0), q1(0.0, d, 0.0);
  const BvpResult r = solve(c, q0, q1, collocation_options(100, CollocationScheme::kHermiteSimpson),
                            sample_times(401));
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  const double energy = energy_of(r), sliding = kMass * d * d;
  record("energy_ratio_to_sliding", energy / sliding);
  record("iterations", r.iterations);
  EXPECT_GT(energy, sliding * (1.0 + 1e-3));
  EXPECT_GT(tests::max_abs(r.trajectory.q.col(2)), 0.1) << "the platform turns";
  EXPECT_LE(worst_lateral_speed(*c.drive, r.trajectory), 1e-12);
}

TEST(NoSlipCollocation, ConstraintHoldsAlongThePlanAndAtTheNodes) {
  for (const CollocationScheme scheme :
       {CollocationScheme::kHermiteSimpson, CollocationScheme::kTrapezoidal}) {
    const MobileCase c = make_case(2);
    const int n = c.dof();
    const int nodes = 40;
    // At the node times, then between them.
    for (const std::vector<double>& t : {sample_times(nodes), sample_times(1001)}) {
      const BvpResult r =
          solve(c, arm_start(n), arm_goal(n), collocation_options(nodes, scheme), t);
      ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
      EXPECT_LE(statistics_of(r).max_defect, 1e-10);
      EXPECT_LE(worst_lateral_speed(*c.drive, r.trajectory), 1e-12);
      EXPECT_LE(std::abs(c.drive->lateral_speed(arm_start(n), r.initial_velocity)), 1e-12);
      // The interpolant passes through the ends, and q̇ = B(q) u is the start's velocity.
      const auto last = r.trajectory.q.rows() - 1;
      EXPECT_LE((r.trajectory.q.row(0).transpose() - arm_start(n)).cwiseAbs().maxCoeff(), 0.0);
      EXPECT_LE((r.trajectory.q.row(last).transpose() - arm_goal(n)).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_LE((r.trajectory.qd.row(0).transpose() - r.initial_velocity).cwiseAbs().maxCoeff(),
                1e-15);
    }
  }
}

TEST(NoSlipCollocation, SampledDerivativesAreThoseOfTheDrivenMotion) {
  // q̈ and q⃛ are the time derivatives of the sampled q̇ = B(q(t)) u(t) wherever the samples
  // fall inside one interval: central differences of the samples, step δ, match them to O(δ²).
  const MobileCase c = make_case(2);
  const int n = c.dof(), nodes = 20;
  const double h = 1.0 / (nodes - 1), delta = 1e-5;
  for (const CollocationScheme scheme :
       {CollocationScheme::kHermiteSimpson, CollocationScheme::kTrapezoidal}) {
    std::vector<double> t;
    for (const double s : {0.3, 0.7}) {
      for (int k : {2, 9, 15}) {
        const double tk = (k + s) * h;
        t.insert(t.end(), {tk - delta, tk, tk + delta});
      }
    }
    std::sort(t.begin(), t.end());
    t.insert(t.begin(), 0.0);
    t.push_back(1.0);
    const BvpResult r = solve(c, arm_start(n), arm_goal(n), collocation_options(nodes, scheme), t);
    ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
    const Trajectory& traj = r.trajectory;
    double worst_qdd = 0.0, worst_qddd = 0.0;
    for (Eigen::Index i = 2; i + 1 < traj.q.rows(); i += 3) {
      const Eigen::VectorXd fd_qdd = (traj.qd.row(i + 1) - traj.qd.row(i - 1)) / (2 * delta);
      const Eigen::VectorXd fd_qddd = (traj.qdd.row(i + 1) - traj.qdd.row(i - 1)) / (2 * delta);
      worst_qdd = std::max(worst_qdd, (fd_qdd - traj.qdd.row(i).transpose()).cwiseAbs().maxCoeff());
      worst_qddd =
          std::max(worst_qddd, (fd_qddd - traj.qddd.row(i).transpose()).cwiseAbs().maxCoeff());
    }
    record("worst_qdd_difference", worst_qdd);
    record("worst_qddd_difference", worst_qddd);
    // δ² |q⁽⁴⁾| / 6 with |q⁽⁴⁾| = O(10²), and round-off ε |q̇| / δ ≈ 1e-11.
    EXPECT_LE(worst_qdd, 1e-7);
    EXPECT_LE(worst_qddd, 1e-6);
  }
}

// ---------------------------------------------------------------------------------------------
// Orders and options

TEST(NoSlipCollocation, EnergyConvergesAtTheSchemesOrders) {
  // The discrete least energy against a fine Hermite–Simpson reference (129 nodes, error
  // ~ (1/128)⁴ relative to the coarse grids' (1/8)⁴): successive halvings of h divide the error
  // by 2^order.
  const MobileCase c = make_case(2);
  const int n = c.dof();
  CollocationOptions fine = collocation_options(129, CollocationScheme::kHermiteSimpson);
  fine.tol = 1e-12;
  const BvpResult ref = solve(c, arm_start(n), arm_goal(n), fine);
  ASSERT_EQ(ref.status, SolveStatus::kConverged) << ref.message;
  const double E = energy_of(ref);
  for (const auto& [scheme, order, name, grids] :
       {std::tuple{CollocationScheme::kHermiteSimpson, 4.0, "hermite_simpson",
                   std::vector<int>{9, 17, 33}},
        std::tuple{CollocationScheme::kTrapezoidal, 2.0, "trapezoidal",
                   std::vector<int>{9, 17, 33}}}) {
    SCOPED_TRACE(name);
    std::vector<double> errors;
    for (int nodes : grids) {
      CollocationOptions o = collocation_options(nodes, scheme);
      o.tol = 1e-12;
      o.speed_tol = 1.0;  // coarse on purpose: 9 nodes leave the speed drift above 1e-3
      const BvpResult r = solve(c, arm_start(n), arm_goal(n), o);
      ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
      errors.push_back(std::abs(energy_of(r) - E));
    }
    tests::expect_observed_orders(errors, order, name);
  }
}

TEST(NoSlipCollocation, HessianModesReachTheSameMinimum) {
  // Unlike the Riemannian square system, the Hessian shapes the primal steps here: L-BFGS
  // takes far more iterations and (on this badly scaled metric: platform 20 kg, arm 0.5–2 kg)
  // stalls near tol, where Ipopt stops at its acceptable level (KKT error 1e-6 for 15
  // iterations). Both points are minima of the same discrete problem: their energies agree to
  // the square of that error, their nodes to about the error over the smallest curvature.
  const MobileCase c = make_case(2);
  const int n = c.dof();
  CollocationOptions exact = collocation_options(10, CollocationScheme::kHermiteSimpson);
  exact.tol = 1e-8;
  exact.speed_tol = 1.0;  // a coarse grid, on purpose (speed is not what is compared)
  CollocationOptions lbfgs = exact;
  lbfgs.hessian = CollocationOptions::Hessian::kLimitedMemory;
  lbfgs.max_iterations = 1000;
  const std::vector<double> t = sample_times(51);
  const BvpResult a = solve(c, arm_start(n), arm_goal(n), exact, t);
  const BvpResult b = solve(c, arm_start(n), arm_goal(n), lbfgs, t);
  ASSERT_EQ(a.status, SolveStatus::kConverged) << a.message;
  ASSERT_TRUE(b.status == SolveStatus::kConverged || b.status == SolveStatus::kInaccurate)
      << b.message;
  EXPECT_LE(statistics_of(b).max_defect, exact.tol);
  record("iterations_exact", a.iterations);
  record("iterations_limited_memory", b.iterations);
  EXPECT_LT(a.iterations, b.iterations);
  EXPECT_GT(statistics_of(a).hessian_evaluations, 0);
  EXPECT_EQ(statistics_of(b).hessian_evaluations, 0);
  const double E = energy_of(a);
  record("energy_difference", std::abs(energy_of(a) - energy_of(b)) / E);
  record("q_difference", tests::max_abs(a.trajectory.q - b.trajectory.q));
  EXPECT_NEAR(energy_of(a), energy_of(b), 1e-11 * E);
  EXPECT_LE(tests::max_abs(a.trajectory.q - b.trajectory.q), 1e-5);
}

TEST(NoSlipCollocation, IterationCapIsReported) {
  const MobileCase c = make_case(0);
  CollocationOptions o = collocation_options(30, CollocationScheme::kHermiteSimpson);
  o.max_iterations = 1;
  tests::expect_iteration_cap(solve(c, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0.5, 0), o));
}

TEST(NoSlipCollocation, TimeLimitIsReported) {
  const MobileCase c = make_case(0);
  CollocationOptions o = collocation_options(30, CollocationScheme::kHermiteSimpson);
  o.max_time_s = 1e-9;
  tests::expect_time_limit(solve(c, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0.5, 0), o));
}

TEST(NoSlipCollocation, JointLimitsBoundTheNodes) {
  // The lateral move with the heading capped: the platform must turn less far than it would
  // freely, so it takes more energy, and every node keeps within the cap.
  const MobileCase c = make_case(0);
  const Eigen::Vector3d q0(0.0, 0.0, 0.0), q1(0.0, 0.5, 0.0);
  CollocationOptions o = collocation_options(40, CollocationScheme::kHermiteSimpson);
  // Not the speed check's case: the speed of a coarse grid drifts by O(h²), and where the limit
  // is active the motion is no normal extremal.
  o.speed_tol = 1.0;
  const BvpResult free_run = solve(c, q0, q1, o, sample_times(40));
  ASSERT_EQ(free_run.status, SolveStatus::kConverged) << free_run.message;
  const double turn = tests::max_abs(free_run.trajectory.q.col(2));
  BvpProblem problem{c.metric.get(), q0, q1, sample_times(40)};
  problem.no_slip = c.drive;
  problem.lower = Eigen::Vector3d(-10.0, -10.0, -0.5 * turn);
  problem.upper = Eigen::Vector3d(10.0, 10.0, 0.5 * turn);
  const BvpResult r = Collocation(o).solve(problem);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_LE(tests::max_abs(r.trajectory.q.col(2)), 0.5 * turn);
  EXPECT_GT(energy_of(r), energy_of(free_run));
}

TEST(NoSlipCollocation, PaperLikeMobileManipulatorAtOneHundredNodes) {
  // The paper's shape of problem (docs/theory.md §7): a platform with the paper's drive
  // convention (heading_offset π/2) carrying a 3R arm from the elbow-up q(P1) to q(P2), while
  // the platform drives and turns. The benchmark's grid: 100 Hermite–Simpson nodes.
  const MobileCase c = make_case(3, std::numbers::pi / 2);
  Eigen::VectorXd q0(6), q1(6);
  q0 << 0.0, 0.0, 0.0, 0.036230, 0.509484, 0.787968;
  q1 << 0.8, 1.5, 0.6, 0.207950, 0.566151, 0.895163;
  Collocation solver(collocation_options(100, CollocationScheme::kHermiteSimpson));
  BvpProblem problem{c.metric.get(), q0, q1, sample_times(201)};
  problem.no_slip = c.drive;
  const BvpResult r = solver.solve(problem);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  record("solve_time_s", r.solve_time_s);
  record("iterations", r.iterations);
  record("metric_evaluations", static_cast<double>(r.rhs_evaluations));
  EXPECT_LE(worst_lateral_speed(*c.drive, r.trajectory), 1e-12);
  // The sliding base's least energy is the Riemannian geodesic's, its constant speed q̇ᵀGq̇: the
  // geodesic slides (its start is not an allowed velocity), so the no-slip minimum costs more.
  // The same solver, which keeps an Ipopt application per problem kind: the Riemannian solve
  // after a no-slip one is exactly a fresh solver's.
  const BvpProblem sliding{c.metric.get(), q0, q1, {}};
  const BvpResult g = solver.solve(sliding);
  ASSERT_EQ(g.status, SolveStatus::kConverged) << g.message;
  const BvpResult fresh =
      Collocation(collocation_options(100, CollocationScheme::kHermiteSimpson)).solve(sliding);
  EXPECT_EQ(g.iterations, fresh.iterations);
  EXPECT_EQ(tests::max_abs(g.initial_velocity - fresh.initial_velocity), 0.0);
  const double geodesic_energy = c.metric->speed(q0, g.initial_velocity);
  record("energy_ratio_to_sliding", energy_of(r) / geodesic_energy);
  EXPECT_GT(std::abs(c.drive->lateral_speed(q0, g.initial_velocity)), 1e-3);
  EXPECT_GT(energy_of(r), geodesic_energy * (1.0 + 1e-6));
}

}  // namespace
}  // namespace geo
