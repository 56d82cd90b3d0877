// The kinetic-energy metric of the paper's arm (docs/theory.md §2, §2 assumption e): point masses
// at link 1's end, the elbow and the end effector. Their task maps against closed forms and finite
// differences; G = Σ mᵢ JᵢᵀJᵢ in closed form and against the mass matrix of an independent
// recursive Newton–Euler; the spray against the generic Christoffel route and against the free
// motion −M⁻¹ C q̇; energy conservation under RK4; the geodesic between the paper's endpoints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "experiments/measures.h"
#include "metrics/arc_length.h"
#include "metrics/christoffel.h"
#include "metrics/kinetic_energy.h"
#include "robots/paper_mobile_3r.h"
#include "solvers/geodesic_ode.h"
#include "solvers/rk4.h"
#include "solvers/shooting.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::central_difference;
using tests::kFdTol;
using tests::kP1;
using tests::kP2;
using tests::max_abs;
using tests::PaperCase;
using tests::random_angles;
using tests::random_params;
using tests::random_vector;
using tests::record;
using tests::uniform;
using tests::wrist_radius;

const TaskMap& link1_end(const PaperMobile3r& robot) { return *robot.point_masses()[0].map; }
const TaskMap& elbow(const PaperMobile3r& robot) { return *robot.point_masses()[1].map; }

Eigen::Vector3d random_masses(std::mt19937& rng) {
  const double m_ee = uniform(rng, 0.2, 2.0);  // last first, as tests::uniform_vector
  const double m_elbow = uniform(rng, 0.2, 2.0);
  return Eigen::Vector3d(uniform(rng, 0.0, 2.0), m_elbow, m_ee);
}

/// Masses (m1, m_elbow, m_ee) in closed form: G is block diagonal, with
/// g11 = m_elbow l2² c2² + m_ee r² and the (θ2, θ3) block of the elbow (m_elbow l2² in g22) plus
/// the end effector's arc-length block.
Eigen::Matrix3d closed_form_mass_matrix(const PaperMobile3rParams& p, const Eigen::Vector3d& m,
                                        const Eigen::Vector3d& q) {
  const double l2 = p.l2, l3 = p.l3, c2 = std::cos(q[1]), c3 = std::cos(q[2]);
  const double r = wrist_radius(p, q);
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  G(0, 0) = m[1] * l2 * l2 * c2 * c2 + m[2] * r * r;
  G(1, 1) = m[1] * l2 * l2 + m[2] * (l2 * l2 + l3 * l3 + 2.0 * l2 * l3 * c3);
  G(1, 2) = G(2, 1) = m[2] * (l3 * l3 + l2 * l3 * c3);
  G(2, 2) = m[2] * l3 * l3;
  return G;
}

/// True when q keeps `margin` away from the singular set of the kinetic-energy metric with
/// positive elbow and end-effector masses: c2 = 0 and c23 = 0 together.
bool away_from_kinetic_singularity(const Eigen::Vector3d& q, double margin) {
  return std::hypot(std::cos(q[1]), std::cos(q[1] + q[2])) > margin;
}

Eigen::Vector3d random_kinetic_regular(std::mt19937& rng, double margin) {
  for (;;) {
    const Eigen::Vector3d q = random_angles(rng);
    if (away_from_kinetic_singularity(q, margin)) return q;
  }
}

Eigen::Matrix3d tensor(const Metric& metric, const Eigen::Vector3d& q) {
  Eigen::MatrixXd G(3, 3);
  metric.tensor(q, G);
  return G;
}

// ---------------------------------------------------------------------------------------------
// The mass points (assumption e)

