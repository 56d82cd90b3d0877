// solve_ik round trips: targets from the forward kinematics of random configurations, solved
// from seeds near and far, and checked on a fresh forward kinematics; failures and arguments.

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>
#include <pinocchio/multibody/data.hpp>

#include "multibody_support.h"
#include "robots/inverse_kinematics.h"
#include "robots/multibody_build.h"

namespace geo::multibody {
namespace {

using testing::frame_id;
using testing::report;

constexpr double kPi = std::numbers::pi;

const std::string kPanda = testing::robot_data_path("panda_description/urdf/panda.urdf");
const std::string kUr5 = testing::robot_data_path("ur_description/urdf/ur5_robot.urdf");

struct RoundTrips {
  int solved = 0, attempts = 0, max_iterations = 0;
  double worst_position = 0.0, worst_rotation = 0.0;
};

/// Solves for the pose (or position) of `frame` at `targets` random configurations (5 cm or
/// 0.05 rad inside the limits) from one seed each, checking every converged result on an
/// independent forward kinematics and every failure's report.
///   near:  the configuration with each joint moved by up to ±0.1 rad (clamped to the limits);
///   far:   a uniform random configuration within the limits, unrelated to the target.
RoundTrips round_trips(const pinocchio::Model& model, pinocchio::FrameIndex frame, bool pose,
                       bool near, int targets, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> perturbation(-0.1, 0.1);
  pinocchio::Data data(model);
  RoundTrips result;
  for (int t = 0; t < targets; ++t) {
    const Eigen::VectorXd q_true = testing::random_configuration(model, rng, 0.05);
    const pinocchio::SE3 oMtarget = testing::frame_pose(model, q_true, frame);
    IkTarget target{oMtarget.translation(), std::nullopt};
    if (pose) target.rotation = oMtarget.rotation();
    Eigen::VectorXd q_seed = q_true;
    if (near) {
      for (Eigen::Index i = 0; i < q_seed.size(); ++i) q_seed[i] += perturbation(rng);
    } else {
      q_seed = testing::random_configuration(model, rng);
    }
    ++result.attempts;
    const IkOutcome outcome = solve_ik(model, data, frame, target, q_seed);
    if (!outcome.ok) {
      EXPECT_GT(outcome.residual, 1e-12);
      EXPECT_TRUE(outcome.message.starts_with("IK did not converge: residual ")) << outcome.message;
      if (near) {
        ADD_FAILURE() << outcome.message << "\n target q " << q_true.transpose() << "\n seed "
                      << q_seed.transpose();
      }
      continue;
    }
    ++result.solved;
    result.max_iterations = std::max(result.max_iterations, outcome.iterations);
    EXPECT_TRUE(outcome.message.empty());
    EXPECT_LE(outcome.residual, 1e-12);
    EXPECT_TRUE((outcome.q.array() >= model.lowerPositionLimit.array()).all() &&
                (outcome.q.array() <= model.upperPositionLimit.array()).all());
    const pinocchio::SE3 oMf = testing::frame_pose(model, outcome.q, frame);
    result.worst_position =
        std::max(result.worst_position, (oMf.translation() - target.position).norm());
    if (pose) {
      result.worst_rotation = std::max(result.worst_rotation,
                                       testing::rotation_angle(oMf.rotation(), *target.rotation));
    }
  }
  return result;
}

/// Near seeds must all converge; far ones, at least `far_floor` of them (local IK from an
/// unrelated seed may end in a local minimum held by the joint limits: the floors are the rates
/// measured for these random draws less a margin, regression guards rather than guarantees).
void expect_round_trips(const std::string& robot, const pinocchio::Model& model,
                        pinocchio::FrameIndex frame, bool pose, double far_floor, unsigned seed) {
  for (const bool near : {true, false}) {
    const RoundTrips r = round_trips(model, frame, pose, near, 50, seed);
    const std::string what = robot + (near ? " IK, near seeds: " : " IK, far seeds: ");
    report(what + "fraction solved", static_cast<double>(r.solved) / r.attempts);
    report(what + "max iterations", r.max_iterations);
    report(what + "max |p − p*| m on fresh FK", r.worst_position);
    if (pose) report(what + "max |log3(Rᵀ R*)| rad on fresh FK", r.worst_rotation);
    if (near) {
      EXPECT_EQ(r.solved, r.attempts);
    } else {
      EXPECT_GE(r.solved, far_floor * r.attempts);
    }
    // The tolerance the solver met on its own evaluation, met again on a fresh one (the same
    // arithmetic: no slack needed).
    EXPECT_LE(r.worst_position, 1e-12);
    EXPECT_LE(r.worst_rotation, 1e-12);
  }
}

TEST(SolveIk, PandaPositionRedundant) {
  const UrdfChain panda = load_urdf_chain(kPanda, "", "panda_hand_tcp");
  expect_round_trips("Panda (position)", panda.model, panda.tip, /*pose=*/false, 0.8, 23);
}

TEST(SolveIk, PandaPose) {
  const UrdfChain panda = load_urdf_chain(kPanda, "", "panda_hand_tcp");
  expect_round_trips("Panda (pose)", panda.model, panda.tip, /*pose=*/true, 0.3, 24);
}

TEST(SolveIk, Puma560Pose) {
  const pinocchio::Model puma = build_dh_model(testing::puma560_table());
  expect_round_trips("PUMA 560 (pose)", puma, frame_id(puma, "tool"), /*pose=*/true, 0.2, 29);
}

TEST(SolveIk, Ur5Pose) {
  const UrdfChain ur5 = load_urdf_chain(kUr5, "base_link", "tool0");
  expect_round_trips("UR5 (pose)", ur5.model, ur5.tip, /*pose=*/true, 0.35, 31);
}

TEST(SolveIk, PaperArmPosition) {
  const pinocchio::Model arm = build_dh_model(testing::paper_arm_table(1.0, 0.8, 0.5, 0.3));
  expect_round_trips("paper 3R arm (position)", arm, frame_id(arm, "tool"), /*pose=*/false, 0.9,
                     37);
}

TEST(SolveIk, Puma560PoseWithoutLimitsFromFarSeeds) {
  // Without joint limits no minimum is held by them: from unrelated seeds the solver finds one
  // of the PUMA's (up to 8) solutions nearly always.
  pinocchio::Model puma = build_dh_model(testing::puma560_table());
  puma.lowerPositionLimit.setConstant(-std::numeric_limits<double>::infinity());
  puma.upperPositionLimit.setConstant(std::numeric_limits<double>::infinity());
  const RoundTrips r =
      round_trips(puma, frame_id(puma, "tool"), /*pose=*/true, /*near=*/false, 50, 41);
  report("PUMA 560 without limits (pose) IK, far seeds: fraction solved",
         static_cast<double>(r.solved) / r.attempts);
  EXPECT_GE(r.solved, 0.95 * r.attempts);
  EXPECT_LE(r.worst_position, 1e-12);
  EXPECT_LE(r.worst_rotation, 1e-12);
}

TEST(SolveIk, TargetOutOfReachFailsWithTheResidual) {
  const pinocchio::Model arm = build_dh_model(testing::paper_arm_table(1.0, 1.0, 0.0, 0.0));
  pinocchio::Data data(arm);
  // The arm reaches 2 m from the shoulder: a target 3 m away is 1 m out of reach.
  const IkTarget target{Eigen::Vector3d(3.0, 0.0, 0.0), std::nullopt};
  const IkOutcome outcome =
      solve_ik(arm, data, frame_id(arm, "tool"), target, Eigen::Vector3d(0.3, 0.4, 0.5));
  EXPECT_FALSE(outcome.ok);
  EXPECT_NEAR(outcome.residual, 1.0, 1e-9);
  EXPECT_TRUE(outcome.message.starts_with("IK did not converge: residual 1.0e+00 m after "))
      << outcome.message;
  report("out-of-reach residual − 1 m", outcome.residual - 1.0);
  report("out-of-reach iterations", outcome.iterations);

  // A pose out of reach names both parts.
  const pinocchio::Model puma = build_dh_model(testing::puma560_table());
  pinocchio::Data puma_data(puma);
  const IkTarget far_pose{Eigen::Vector3d(2.0, 0.0, 0.5), Eigen::Matrix3d::Identity()};
  const IkOutcome pose_outcome =
      solve_ik(puma, puma_data, frame_id(puma, "tool"), far_pose, Eigen::VectorXd::Zero(6));
  EXPECT_FALSE(pose_outcome.ok);
  EXPECT_TRUE(pose_outcome.message.find(" m, rotation ") != std::string::npos)
      << pose_outcome.message;
}

TEST(SolveIk, StopsAtMaxIterationsWithTheResidual) {
  const UrdfChain panda = load_urdf_chain(kPanda, "", "panda_hand_tcp");
  pinocchio::Data data(panda.model);
  const IkTarget target{Eigen::Vector3d(0.4, 0.3, 0.5), std::nullopt};
  IkOptions options;
  options.max_iterations = 2;
  const IkOutcome outcome =
      solve_ik(panda.model, data, panda.tip, target, Eigen::VectorXd::Zero(7), options);
  EXPECT_FALSE(outcome.ok);
  EXPECT_EQ(outcome.iterations, 2);
  EXPECT_TRUE(outcome.message.ends_with(" m after 2 iterations")) << outcome.message;
}

TEST(SolveIk, ProjectsTheSeedOntoTheLimits) {
  // q = 0 violates the Panda's joint 4 limits [−3.0718, −0.0698]: with no iterations the result is
  // the projected seed.
  const UrdfChain panda = load_urdf_chain(kPanda, "", "panda_hand_tcp");
  pinocchio::Data data(panda.model);
  IkOptions options;
  options.max_iterations = 0;
  const IkOutcome outcome =
      solve_ik(panda.model, data, panda.tip, {Eigen::Vector3d(0.4, 0.3, 0.5), std::nullopt},
               Eigen::VectorXd::Zero(7), options);
  EXPECT_EQ(outcome.iterations, 0);
  EXPECT_EQ(outcome.q[3], panda.model.upperPositionLimit[3]);
  EXPECT_EQ(outcome.q[0], 0.0);
}

TEST(SolveIk, RejectsBadArguments) {
  const pinocchio::Model puma = build_dh_model(testing::puma560_table());
  pinocchio::Data data(puma);
  const pinocchio::FrameIndex tool = frame_id(puma, "tool");
  const IkTarget target{Eigen::Vector3d(0.5, 0.1, 0.6), std::nullopt};
  EXPECT_THROW(solve_ik(puma, data, tool, target, Eigen::VectorXd::Zero(5)), std::invalid_argument);
  EXPECT_THROW(solve_ik(puma, data, 999, target, Eigen::VectorXd::Zero(6)), std::invalid_argument);
  IkTarget bad_rotation = target;
  bad_rotation.rotation = 2.0 * Eigen::Matrix3d::Identity();
  EXPECT_THROW(solve_ik(puma, data, tool, bad_rotation, Eigen::VectorXd::Zero(6)),
               std::invalid_argument);
  // A model with a continuous joint left as Pinocchio parses it (nq = 2, nv = 1).
  const pinocchio::Model file = testing::parse_urdf(testing::test_data_path("branched_arm.urdf"));
  pinocchio::Data file_data(file);
  EXPECT_THROW(solve_ik(file, file_data, 1, target, testing::neutral_configuration(file)),
               std::invalid_argument);
}

}  // namespace
}  // namespace geo::multibody
