// The whole-body mobile manipulators (robots/mobile.h): paper_mobile_manipulator against the
// paper's closed forms (eq 8, 9, 17: frame positions, analytic Jacobians and the whole-body
// kinetic-energy metric of assumption e), its drive base against eq (14) and the no-slip
// constraint, the `mobile` robot with a Panda and a PUMA 560 arm against the arms alone (poses,
// the total mass in the XY block of G, the arm block equal to the arm's own mass matrix), the
// bare platform, and the configuration errors, each naming its field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <pinocchio/multibody/model.hpp>

#include "core/params.h"
#include "metrics/metric.h"
#include "robots/drive_base.h"
#include "robots/multibody.h"
#include "robots/robot_model.h"
#include "test_support.h"

namespace geo {
namespace {

using nlohmann::json;
using tests::make_metric;
using tests::make_robot;
using tests::max_abs_diff;
using tests::random_configuration;
using tests::record;
using tests::uniform;

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::MatrixXd tensor(const Metric& metric, const Eigen::VectorXd& q) {
  Eigen::MatrixXd G(q.size(), q.size());
  metric.tensor(q, G);
  return G;
}

/// The path of the ConfigError that making `node` throws, or "" (a test failure) when none.
std::string error_path(const json& node) {
  try {
    make_robot(node);
  } catch (const ConfigError& e) {
    return e.path();
  }
  ADD_FAILURE() << "no ConfigError for " << node.dump();
  return "";
}

Eigen::Matrix3d rot_z(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

/// d Rz(a) / da.
Eigen::Matrix3d rot_z_derivative(double a) {
  Eigen::Matrix3d R;
  R << -std::sin(a), -std::cos(a), 0, std::cos(a), -std::sin(a), 0, 0, 0, 0;
  return R;
}

/// Rz(yaw) Ry(pitch) Rx(roll), from the elementary matrices.
Eigen::Matrix3d rpy_matrix(double roll, double pitch, double yaw) {
  Eigen::Matrix3d Rx, Ry;
  Rx << 1, 0, 0, 0, std::cos(roll), -std::sin(roll), 0, std::sin(roll), std::cos(roll);
  Ry << std::cos(pitch), 0, std::sin(pitch), 0, 1, 0, -std::sin(pitch), 0, std::cos(pitch);
  return rot_z(yaw) * Ry * Rx;
}

// ---------------------------------------------------------------------------------------------
// paper_mobile_manipulator

/// The paper's parameters, deliberately not unit.
struct PaperBody {
  double d = 0.7, h = 0.4, l2 = 1.3, l3 = 0.8;
  double platform_mass = 2.5, platform_inertia = 0.7;
  Eigen::Vector3d masses{0.6, 1.4, 0.9};  // link 1's end, the elbow, the end effector
  double r = 0.3, b = 0.45;

  json config() const {
    return {{"model", "paper_mobile_manipulator"},
            {"d", d},
            {"h", h},
            {"l2", l2},
            {"l3", l3},
            {"platform_mass", platform_mass},
            {"platform_inertia", platform_inertia},
            {"masses", {masses[0], masses[1], masses[2]}},
            {"r", r},
            {"b", b}};
  }
};

/// A point of the paper's arm with link lengths (a, c) — link 1's end (0, 0), the elbow (l2, 0),
/// the end effector (l2, l3) — at q = (X, Y, Φ, θ1, θ2, θ3): p = (X, Y, 0) + Rz(Φ) p_pl with
///   p_pl = (c1 ρ − d, s1 ρ, a s2 + c s23 + h),  ρ = a c2 + c c23   (eq 17),
/// and its world Jacobian J = [e_X, e_Y, Rz'(Φ) p_pl, Rz(Φ) ∂p_pl/∂θ], written out.
struct ArmPoint {
  Eigen::Vector3d p;
  Eigen::Matrix<double, 3, 6> J;
};
ArmPoint arm_point(const PaperBody& body, double a, double c, const Eigen::VectorXd& q) {
  const double c1 = std::cos(q[3]), s1 = std::sin(q[3]);
  const double c2 = std::cos(q[4]), s2 = std::sin(q[4]);
  const double c23 = std::cos(q[4] + q[5]), s23 = std::sin(q[4] + q[5]);
  const double rho = a * c2 + c * c23, z = a * s2 + c * s23 + body.h;
  const Eigen::Vector3d p_pl(c1 * rho - body.d, s1 * rho, z);
  Eigen::Matrix3d dp_pl;  // columns ∂/∂θ1, ∂/∂θ2, ∂/∂θ3
  const double rho2 = -a * s2 - c * s23, z2 = a * c2 + c * c23;
  const double rho3 = -c * s23, z3 = c * c23;
  dp_pl.col(0) << -s1 * rho, c1 * rho, 0.0;
  dp_pl.col(1) << c1 * rho2, s1 * rho2, z2;
  dp_pl.col(2) << c1 * rho3, s1 * rho3, z3;
  ArmPoint out;
  out.p = Eigen::Vector3d(q[0], q[1], 0.0) + rot_z(q[2]) * p_pl;
  out.J.col(0) = Eigen::Vector3d::UnitX();
  out.J.col(1) = Eigen::Vector3d::UnitY();
  out.J.col(2) = rot_z_derivative(q[2]) * p_pl;
  out.J.rightCols<3>() = rot_z(q[2]) * dp_pl;
  return out;
}

TEST(PaperMobileManipulator, JointsFramesAndTheEndEffectorOfEq17) {
  const PaperBody body;
  const auto robot = make_robot(body.config());
  ASSERT_EQ(robot->dof(), 6);
  ASSERT_NE(robot->multibody(), nullptr);
  EXPECT_EQ(robot->name(), "paper_mobile_manipulator");
  const char* names[6] = {"base_x", "base_y", "base_yaw", "theta1", "theta2", "theta3"};
  const JointType types[6] = {JointType::kPrismatic, JointType::kPrismatic, JointType::kRevolute,
                              JointType::kRevolute,  JointType::kRevolute,  JointType::kRevolute};
  for (int i = 0; i < 6; ++i) {
    const JointInfo& j = robot->joints()[static_cast<size_t>(i)];
    EXPECT_EQ(j.name, names[i]);
    EXPECT_EQ(j.type, types[i]) << j.name;
    EXPECT_EQ(j.lower, -kInf) << j.name;
    EXPECT_EQ(j.upper, kInf) << j.name;
  }
  EXPECT_EQ(robot->frames().front(), "tool");
  EXPECT_GE(robot->find_frame("platform"), 0);

  // Eq (8, 9, 17): the end effector at (X, Y, 0) + Rz(Φ) p_pl(θ), with the Jacobian written out;
  // the platform frame at (X, Y, 0) with rotation Rz(Φ).
  const int platform = robot->find_frame("platform");
  std::mt19937 rng(17);
  double worst_p = 0.0, worst_J = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_configuration(*robot, rng);
    const ArmPoint ee = arm_point(body, body.l2, body.l3, q);
    worst_p = std::max(worst_p, (robot->frame_position(q, 0) - ee.p).norm());
    worst_J = std::max(worst_J, max_abs_diff(robot->frame_jacobian(q, 0), ee.J));
    EXPECT_LE((robot->frame_position(q, platform) - Eigen::Vector3d(q[0], q[1], 0.0)).norm(),
              1e-15);
    EXPECT_LE(max_abs_diff(robot->frame_rotation(q, platform), rot_z(q[2])), 1e-15);
  }
  record("max_position_error", worst_p);
  record("max_jacobian_error", worst_J);
  // Lengths and offsets of O(1) m: a few roundings of the compositions.
  EXPECT_LE(worst_p, 1e-13);
  EXPECT_LE(worst_J, 1e-13);

  // Limits on θ come through to the whole body; X, Y, Φ stay unbounded.
  json limited = body.config();
  limited["lower"] = {-1.0, -2.0, -3.0};
  limited["upper"] = {1.0, 2.0, 3.0};
  const auto bounded = make_robot(limited);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(bounded->joints()[static_cast<size_t>(i)].upper, kInf);
    EXPECT_EQ(bounded->joints()[static_cast<size_t>(3 + i)].lower, -(i + 1.0));
    EXPECT_EQ(bounded->joints()[static_cast<size_t>(3 + i)].upper, i + 1.0);
  }
}

TEST(PaperMobileManipulator, KineticEnergyIsTheWholeBodyOfAssumptionE) {
  // G = m_p (e_X e_Xᵀ + e_Y e_Yᵀ) + I_p e_Φ e_Φᵀ + Σ m_i J_iᵀ J_i over link 1's end (at the
  // shoulder: fixed on the platform, but moving with it), the elbow and the end effector.
  const PaperBody body;
  const auto robot = make_robot(body.config());
  const auto metric = make_metric("kinetic_energy", *robot);
  std::mt19937 rng(4);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_configuration(*robot, rng);
    Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(6, 6);
    expected(0, 0) = expected(1, 1) = body.platform_mass;
    expected(2, 2) = body.platform_inertia;
    const double lengths[3][2] = {{0.0, 0.0}, {body.l2, 0.0}, {body.l2, body.l3}};
    for (int i = 0; i < 3; ++i) {
      const ArmPoint point = arm_point(body, lengths[i][0], lengths[i][1], q);
      expected += body.masses[i] * point.J.transpose() * point.J;
    }
    worst = std::max(worst,
                     max_abs_diff(tensor(*metric, q), expected) / expected.cwiseAbs().maxCoeff());
  }
  record("max_relative_error", worst);
  EXPECT_LE(worst, 1e-12);
}