TEST(PaperMassPoints, Link1EndElbowAndEndEffectorInClosedForm) {
  std::mt19937 rng(40);
  double worst_elbow = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    ASSERT_EQ(robot.point_masses().size(), 3u);
    const Eigen::Vector3d q = random_angles(rng), v = random_vector(rng);
    // Link 1's end is the shoulder, for every q: all its derivatives are exactly zero.
    TaskJet jet;
    TaskMat T;
    link1_end(robot).evaluate_with_third(q, v, jet, T);
    ASSERT_LE((Eigen::Vector3d(jet.p) - robot.shoulder()).norm(), 1e-14);
    ASSERT_EQ(max_abs(jet.J), 0.0);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(max_abs(jet.dJ[k]), 0.0);
    ASSERT_EQ(max_abs(T), 0.0);
    // The end effector is the task map itself.
    EXPECT_EQ(robot.point_masses()[2].map, &robot.task_map());
    // The elbow: shoulder + Rz(φ) l2 (c1 c2, s1 c2, s2).
    elbow(robot).evaluate(q, jet);
    const Eigen::Vector3d expected =
        robot.shoulder() +
        Eigen::AngleAxisd(p.phi, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
            (p.l2 * Eigen::Vector3d(std::cos(q[0]) * std::cos(q[1]),
                                    std::sin(q[0]) * std::cos(q[1]), std::sin(q[1])));
    worst_elbow = std::max(worst_elbow, (Eigen::Vector3d(jet.p) - expected).norm());
    // θ3 does not move the elbow.
    ASSERT_EQ(jet.J.col(2).norm(), 0.0);
  }
  record("worst_elbow", worst_elbow);
  EXPECT_LE(worst_elbow, 1e-12);
}

TEST(PaperMassPoints, ElbowDerivativesMatchFiniteDifferences) {
  const double J = tests::worst_jacobian_error(41, elbow);
  const double dJ = tests::worst_second_derivative_error(42, elbow);
  const double T = tests::worst_third_derivative_error(43, elbow);
  record("worst_J", J);
  record("worst_dJ", dJ);
  record("worst_T", T);
  EXPECT_LE(J, kFdTol);
  EXPECT_LE(dJ, kFdTol);
  EXPECT_LE(T, kFdTol);
}

// ---------------------------------------------------------------------------------------------
// G in closed form

TEST(KineticEnergyMetric, UnitLinksHandWrittenMassMatrix) {
  // d = h = 0, unit links and masses: elbow (c1 c2, s1 c2, s2), end effector eq (17).
  const PaperCase c;
  const KineticEnergyMetric metric(c.robot, Eigen::Vector3d::Ones());
  std::mt19937 rng(44);
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Vector3d q = random_angles(rng);
    const double c2 = std::cos(q[1]), c3 = std::cos(q[2]), c23 = std::cos(q[1] + q[2]);
    Eigen::Matrix3d M;
    M << c2 * c2 + (c2 + c23) * (c2 + c23), 0.0, 0.0,  //
        0.0, 3.0 + 2.0 * c3, 1.0 + c3,                 //
        0.0, 1.0 + c3, 1.0;
    worst = std::max(worst, max_abs(tensor(metric, q) - M));
  }
  record("worst", worst);
  EXPECT_LE(worst, 1e-12);
}

TEST(KineticEnergyMetric, ClosedFormForGeneralArmsPosesAndMasses) {
  std::mt19937 rng(45);
  double worst = 0.0, worst_det = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const Eigen::Vector3d m = random_masses(rng);
    const KineticEnergyMetric metric(robot, m);
    const Eigen::Vector3d q = random_angles(rng);
    const Eigen::Matrix3d G = tensor(metric, q);
    const double scale = m.sum() * std::pow(p.l2 + p.l3, 2);
    worst = std::max(worst, max_abs(G - closed_form_mass_matrix(p, m, q)) / scale);
    // det G = g11 · m_ee l2² l3² (m_elbow + m_ee s3²): zero only where c2 = c23 = 0.
    const double l2l3 = p.l2 * p.l3, s3 = std::sin(q[2]);
    const double det = G(0, 0) * m[2] * l2l3 * l2l3 * (m[1] + m[2] * s3 * s3);
    worst_det = std::max(worst_det, std::abs(G.determinant() - det) / std::pow(scale, 3));
  }
  record("worst", worst);
  record("worst_det", worst_det);
  EXPECT_LE(worst, 1e-13);
  EXPECT_LE(worst_det, 1e-13);
}

