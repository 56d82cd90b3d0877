// load_urdf_chain on example-robot-data's Panda and UR5 and on tests/data/branched_arm.urdf:
// kinematics and mass matrix against the file's full model, continuous joints, the base frame,
// the Panda's DH table, and the error messages.

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "multibody_support.h"
#include "robots/multibody_build.h"
#include "test_support.h"

namespace geo::multibody {
namespace {

using testing::frame_id;
using testing::report;
using tests::max_abs_diff;

const std::string kPanda = testing::robot_data_path("panda_description/urdf/panda.urdf");
const std::string kUr5 = testing::robot_data_path("ur_description/urdf/ur5_robot.urdf");
const std::string kBranched = testing::test_data_path("branched_arm.urdf");

/// The file model's configuration for chain configuration q: the chain's joints at q (a
/// continuous joint as (cos θ, sin θ)), every other joint neutral.
Eigen::VectorXd file_configuration(const pinocchio::Model& file, const pinocchio::Model& chain,
                                   const Eigen::VectorXd& q) {
  Eigen::VectorXd q_file = testing::neutral_configuration(file);
  for (pinocchio::JointIndex j = 1; j < chain.joints.size(); ++j) {
    const pinocchio::JointIndex k = file.getJointId(chain.names[j]);
    const double angle = q[chain.idx_qs[j]];
    if (file.nqs[k] == 2) {
      q_file.segment<2>(file.idx_qs[k]) << std::cos(angle), std::sin(angle);
    } else {
      q_file[file.idx_qs[k]] = angle;
    }
  }
  return q_file;
}

/// The chain's velocity indices in the file model's, joint by joint.
std::vector<Eigen::Index> file_velocity_indices(const pinocchio::Model& file,
                                                const pinocchio::Model& chain) {
  std::vector<Eigen::Index> indices;
  for (pinocchio::JointIndex j = 1; j < chain.joints.size(); ++j) {
    indices.push_back(file.idx_vs[file.getJointId(chain.names[j])]);
  }
  return indices;
}

double total_mass(const pinocchio::Model& model) {
  double mass = 0.0;
  for (const pinocchio::Inertia& Y : model.inertias) mass += Y.mass();
  return mass;
}

struct Agreement {
  double frames = 0.0;  ///< max |ΔT| over all frames of the chain
  double mass_matrix = 0.0;
};

/// Compares every frame of `chain` (expressed in its base, whose file pose at the neutral
/// configuration is oMbase) and its mass matrix with the file model at random configurations.
Agreement compare_with_file(const pinocchio::Model& file, const UrdfChain& chain,
                            const std::string& base, int samples) {
  std::mt19937 rng(17);
  const pinocchio::FrameIndex file_base = frame_id(file, base);
  const pinocchio::SE3 baseMworld =
      testing::frame_pose(file, testing::neutral_configuration(file), file_base).inverse();
  const std::vector<Eigen::Index> v = file_velocity_indices(file, chain.model);
  Agreement worst;
  for (int trial = 0; trial < samples; ++trial) {
    const Eigen::VectorXd q = testing::random_configuration(chain.model, rng);
    const Eigen::VectorXd q_file = file_configuration(file, chain.model, q);
    for (pinocchio::FrameIndex f = 1; f < chain.model.frames.size(); ++f) {
      const pinocchio::SE3 expected =
          baseMworld *
          testing::frame_pose(file, q_file, frame_id(file, chain.model.frames[f].name));
      const pinocchio::SE3 actual = testing::frame_pose(chain.model, q, f);
      worst.frames = std::max(
          worst.frames, max_abs_diff(actual.toHomogeneousMatrix(), expected.toHomogeneousMatrix()));
    }
    const Eigen::MatrixXd M_file = testing::mass_matrix(file, q_file);
    const Eigen::MatrixXd M = testing::mass_matrix(chain.model, q);
    for (Eigen::Index r = 0; r < M.rows(); ++r) {
      for (Eigen::Index c = 0; c < M.cols(); ++c) {
        worst.mass_matrix =
            std::max(worst.mass_matrix, std::abs(M(r, c) - M_file(v[static_cast<std::size_t>(r)],
                                                                  v[static_cast<std::size_t>(c)])));
      }
    }
  }
  return worst;
}

// --- Panda ---------------------------------------------------------------------------------------

TEST(UrdfChain, PandaArmKeepsTheFilesJointsLimitsAndDynamics) {
  const pinocchio::Model file = testing::parse_urdf(kPanda);
  const UrdfChain chain = load_urdf_chain(kPanda, "", "panda_hand_tcp");
  ASSERT_EQ(chain.model.nq, 7);
  ASSERT_EQ(chain.model.nv, 7);
  EXPECT_EQ(chain.model.frames[chain.tip].name, "panda_hand_tcp");
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(chain.model.names[static_cast<std::size_t>(i + 1)],
              "panda_joint" + std::to_string(i + 1));
    EXPECT_EQ(chain.model.lowerPositionLimit[i], file.lowerPositionLimit[i]);
    EXPECT_EQ(chain.model.upperPositionLimit[i], file.upperPositionLimit[i]);
    EXPECT_EQ(chain.model.velocityLimit[i], file.velocityLimit[i]);
    EXPECT_EQ(chain.model.effortLimit[i], file.effortLimit[i]);
  }
  // The fingers, locked, still weigh: their mass moved to joint 7.
  EXPECT_NEAR(total_mass(chain.model), total_mass(file), 1e-12);
  EXPECT_EQ(chain.model.frames.size(), file.frames.size());
  const Agreement agreement = compare_with_file(file, chain, "panda_link0", 20);
  report("Panda chain vs file model (fingers at 0), all frames, max |ΔT|", agreement.frames);
  report("Panda chain vs file model, M vs M_file[arm, arm], max |ΔM|", agreement.mass_matrix);
  // Same products in another grouping: rounding ~1e-16 on O(1) entries, ~1e-15 on M (<= 3 kg m²).
  EXPECT_LT(agreement.frames, 1e-13);
  EXPECT_LT(agreement.mass_matrix, 1e-12);
}

TEST(UrdfChain, PandaFileMatchesTheDhTable) {
  const UrdfChain chain = load_urdf_chain(kPanda, "", "panda_hand_tcp");
  const pinocchio::Model dh = build_dh_model(testing::panda_table());
  // DH frame {7} includes d7 = 0.107, the flange: it is panda_link8. The DH tool,
  // transl(0, 0, 0.103)·rotz(−π/4), is panda_hand (rotz(−π/4) on panda_link8) moved 0.103 m along
  // its z; panda_hand_tcp is 0.1034 m along it, 0.4 mm further.
  const pinocchio::SE3 handMtool(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.103));
  const pinocchio::SE3 toolMtcp(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.0004));
  std::mt19937 rng(19);
  double link8 = 0.0, tool = 0.0, tcp = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = testing::random_configuration(chain.model, rng);
    const auto urdf = [&](const char* name) {
      return testing::frame_pose(chain.model, q, frame_id(chain.model, name));
    };
    const pinocchio::SE3 oMtool = testing::frame_pose(dh, q, frame_id(dh, "tool"));
    link8 = std::max(
        link8, max_abs_diff(testing::frame_pose(dh, q, frame_id(dh, "link7")).toHomogeneousMatrix(),
                            urdf("panda_link8").toHomogeneousMatrix()));
    tool = std::max(tool, max_abs_diff(oMtool.toHomogeneousMatrix(),
                                       (urdf("panda_hand") * handMtool).toHomogeneousMatrix()));
    tcp = std::max(tcp, max_abs_diff((oMtool * toolMtcp).toHomogeneousMatrix(),
                                     urdf("panda_hand_tcp").toHomogeneousMatrix()));
  }
  report("Panda DH frame {7} vs URDF panda_link8, max |ΔT|", link8);
  report("Panda DH tool vs URDF panda_hand·transl(0,0,0.103), max |ΔT|", tool);
  report("Panda DH tool·transl(0,0,0.0004) vs URDF panda_hand_tcp, max |ΔT|", tcp);
  // The file's constants are the DH table's (π/2 written to 17 digits): rounding only.
  EXPECT_LT(link8, 1e-13);
  EXPECT_LT(tool, 1e-13);
  EXPECT_LT(tcp, 1e-13);
}