TEST(PaperMobileManipulator, DriveBaseIsEq14AndItsNoSlipConstraint) {
  const PaperBody body;
  const auto robot = make_robot(body.config());
  const DriveBase* drive = robot->drive_base();
  ASSERT_NE(drive, nullptr);
  EXPECT_EQ(drive->x, 0);
  EXPECT_EQ(drive->y, 1);
  EXPECT_EQ(drive->phi, 2);
  std::mt19937 rng(14);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_configuration(*robot, rng);
    Eigen::VectorXd qd(6);
    for (int i = 0; i < 6; ++i) qd[i] = uniform(rng, -1.0, 1.0);
    const double c = std::cos(q[2]), s = std::sin(q[2]);
    // Eq (14) drives along (−sin Φ, cos Φ): the sideways speed is Ẋ cos Φ + Ẏ sin Φ.
    EXPECT_NEAR(drive->lateral_speed(q, qd), qd[0] * c + qd[1] * s, 1e-15);
    EXPECT_NEAR(drive->forward_speed(q, qd), -qd[0] * s + qd[1] * c, 1e-15);
    Eigen::VectorXd a(6);
    drive->constraint_row(q, a);
    Eigen::VectorXd a_expected = Eigen::VectorXd::Zero(6);
    a_expected[0] = c;
    a_expected[1] = s;
    EXPECT_LE(max_abs_diff(a, a_expected), 1e-15);
    // B: five orthonormal columns in the null space of a, which has dimension 5 (a ≠ 0), so
    // they span it.
    Eigen::MatrixXd B(6, 5);
    drive->allowed_velocities(q, B);
    EXPECT_LE(max_abs_diff(B.transpose() * B, Eigen::MatrixXd::Identity(5, 5)), 1e-15);
    EXPECT_LE((a_expected.transpose() * B).cwiseAbs().maxCoeff(), 1e-15);
    // Eq (14) again: forward speed (r/2)(ω_r + ω_l) and Φ̇ = (r/b)(ω_r − ω_l).
    const double v = uniform(rng, -1.0, 1.0), w = uniform(rng, -1.0, 1.0);
    const Eigen::Vector2d wheels = drive->wheel_rates(v, w);
    EXPECT_NEAR(0.5 * body.r * (wheels[0] + wheels[1]), v, 1e-15);
    EXPECT_NEAR((body.r / body.b) * (wheels[0] - wheels[1]), w, 1e-14);
  }
}

