// The no-slip flow (solvers/no_slip_flow.h, docs/theory.md §9): the normal extremals of the
// least-energy problem of a differential-drive base, in the coordinates (q, u, μ). Checked
// against Hamilton's equations of H(q, p) = ½ pᵀ B (BᵀGB)⁻¹ Bᵀ p evaluated independently
// (dense algebra and central differences of H), its exact Jacobian against differences of the
// flow, and shooting on it against closed forms (a unicycle's straight drive, a turn in place)
// and against the sliding base's Riemannian geodesic.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/finite_difference.h"
#include "core/params.h"
#include "metrics/metric.h"
#include "robots/drive_base.h"
#include "robots/robot_model.h"
#include "solvers/cvode.h"
#include "solvers/geodesic_ode.h"
#include "solvers/no_slip_flow.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"
#include "test_support.h"

namespace geo {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Body {
  std::unique_ptr<RobotModel> robot;
  std::unique_ptr<Metric> metric;
  const DriveBase& drive() const { return *robot->drive_base(); }
  int n() const { return robot->dof(); }
};

Body make_body(const std::string& robot_json) {
  Body b;
  const nlohmann::json r = nlohmann::json::parse(robot_json);
  Params rp(r, "robot", nullptr);
  b.robot = robot_registry().find(rp.string("model"), "robot.model").make(rp, "");
  const nlohmann::json m = nlohmann::json::parse(R"({"type": "kinetic_energy"})");
  Params mp(m, "metric", nullptr);
  b.metric = metric_registry().find("kinetic_energy", "metric.type").make(mp, *b.robot);
  return b;
}

/// The paper's whole body with non-unit parameters, so that no term hides behind a 1.
const Body& paper_body() {
  static const Body b = make_body(
      R"({"model": "paper_mobile_manipulator", "d": 0.4, "h": 0.3, "l2": 0.9, "l3": 0.7,
          "platform_mass": 3.0, "platform_inertia": 0.8, "masses": [0.5, 1.2, 0.9]})");
  return b;
}

VectorXd random_state(std::mt19937& rng, int n) {
  VectorXd x(2 * n);
  for (int i = 0; i < 2 * n; ++i) x[i] = tests::uniform(rng, -1.0, 1.0);
  return x;
}

/// H(q, p) = ½ pᵀ B (BᵀGB)⁻¹ Bᵀ p, by dense algebra.
double hamiltonian(const Body& b, const VectorXd& q, const VectorXd& p) {
  const int n = b.n();
  MatrixXd G(n, n), B(n, n - 1);
  b.metric->tensor(q, G);
  b.drive().allowed_velocities(q, B);
  const MatrixXd Gh = B.transpose() * G * B;
  const VectorXd Btp = B.transpose() * p;
  return 0.5 * Btp.dot(Gh.ldlt().solve(Btp));
}