// --- UR5 -----------------------------------------------------------------------------------------

TEST(UrdfChain, Ur5FromBaseLinkToTool0) {
  const pinocchio::Model file = testing::parse_urdf(kUr5);
  const UrdfChain chain = load_urdf_chain(kUr5, "base_link", "tool0");
  ASSERT_EQ(chain.model.nq, 6);
  ASSERT_EQ(chain.model.nv, 6);
  EXPECT_EQ(chain.model.names[1], "shoulder_pan_joint");
  EXPECT_EQ(chain.model.names[6], "wrist_3_joint");
  EXPECT_EQ(chain.model.upperPositionLimit[2], file.upperPositionLimit[2]);
  const Agreement agreement = compare_with_file(file, chain, "base_link", 20);
  report("UR5 chain base_link→tool0 vs file model, max |ΔT|", agreement.frames);
  report("UR5 chain vs file model, max |ΔM|", agreement.mass_matrix);
  EXPECT_LT(agreement.frames, 1e-13);
  EXPECT_LT(agreement.mass_matrix, 1e-12);
  // The base link sits at the identity.
  EXPECT_TRUE(
      testing::frame_pose(chain.model, Eigen::VectorXd::Zero(6), frame_id(chain.model, "base_link"))
          .isIdentity(1e-15));
}