// ---------------------------------------------------------------------------------------------
// mobile

TEST(MobileRobot, PandaOnAPlatformIsThePandaMovedByThePlatform) {
  const double mass = 12.5, inertia = 1.7;
  const Eigen::Vector3d xyz(0.2, -0.1, 0.45), rpy(0.1, -0.2, 0.3);
  const json config = {
      {"model", "mobile"},
      {"base", {{"type", "differential_drive"}, {"mass", mass}, {"inertia", inertia}}},
      {"arm", {{"model", "panda"}}},
      {"mount", {{"xyz", {xyz[0], xyz[1], xyz[2]}}, {"rpy", {rpy[0], rpy[1], rpy[2]}}}}};
  const auto robot = make_robot(config);
  const auto panda = make_robot({{"model", "panda"}});
  ASSERT_EQ(robot->dof(), 10);
  ASSERT_NE(robot->multibody(), nullptr);
  EXPECT_EQ(robot->name(), "mobile_panda");
  EXPECT_EQ(robot->frames().front(), panda->frames().front());
  for (int i = 0; i < 7; ++i) {
    const JointInfo& mine = robot->joints()[static_cast<size_t>(3 + i)];
    const JointInfo& theirs = panda->joints()[static_cast<size_t>(i)];
    EXPECT_EQ(mine.name, theirs.name);
    EXPECT_EQ(mine.lower, theirs.lower) << mine.name;
    EXPECT_EQ(mine.upper, theirs.upper) << mine.name;
    EXPECT_EQ(mine.velocity_limit, theirs.velocity_limit) << mine.name;
  }
  const DriveBase* drive = robot->drive_base();
  ASSERT_NE(drive, nullptr);
  EXPECT_EQ(drive->heading_offset, 0.0);
  EXPECT_EQ(drive->wheel_radius, 0.1);
  EXPECT_EQ(drive->track, 0.5);

  // The tip: (X, Y, 0) + Rz(Φ) (mount ∘ panda tip), rotation Rz(Φ) R_mount R_panda.
  const Eigen::Matrix3d R_mount = rpy_matrix(rpy[0], rpy[1], rpy[2]);
  // The total mass: the platform and every body of the Panda model (its universe's included,
  // which the platform now carries).
  double total_mass = mass;
  for (const pinocchio::Inertia& body : panda->multibody()->model().inertias)
    total_mass += body.mass();
  const auto metric = make_metric("kinetic_energy", *robot);
  const auto panda_metric = make_metric("kinetic_energy", *panda);
  std::mt19937 rng(7);
  double worst_p = 0.0, worst_R = 0.0, worst_arm_block = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_configuration(*robot, rng);
    const Eigen::VectorXd theta = q.tail(7);
    const Eigen::Vector3d expected_p =
        Eigen::Vector3d(q[0], q[1], 0.0) +
        rot_z(q[2]) * (xyz + R_mount * panda->frame_position(theta, 0));
    const Eigen::Matrix3d expected_R = rot_z(q[2]) * R_mount * panda->frame_rotation(theta, 0);
    worst_p = std::max(worst_p, (robot->frame_position(q, 0) - expected_p).norm());
    worst_R = std::max(worst_R, max_abs_diff(robot->frame_rotation(q, 0), expected_R));

    // Linear momentum: translating the whole body moves every mass, so the XY block of G is the
    // total mass times I₂, at any heading and arm pose.
    const Eigen::MatrixXd G = tensor(*metric, q);
    EXPECT_LE(max_abs_diff(G.topLeftCorner(2, 2), total_mass * Eigen::Matrix2d::Identity()),
              1e-12 * total_mass);
    // Moving only the arm is the fixed-base arm's motion: the arm block is the Panda's M(θ).
    const Eigen::MatrixXd M = tensor(*panda_metric, theta);
    worst_arm_block = std::max(
        worst_arm_block, max_abs_diff(G.bottomRightCorner(7, 7), M) / M.cwiseAbs().maxCoeff());
  }
  record("max_position_error", worst_p);
  record("max_arm_block_error", worst_arm_block);
  EXPECT_LE(worst_p, 1e-13);
  EXPECT_LE(worst_R, 1e-13);
  EXPECT_LE(worst_arm_block, 1e-12);
}