TEST(NoSlipFlow, IsHamiltonsFlowOfTheSubRiemannianHamiltonian) {
  // With p = G q̇ + μ aᵀ (eq T12): q̇ = B Ĝ⁻¹ Bᵀ p = ∂H/∂p, and ṗ (from the flow's q̈ and μ̇)
  // = −∂H/∂q by central differences of H at fixed p.
  const Body& b = paper_body();
  const int n = b.n();
  NoSlipFlow flow(*b.metric, b.drive(), ShootingFlow::Sensitivity::kNone);
  std::mt19937 rng(7);
  double worst_qd = 0.0, worst_pd = 0.0;
  for (int trial = 0; trial < 8; ++trial) {
    const VectorXd x = random_state(rng, n);
    const VectorXd q = x.head(n);
    VectorXd xdot(2 * n), qd(n), qdd(n), qddd(n);
    ASSERT_EQ(flow.base_rhs(0.0, x, xdot), 0);
    ASSERT_TRUE(flow.kinematics(x, xdot, qd, qdd, qddd));
    const VectorXd p = flow.costate(x);
    // ∂H/∂p = B Ĝ⁻¹ Bᵀ p.
    MatrixXd G(n, n), B(n, n - 1);
    b.metric->tensor(q, G);
    b.drive().allowed_velocities(q, B);
    const MatrixXd Gh = B.transpose() * G * B;
    const VectorXd dH_dp = B * Gh.ldlt().solve(B.transpose() * p);
    worst_qd = std::max(worst_qd, (dH_dp - qd).cwiseAbs().maxCoeff());
    // ṗ = d/dt (G q̇ + μ a) = Ġ q̇ + G q̈ + μ̇ a + μ ȧ, with Ġ = Σ_k ∂_k G q̇_k.
    std::vector<MatrixXd> dG;
    b.metric->tensor_derivatives(q, G, dG);
    MatrixXd Gdot = MatrixXd::Zero(n, n);
    for (int k = 0; k < n; ++k) Gdot += dG[static_cast<size_t>(k)] * qd[k];
    // a(q) = (ℓ(Φ) in the X, Y rows), ∂ℓ/∂Φ = f: ȧ = f Φ̇ there.
    VectorXd a(n), adot = VectorXd::Zero(n);
    b.drive().constraint_row(q, a);
    const Eigen::Vector2d f = b.drive().forward(q[b.drive().phi]);
    adot[b.drive().x] = f.x() * qd[b.drive().phi];
    adot[b.drive().y] = f.y() * qd[b.drive().phi];
    const double mu = x[2 * n - 1], mudot = xdot[2 * n - 1];
    const VectorXd pdot = Gdot * qd + G * qdd + mudot * a + mu * adot;
    VectorXd dH_dq(n);
    for (int k = 0; k < n; ++k) {
      VectorXd qkp = q, qkm = q;
      const double hk = central_difference_step(q[k]);
      qkp[k] += hk;
      qkm[k] -= hk;
      dH_dq[k] = (hamiltonian(b, qkp, p) - hamiltonian(b, qkm, p)) / (2.0 * hk);
    }
    worst_pd = std::max(worst_pd, (pdot + dH_dq).cwiseAbs().maxCoeff());
    // The constraint holds by construction, and so does its derivative.
    EXPECT_NEAR(b.drive().lateral_speed(q, qd), 0.0, 1e-14);
    EXPECT_NEAR(a.dot(qdd) + adot.dot(qd), 0.0, 1e-11);
  }
  tests::record("no-slip flow: |q̇ − ∂H/∂p|", worst_qd);
  tests::record("no-slip flow: |ṗ + ∂H/∂q| (central differences of H)", worst_pd);
  EXPECT_LT(worst_qd, 1e-12);
  EXPECT_LT(worst_pd, 1e-7);
}

TEST(NoSlipFlow, JacobianMatchesCentralDifferences) {
  const Body& b = paper_body();
  const int n = b.n();
  NoSlipFlow flow(*b.metric, b.drive(), ShootingFlow::Sensitivity::kNone);
  std::mt19937 rng(11);
  double worst = 0.0;
  for (int trial = 0; trial < 6; ++trial) {
    const VectorXd x = random_state(rng, n);
    MatrixXd J(2 * n, 2 * n), J_fd(2 * n, 2 * n);
    ASSERT_EQ(flow.base_jacobian(0.0, x, J), 0);
    VectorXd fp(2 * n), fm(2 * n);
    for (int c = 0; c < 2 * n; ++c) {
      VectorXd xp = x, xm = x;
      const double h = central_difference_step(x[c]);
      xp[c] += h;
      xm[c] -= h;
      ASSERT_EQ(flow.base_rhs(0.0, xp, fp), 0);
      ASSERT_EQ(flow.base_rhs(0.0, xm, fm), 0);
      J_fd.col(c) = (fp - fm) / (2.0 * h);
    }
    worst =
        std::max(worst, (J - J_fd).cwiseAbs().maxCoeff() / std::max(1.0, J.cwiseAbs().maxCoeff()));
  }
  tests::record("no-slip flow: |∂F/∂x − central differences| (relative)", worst);
  EXPECT_LT(worst, 1e-7);
}

