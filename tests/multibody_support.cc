// The definitions of multibody_support.h. Not compiled on its own (tests/CMakeLists.txt globs
// only tests/test_*.cc): test_multibody_build.cc #includes this file, and no other file may, or
// these non-inline functions would be defined twice.
#include "multibody_support.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <pinocchio/spatial/explog.hpp>

namespace geo::multibody::testing {
namespace {

/// crba, rnea and aba are instantiated in the Pinocchio library for Eigen::Ref<const VectorXd>
/// arguments; passing them keeps these algorithms from being compiled again here.
using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

DhLink revolute(double d, double a, double alpha) {
  DhLink link;
  link.d = d;
  link.a = a;
  link.alpha = alpha;
  return link;
}

}  // namespace

DhTable puma560_table() {
  struct Row {
    double d, a, alpha, m;
    Eigen::Vector3d r, I;
    double Jm, G, limit_deg;
  };
  const Row rows[] = {
      {0.67183, 0.0, kPi / 2, 0.0, {0, 0, 0}, {0, 0.35, 0}, 200e-6, -62.6111, 160},
      {0.0,
       0.4318,
       0.0,
       17.4,
       {-0.3638, 0.006, 0.2275},
       {0.13, 0.524, 0.539},
       200e-6,
       107.815,
       110},
      {0.15005,
       0.0203,
       -kPi / 2,
       4.8,
       {-0.0203, -0.0141, 0.070},
       {0.066, 0.086, 0.0125},
       200e-6,
       -53.7063,
       135},
      {0.4318, 0.0, kPi / 2, 0.82, {0, 0.019, 0}, {1.8e-3, 1.3e-3, 1.8e-3}, 33e-6, 76.0364, 266},
      {0.0, 0.0, -kPi / 2, 0.34, {0, 0, 0}, {0.3e-3, 0.4e-3, 0.3e-3}, 33e-6, 71.923, 100},
      {0.0, 0.0, 0.0, 0.09, {0, 0, 0.032}, {0.15e-3, 0.15e-3, 0.04e-3}, 33e-6, 76.686, 266},
  };
  DhTable table;
  table.convention = DhConvention::kStandard;
  for (const Row& row : rows) {
    DhLink link = revolute(row.d, row.a, row.alpha);
    link.mass = row.m;
    link.com = row.r;
    link.inertia = row.I.asDiagonal();
    link.motor_inertia = row.Jm;
    link.gear_ratio = row.G;
    link.lower = -row.limit_deg * kDeg;
    link.upper = row.limit_deg * kDeg;
    table.links.push_back(link);
  }
  return table;
}

DhTable panda_table() {
  // (a_{k−1}, d_k, α_{k−1}).
  const double rows[7][3] = {
      {0, 0.333, 0},          {0, 0, -kPi / 2},           {0, 0.316, kPi / 2},
      {0.0825, 0, kPi / 2},   {-0.0825, 0.384, -kPi / 2}, {0, 0, kPi / 2},
      {0.088, 0.107, kPi / 2}};
  DhTable table;
  table.convention = DhConvention::kModified;
  for (const auto& row : rows) table.links.push_back(revolute(row[1], row[0], row[2]));
  table.tool =
      pinocchio::SE3(Eigen::AngleAxisd(-kPi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                     Eigen::Vector3d(0, 0, 0.103));
  return table;
}

DhTable paper_arm_table(double l2, double l3, double d, double h, double m_elbow, double m_ee) {
  DhTable table;
  table.convention = DhConvention::kModified;
  table.links = {revolute(0, 0, 0), revolute(0, 0, kPi / 2), revolute(0, l2, 0)};
  table.links[0].mass = 1.0;  // at the shoulder, on the axes of joints 1 and 2: no contribution
  table.links[1].mass = m_elbow;
  table.links[1].com = Eigen::Vector3d(l2, 0, 0);
  table.links[2].mass = m_ee;
  table.links[2].com = Eigen::Vector3d(l3, 0, 0);
  table.base = pinocchio::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-d, 0, h));
  table.tool = pinocchio::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(l3, 0, 0));
  return table;
}

std::string robot_data_path(const std::string& relative) {
  return std::string(EXAMPLE_ROBOT_DATA_MODEL_DIR) + "/" + relative;
}

std::string test_data_path(const std::string& name) {
  // tests/data/ next to this file: CMake compiles with absolute source paths, so __FILE__ (this
  // file's path as the including test found it) is absolute.
  return (std::filesystem::path(__FILE__).parent_path() / "data" / name).string();
}

