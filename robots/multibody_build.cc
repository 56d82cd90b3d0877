#include "robots/multibody_build.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/parsers/urdf.hpp>

namespace geo::multibody {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Relative tolerance of the inertia symmetry and semi-definiteness checks, and absolute one of
/// the rotation checks: far above rounding, far below a typo.
constexpr double kValidityTolerance = 1e-9;

std::string to_text(double x) {
  std::ostringstream out;
  out.precision(6);
  out << x;
  return out.str();
}

std::string link_field(std::size_t i, const char* field) {
  return "links[" + std::to_string(i) + "]." + field;
}

// The elementary transforms of the DH formulas.
pinocchio::SE3 rot_x(double angle) {
  return pinocchio::SE3(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                        Eigen::Vector3d::Zero());
}
pinocchio::SE3 rot_z(double angle) {
  return pinocchio::SE3(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                        Eigen::Vector3d::Zero());
}
pinocchio::SE3 trans_x(double distance) {
  return pinocchio::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(distance, 0.0, 0.0));
}
pinocchio::SE3 trans_z(double distance) {
  return pinocchio::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, distance));
}

std::string joint_name(const DhLink& link, std::size_t i) {
  return link.name.empty() ? "joint" + std::to_string(i + 1) : link.name;
}

/// Empty, or what is wrong with a pose: "rotation not orthonormal with determinant +1" etc.
std::string pose_error(const pinocchio::SE3& M) {
  const Eigen::Matrix3d& R = M.rotation();
  if (!R.allFinite() || !M.translation().allFinite()) return "not finite";
  const double orthogonality =
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > kValidityTolerance || R.determinant() < 0.0) {
    return "rotation not orthonormal with determinant +1 (|RᵀR − I| = " + to_text(orthogonality) +
           ")";
  }
  return {};
}

/// Empty, or what is wrong with a rotational inertia.
std::string inertia_error(const Eigen::Matrix3d& I) {
  if (!I.allFinite()) return "not finite";
  const double tolerance = kValidityTolerance * I.cwiseAbs().maxCoeff();
  const double asymmetry = (I - I.transpose()).cwiseAbs().maxCoeff();
  if (asymmetry > tolerance) return "not symmetric (|I − Iᵀ| = " + to_text(asymmetry) + ")";
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly)
                              .eigenvalues()
                              .minCoeff();
  if (smallest < -tolerance) {
    return "not positive semi-definite (smallest eigenvalue " + to_text(smallest) + ")";
  }
  return {};
}

std::string link_error(const DhLink& link, std::size_t i) {
  const std::pair<const char*, double> finite_fields[] = {{"d", link.d},
                                                          {"a", link.a},
                                                          {"alpha", link.alpha},
                                                          {"theta", link.theta},
                                                          {"offset", link.offset},
                                                          {"mass", link.mass},
                                                          {"motor_inertia", link.motor_inertia},
                                                          {"gear_ratio", link.gear_ratio}};
  for (const auto& [field, value] : finite_fields) {
    if (!std::isfinite(value)) {
      return link_field(i, field) + ": not finite (" + to_text(value) + ")";
    }
  }
  if (std::isnan(link.lower) || link.lower == kInf) {
    return link_field(i, "lower") + ": must be a number below +inf (" + to_text(link.lower) + ")";
  }
  if (std::isnan(link.upper) || link.upper == -kInf) {
    return link_field(i, "upper") + ": must be a number above -inf (" + to_text(link.upper) + ")";
  }
  if (link.lower > link.upper) {
    return link_field(i, "lower") + ": above upper (" + to_text(link.lower) + " > " +
           to_text(link.upper) + ")";
  }
  if (!(link.velocity_limit >= 0.0)) {
    return link_field(i, "velocity_limit") + ": must be >= 0 (" + to_text(link.velocity_limit) +
           ")";
  }
  if (link.mass < 0.0) return link_field(i, "mass") + ": negative (" + to_text(link.mass) + ")";
  if (!link.com.allFinite()) return link_field(i, "com") + ": not finite";
  if (const std::string error = inertia_error(link.inertia); !error.empty()) {
    return link_field(i, "inertia") + ": " + error;
  }
  if (link.motor_inertia < 0.0) {
    return link_field(i, "motor_inertia") + ": negative (" + to_text(link.motor_inertia) + ")";
  }
  return {};
}

/// Standard DH: B_i, the constant part of A_i = M_i(q_i) · B_i (see build_dh_model).
pinocchio::SE3 standard_link_transform(const DhLink& link) {
  const bool revolute = link.type == DhLink::Type::kRevolute;
  return rot_z(revolute ? link.offset : link.theta) * trans_z(revolute ? link.d : link.offset) *
         trans_x(link.a) * rot_x(link.alpha);
}
/// Modified DH: Rx(α_{i−1}) Tx(a_{i−1}) C_i, the constant part of A_i = (Rx Tx C_i) · M_i(q_i).
pinocchio::SE3 modified_joint_transform(const DhLink& link) {
  const bool revolute = link.type == DhLink::Type::kRevolute;
  return rot_x(link.alpha) * trans_x(link.a) * rot_z(revolute ? link.offset : link.theta) *
         trans_z(revolute ? link.d : link.offset);
}