TEST(KineticEnergyMetric, EndEffectorMassAloneIsTheArcLengthMetric) {
  std::mt19937 rng(46);
  double worst_G = 0.0, worst_dG = 0.0, worst_a = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const KineticEnergyMetric kinetic(robot, Eigen::Vector3d(0.0, 0.0, 1.0));
    const ArcLengthMetric arc(robot);
    const Eigen::Vector3d q = tests::random_regular_angles(rng, p, 0.1), v = random_vector(rng);
    Eigen::MatrixXd G_k(3, 3), G_a(3, 3);
    std::vector<Eigen::MatrixXd> dG_k, dG_a;
    kinetic.tensor_derivatives(q, G_k, dG_k);
    arc.tensor_derivatives(q, G_a, dG_a);
    worst_G = std::max(worst_G, max_abs(G_k - G_a));
    for (int k = 0; k < 3; ++k) worst_dG = std::max(worst_dG, max_abs(dG_k[k] - dG_a[k]));
    Eigen::VectorXd a_k(3), a_a(3);
    ASSERT_TRUE(kinetic.acceleration(q, v, a_k));
    ASSERT_TRUE(arc.acceleration(q, v, a_a));
    worst_a = std::max(worst_a, (a_k - a_a).norm() / (1.0 + a_a.norm()));
  }
  record("worst_G", worst_G);
  record("worst_dG", worst_dG);
  record("worst_a", worst_a);
  // The same products summed the same way.
  EXPECT_EQ(worst_G, 0.0);
  EXPECT_EQ(worst_dG, 0.0);
  // Cholesky of JᵀJ against LU of J: ε cond(G) apart, cond(G) <= ~1e3 at this margin.
  EXPECT_LE(worst_a, 1e-10);
}

// ---------------------------------------------------------------------------------------------
// Derivatives and the connection

TEST(KineticEnergyMetric, TensorDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(47);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const KineticEnergyMetric metric(robot, random_masses(rng));
    const Eigen::VectorXd q = random_angles(rng);
    Eigen::MatrixXd G(3, 3);
    std::vector<Eigen::MatrixXd> dG;
    metric.tensor_derivatives(q, G, dG);
    EXPECT_EQ(max_abs(G - tensor(metric, q)), 0.0);
    const auto f = [&](const Eigen::VectorXd& x) { return Eigen::MatrixXd(tensor(metric, x)); };
    for (int k = 0; k < 3; ++k) {
      const Eigen::MatrixXd fd = central_difference(f, q, Eigen::VectorXd::Unit(3, k));
      worst = std::max(worst, max_abs(fd - dG[k]) / (1.0 + max_abs(G)));
    }
  }
  record("worst", worst);
  EXPECT_LE(worst, kFdTol);
}

TEST(KineticEnergyMetric, AccelerationAgreesWithGenericChristoffelRoute) {
  std::mt19937 rng(48);
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const PaperMobile3r robot(random_params(rng));
    const KineticEnergyMetric metric(robot, random_masses(rng));
    const Eigen::Vector3d q = random_kinetic_regular(rng, 0.1), v = random_vector(rng);
    Eigen::VectorXd a(3), a_generic(3);
    ASSERT_TRUE(metric.acceleration(q, v, a));
    ASSERT_TRUE(christoffel_acceleration(metric, q, v, a_generic));
    worst = std::max(worst, (a - a_generic).norm() / (1.0 + a.norm()));
  }
  record("worst", worst);
  EXPECT_LE(worst, 1e-10);
}