TEST(MobileRobot, ArmBlockKeepsTheArmsArmature) {
  // The PUMA 560's motor inertias (Jm G², large) are in its mass matrix; on a platform the arm
  // block of G is the same matrix, so the armature came along.
  const auto robot = make_robot({{"model", "mobile"}, {"arm", {{"model", "puma560"}}}});
  const auto puma = make_robot({{"model", "puma560"}});
  ASSERT_EQ(robot->dof(), 9);
  ASSERT_GT(puma->multibody()->armature().maxCoeff(), 0.0);
  EXPECT_LE(max_abs_diff(robot->multibody()->armature().tail(6), puma->multibody()->armature()),
            0.0);
  const auto metric = make_metric("kinetic_energy", *robot);
  const auto puma_metric = make_metric("kinetic_energy", *puma);
  std::mt19937 rng(560);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_configuration(*robot, rng);
    const Eigen::MatrixXd M = tensor(*puma_metric, q.tail(6));
    EXPECT_LE(max_abs_diff(tensor(*metric, q).bottomRightCorner(6, 6), M),
              1e-12 * M.cwiseAbs().maxCoeff());
  }
}

TEST(MobileRobot, BarePlatformIsAUnicycleWithDiagonalKineticEnergy) {
  const double mass = 7.0, inertia = 0.3;
  const auto robot = make_robot({{"model", "mobile"},
                                 {"base",
                                  {{"mass", mass},
                                   {"inertia", inertia},
                                   {"wheel_radius", 0.2},
                                   {"track", 0.8},
                                   {"heading_offset", -0.4}}}});
  ASSERT_EQ(robot->dof(), 3);
  EXPECT_EQ(robot->name(), "mobile");
  EXPECT_EQ(robot->frames().front(), "platform");
  for (const JointInfo& j : robot->joints()) {
    EXPECT_EQ(j.lower, -kInf) << j.name;
    EXPECT_EQ(j.upper, kInf) << j.name;
  }
  const DriveBase* drive = robot->drive_base();
  ASSERT_NE(drive, nullptr);
  EXPECT_EQ(drive->wheel_radius, 0.2);
  EXPECT_EQ(drive->track, 0.8);
  EXPECT_EQ(drive->heading_offset, -0.4);

  const auto metric = make_metric("kinetic_energy", *robot);
  const Eigen::Matrix3d expected = Eigen::Vector3d(mass, mass, inertia).asDiagonal();
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_configuration(*robot, rng);
    EXPECT_LE(max_abs_diff(tensor(*metric, q), expected), 1e-15);
    EXPECT_LE((robot->frame_position(q, 0) - Eigen::Vector3d(q[0], q[1], 0.0)).norm(), 1e-15);
    EXPECT_LE(max_abs_diff(robot->frame_rotation(q, 0), rot_z(q[2])), 1e-15);
  }
}

