// The multibody robots as the product makes them (robot_registry(), robots/*.json, the `urdf`,
// `dh` and `chain` models): the built-ins' joints and frames, Corke's Panda forward-kinematics and
// PUMA 560 mass-matrix check values through the product's metric, the paper_arm built-in against
// the closed-form paper_mobile_3r (positions, Jacobians, the arc-length and kinetic-energy metrics
// and their sprays), MultibodyRobot's frames, joints, 2π shifts and IK, a URDF tool, and the
// configuration errors, each naming its field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <pinocchio/multibody/model.hpp>

#include "core/params.h"
#include "metrics/metric.h"
#include "multibody_support.h"
#include "robots/multibody.h"
#include "robots/multibody_build.h"
#include "robots/robot_model.h"
#include "test_support.h"

namespace geo {
namespace {

using multibody::testing::rounds_to;
using nlohmann::json;
using tests::make_metric;
using tests::max_abs_diff;
using tests::random_configuration;
using tests::record;
using tests::uniform;

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// tests/data/, next to this file: the folder relative URDF names of the configs below resolve
/// against (CMake compiles with absolute source paths, so __FILE__ is absolute).
const std::string kDataDir = (std::filesystem::path(__FILE__).parent_path() / "data").string();

/// The robot of a config's `robot` object, made as `geodesic run` makes it (unknown keys are
/// errors), with relative URDF names resolved against kDataDir.
std::unique_ptr<RobotModel> make_robot(const json& node) {
  return tests::make_robot(node, kDataDir);
}

/// The multibody robot behind `robot`; throws (a test failure) for a closed-form model.
const MultibodyRobot& as_multibody(const RobotModel& robot) {
  if (robot.multibody() == nullptr) {
    throw std::logic_error(std::string(robot.name()) + " is not a multibody robot");
  }
  return *robot.multibody();
}

/// Rz(yaw) Ry(pitch) Rx(roll), the URDF convention, from the elementary matrices.
Eigen::Matrix3d rpy_matrix(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch),
               cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d Rx, Ry, Rz;
  Rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  Ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  Rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  return Rz * Ry * Rx;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

/// The frame position and rotation of `robot` at q.
struct Pose {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
};
Pose pose(const RobotModel& robot, const Eigen::VectorXd& q, int frame) {
  return {robot.frame_position(q, frame), robot.frame_rotation(q, frame)};
}

int frame_index(const RobotModel& robot, const std::string& name) {
  const int f = robot.find_frame(name);
  EXPECT_GE(f, 0) << "no frame " << name << " in " << robot.name();
  return std::max(f, 0);
}

// ---------------------------------------------------------------------------------------------
// Built-ins

TEST(BuiltinRobots, LoadThroughTheRegistryWithTheirJointsAndFrames) {
  // PUMA 560: Corke's limits ±160, ±110, ±135, ±266, ±100, ±266 degrees, no speed limits.
  const auto puma = make_robot({{"model", "puma560"}});
  ASSERT_EQ(puma->dof(), 6);
  EXPECT_EQ(puma->name(), "puma560");
  EXPECT_EQ(puma->frames().front(), "tool");
  const double limits_deg[6] = {160, 110, 135, 266, 100, 266};
  for (int i = 0; i < 6; ++i) {
    const JointInfo& j = puma->joints()[static_cast<size_t>(i)];
    EXPECT_EQ(j.name, "joint" + std::to_string(i + 1));
    EXPECT_EQ(j.type, JointType::kRevolute);
    // The file writes the radians to 16 digits: within one rounding of the degrees' value.
    EXPECT_NEAR(j.upper, limits_deg[i] * kPi / 180.0, 1e-15) << j.name;
    EXPECT_EQ(j.lower, -j.upper) << j.name;
    EXPECT_EQ(j.velocity_limit, kInf) << j.name;
  }

  const auto panda = make_robot({{"model", "panda"}});
  ASSERT_EQ(panda->dof(), 7);
  EXPECT_EQ(panda->frames().front(), "tool");
  for (int i = 0; i < 7; ++i) {
    const JointInfo& j = panda->joints()[static_cast<size_t>(i)];
    EXPECT_EQ(j.name, "panda_joint" + std::to_string(i + 1));
    EXPECT_EQ(j.type, JointType::kRevolute);
    EXPECT_TRUE(std::isfinite(j.lower) && std::isfinite(j.upper) && j.lower < j.upper) << j.name;
    EXPECT_TRUE(std::isfinite(j.velocity_limit) && j.velocity_limit > 0.0) << j.name;
  }
  // The file's joint 4 range, [−3.0718, −0.0698] rad, excludes 0.
  EXPECT_NEAR(panda->joints()[3].upper, -0.0698, 1e-12);

  const auto ur5 = make_robot({{"model", "ur5"}});
  EXPECT_EQ(ur5->dof(), 6);
  EXPECT_EQ(ur5->frames().front(), "tool0");
  EXPECT_EQ(ur5->joints().front().name, "shoulder_pan_joint");

  const auto arm = make_robot({{"model", "paper_arm"}});
  ASSERT_EQ(arm->dof(), 3);
  EXPECT_EQ(arm->frames().front(), "tool");
  EXPECT_EQ(arm->joints()[2].name, "theta3");

  // The generated chain has no cap on its joints; n defaults to 7.
  for (const int n : {7, 100}) {
    const auto chain = make_robot({{"model", "chain"}, {"n", n}});
    EXPECT_EQ(chain->dof(), n);
    EXPECT_EQ(as_multibody(*chain).model().nq, n);
    EXPECT_EQ(chain->frames().front(), "tool");
  }
  EXPECT_EQ(make_robot({{"model", "chain"}})->dof(), 7);

  // `geodesic list` prints a description of every model.
  for (const auto& entry : robot_registry().entries()) {
    EXPECT_FALSE(entry.description.empty()) << entry.name;
  }
  for (const auto* robot : {puma.get(), panda.get(), ur5.get(), arm.get()}) {
    EXPECT_NE(robot->multibody(), nullptr) << robot->name();
    EXPECT_TRUE(robot->has_orientation()) << robot->name();
    EXPECT_TRUE(robot->frame_position(robot->neutral(), 0).allFinite()) << robot->name();
  }
}

// ---------------------------------------------------------------------------------------------
// Corke's check values

/// Corke's Panda (mdl_panda), modified DH, as a `dh` robot config: (a_{k−1}, d_k, α_{k−1}) and
/// the flange tool transl(0, 0, 0.103)·rotz(−π/4).
json panda_dh_config() {
  const double rows[7][3] = {
      {0, 0.333, 0},          {0, 0, -kPi / 2},           {0, 0.316, kPi / 2},
      {0.0825, 0, kPi / 2},   {-0.0825, 0.384, -kPi / 2}, {0, 0, kPi / 2},
      {0.088, 0.107, kPi / 2}};
  json links = json::array();
  for (const auto& row : rows) links.push_back({{"a", row[0]}, {"d", row[1]}, {"alpha", row[2]}});
  return {{"model", "dh"},
          {"convention", "modified"},
          {"links", links},
          {"tool", {{"xyz", {0.0, 0.0, 0.103}}, {"rpy", {0.0, 0.0, -kPi / 4}}}}};
}

TEST(BuiltinRobots, PandaForwardKinematicsIsTheToolboxsAndTheDhTables) {
  const auto panda = make_robot({{"model", "panda"}});
  Eigen::VectorXd q(7);
  q << 1, 2, 3, 4, 5, 6, 7;
  const Eigen::Vector3d p = panda->frame_position(q, 0);
  const Eigen::Vector3d check(0.1372, 0.3246, 0.4436);  // fkine(1:7), printed to 4 decimals
  const double error = (p - check).cwiseAbs().maxCoeff();
  record("toolbox_error", error);
  EXPECT_LE(error, 5e-5) << p.transpose();
  EXPECT_TRUE(rounds_to(p.x(), check.x()) && rounds_to(p.y(), check.y()) &&
              rounds_to(p.z(), check.z()))
      << p.transpose();

  // example-robot-data's URDF is the modified-DH table: the file's constants are the table's
  // (π/2 to 17 digits), so the two agree to rounding on O(1) entries (~1e-16 per product).
  const auto dh = make_robot(panda_dh_config());
  ASSERT_EQ(dh->dof(), 7);
  std::mt19937 rng(101);
  double worst_p = 0.0, worst_R = 0.0, worst_J = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd x = random_configuration(*panda, rng);
    const Pose a = pose(*panda, x, 0), b = pose(*dh, x, 0);
    worst_p = std::max(worst_p, (a.p - b.p).cwiseAbs().maxCoeff());
    worst_R = std::max(worst_R, max_abs_diff(a.R, b.R));
    worst_J = std::max(
        worst_J, max_abs_diff(panda->frame_twist_jacobian(x, 0), dh->frame_twist_jacobian(x, 0)));
  }
  record("worst_position", worst_p);
  record("worst_rotation", worst_R);
  record("worst_twist_jacobian", worst_J);
  EXPECT_LE(worst_p, 1e-12);
  EXPECT_LE(worst_R, 1e-12);
  EXPECT_LE(worst_J, 1e-12);
}

TEST(BuiltinRobots, Puma560MassMatrixThroughTheKineticEnergyMetricIsTheToolboxs) {
  const auto puma = make_robot({{"model", "puma560"}});
  const auto metric = make_metric("kinetic_energy", *puma);
  EXPECT_EQ(metric->name(), "kinetic_energy");
  ASSERT_EQ(metric->dimension(), 6);
  const auto data = metric->make_data();
  Eigen::VectorXd qn(6);
  qn << 0, kPi / 4, kPi, 0, kPi / 4, 0;
  Eigen::MatrixXd M(6, 6);
  metric->tensor(qn, M, *data);
  // The toolbox's values, printed to 4 decimals: rows 1 and 2 and the diagonal of joints 3–6
  // (armature Jm G² included).
  Eigen::VectorXd row1(6), row2(6), diagonal(4);
  row1 << 3.6594, -0.4044, 0.1006, -0.0025, 0, 0;
  row2 << -0.4044, 4.4137, 0.3509, 0, 0.0024, 0;
  diagonal << 0.9378, 0.1925, 0.1713, 0.1941;
  const double error = std::max({(M.row(0).transpose() - row1).cwiseAbs().maxCoeff(),
                                 (M.row(1).transpose() - row2).cwiseAbs().maxCoeff(),
                                 (M.diagonal().tail(4) - diagonal).cwiseAbs().maxCoeff()});
  record("toolbox_error", error);
  // Half a unit of the 4th decimal: each entry rounds to the printed value.
  EXPECT_LE(error, 5e-5) << "\n" << M;
  EXPECT_LE(max_abs_diff(M, M.transpose()), 1e-15);
  // The armature Jm G² is the model's: joint 1's 0.0002 · 62.6111² ≈ 0.784 kg m² of M(0, 0).
  EXPECT_NEAR(as_multibody(*puma).armature()[0], 200e-6 * 62.6111 * 62.6111, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// paper_arm (DH built-in) against paper_mobile_3r (closed form, eq 17)

TEST(PaperArm, BuiltinIsTheClosedFormArmWithItsMetricsAndSprays) {
  std::mt19937 rng(102);
  double worst_p = 0.0, worst_J = 0.0, worst_G_arc = 0.0, worst_a_arc = 0.0, worst_G_ke = 0.0,
         worst_a_ke = 0.0;
  int configurations = 0;
  for (int trial = 0; trial < 20; ++trial) {
    PaperMobile3rParams p;
    p.d = uniform(rng, -1.5, 1.5);
    p.h = uniform(rng, -1.5, 1.5);
    const auto arm = make_robot({{"model", "paper_arm"}, {"base", {{"xyz", {-p.d, 0.0, p.h}}}}});
    const auto closed = make_robot({{"model", "paper_mobile_3r"}, {"d", p.d}, {"h", p.h}});
    const auto arc_arm = make_metric("arc_length", *arm);
    const auto arc_closed = make_metric("arc_length", *closed);
    const auto ke_arm = make_metric("kinetic_energy", *arm);
    const auto ke_closed = make_metric("kinetic_energy", *closed, {{"masses", {1.0, 1.0, 1.0}}});
    const auto d_arc_arm = arc_arm->make_data(), d_arc_closed = arc_closed->make_data();
    const auto d_ke_arm = ke_arm->make_data(), d_ke_closed = ke_closed->make_data();
    Eigen::MatrixXd G_a(3, 3), G_c(3, 3);
    Eigen::VectorXd a_a(3), a_c(3);
    for (int k = 0; k < 25; ++k, ++configurations) {
      // |sin θ3| > 0.1 and |l2 c2 + l3 c23| > 0.2: away from both singular sets of arc length.
      const Eigen::VectorXd q = tests::random_regular_angles(rng, p, 0.1);
      const Eigen::VectorXd v = tests::random_vector(rng);
      worst_p = std::max(
          worst_p,
          (arm->frame_position(q, 0) - closed->frame_position(q, 0)).cwiseAbs().maxCoeff());
      worst_J =
          std::max(worst_J, max_abs_diff(arm->frame_jacobian(q, 0), closed->frame_jacobian(q, 0)));

      arc_arm->tensor(q, G_a, *d_arc_arm);
      arc_closed->tensor(q, G_c, *d_arc_closed);
      worst_G_arc = std::max(worst_G_arc, max_abs_diff(G_a, G_c) / G_c.cwiseAbs().maxCoeff());
      ASSERT_TRUE(arc_arm->acceleration(q, v, a_a, *d_arc_arm));
      ASSERT_TRUE(arc_closed->acceleration(q, v, a_c, *d_arc_closed));
      worst_a_arc = std::max(worst_a_arc, (a_a - a_c).norm() / a_c.norm());

      ke_arm->tensor(q, G_a, *d_ke_arm);
      ke_closed->tensor(q, G_c, *d_ke_closed);
      worst_G_ke = std::max(worst_G_ke, max_abs_diff(G_a, G_c) / G_c.cwiseAbs().maxCoeff());
      ASSERT_TRUE(ke_arm->acceleration(q, v, a_a, *d_ke_arm));
      ASSERT_TRUE(ke_closed->acceleration(q, v, a_c, *d_ke_closed));
      worst_a_ke = std::max(worst_a_ke, (a_a - a_c).norm() / a_c.norm());
    }
  }
  record("configurations", configurations);
  record("worst_position", worst_p);
  record("worst_jacobian", worst_J);
  record("worst_G_arc_length", worst_G_arc);
  record("worst_spray_arc_length", worst_a_arc);
  record("worst_G_kinetic_energy", worst_G_ke);
  record("worst_spray_kinetic_energy", worst_a_ke);
  // Lengths 1 m and offsets below 1.5 m: the products round to ~1e-15.
  EXPECT_LE(worst_p, 1e-13);
  EXPECT_LE(worst_J, 1e-13);
  // G from CRBA against Σ JᵀJ in closed form, and the sprays ABA against the Christoffel
  // symbols: rounding amplified by cond(G) <= ~1e3 at this distance from the singular sets.
  EXPECT_LE(worst_G_arc, 1e-12);
  EXPECT_LE(worst_a_arc, 1e-12);
  EXPECT_LE(worst_G_ke, 1e-12);
  EXPECT_LE(worst_a_ke, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// MultibodyRobot

json branched_arm(const std::string& tip = "flange") {
  return {{"model", "urdf"}, {"file", "branched_arm.urdf"}, {"tip", tip}};
}

TEST(MultibodyRobot, FramesStartWithTheTipAndJointsComeFromTheModel) {
  const auto robot = make_robot(branched_arm());
  const MultibodyRobot& mb = as_multibody(*robot);
  const pinocchio::Model& model = mb.model();
  // Every frame but the universe, once, the tip first; frame_id maps each back to its name.
  ASSERT_EQ(robot->frames().size(), model.frames.size() - 1);
  EXPECT_EQ(robot->frames().front(), "flange");
  EXPECT_EQ(robot->find_frame("flange"), 0);
  std::set<std::string> names(robot->frames().begin(), robot->frames().end());
  EXPECT_EQ(names.size(), robot->frames().size());
  EXPECT_EQ(names.count("universe"), 0u);
  for (int f = 0; f < static_cast<int>(robot->frames().size()); ++f) {
    EXPECT_EQ(model.frames[mb.frame_id(f)].name, robot->frames()[static_cast<size_t>(f)]);
  }

  // The file's joints on the path to the flange: two continuous joints (one unbounded angle
  // each), a revolute and a prismatic one, with the file's limits.
  struct Expected {
    const char* name;
    JointType type;
    double lower, upper, velocity;
  };
  const Expected expected[] = {{"waist", JointType::kRevolute, -kInf, kInf, 2.0},
                               {"shoulder", JointType::kRevolute, -1.5, 1.5, 1.5},
                               {"elbow", JointType::kRevolute, -kInf, kInf, 3.0},
                               {"slide", JointType::kPrismatic, 0.0, 0.1, 0.5}};
  ASSERT_EQ(robot->dof(), 4);
  ASSERT_EQ(model.nq, 4);
  for (int i = 0; i < 4; ++i) {
    const JointInfo& j = robot->joints()[static_cast<size_t>(i)];
    const Expected& e = expected[i];
    EXPECT_EQ(j.name, e.name);
    EXPECT_EQ(j.name, model.names[static_cast<size_t>(i + 1)]);
    EXPECT_EQ(j.type, e.type) << e.name;
    EXPECT_EQ(j.lower, e.lower) << e.name;
    EXPECT_EQ(j.upper, e.upper) << e.name;
    EXPECT_EQ(j.velocity_limit, e.velocity) << e.name;
    EXPECT_EQ(j.lower, model.lowerPositionLimit[i]) << e.name;
    EXPECT_EQ(j.upper, model.upperPositionLimit[i]) << e.name;
  }
  // Panda: the file's limits, joint by joint.
  const auto panda = make_robot({{"model", "panda"}});
  const pinocchio::Model& pm = as_multibody(*panda).model();
  for (int i = 0; i < 7; ++i) {
    const JointInfo& j = panda->joints()[static_cast<size_t>(i)];
    EXPECT_EQ(j.lower, pm.lowerPositionLimit[i]);
    EXPECT_EQ(j.upper, pm.upperPositionLimit[i]);
    EXPECT_EQ(j.velocity_limit, pm.velocityLimit[i]);
  }
}

TEST(MultibodyRobot, ContinuousJointIsOneUnboundedAngle) {
  // The waist turns about the base's z axis (through the origin): turning it by θ rotates every
  // frame by Rz(θ), for any θ, 2π-periodically.
  const auto robot = make_robot(branched_arm());
  std::mt19937 rng(103);
  double worst_rotation = 0.0, worst_period = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_configuration(*robot, rng);
    const double theta = uniform(rng, -10.0, 10.0);
    Eigen::VectorXd turned = q;
    turned[0] += theta;
    const Eigen::Matrix3d Rz =
        Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::VectorXd shifted = q;
    shifted[0] += 2.0 * kPi;
    shifted[2] -= 4.0 * kPi;  // the elbow is continuous too
    for (const char* frame : {"flange", "link3", "link2"}) {
      const int f = frame_index(*robot, frame);
      const Pose a = pose(*robot, q, f), b = pose(*robot, turned, f), c = pose(*robot, shifted, f);
      worst_rotation =
          std::max({worst_rotation, (b.p - Rz * a.p).norm(), max_abs_diff(b.R, Rz * a.R)});
      worst_period = std::max({worst_period, (c.p - a.p).norm(), max_abs_diff(c.R, a.R)});
    }
  }
  record("worst_rotation", worst_rotation);
  record("worst_period", worst_period);
  // O(1) entries, angles up to ~13 rad: rounding of the angle's argument, ~1e-15.
  EXPECT_LE(worst_rotation, 1e-13);
  EXPECT_LE(worst_period, 1e-13);
  EXPECT_EQ(robot->neutral()[0], 0.0);
}

TEST(MultibodyRobot, NearestEquivalentShiftsRevoluteAnglesBy2PiWithinTheLimits) {
  const auto robot = make_robot(branched_arm());
  // waist (unbounded): 5 → 5 − 2π, nearer 0; shoulder (±1.5): 1.4 − 2π is nearer −5 but outside
  // the limits, so it stays; elbow (unbounded): 4 → 4 − 2π; slide (prismatic): never shifted.
  const Eigen::Vector4d q(5.0, 1.4, 4.0, 0.05), reference(0.0, -5.0, -2.0, 3.0);
  const Eigen::VectorXd out = robot->nearest_equivalent(q, reference);
  EXPECT_EQ(out[0], 5.0 - 2.0 * kPi);
  EXPECT_EQ(out[1], 1.4);
  EXPECT_EQ(out[2], 4.0 - 2.0 * kPi);
  EXPECT_EQ(out[3], 0.05);
  // The same pose.
  EXPECT_LE((robot->frame_position(out, 0) - robot->frame_position(q, 0)).norm(), 1e-14);

  // PUMA: joint 4 (±266°) shifts 3 → 3 − 2π towards −3; joint 1 (±160°) cannot (2.5 − 2π is
  // beyond −160°).
  const auto puma = make_robot({{"model", "puma560"}});
  Eigen::VectorXd p = Eigen::VectorXd::Zero(6), r = Eigen::VectorXd::Zero(6);
  p[0] = 2.5;
  r[0] = -2.5;
  p[3] = 3.0;
  r[3] = -3.0;
  const Eigen::VectorXd shifted = puma->nearest_equivalent(p, r);
  EXPECT_EQ(shifted[0], 2.5);
  EXPECT_EQ(shifted[3], 3.0 - 2.0 * kPi);
  EXPECT_LE(max_abs_diff(puma->frame_rotation(shifted, 0), puma->frame_rotation(p, 0)), 1e-14);
}

/// Round trips of inverse_kinematics: targets at random configurations 0.05 inside the limits,
/// seeds within ±0.1 rad of them; every result checked on a fresh forward kinematics.
struct IkTrips {
  int solved = 0, attempts = 0;
  double worst_position = 0.0, worst_rotation = 0.0;
};
IkTrips ik_round_trips(const RobotModel& robot, int frame, bool with_rotation, unsigned seed) {
  std::mt19937 rng(seed);
  IkTrips trips;
  for (int t = 0; t < 20; ++t) {
    const Eigen::VectorXd q_true = random_configuration(robot, rng, 0.05);
    IkTarget target;
    target.frame = frame;
    target.position = robot.frame_position(q_true, frame);
    if (with_rotation) target.rotation = robot.frame_rotation(q_true, frame);
    Eigen::VectorXd seed_q = q_true;
    for (Eigen::Index i = 0; i < seed_q.size(); ++i) seed_q[i] += uniform(rng, -0.1, 0.1);
    ++trips.attempts;
    const IkResult r = robot.inverse_kinematics(target, seed_q);
    EXPECT_TRUE(r.ok) << r.message;
    if (!r.ok) continue;
    ++trips.solved;
    EXPECT_TRUE(r.message.empty()) << r.message;
    EXPECT_LE(r.residual, 1e-12);
    const auto [lower, upper] = robot.joint_limits();
    if (lower.size() > 0) {
      EXPECT_TRUE((r.q.array() >= lower.array()).all() && (r.q.array() <= upper.array()).all());
    }
    trips.worst_position =
        std::max(trips.worst_position, (robot.frame_position(r.q, frame) - target.position).norm());
    if (with_rotation) {
      trips.worst_rotation = std::max(
          trips.worst_rotation,
          multibody::testing::rotation_angle(robot.frame_rotation(r.q, frame), *target.rotation));
    }
  }
  return trips;
}

TEST(MultibodyRobot, InverseKinematicsRoundTrips) {
  const auto puma = make_robot({{"model", "puma560"}});
  const auto panda = make_robot({{"model", "panda"}});
  const IkTrips puma_pose = ik_round_trips(*puma, 0, true, 104);
  const IkTrips panda_position = ik_round_trips(*panda, 0, false, 105);
  // A frame other than the tip: the index goes through frames().
  const IkTrips panda_link7 = ik_round_trips(*panda, frame_index(*panda, "panda_link7"), true, 106);
  for (const IkTrips* t : {&puma_pose, &panda_position, &panda_link7}) {
    EXPECT_EQ(t->solved, t->attempts);
    // The solver's own tolerance, met again on a fresh forward kinematics (same arithmetic).
    EXPECT_LE(t->worst_position, 1e-12);
    EXPECT_LE(t->worst_rotation, 1e-12);
  }
  record("puma_pose_position", puma_pose.worst_position);
  record("puma_pose_rotation", puma_pose.worst_rotation);
  record("panda_position", panda_position.worst_position);
  record("panda_link7_position", panda_link7.worst_position);
  record("panda_link7_rotation", panda_link7.worst_rotation);
}

TEST(MultibodyRobot, UnreachableTargetFailsWithTheResidual) {
  // paper_arm with d = h = 0 and unit links reaches 2 m from the origin (the shoulder): a target
  // 3 m away is 1 m out of reach, the distance IK ends at (the arm stretched towards it).
  const auto arm = make_robot({{"model", "paper_arm"}});
  IkTarget target;
  target.position = Eigen::Vector3d(3.0, 0.0, 0.0);
  const IkResult r = arm->inverse_kinematics(target, Eigen::Vector3d(0.3, 0.4, 0.5));
  EXPECT_FALSE(r.ok);
  record("residual_minus_1m", r.residual - 1.0);
  EXPECT_NEAR(r.residual, 1.0, 1e-9);
  EXPECT_TRUE(r.message.starts_with("IK did not converge: residual 1.0e+00 m")) << r.message;

  // A pose out of reach names both parts of the residual.
  const auto puma = make_robot({{"model", "puma560"}});
  IkTarget far_pose;
  far_pose.position = Eigen::Vector3d(2.0, 0.0, 0.5);
  far_pose.rotation = Eigen::Matrix3d::Identity();
  const IkResult p = puma->inverse_kinematics(far_pose, Eigen::VectorXd::Zero(6));
  EXPECT_FALSE(p.ok);
  EXPECT_GT(p.residual, 0.5);
  EXPECT_TRUE(p.message.starts_with("IK did not converge: residual ") &&
              p.message.find(" m, rotation ") != std::string::npos)
      << p.message;
}

// ---------------------------------------------------------------------------------------------
// The URDF tool

TEST(MultibodyRobot, UrdfToolIsFixedOnTheTip) {
  const Eigen::Vector3d xyz(0.01, -0.02, 0.03), rpy(0.4, -0.3, 1.2);
  json config = branched_arm();
  config["tool"] = {{"xyz", {xyz.x(), xyz.y(), xyz.z()}}, {"rpy", {rpy.x(), rpy.y(), rpy.z()}}};
  const auto robot = make_robot(config);
  EXPECT_EQ(robot->frames().front(), "tool");
  const int flange = frame_index(*robot, "flange");
  const Eigen::Matrix3d R_tool = rpy_matrix(rpy.x(), rpy.y(), rpy.z());
  std::mt19937 rng(107);
  double worst_pose = 0.0, worst_jacobian = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_configuration(*robot, rng);
    const Pose tip = pose(*robot, q, flange), tool = pose(*robot, q, 0);
    // oM(tool) = oM(flange) · (R_tool, xyz).
    worst_pose = std::max({worst_pose, (tool.p - (tip.p + tip.R * xyz)).norm(),
                           max_abs_diff(tool.R, tip.R * R_tool)});
    // A rigid body's velocities: v_tool = v_flange + ω × (R xyz), same ω.
    const Eigen::MatrixXd J_tip = robot->frame_twist_jacobian(q, flange);
    const Eigen::MatrixXd J_tool = robot->frame_twist_jacobian(q, 0);
    Eigen::MatrixXd expected = J_tip;
    expected.topRows(3) -= skew(tip.R * xyz) * J_tip.bottomRows(3);
    worst_jacobian = std::max(worst_jacobian, max_abs_diff(J_tool, expected));
  }
  record("worst_pose", worst_pose);
  record("worst_jacobian", worst_jacobian);
  EXPECT_LE(worst_pose, 1e-14);
  EXPECT_LE(worst_jacobian, 1e-14);

  // The Panda built-in's tip is the same construction: panda_hand · transl(0, 0, 0.103).
  const auto panda = make_robot({{"model", "panda"}});
  const int hand = frame_index(*panda, "panda_hand");
  double worst_panda = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_configuration(*panda, rng);
    const Pose h = pose(*panda, q, hand), t = pose(*panda, q, 0);
    worst_panda = std::max({worst_panda, (t.p - (h.p + h.R * Eigen::Vector3d(0, 0, 0.103))).norm(),
                            max_abs_diff(t.R, h.R)});
  }
  record("worst_panda", worst_panda);
  EXPECT_LE(worst_panda, 1e-14);
}

// ---------------------------------------------------------------------------------------------
// Configuration errors

/// The ConfigError of making the robot of `node`; a test failure when there is none.
ConfigError robot_error(const json& node) {
  try {
    make_robot(node);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError for " << node.dump();
  return ConfigError("", "");
}

/// The message of a ConfigError, without its "path: ".
std::string message(const ConfigError& e) {
  const std::string what = e.what();
  return e.path().empty() ? what : what.substr(e.path().size() + 2);
}

/// A `dh` config of three revolute links, `link` replacing row `index`'s fields.
json dh_config(size_t index, const json& link) {
  json config = {{"model", "dh"}, {"links", {json::object(), json::object(), json::object()}}};
  config["links"][index] = link;
  return config;
}

/// Checks that the error of `node` is at `path` and its message starts with `start`.
void expect_error(const json& node, const std::string& path, const std::string& start) {
  const ConfigError e = robot_error(node);
  EXPECT_EQ(e.path(), path) << e.what();
  EXPECT_TRUE(message(e).starts_with(start))
      << e.what() << "\n  expected the message to start with: " << start;
}

TEST(RobotConfig, UrdfErrorsNameTheField) {
  const std::string dir = kDataDir + "/";
  expect_error({{"model", "urdf"}, {"file", "no_such.urdf"}, {"tip", "flange"}}, "robot.file",
               "cannot open the URDF file ");
  expect_error({{"model", "urdf"}, {"tip", "flange"}}, "robot.file", "required field is missing");
  expect_error({{"model", "urdf"}, {"file", "malformed.urdf"}, {"tip", "j1"}}, "robot.file",
               "URDF file \"" + dir + "malformed.urdf\": cannot parse");
  const ConfigError tip = robot_error(branched_arm("foo"));
  EXPECT_EQ(tip.path(), "robot.tip");
  EXPECT_TRUE(message(tip).starts_with("unknown frame \"foo\"; expected one of base_link, waist, "))
      << tip.what();
  EXPECT_NE(message(tip).find("flange"), std::string::npos) << tip.what();
  json base = branched_arm();
  base["base"] = "bar";
  expect_error(base, "robot.base", "unknown link \"bar\"; expected one of base_link, link1, ");
  base["base"] = "side_link";
  expect_error(base, "robot.tip", "tip frame \"flange\" is not below base link \"side_link\"");
  expect_error(branched_arm("drone"), "robot.file",
               "joint \"side_free\" (JointModelFreeFlyer) is not a revolute");
  json tool = branched_arm();
  tool["tool"] = {{"xyz", {0, 0}}};
  expect_error(tool, "robot.tool.xyz", "expected 3 values, got 2");
  tool["tool"] = {{"xzy", {0, 0, 0}}};
  expect_error(tool, "robot.tool.xzy", "");
}

TEST(RobotConfig, DhErrorsNameTheField) {
  expect_error(dh_config(1, {{"type", "spherical"}}), "robot.links[1].type",
               "unknown value \"spherical\"; expected \"revolute\" or \"prismatic\"");
  expect_error(dh_config(0, {{"type", "prismatic"}, {"d", 0.1}}), "robot.links[0].d",
               "d is the joint variable of a prismatic link");
  expect_error(dh_config(1, {{"theta", 0.2}}), "robot.links[1].theta",
               "θ is the joint variable of a revolute link");
  expect_error(dh_config(2, {{"mass", -1.0}}), "robot.links[2].mass", "expected a number >= 0");
  // Symmetric with a positive diagonal, but eigenvalues (−0.1, 0.1, 0.3).
  expect_error(dh_config(2, {{"mass", 1.0}, {"inertia", {0.1, 0.1, 0.1, 0.2, 0.0, 0.0}}}),
               "robot.links[2].inertia", "expected a positive semi-definite inertia");
  expect_error(dh_config(0, {{"lower", 1.0}, {"upper", -1.0}}), "robot.links[0].upper",
               "expected upper >= lower");
  expect_error(dh_config(2, {{"lenght", 1.0}}), "robot.links[2].lenght", "");
  expect_error({{"model", "dh"}, {"links", json::array()}}, "robot.links",
               "expected a non-empty array of objects");
  json tip = dh_config(0, json::object());
  tip["tip"] = "foo";
  expect_error(tip, "robot.tip", "unknown frame \"foo\"; expected ");
  // A DH table's own checks (here: joint names unique) name the link's field too.
  json names = dh_config(1, {{"name", "joint1"}});
  expect_error(names, "robot.links[1].name", "duplicate \"joint1\"");
  expect_error(dh_config(0, {{"name", "link2"}}), "robot.links[0].name",
               "reserved frame name \"link2\"");
}

TEST(RobotConfig, CorkesPumaLink1IsAcceptedAndIsARotorAboutTheJointAxis) {
  // m = 0 and I = diag(0, 0.35, 0) breaks the triangle inequality of a rigid body's principal
  // moments, but is Corke's lumped rotor term: positive semi-definite, and accepted. With α = π/2
  // the link frame's y axis is the joint axis z0, so G = (0.35) at every angle.
  const auto link1 = make_robot({{"model", "dh"},
                                 {"links",
                                  {{{"d", 0.67183},
                                    {"alpha", kPi / 2},
                                    {"mass", 0.0},
                                    {"inertia", {0, 0.35, 0, 0, 0, 0}}}}}});
  const auto metric = make_metric("kinetic_energy", *link1);
  const auto data = metric->make_data();
  Eigen::MatrixXd G(1, 1);
  double worst = 0.0;
  for (const double q : {0.0, 0.7, -2.0, 3.0}) {
    metric->tensor(Eigen::VectorXd::Constant(1, q), G, *data);
    worst = std::max(worst, std::abs(G(0, 0) - 0.35));
  }
  record("worst", worst);
  EXPECT_LE(worst, 1e-15);
  EXPECT_NO_THROW(make_robot({{"model", "puma560"}}));
}

TEST(RobotConfig, ChainAndBuiltinErrorsNameTheField) {
  expect_error({{"model", "chain"}, {"n", 0}}, "robot.n",
               "expected an integer in [1, 1000], got 0");
  expect_error({{"model", "chain"}, {"n", 1001}}, "robot.n",
               "expected an integer in [1, 1000], got 1001");
  expect_error({{"model", "puma560"}, {"bogus", 1}}, "robot.bogus", "");
  // Overrides are read at the config's own path.
  expect_error({{"model", "paper_arm"}, {"base", {{"xyz", {1.0, 2.0}}}}}, "robot.base.xyz",
               "expected 3 values, got 2");
  expect_error({{"model", "panda"}, {"tip", "nowhere"}}, "robot.tip", "unknown frame \"nowhere\"");
  // An override replaces the file's value: puma560 with a tip at DH frame {3}.
  const auto puma = make_robot({{"model", "puma560"}, {"tip", "link3"}});
  EXPECT_EQ(puma->frames().front(), "link3");
}

/// The robot of `node`, and the config its reading recorded (Params' `filled`: every value read,
/// defaults included), which a result stores as the configuration used.
std::unique_ptr<RobotModel> make_recorded(const json& node, json& filled) {
  Params params(node, "robot", &filled);
  auto robot =
      robot_registry().find(params.string("model"), params.field("model")).make(params, kDataDir);
  params.finish();
  return robot;
}

TEST(RobotConfig, RecordedConfigRebuildsTheSameRobot) {
  json urdf = branched_arm();
  urdf["tool"] = {{"xyz", {0.0, 0.0, 0.05}}};
  const json configs[] = {
      urdf,
      {{"model", "chain"}, {"n", 5}},
      {{"model", "puma560"}, {"tip", "link5"}},
      {{"model", "paper_arm"}, {"base", {{"xyz", {-0.5, 0.0, 0.3}}}}},
      dh_config(1, {{"a", 0.4}, {"alpha", 1.0}, {"mass", 2.0}}),
  };
  std::mt19937 rng(108);
  for (const json& config : configs) {
    json filled;
    const auto robot = make_recorded(config, filled);
    std::unique_ptr<RobotModel> again;
    try {
      again = make_robot(filled);
    } catch (const ConfigError& e) {
      ADD_FAILURE() << config.dump() << " recorded as " << filled.dump() << ": " << e.what();
      continue;
    }
    ASSERT_EQ(again->dof(), robot->dof()) << filled.dump();
    EXPECT_EQ(again->frames(), robot->frames()) << filled.dump();
    const Eigen::VectorXd q = random_configuration(*robot, rng);
    EXPECT_EQ(again->frame_position(q, 0), robot->frame_position(q, 0))
        << config.dump() << " recorded as " << filled.dump();
  }
}

}  // namespace
}  // namespace geo