TEST(KineticEnergyMetric, AccelerationTangentMatchesFiniteDifferences) {
  std::mt19937 rng(49);
  double worst = 0.0, worst_value = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const PaperMobile3r robot(random_params(rng));
    const KineticEnergyMetric metric(robot, random_masses(rng));
    const Eigen::Vector3d q = random_kinetic_regular(rng, 0.3), v = random_vector(rng);
    constexpr int kColumns = 8;
    Eigen::MatrixXd dq(3, kColumns), dv(3, kColumns), da(3, kColumns);
    dq << Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Identity(), random_vector(rng),
        random_vector(rng);
    dv << Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Zero(), random_vector(rng),
        random_vector(rng);
    Eigen::VectorXd a(3), a_plain(3);
    ASSERT_TRUE(metric.acceleration_tangent(q, v, dq, dv, a, da));
    ASSERT_TRUE(metric.acceleration(q, v, a_plain));
    worst_value = std::max(worst_value, (a - a_plain).norm() / (1.0 + a.norm()));
    worst = std::max(worst, tests::tangent_error(metric, q, v, dq, dv));
  }
  record("worst", worst);
  record("worst_value", worst_value);
  EXPECT_LE(worst_value, 1e-14);
  EXPECT_LE(worst, kFdTol);
}

TEST(KineticEnergyMetric, SingularOnlyWhereElbowAndEndEffectorAreOnTheWaistAxis) {
  const double pi = std::numbers::pi;
  const PaperMobile3r robot{PaperMobile3rParams{}};
  const KineticEnergyMetric metric(robot, Eigen::Vector3d::Ones());
  const Eigen::Vector3d v(0.3, -0.2, 0.5);
  Eigen::VectorXd a(3);
  Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(3, 3), dv = Eigen::MatrixXd::Identity(3, 3), da(3, 3);
  const auto regular = [&](const Eigen::Vector3d& q) {
    const bool accel = metric.acceleration(q, v, a);
    EXPECT_EQ(metric.acceleration_tangent(q, v, dq, dv, a, da), accel) << q.transpose();
    EXPECT_EQ(christoffel_acceleration(metric, q, v, a), accel) << q.transpose();
    return accel;
  };
  // Arm straight up or down, stretched or folded: c2 = c23 = 0.
  for (const Eigen::Vector3d& q :
       {Eigen::Vector3d(0.3, pi / 2, 0.0), Eigen::Vector3d(0.3, pi / 2, pi),
        Eigen::Vector3d(-1.0, -pi / 2, 0.0)}) {
    EXPECT_FALSE(regular(q)) << q.transpose();
  }
  // The arc-length metric's singular sets are regular here: the elbow mass keeps θ3 and the
  // waist in play.
  EXPECT_TRUE(regular(Eigen::Vector3d(0.3, 0.4, 0.0)));       // θ3 = 0
  EXPECT_TRUE(regular(Eigen::Vector3d(0.3, 1.0, pi - 2.0)));  // wrist on the waist axis
  EXPECT_TRUE(regular(Eigen::Vector3d(0.3, pi / 2, 0.05)));   // next to the singular set
  // Without the elbow's mass the arc-length sets come back; without the end effector's, θ3
  // moves no mass at all.
  const KineticEnergyMetric no_elbow(robot, Eigen::Vector3d(1.0, 0.0, 1.0));
  const KineticEnergyMetric no_end(robot, Eigen::Vector3d(1.0, 1.0, 0.0));
  EXPECT_FALSE(no_elbow.acceleration(Eigen::Vector3d(0.3, 0.4, 0.0), v, a));
  EXPECT_FALSE(no_end.acceleration(Eigen::Vector3d(0.3, 0.4, 0.7), v, a));
}