TEST(UrdfChain, Ur5InItsRotatedBaseFrame) {
  // "base" is base_link turned by π about z (the ROS-Industrial convention).
  const pinocchio::Model file = testing::parse_urdf(kUr5);
  const UrdfChain chain = load_urdf_chain(kUr5, "base", "ee_link");
  ASSERT_EQ(chain.model.nq, 6);
  const Agreement agreement = compare_with_file(file, chain, "base", 10);
  report("UR5 chain base→ee_link vs file model in base's frame, max |ΔT|", agreement.frames);
  EXPECT_LT(agreement.frames, 1e-13);
  EXPECT_TRUE(
      testing::frame_pose(chain.model, Eigen::VectorXd::Zero(6), frame_id(chain.model, "base"))
          .isIdentity(1e-15));
}

// --- The test arm: continuous joints, a fixed joint, branches ------------------------------------

TEST(UrdfChain, ContinuousJointsBecomeOneAngleRevoluteJoints) {
  const pinocchio::Model file = testing::parse_urdf(kBranched);
  ASSERT_EQ(file.nq,
            2 + 1 + 2 + 1 + 1 + 7);  // waist, shoulder, elbow, slide, side_joint, side_free
  const UrdfChain chain = load_urdf_chain(kBranched, "", "flange");
  const pinocchio::Model& model = chain.model;
  ASSERT_EQ(model.nq, 4);
  ASSERT_EQ(model.nv, 4);
  EXPECT_EQ(model.names,
            (std::vector<std::string>{"universe", "waist", "shoulder", "elbow", "slide"}));
  EXPECT_EQ(model.joints[1].shortname(), "JointModelRZ");
  EXPECT_EQ(model.joints[3].shortname(), "JointModelRevoluteUnaligned");
  EXPECT_EQ(model.joints[4].shortname(), "JointModelPX");
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(model.lowerPositionLimit, Eigen::Vector4d(-inf, -1.5, -inf, 0.0));
  EXPECT_EQ(model.upperPositionLimit, Eigen::Vector4d(inf, 1.5, inf, 0.1));
  EXPECT_EQ(model.velocityLimit, Eigen::Vector4d(2.0, 1.5, 3.0, 0.5));
  EXPECT_EQ(model.effortLimit, Eigen::Vector4d(10, 20, 5, 50));
  EXPECT_EQ(model.frames[chain.tip].name, "flange");
  EXPECT_NEAR(total_mass(model), total_mass(file), 1e-14);
  const Agreement agreement = compare_with_file(file, chain, "base_link", 20);
  report("branched arm chain vs file model (cos/sin of continuous joints), max |ΔT|",
         agreement.frames);
  report("branched arm chain vs file model, max |ΔM|", agreement.mass_matrix);
  EXPECT_LT(agreement.frames, 1e-13);
  EXPECT_LT(agreement.mass_matrix, 1e-13);
  // Every frame has a parent before it: a tree, without buildReducedModel's self-parents.
  for (pinocchio::FrameIndex f = 1; f < model.frames.size(); ++f) {
    EXPECT_LT(model.frames[f].parentFrame, f) << model.frames[f].name;
  }
}

