// Robots, oracles and Pinocchio algorithm wrappers shared by the multibody tests
// (test_multibody_build.cc, test_urdf_chain.cc, test_inverse_kinematics.cc).
//
// The definitions are in multibody_support.cc, which is compiled as part of exactly one test,
// test_multibody_build.cc (it #includes it), because tests/CMakeLists.txt globs only
// tests/test_*.cc into geo_tests. Not header-only on purpose: the wrappers keep Pinocchio's
// algorithm headers (frames, Jacobians, CRBA, RNEA, ABA, the URDF parser), slow to compile, in
// one translation unit instead of one per test file.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <pinocchio/multibody/model.hpp>

#include "robots/multibody_build.h"

namespace geo::multibody::testing {

/// Corke's PUMA 560 (Robotics Toolbox, standard DH, d1 includes the pedestal), with its link
/// masses, centres of mass, inertias, motor inertias Jm, gear ratios G and joint limits.
DhTable puma560_table();
/// Corke's Franka Panda (modified DH), with the flange tool transl(0, 0, 0.103)·rotz(−π/4).
DhTable panda_table();
/// The paper's 3R arm as modified DH: (a_{i−1}, α_{i−1}, d_i) = (0, 0, 0), (0, π/2, 0), (l2, 0, 0),
/// base translation (−d, 0, h), tool transl(l3, 0, 0); point masses m1 at the shoulder (frame {1}'s
/// origin, on both joint axes 1 and 2), m_elbow at link 2's end (l2, 0, 0) in {2} and m_ee at
/// link 3's end (l3, 0, 0) in {3}, the tool point.
DhTable paper_arm_table(double l2, double l3, double d, double h, double m_elbow = 1.0,
                        double m_ee = 1.0);

/// <example-robot-data>/robots/<relative>, and tests/data/<name> (found next to this file).
std::string robot_data_path(const std::string& relative);
std::string test_data_path(const std::string& name);

/// Textbook oracle of a DH table: the world poses base·A_1⋯A_i of the DH frames {0}, …, {n},
/// then base·A_1⋯A_n·tool, from the 4×4 matrices of the DH formulas (independent of
/// build_dh_model's SE3 compositions).
std::vector<Eigen::Matrix4d> dh_frame_poses(const DhTable& table, const Eigen::VectorXd& q);

// Pinocchio parser and algorithms, each on a fresh Data.
/// pinocchio::urdf::buildModel of the whole file, and its neutral configuration.
pinocchio::Model parse_urdf(const std::string& path);
Eigen::VectorXd neutral_configuration(const pinocchio::Model& model);
pinocchio::SE3 frame_pose(const pinocchio::Model& model, const Eigen::VectorXd& q,
                          pinocchio::FrameIndex frame);
/// 6 × nv frame Jacobian (linear rows first) in LOCAL_WORLD_ALIGNED axes.
Eigen::MatrixXd frame_jacobian(const pinocchio::Model& model, const Eigen::VectorXd& q,
                               pinocchio::FrameIndex frame);
/// The joint-space mass matrix from crba, symmetrised (armature included).
Eigen::MatrixXd mass_matrix(const pinocchio::Model& model, const Eigen::VectorXd& q);
/// Inverse (rnea) and forward (aba) dynamics.
Eigen::VectorXd inverse_dynamics(const pinocchio::Model& model, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& v, const Eigen::VectorXd& a);
Eigen::VectorXd forward_dynamics(const pinocchio::Model& model, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& v, const Eigen::VectorXd& tau);
/// |log3(Rᵀ R_ref)|: the angle between two orientations.
double rotation_angle(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_ref);

/// A uniform random configuration inside the limits, `margin` (rad or m) away from finite ones;
/// [−π, π] where a joint is unbounded. The model must have nq == nv.
Eigen::VectorXd random_configuration(const pinocchio::Model& model, std::mt19937& rng,
                                     double margin = 0.0);

/// The frame named `name`; fails the calling test when there is none.
pinocchio::FrameIndex frame_id(const pinocchio::Model& model, const std::string& name);

/// Prints "[ measured ] what: value" so the test log records the errors the tests bound.
void report(const std::string& what, double value);

/// Whether x printed to 4 decimals reads `printed`, as the toolbox's check values are.
inline bool rounds_to(double x, double printed) {
  return std::round(x * 1e4) == std::round(printed * 1e4);
}

}  // namespace geo::multibody::testing