TEST(KineticEnergyMetric, GeneralCodePathIdentities) {
  // Two joints (elbow locked): the dynamically sized path. G is the (θ1, θ2) block of the 3R
  // closed form; the spray agrees with the generic route and its tangent with differences.
  std::mt19937 rng(52);
  double worst_G = 0.0, worst_routes = 0.0, worst_tangent = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const double theta3 = uniform(rng, -3.0, 3.0);
    const tests::LockedElbowArm robot(p, theta3);
    const Eigen::Vector3d m = random_masses(rng);
    const KineticEnergyMetric metric(robot, m);
    ASSERT_EQ(metric.dimension(), 2);
    Eigen::Vector3d q3;
    do {
      q3 << tests::uniform_vector<2>(rng, -3.0, 3.0), theta3;
    } while (!away_from_kinetic_singularity(q3, 0.3));
    const Eigen::Vector2d q(q3[0], q3[1]), v = tests::uniform_vector<2>(rng, -1.0, 1.0);
    Eigen::MatrixXd G(2, 2);
    metric.tensor(q, G);
    const Eigen::Matrix3d G3 = closed_form_mass_matrix(p, m, q3);
    worst_G = std::max(worst_G, max_abs(G - G3.topLeftCorner(2, 2)));
    Eigen::VectorXd a(2), a_generic(2), a_tangent(2);
    ASSERT_TRUE(metric.acceleration(q, v, a));
    ASSERT_TRUE(christoffel_acceleration(metric, q, v, a_generic));
    worst_routes = std::max(worst_routes, (a - a_generic).norm() / (1.0 + a.norm()));
    Eigen::MatrixXd dq(2, 4), dv(2, 4), da(2, 4);
    dq << Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Identity();
    dv << Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Zero();
    ASSERT_TRUE(metric.acceleration_tangent(q, v, dq, dv, a_tangent, da));
    ASSERT_LE((a_tangent - a).norm(), 1e-14 * (1.0 + a.norm()));
    worst_tangent = std::max(worst_tangent, tests::tangent_error(metric, q, v, dq, dv));
  }
  record("worst_G", worst_G);
  record("worst_routes", worst_routes);
  record("worst_tangent", worst_tangent);
  EXPECT_LE(worst_G, 1e-12);
  EXPECT_LE(worst_routes, 1e-10);
  EXPECT_LE(worst_tangent, kFdTol);
}

// ---------------------------------------------------------------------------------------------
// The dynamics route: recursive Newton–Euler

/// Joint torques τ(q, q̇, q̈) of the arm with point masses m_elbow at the elbow and m_ee at the
/// end effector (link 1's mass sits on the waist axis, where it never moves), zero gravity, by
/// recursive Newton–Euler over the arm's frames: the platform Rz(φ), the waist about its z axis,
/// shoulder and elbow about the horizontal axis −y of the waist frame (positive θ2, θ3 raise the
/// arm), links along their frames' x axes.
struct NewtonEuler {
  PaperMobile3rParams p;
  double m_elbow, m_ee;

  /// The arm's frames at q: rotations of the platform, waist, link 2 and link 3 frames, and the
  /// link vectors shoulder → elbow (r2) and elbow → end effector (r3), in world coordinates.
  struct Frames {
    Eigen::Matrix3d R0, R1, R2, R3;
    Eigen::Vector3d r2, r3;
  };
  Frames frames(const Eigen::Vector3d& q) const {
    using Eigen::AngleAxisd;
    using Eigen::Vector3d;
    Frames f;
    f.R0 = AngleAxisd(p.phi, Vector3d::UnitZ()).toRotationMatrix();
    f.R1 = f.R0 * AngleAxisd(q[0], Vector3d::UnitZ()).toRotationMatrix();
    f.R2 = f.R1 * AngleAxisd(-q[1], Vector3d::UnitY()).toRotationMatrix();
    f.R3 = f.R2 * AngleAxisd(-q[2], Vector3d::UnitY()).toRotationMatrix();
    f.r2 = f.R2 * Vector3d(p.l2, 0.0, 0.0);
    f.r3 = f.R3 * Vector3d(p.l3, 0.0, 0.0);
    return f;
  }