TEST(UrdfChain, IsExpressedInTheBaseLinkWithGravityRotated) {
  const pinocchio::Model file = testing::parse_urdf(kBranched);
  const UrdfChain chain = load_urdf_chain(kBranched, "link2", "link4");
  ASSERT_EQ(chain.model.nq, 2);  // elbow, slide
  EXPECT_EQ(chain.model.frames[chain.tip].name, "link4");
  const Agreement agreement = compare_with_file(file, chain, "link2", 20);
  report("branched arm chain link2→link4 vs file model in link2's frame, max |ΔT|",
         agreement.frames);
  EXPECT_LT(agreement.frames, 1e-13);
  // link2 is tilted by the shoulder's rpy (0.3, 0, 0): gravity in its axes is R_xᵀ(0.3) g.
  const Eigen::Vector3d g =
      Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()) * Eigen::Vector3d(0, 0, -9.81);
  EXPECT_LT((chain.model.gravity.linear() - g).norm(), 1e-14);
  EXPECT_TRUE(chain.model.gravity.angular().isZero(0.0));
  // Locked branches and the links above the base keep their frames, now fixed to the base.
  EXPECT_EQ(chain.model.frames[frame_id(chain.model, "side_joint")].type, pinocchio::FIXED_JOINT);
  EXPECT_EQ(chain.model.frames[frame_id(chain.model, "side_joint")].parentJoint, 0u);
}

// --- Errors --------------------------------------------------------------------------------------

std::string error_of(const std::string& path, const std::string& base, const std::string& tip) {
  try {
    load_urdf_chain(path, base, tip);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

TEST(UrdfChain, ErrorsSayWhatIsWrong) {
  const auto contains = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  };
  std::string e = error_of("/nonexistent/robot.urdf", "", "tool");
  EXPECT_TRUE(contains(e, "\"/nonexistent/robot.urdf\"") && contains(e, "no such file")) << e;
  const std::string malformed = testing::test_data_path("malformed.urdf");
  e = error_of(malformed, "", "j1");
  EXPECT_TRUE(contains(e, malformed) && contains(e, "cannot parse")) << e;
  e = error_of(kPanda, "", "foo");
  EXPECT_TRUE(contains(e,
                       "unknown frame \"foo\"; expected one of panda_link0, panda_joint1, "
                       "panda_link1,"))
      << e;
  e = error_of(kPanda, "bar", "panda_hand");
  EXPECT_TRUE(contains(e, "unknown link \"bar\"; expected one of panda_link0, panda_link1,")) << e;
  e = error_of(kPanda, "", "");
  EXPECT_TRUE(contains(e, "the tip frame is required; expected one of panda_link0")) << e;
  e = error_of(kPanda, "panda_link3", "panda_link1");
  EXPECT_TRUE(contains(e, "tip frame \"panda_link1\" is not below base link \"panda_link3\"")) << e;
  e = error_of(kPanda, "panda_link3", "panda_joint3");  // the joint frame is on link 3
  EXPECT_TRUE(contains(e, "rigidly fixed to base link \"panda_link3\"")) << e;
  // A sibling branch is not below either.
  e = error_of(kPanda, "panda_leftfinger", "panda_rightfinger");
  EXPECT_TRUE(contains(e, "is not below")) << e;
  e = error_of(kPanda, "panda_link8", "panda_hand_tcp");
  EXPECT_TRUE(contains(e, "rigidly fixed to base link \"panda_link8\"")) << e;
  e = error_of(kBranched, "", "drone");
  EXPECT_TRUE(contains(e,
                       "joint \"side_free\" (JointModelFreeFlyer) is not a revolute, continuous "
                       "or prismatic joint"))
      << e;
}

}  // namespace
}  // namespace geo::multibody