// --- URDF chains -----------------------------------------------------------------------------

/// The first frame named `name` whose type is in `types`.
std::optional<pinocchio::FrameIndex> find_frame(const pinocchio::Model& model,
                                                const std::string& name,
                                                pinocchio::FrameType types) {
  for (pinocchio::FrameIndex f = 0; f < model.frames.size(); ++f) {
    if (model.frames[f].name == name && (model.frames[f].type & types)) return f;
  }
  return std::nullopt;
}

constexpr auto kAnyFrame =
    static_cast<pinocchio::FrameType>(pinocchio::JOINT | pinocchio::FIXED_JOINT | pinocchio::BODY |
                                      pinocchio::OP_FRAME | pinocchio::SENSOR);

/// The names of the frames of `types` but the universe, in model order, each once: "a, b, …".
std::string frame_names(const pinocchio::Model& model, pinocchio::FrameType types) {
  std::string names;
  std::unordered_set<std::string> listed;
  for (pinocchio::FrameIndex f = 1; f < model.frames.size(); ++f) {
    const pinocchio::Frame& frame = model.frames[f];
    if ((frame.type & types) && listed.insert(frame.name).second) {
      names += (names.empty() ? "" : ", ") + frame.name;
    }
  }
  return names;
}

/// The types a frame of `type` may have after buildReducedModel: a JOINT frame becomes a
/// FIXED_JOINT frame when its joint is locked.
pinocchio::FrameType reduced_types(pinocchio::FrameType type) {
  return type == pinocchio::JOINT
             ? static_cast<pinocchio::FrameType>(pinocchio::JOINT | pinocchio::FIXED_JOINT)
             : type;
}

/// The joint that takes one angle for a continuous (RevoluteUnbounded, q = (cos θ, sin θ)) joint:
/// the revolute joint about the same axis; any other joint unchanged.
pinocchio::JointModel one_angle_joint(const pinocchio::JointModel& joint) {
  if (boost::get<pinocchio::JointModelRUBX>(&joint)) return pinocchio::JointModelRX();
  if (boost::get<pinocchio::JointModelRUBY>(&joint)) return pinocchio::JointModelRY();
  if (boost::get<pinocchio::JointModelRUBZ>(&joint)) return pinocchio::JointModelRZ();
  if (const auto* unaligned = boost::get<pinocchio::JointModelRevoluteUnboundedUnaligned>(&joint)) {
    return pinocchio::JointModelRevoluteUnaligned(unaligned->axis);
  }
  return joint;
}

}  // namespace

std::string dh_table_error(const DhTable& table) {
  if (table.links.empty()) return "links: empty (a DH table needs at least one link)";
  std::unordered_set<std::string> reserved = {"universe", "tool"};
  for (std::size_t k = 0; k <= table.links.size(); ++k) reserved.insert("link" + std::to_string(k));
  std::unordered_set<std::string> names;
  for (std::size_t i = 0; i < table.links.size(); ++i) {
    const std::string name = joint_name(table.links[i], i);
    if (reserved.count(name)) {
      return link_field(i, "name") + ": \"" + name + "\" is the name of one of the model's frames";
    }
    if (!names.insert(name).second) return link_field(i, "name") + ": duplicate \"" + name + "\"";
    if (const std::string error = link_error(table.links[i], i); !error.empty()) return error;
  }
  if (const std::string error = pose_error(table.base); !error.empty()) return "base: " + error;
  if (const std::string error = pose_error(table.tool); !error.empty()) return "tool: " + error;
  return {};
}