  Eigen::Vector3d torques(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                          const Eigen::Vector3d& qdd) const {
    using Eigen::Vector3d;
    const Frames f = frames(q);
    const Vector3d z1 = f.R0 * Vector3d::UnitZ(), z2 = -(f.R1 * Vector3d::UnitY()),
                   z3 = -(f.R2 * Vector3d::UnitY());
    // Forward: angular velocities and accelerations, then the accelerations of the masses.
    const Vector3d w1 = qd[0] * z1, al1 = qdd[0] * z1;
    const Vector3d w2 = w1 + qd[1] * z2, al2 = al1 + qdd[1] * z2 + w1.cross(qd[1] * z2);
    const Vector3d w3 = w2 + qd[2] * z3, al3 = al2 + qdd[2] * z3 + w2.cross(qd[2] * z3);
    const Vector3d acc_elbow = al2.cross(f.r2) + w2.cross(w2.cross(f.r2));  // fixed shoulder
    const Vector3d acc_ee = acc_elbow + al3.cross(f.r3) + w3.cross(w3.cross(f.r3));
    // Backward: the force and moment each link passes to its parent joint.
    const Vector3d f3 = m_ee * acc_ee, n3 = f.r3.cross(f3);                  // about the elbow
    const Vector3d f2 = f3 + m_elbow * acc_elbow, n2 = n3 + f.r2.cross(f2);  // about the shoulder
    const Vector3d n1 = n2;  // link 1 ends at the shoulder, on the waist axis
    return Vector3d(z1.dot(n1), z2.dot(n2), z3.dot(n3));
  }
};

void check_newton_euler(const Eigen::Vector3d& masses, unsigned seed) {
  SCOPED_TRACE(::testing::Message() << "masses " << masses.transpose());
  std::mt19937 rng(seed);
  double worst_M = 0.0, worst_a = 0.0, worst_frames = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const PaperMobile3rParams p = random_params(rng);
    const PaperMobile3r robot(p);
    const KineticEnergyMetric metric(robot, masses);
    const NewtonEuler rnea{p, masses[1], masses[2]};
    const Eigen::Vector3d q = random_kinetic_regular(rng, 0.2), qd = random_vector(rng);
    // The frames put the masses where the mass points say they are.
    const NewtonEuler::Frames f = rnea.frames(q);
    TaskJet jet_elbow, jet_ee;
    elbow(robot).evaluate(q, jet_elbow);
    robot.task_map().evaluate(q, jet_ee);
    worst_frames =
        std::max({worst_frames, (robot.shoulder() + f.r2 - Eigen::Vector3d(jet_elbow.p)).norm(),
                  (robot.shoulder() + f.r2 + f.r3 - Eigen::Vector3d(jet_ee.p)).norm()});
    Eigen::Matrix3d M;
    for (int i = 0; i < 3; ++i) {
      M.col(i) = rnea.torques(q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Unit(i));
    }
    const Eigen::Vector3d bias = rnea.torques(q, qd, Eigen::Vector3d::Zero());  // C(q, q̇) q̇
    const Eigen::Matrix3d G = tensor(metric, q);
    worst_M = std::max(worst_M, max_abs(M - G) / (1.0 + max_abs(G)));
    const Eigen::Vector3d free_motion = -M.partialPivLu().solve(bias);
    Eigen::VectorXd a(3);
    ASSERT_TRUE(metric.acceleration(q, qd, a));
    worst_a = std::max(worst_a, (free_motion - a).norm() / (1.0 + a.norm()));
  }
  record("worst_frames", worst_frames);
  record("worst_M", worst_M);
  record("worst_a", worst_a);
  EXPECT_LE(worst_frames, 1e-12);
  EXPECT_LE(worst_M, 1e-12);
  EXPECT_LE(worst_a, 1e-12);
}

TEST(KineticEnergyMetric, MassMatrixAndFreeMotionEqualNewtonEulerUnitMasses) {
  check_newton_euler(Eigen::Vector3d::Ones(), 50);
}

TEST(KineticEnergyMetric, MassMatrixAndFreeMotionEqualNewtonEulerUnequalMasses) {
  check_newton_euler(Eigen::Vector3d(0.3, 2.0, 0.7), 51);
}

// ---------------------------------------------------------------------------------------------
// Geodesics