TEST(NoSlipFlow, VariationalEquationsMatchDifferencesOfTheFlow) {
  // RK4 of the state with its 2n sensitivities against central differences of RK4 of the state
  // alone (the same fixed steps: the discrete flows' derivatives agree to the differences'
  // error).
  const Body& b = paper_body();
  const int n = b.n();
  NoSlipFlow with(*b.metric, b.drive(), ShootingFlow::Sensitivity::kState);
  NoSlipFlow plain(*b.metric, b.drive(), ShootingFlow::Sensitivity::kNone);
  Rk4 rk4(40);
  std::mt19937 rng(3);
  const VectorXd x0 = 0.5 * random_state(rng, n);
  const double ends[2] = {0.0, 1.0};
  VectorXd y(with.dimension());
  with.initial_state(x0.head(n), x0.tail(n), y);
  ASSERT_TRUE(rk4.integrate(with, ends, y, nullptr).ok());
  const Eigen::Map<const MatrixXd> S(y.data() + 2 * n, 2 * n, 2 * n);
  double worst = 0.0;
  for (int c = 0; c < 2 * n; ++c) {
    VectorXd xp = x0, xm = x0;
    const double h = tests::kFdStep;
    xp[c] += h;
    xm[c] -= h;
    ASSERT_TRUE(rk4.integrate(plain, ends, xp, nullptr).ok());
    ASSERT_TRUE(rk4.integrate(plain, ends, xm, nullptr).ok());
    worst = std::max(worst, ((xp - xm) / (2.0 * h) - S.col(c)).cwiseAbs().maxCoeff());
  }
  tests::record("no-slip flow: |S(1) − differences of the flow|", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(NoSlipFlow, ConservesTheSpeedAtFourthOrderUnderRk4) {
  const Body& b = paper_body();
  const int n = b.n();
  NoSlipFlow flow(*b.metric, b.drive(), ShootingFlow::Sensitivity::kNone);
  std::mt19937 rng(5);
  const VectorXd x0 = 0.7 * random_state(rng, n);
  const double s0 = flow.invariant(x0);
  std::vector<double> drift;
  for (const int steps : {20, 40, 80}) {
    Rk4 rk4(steps);
    VectorXd x = x0;
    const double ends[2] = {0.0, 1.0};
    ASSERT_TRUE(rk4.integrate(flow, ends, x, nullptr).ok());
    drift.push_back(std::abs(flow.invariant(x) - s0) / s0);
  }
  const double order1 = std::log2(drift[0] / drift[1]), order2 = std::log2(drift[1] / drift[2]);
  tests::record("no-slip flow: speed drift order, 20→40 steps", order1);
  tests::record("no-slip flow: speed drift order, 40→80 steps", order2);
  EXPECT_GT(order2, 3.6);
  EXPECT_LT(order2, 4.6);
}

BvpResult solve_no_slip(
    const Body& b, const VectorXd& q0, const VectorXd& q1, std::unique_ptr<Integrator> integrator,
    int segments = 1, bool constrained = true,
    ShootingOptions::Jacobian jacobian = ShootingOptions::Jacobian::kVariational) {
  ShootingOptions o;
  o.tol = 1e-11;
  o.segments = segments;
  o.jacobian = jacobian;
  Shooting shooting(o, std::move(integrator));
  BvpProblem problem{b.metric.get(), q0, q1, {}};
  for (int i = 0; i <= 100; ++i) problem.t_samples.push_back(i / 100.0);
  if (constrained) problem.no_slip = b.robot->drive_base();
  return shooting.solve(problem);
}

TEST(NoSlipShooting, UnicycleDrivesStraightAheadAndTurnsInPlace) {
  // A bare platform (q = (X, Y, Φ)), mass m, yaw inertia I: from rest pose (0, 0, ψ) to
  // (L cos ψ, L sin ψ, ψ) the least energy is the straight drive, q(t) = q0 + t (q1 − q0),
  // energy m L²; a turn in place by ΔΦ costs I ΔΦ².
  const Body b = make_body(
      R"({"model": "mobile", "base": {"type": "differential_drive", "mass": 2.5,
          "inertia": 0.6, "wheel_radius": 0.1, "track": 0.5}})");
  const double m = 2.5, I = 0.6, L = 1.7, psi = 0.4;
  const VectorXd q0 = (VectorXd(3) << 0.0, 0.0, psi).finished();
  const VectorXd q1 = (VectorXd(3) << L * std::cos(psi), L * std::sin(psi), psi).finished();
  const BvpResult r = solve_no_slip(b, q0, q1, std::make_unique<Rk4>(20));
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  double worst = 0.0;
  for (size_t i = 0; i < r.trajectory.t.size(); ++i) {
    const VectorXd expected = q0 + r.trajectory.t[i] * (q1 - q0);
    worst =
        std::max(worst, (r.trajectory.q.row(static_cast<Eigen::Index>(i)).transpose() - expected)
                            .cwiseAbs()
                            .maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(b.metric->speed(q0, r.initial_velocity), m * L * L, 1e-11);

  const VectorXd q2 = (VectorXd(3) << 0.0, 0.0, psi + 1.3).finished();
  const BvpResult turn = solve_no_slip(b, q0, q2, std::make_unique<Rk4>(20));
  ASSERT_EQ(turn.status, SolveStatus::kConverged) << turn.message;
  EXPECT_NEAR(b.metric->speed(q0, turn.initial_velocity), I * 1.3 * 1.3, 1e-11);
  EXPECT_LT(turn.trajectory.q.leftCols(2).cwiseAbs().maxCoeff(), 1e-12);
}

struct PaperProblem {
  VectorXd q0, q1;
  PaperProblem()
      : q0((VectorXd(6) << 0.0, 0.0, 0.0, 0.1, 0.5, 0.8).finished()),
        q1((VectorXd(6) << 0.6, 0.9, 0.5, 0.4, 0.6, 1.0).finished()) {}
};

TEST(NoSlipShooting, PlansWithoutSlipAndCostsAtLeastTheSlidingBase) {
  const Body& b = paper_body();
  const PaperProblem p;
  const BvpResult constrained = solve_no_slip(b, p.q0, p.q1, std::make_unique<Rk4>(50));
  ASSERT_EQ(constrained.status, SolveStatus::kConverged) << constrained.message;
  const BvpResult sliding =
      solve_no_slip(b, p.q0, p.q1, std::make_unique<Rk4>(50), 1, /*constrained=*/false);
  ASSERT_EQ(sliding.status, SolveStatus::kConverged) << sliding.message;
  const auto& drive = b.drive();
  double slip = 0.0, sliding_slip = 0.0;
  for (Eigen::Index i = 0; i < constrained.trajectory.q.rows(); ++i) {
    slip =
        std::max(slip, std::abs(drive.lateral_speed(constrained.trajectory.q.row(i).transpose(),
                                                    constrained.trajectory.qd.row(i).transpose())));
    sliding_slip = std::max(
        sliding_slip, std::abs(drive.lateral_speed(sliding.trajectory.q.row(i).transpose(),
                                                   sliding.trajectory.qd.row(i).transpose())));
  }
  const double energy = b.metric->speed(p.q0, constrained.initial_velocity);
  const double sliding_energy = b.metric->speed(p.q0, sliding.initial_velocity);
  tests::record("no-slip shooting: max |sideways speed|", slip);
  tests::record("sliding base: max |sideways speed|", sliding_slip);
  tests::record("no-slip energy / sliding energy", energy / sliding_energy);
  EXPECT_LT(slip, 1e-13);
  EXPECT_GT(sliding_slip, 1e-2);
  // The costate reported for p(0) (eq T12) has H(q0, p0) = ½ q̇ᵀGq̇ (eq T11).
  ASSERT_EQ(constrained.initial_costate.size(), 6);
  EXPECT_NEAR(hamiltonian(b, p.q0, constrained.initial_costate), 0.5 * energy, 1e-10);
  EXPECT_EQ(sliding.initial_costate.size(), 0);
  EXPECT_GT(energy, sliding_energy);
  EXPECT_LT((constrained.trajectory.q.bottomRows(1).transpose() - p.q1).cwiseAbs().maxCoeff(),
            1e-10);
}

TEST(NoSlipShooting, MultipleShootingCvodeAndDifferencedJacobianAgree) {
  const Body& b = paper_body();
  const PaperProblem p;
  const BvpResult single = solve_no_slip(b, p.q0, p.q1, std::make_unique<Rk4>(200));
  ASSERT_EQ(single.status, SolveStatus::kConverged) << single.message;
  const BvpResult multiple = solve_no_slip(b, p.q0, p.q1, std::make_unique<Rk4>(50), 4);
  ASSERT_EQ(multiple.status, SolveStatus::kConverged) << multiple.message;
  CvodeOptions co;
  co.rtol = 1e-11;
  co.atol = 1e-12;
  const BvpResult cvode = solve_no_slip(b, p.q0, p.q1, std::make_unique<Cvode>(co));
  ASSERT_EQ(cvode.status, SolveStatus::kConverged) << cvode.message;
  const BvpResult fd = solve_no_slip(b, p.q0, p.q1, std::make_unique<Rk4>(200), 1, true,
                                     ShootingOptions::Jacobian::kFiniteDifference);
  ASSERT_EQ(fd.status, SolveStatus::kConverged) << fd.message;
  // The same extremal: RK4-200 and 4×50 take the same steps; CVODE within its tolerance.
  EXPECT_LT((single.initial_velocity - multiple.initial_velocity).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((single.initial_velocity - fd.initial_velocity).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((single.initial_velocity - cvode.initial_velocity).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LE(single.iterations, 8);
}

}  // namespace
}  // namespace geo