std::vector<Eigen::Matrix4d> dh_frame_poses(const DhTable& table, const Eigen::VectorXd& q) {
  std::vector<Eigen::Matrix4d> poses = {table.base.toHomogeneousMatrix()};
  for (std::size_t i = 0; i < table.links.size(); ++i) {
    const DhLink& link = table.links[i];
    const bool revolute_joint = link.type == DhLink::Type::kRevolute;
    const double theta =
        revolute_joint ? q[static_cast<Eigen::Index>(i)] + link.offset : link.theta;
    const double d = revolute_joint ? link.d : q[static_cast<Eigen::Index>(i)] + link.offset;
    const double ct = std::cos(theta), st = std::sin(theta);
    const double ca = std::cos(link.alpha), sa = std::sin(link.alpha);
    Eigen::Matrix4d A;
    if (table.convention == DhConvention::kStandard) {
      A << ct, -st * ca, st * sa, link.a * ct,  //
          st, ct * ca, -ct * sa, link.a * st,   //
          0, sa, ca, d,                         //
          0, 0, 0, 1;
    } else {
      A << ct, -st, 0, link.a,             //
          st * ca, ct * ca, -sa, -sa * d,  //
          st * sa, ct * sa, ca, ca * d,    //
          0, 0, 0, 1;
    }
    poses.push_back(poses.back() * A);
  }
  poses.push_back(poses.back() * table.tool.toHomogeneousMatrix());
  return poses;
}

pinocchio::Model parse_urdf(const std::string& path) {
  pinocchio::Model model;
  pinocchio::urdf::buildModel(path, model);
  return model;
}

Eigen::VectorXd neutral_configuration(const pinocchio::Model& model) {
  return pinocchio::neutral(model);
}

pinocchio::SE3 frame_pose(const pinocchio::Model& model, const Eigen::VectorXd& q,
                          pinocchio::FrameIndex frame) {
  pinocchio::Data data(model);
  pinocchio::framesForwardKinematics(model, data, q);
  return data.oMf[frame];
}

Eigen::MatrixXd frame_jacobian(const pinocchio::Model& model, const Eigen::VectorXd& q,
                               pinocchio::FrameIndex frame) {
  pinocchio::Data data(model);
  pinocchio::Data::Matrix6x J = pinocchio::Data::Matrix6x::Zero(6, model.nv);
  pinocchio::computeFrameJacobian(model, data, q, frame, pinocchio::LOCAL_WORLD_ALIGNED, J);
  return J;
}

Eigen::MatrixXd mass_matrix(const pinocchio::Model& model, const Eigen::VectorXd& q) {
  pinocchio::Data data(model);
  pinocchio::crba(model, data, VectorRef(q));
  // crba fills the upper triangle only.
  data.M.triangularView<Eigen::StrictlyLower>() =
      data.M.transpose().triangularView<Eigen::StrictlyLower>();
  return data.M;
}

Eigen::VectorXd inverse_dynamics(const pinocchio::Model& model, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& v, const Eigen::VectorXd& a) {
  pinocchio::Data data(model);
  return pinocchio::rnea(model, data, VectorRef(q), VectorRef(v), VectorRef(a));
}

Eigen::VectorXd forward_dynamics(const pinocchio::Model& model, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& v, const Eigen::VectorXd& tau) {
  pinocchio::Data data(model);
  return pinocchio::aba(model, data, VectorRef(q), VectorRef(v), VectorRef(tau));
}

double rotation_angle(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_ref) {
  return pinocchio::log3(Eigen::Matrix3d(R.transpose() * R_ref)).norm();
}

Eigen::VectorXd random_configuration(const pinocchio::Model& model, std::mt19937& rng,
                                     double margin) {
  Eigen::VectorXd q(model.nq);
  for (Eigen::Index i = 0; i < model.nq; ++i) {
    double lower = model.lowerPositionLimit[i], upper = model.upperPositionLimit[i];
    lower = std::isfinite(lower) ? lower + margin : -kPi;
    upper = std::isfinite(upper) ? upper - margin : kPi;
    q[i] = std::uniform_real_distribution<double>(lower, upper)(rng);
  }
  return q;
}

pinocchio::FrameIndex frame_id(const pinocchio::Model& model, const std::string& name) {
  for (pinocchio::FrameIndex f = 0; f < model.frames.size(); ++f) {
    if (model.frames[f].name == name) return f;
  }
  ADD_FAILURE() << "no frame named \"" << name << "\"";
  return 0;
}

void report(const std::string& what, double value) {
  std::printf("[ measured ] %s: %.3g\n", what.c_str(), value);
}

}  // namespace geo::multibody::testing