TEST(KineticEnergyMetric, EnergyConservedToFourthOrderUnderRk4) {
  // T = ½ q̇ᵀ M q̇ is a first integral of the free motion; RK4 conserves it up to O(h⁴).
  const PaperCase c;
  const KineticEnergyMetric metric(c.robot, Eigen::Vector3d::Ones());
  const Eigen::VectorXd q0 = c.ik(kP1, "up");
  ASSERT_EQ(q0.size(), 3);
  // A fast swing (several radians in t ∈ [0, 1]) so that the drift stays above round-off.
  const Eigen::Vector3d v0(2.0, -1.5, 3.0);
  GeodesicOde ode(metric, GeodesicOde::Sensitivity::kNone);
  const double ends[2] = {0.0, 1.0};
  const auto energy = [&](const Eigen::VectorXd& y) {
    const Eigen::Vector3d v = y.tail(3);
    return v.dot(tensor(metric, y.head(3)) * v);
  };
  std::vector<double> drift;
  for (int steps : {50, 100, 200, 400}) {
    Rk4 rk4(steps);
    Eigen::VectorXd y(ode.dimension());
    ode.initial_state(q0, v0, y);
    const double e0 = energy(y);
    const IntegrationResult r = rk4.integrate(ode, ends, y, nullptr);
    ASSERT_TRUE(r.ok()) << r.message;
    drift.push_back(std::abs(energy(y) - e0) / e0);
    record("drift_" + std::to_string(steps), drift.back());
  }
  for (size_t i = 1; i < drift.size(); ++i) {
    // The observed order log2(ratio) tends to 4 (a ratio of 16) from above as h shrinks.
    const double order = std::log2(drift[i - 1] / drift[i]);
    record("order_" + std::to_string(i), order);
    EXPECT_GT(order, 3.8) << "halving " << i;
    EXPECT_LT(order, 4.4) << "halving " << i;
  }
}

/// ∫ q̇ᵀ G q̇ dt of the path through the rows of q with velocities qd, by Simpson's rule.
double path_energy(const Metric& metric, const Eigen::MatrixXd& q, const Eigen::MatrixXd& qd) {
  Eigen::VectorXd speed2(q.rows());
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    const Eigen::Vector3d v = qd.row(i).transpose();
    speed2[i] = v.dot(tensor(metric, q.row(i).transpose()) * v);
  }
  return integrate_samples(speed2, 0.0, 1.0);
}

TEST(KineticEnergyMetric, ShootingBetweenThePaperEndpoints) {
  const PaperCase c;
  const KineticEnergyMetric metric(c.robot, Eigen::Vector3d::Ones());
  const Eigen::VectorXd q_start = c.ik(kP1, "up"), q_goal = c.ik(kP2, "up");
  ASSERT_EQ(q_start.size(), 3);
  ASSERT_EQ(q_goal.size(), 3);
  constexpr int kSamples = 201;
  BvpProblem problem{&metric, q_start, q_goal, {}};
  for (int i = 0; i < kSamples; ++i) problem.t_samples.push_back(i / (kSamples - 1.0));
  Shooting shooting(ShootingOptions{}, std::make_unique<Rk4>(400));
  const BvpResult r = shooting.solve(problem);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  const Trajectory& traj = r.trajectory;
  ASSERT_EQ(traj.q.rows(), kSamples);
  const Eigen::MatrixXd task = task_points(c.robot, 0, traj.q);
  const Measures m = compute_measures(metric, traj, task, q_goal);
  record("iterations", r.iterations);
  record("boundary_error", m.boundary_error);
  record("length", m.length);
  record("energy", m.energy);
  record("straightness", m.straightness);
  record("speed_variation", m.speed_variation);
  EXPECT_LE(m.boundary_error, 1e-10);
  EXPECT_LE(m.speed_variation, 1e-8);
  // Constant speed on t ∈ [0, 1]: energy = length².
  EXPECT_NEAR(m.energy, m.length * m.length, 1e-9 * m.energy);
  // The free motion does not keep the end effector on the segment P1 P2.
  EXPECT_GT(m.straightness, 1e-3);

  // Among curves joining the endpoints a geodesic is critical for the energy, and on this short
  // segment a minimum: the joint-space line and the Cartesian line (by IK) cost more.
  Eigen::MatrixXd q_line(kSamples, 3), qd_line(kSamples, 3), q_cart(kSamples, 3),
      qd_cart(kSamples, 3);
  for (int i = 0; i < kSamples; ++i) {
    const double t = traj.t[static_cast<size_t>(i)];
    q_line.row(i) = (q_start + t * (q_goal - q_start)).transpose();
    qd_line.row(i) = (q_goal - q_start).transpose();
    const Eigen::VectorXd q = c.ik(kP1 + t * (kP2 - kP1), "up");
    TaskJet jet;
    c.robot.task_map().evaluate(q, jet);
    q_cart.row(i) = q.transpose();
    qd_cart.row(i) = Eigen::Matrix3d(jet.J).partialPivLu().solve(kP2 - kP1).transpose();
  }
  const double e_line = path_energy(metric, q_line, qd_line);
  const double e_cart = path_energy(metric, q_cart, qd_cart);
  record("energy_joint_line_excess", e_line - m.energy);
  record("energy_cartesian_line_excess", e_cart - m.energy);
  EXPECT_LT(m.energy, e_line);
  EXPECT_LT(m.energy, e_cart);
}