TEST(MobileRobot, ConfigErrorsNameTheirField) {
  const json ok_arm = {{"model", "paper_arm"}};
  // The arm must be a multibody robot: the closed-form paper_mobile_3r is not.
  EXPECT_EQ(error_path({{"model", "mobile"}, {"arm", {{"model", "paper_mobile_3r"}}}}),
            "robot.arm");
  // An error inside the arm's own config names the arm's field.
  EXPECT_EQ(error_path({{"model", "mobile"}, {"arm", {{"model", "chain"}, {"n", 0}}}}),
            "robot.arm.n");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"arm", {{"model", "paper_arm"}, {"colour", 1}}}}),
            "robot.arm.colour");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"base", {{"mass", 0.0}}}}), "robot.base.mass");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"base", {{"mass", -1.0}}}}), "robot.base.mass");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"base", {{"inertia", 0.0}}}}), "robot.base.inertia");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"base", {{"track", -0.5}}}}), "robot.base.track");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"base", {{"wheel_radius", 0.0}}}}),
            "robot.base.wheel_radius");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"base", {{"type", "omnidirectional"}}}}),
            "robot.base.type");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"base", {{"radius", 0.1}}}}), "robot.base.radius");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"arm", ok_arm}, {"colour", "red"}}), "robot.colour");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"arm", ok_arm}, {"mount", {{"z", 1.0}}}}),
            "robot.mount.z");
  EXPECT_EQ(error_path({{"model", "mobile"}, {"arm", ok_arm}, {"mount", {{"xyz", {1.0, 2.0}}}}}),
            "robot.mount.xyz");
  // A mount places an arm.
  EXPECT_EQ(error_path({{"model", "mobile"}, {"mount", {{"xyz", {0.0, 0.0, 1.0}}}}}),
            "robot.mount");
  // An arm joint named like a platform joint.
  EXPECT_EQ(error_path({{"model", "mobile"},
                        {"arm", {{"model", "dh"}, {"links", {{{"name", "base_yaw"}}}}}}}),
            "robot.arm");

  const json paper = PaperBody().config();
  const auto with = [&paper](const std::string& key, const json& value) {
    json node = paper;
    node[key] = value;
    return node;
  };
  EXPECT_EQ(error_path(with("l2", 0.0)), "robot.l2");
  EXPECT_EQ(error_path(with("l3", -1.0)), "robot.l3");
  EXPECT_EQ(error_path(with("platform_mass", 0.0)), "robot.platform_mass");
  EXPECT_EQ(error_path(with("platform_inertia", -2.0)), "robot.platform_inertia");
  EXPECT_EQ(error_path(with("masses", {1.0, 0.0, 1.0})), "robot.masses");
  EXPECT_EQ(error_path(with("masses", {1.0, 1.0})), "robot.masses");
  EXPECT_EQ(error_path(with("r", 0.0)), "robot.r");
  EXPECT_EQ(error_path(with("b", -1.0)), "robot.b");
  EXPECT_EQ(error_path(with("upper", {1.0, 1.0, 1.0})), "robot.lower");  // lower is missing
  json crossed = with("lower", {0.0, 0.0, 0.0});
  crossed["upper"] = {1.0, 0.0, 1.0};
  EXPECT_EQ(error_path(crossed), "robot.upper");
  // The platform pose is a coordinate of the whole body, not a parameter.
  EXPECT_EQ(error_path(with("x", 1.0)), "robot.x");
}

}  // namespace
}  // namespace geo