pinocchio::Model build_dh_model(const DhTable& table) {
  if (const std::string error = dh_table_error(table); !error.empty()) {
    throw std::invalid_argument("build_dh_model: " + error);
  }
  const bool standard = table.convention == DhConvention::kStandard;
  pinocchio::Model model;
  pinocchio::FrameIndex link_frame = model.addFrame(
      pinocchio::Frame("link0", 0, 0, table.base, pinocchio::BODY), /*append_inertia=*/false);
  pinocchio::JointIndex parent = 0;
  // Standard DH: the placement of the next joint in the frame of the current one, B_{i−1}.
  pinocchio::SE3 next_joint_placement = table.base;
  pinocchio::SE3 link_placement = pinocchio::SE3::Identity();  // link i's frame {i} in joint i's
  for (std::size_t i = 0; i < table.links.size(); ++i) {
    const DhLink& link = table.links[i];
    const bool revolute = link.type == DhLink::Type::kRevolute;
    pinocchio::SE3 joint_placement;
    if (standard) {
      joint_placement = next_joint_placement;
      link_placement = standard_link_transform(link);
      next_joint_placement = link_placement;
    } else {
      joint_placement =
          (i == 0 ? table.base : pinocchio::SE3::Identity()) * modified_joint_transform(link);
      link_placement = pinocchio::SE3::Identity();
    }
    const Eigen::VectorXd one_inf = Eigen::VectorXd::Constant(1, kInf);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
    const pinocchio::JointIndex joint =
        model.addJoint(parent,
                       revolute ? pinocchio::JointModel(pinocchio::JointModelRZ())
                                : pinocchio::JointModel(pinocchio::JointModelPZ()),
                       joint_placement, joint_name(link, i), /*max_effort=*/one_inf,
                       /*max_velocity=*/Eigen::VectorXd::Constant(1, link.velocity_limit),
                       /*min_config=*/Eigen::VectorXd::Constant(1, link.lower),
                       /*max_config=*/Eigen::VectorXd::Constant(1, link.upper), /*friction=*/zero,
                       /*damping=*/zero);
    const pinocchio::FrameIndex joint_frame =
        model.addJointFrame(joint, static_cast<int>(link_frame));
    model.appendBodyToJoint(joint, pinocchio::Inertia(link.mass, link.com, link.inertia),
                            link_placement);
    link_frame = model.addFrame(pinocchio::Frame("link" + std::to_string(i + 1), joint, joint_frame,
                                                 link_placement, pinocchio::BODY),
                                /*append_inertia=*/false);
    const int v = model.idx_vs[joint];
    model.rotorInertia[v] = link.motor_inertia;
    model.rotorGearRatio[v] = link.gear_ratio;
    model.armature[v] = link.motor_inertia * link.gear_ratio * link.gear_ratio;
    parent = joint;
  }
  model.addFrame(pinocchio::Frame("tool", parent, link_frame, link_placement * table.tool,
                                  pinocchio::OP_FRAME),
                 /*append_inertia=*/false);
  return model;
}