// ---------------------------------------------------------------------------------------------
// Configuration

/// A robot without point masses.
class Massless final : public closed_form::ClosedFormRobot {
 public:
  std::string_view name() const override { return "massless"; }
  const std::vector<JointInfo>& joints() const override { return joints_; }
  const std::vector<std::string>& frames() const override { return frames_; }
  const TaskMap& task_map() const override { return arm_.task_map(); }
  IkResult inverse_kinematics(const IkTarget&, VecIn) const override { return {}; }

 private:
  PaperMobile3r arm_{PaperMobile3rParams{}};
  std::vector<JointInfo> joints_{{"a"}, {"b"}, {"c"}};
  std::vector<std::string> frames_{"tip"};
};

std::string config_error(const RobotModel& robot, const nlohmann::json& node) {
  Params params(node, "metric", nullptr);
  try {
    metric_registry().find("kinetic_energy", "metric.type").make(params, robot);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(KineticEnergyMetric, ConfigErrorsNameTheField) {
  const PaperMobile3r robot{PaperMobile3rParams{}};
  using nlohmann::json;
  EXPECT_EQ(config_error(robot, json::parse(R"({"masses": [1, 2, 3], "singular_rcond": 1e-10})")),
            "");
  EXPECT_EQ(config_error(robot, json::object()), "");
  const std::string size = config_error(robot, json::parse(R"({"masses": [1, 2]})"));
  EXPECT_EQ(size.rfind("metric.masses: ", 0), 0u) << size;
  const std::string negative = config_error(robot, json::parse(R"({"masses": [1, -2, 3]})"));
  EXPECT_EQ(negative.rfind("metric.masses: expected finite masses >= 0", 0), 0u) << negative;
  const std::string zero = config_error(robot, json::parse(R"({"masses": [0, 0, 0]})"));
  EXPECT_EQ(zero.rfind("metric.masses: expected at least one positive mass", 0), 0u) << zero;
  EXPECT_EQ(
      config_error(Massless(), json::object()),
      "metric: kinetic_energy needs a robot model with point masses or inertias; massless has "
      "none");
  // The default masses are one per point: G of the default equals that of explicit ones.
  const json empty = json::object();  // Params keeps a reference to its node
  Params params(empty, "metric", nullptr);
  const auto metric = metric_registry().find("kinetic_energy", "metric.type").make(params, robot);
  const KineticEnergyMetric ones(robot, Eigen::Vector3d::Ones());
  const Eigen::Vector3d q(0.1, 0.2, 0.3);
  EXPECT_EQ(max_abs(tensor(*metric, q) - tensor(ones, q)), 0.0);
  EXPECT_EQ(metric->name(), "kinetic_energy");
}

}  // namespace
}  // namespace geo