UrdfChain load_urdf_chain(const std::string& path, const std::string& base,
                          const std::string& tip) {
  // The file's problems name the file; the others name the link, frame or joint (callers know
  // the file, and wrap the message with the field it is about).
  const std::string file = "URDF file \"" + path + "\": ";
  std::error_code filesystem_error;
  if (!std::filesystem::is_regular_file(path, filesystem_error)) {
    throw std::invalid_argument(file + "no such file");
  }
  pinocchio::Model file_model;
  try {
    pinocchio::urdf::buildModel(path, file_model);
  } catch (const std::exception& e) {
    throw std::invalid_argument(file + "cannot parse: " + e.what());
  }

  // The base link (the root link is the parser's first BODY frame) and the tip frame.
  const std::optional<pinocchio::FrameIndex> base_frame =
      base.empty() ? find_frame(file_model, file_model.frames.at(1).name, pinocchio::BODY)
                   : find_frame(file_model, base, pinocchio::BODY);
  if (!base_frame) {
    throw std::invalid_argument("unknown link \"" + base + "\"; expected one of " +
                                frame_names(file_model, pinocchio::BODY));
  }
  const std::optional<pinocchio::FrameIndex> tip_frame =
      tip.empty() ? std::nullopt : find_frame(file_model, tip, kAnyFrame);
  if (!tip_frame) {
    throw std::invalid_argument(
        (tip.empty() ? "the tip frame is required" : "unknown frame \"" + tip + "\"") +
        "; expected one of " + frame_names(file_model, kAnyFrame));
  }
  const std::string base_name = file_model.frames[*base_frame].name;
  // The tip is below the base when the joint carrying the base link supports it; the path is then
  // the joints supporting the tip below that joint.
  const pinocchio::JointIndex base_joint = file_model.frames[*base_frame].parentJoint;
  const std::vector<pinocchio::JointIndex>& support =
      file_model.supports[file_model.frames[*tip_frame].parentJoint];
  const auto base_in_support = std::find(support.begin(), support.end(), base_joint);
  if (base_in_support == support.end()) {
    throw std::invalid_argument("tip frame \"" + tip + "\" is not below base link \"" + base_name +
                                "\"");
  }
  const std::vector<pinocchio::JointIndex> kept(base_in_support + 1, support.end());
  if (kept.empty()) {
    throw std::invalid_argument("tip frame \"" + tip + "\" is rigidly fixed to base link \"" +
                                base_name + "\": no joint between them");
  }
  for (const pinocchio::JointIndex j : kept) {
    const pinocchio::JointModel joint = one_angle_joint(file_model.joints[j]);
    if (joint.nq() != 1 || joint.nv() != 1) {
      throw std::invalid_argument("joint \"" + file_model.names[j] + "\" (" +
                                  file_model.joints[j].shortname() +
                                  ") is not a revolute, continuous or prismatic joint");
    }
  }
  std::vector<pinocchio::JointIndex> locked;
  for (pinocchio::JointIndex j = 1; j < file_model.joints.size(); ++j) {
    if (std::find(kept.begin(), kept.end(), j) == kept.end()) locked.push_back(j);
  }
  const Eigen::VectorXd q_neutral = pinocchio::neutral(file_model);
  pinocchio::Model reduced;
  try {
    pinocchio::buildReducedModel(file_model, locked, q_neutral, reduced);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("cannot lock the joints off the path: ") + e.what());
  }

  // Rebuild the reduced model joint by joint with one-angle joints, in the base link's frame.
  pinocchio::Data file_data(file_model);
  pinocchio::framesForwardKinematics(file_model, file_data, q_neutral);
  const pinocchio::SE3 baseMworld = file_data.oMf[*base_frame].inverse();
  UrdfChain chain;
  pinocchio::Model& model = chain.model;
  model.name = reduced.name;
  model.gravity = baseMworld.act(reduced.gravity);
  model.inertias[0] = baseMworld.act(reduced.inertias[0]);
  for (pinocchio::JointIndex j = 1; j < reduced.joints.size(); ++j) {
    const pinocchio::JointModel& file_joint = reduced.joints[j];
    const pinocchio::JointModel joint = one_angle_joint(file_joint);
    const bool continuous = file_joint.nq() != joint.nq();
    const int q = reduced.idx_qs[j], v = reduced.idx_vs[j];
    const auto one = [](double x) { return Eigen::VectorXd::Constant(1, x); };
    const pinocchio::JointIndex parent = reduced.parents[j];
    const pinocchio::JointIndex joint_id = model.addJoint(
        parent, joint,
        parent == 0 ? baseMworld * reduced.jointPlacements[j] : reduced.jointPlacements[j],
        reduced.names[j], one(reduced.effortLimit[v]), one(reduced.velocityLimit[v]),
        one(continuous ? -kInf : reduced.lowerPositionLimit[q]),
        one(continuous ? kInf : reduced.upperPositionLimit[q]), one(reduced.friction[v]),
        one(reduced.damping[v]));
    model.appendBodyToJoint(joint_id, reduced.inertias[j]);
    model.armature[model.idx_vs[joint_id]] = reduced.armature[v];
    model.rotorInertia[model.idx_vs[joint_id]] = reduced.rotorInertia[v];
    model.rotorGearRatio[model.idx_vs[joint_id]] = reduced.rotorGearRatio[v];
  }
  for (pinocchio::FrameIndex f = 1; f < reduced.frames.size(); ++f) {
    pinocchio::Frame frame = reduced.frames[f];
    if (frame.parentJoint == 0) frame.placement = baseMworld * frame.placement;
    if (frame.parentFrame == f) {
      // buildReducedModel makes the frame of a locked joint its own parent: restore the parent it
      // had in the file model.
      const pinocchio::Frame& file_frame =
          file_model.frames[find_frame(file_model, frame.name, pinocchio::JOINT).value()];
      const pinocchio::Frame& file_parent = file_model.frames[file_frame.parentFrame];
      frame.parentFrame =
          find_frame(reduced, file_parent.name, reduced_types(file_parent.type)).value();
    }
    // The frames' inertias are already in the joints' (Model::addFrame would add them again).
    model.addFrame(frame, /*append_inertia=*/false);
  }
  chain.tip = find_frame(model, tip, reduced_types(file_model.frames[*tip_frame].type)).value();
  return chain;
}

pinocchio::Model build_chain_model(int n) {
  if (n < 1) {
    throw std::invalid_argument("build_chain_model: n = " + std::to_string(n) +
                                "; the chain needs at least one link");
  }
  const double length = 1.0 / n, mass = 1.0 / n, radius = length / 10.0;
  const double axial = mass * radius * radius / 2.0;
  const double transverse = mass * (3.0 * radius * radius + length * length) / 12.0;
  DhTable table;
  table.convention = DhConvention::kStandard;
  table.links.resize(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < table.links.size(); ++i) {
    DhLink& link = table.links[i];
    link.a = length;
    link.d = length / 10.0;
    link.alpha = (i % 2 == 0 ? 1.0 : -1.0) * std::numbers::pi / 2.0;
    link.mass = mass;
    link.com = Eigen::Vector3d(-length / 2.0, 0.0, 0.0);
    link.inertia = Eigen::Vector3d(axial, transverse, transverse).asDiagonal();
  }
  return build_dh_model(table);
}

}  // namespace geo::multibody
