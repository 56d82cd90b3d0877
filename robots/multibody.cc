#include "robots/multibody.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include "robots/inverse_kinematics.h"
#include "robots/multibody_build.h"

namespace geo {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// "a, b or c" of the frame names of `model` but the universe.
std::string frame_list(const pinocchio::Model& model) {
  std::vector<std::string> names;
  for (const pinocchio::Frame& f : model.frames)
    if (f.name != "universe") names.push_back(f.name);
  return join_alternatives(names);
}

/// {"xyz": [3], "rpy": [3]} (both optional, zero by default): R = Rz(yaw) Ry(pitch) Rx(roll),
/// as URDF.
pinocchio::SE3 placement(Params& params) {
  const Eigen::Vector3d xyz =
      params.has("xyz") ? Eigen::Vector3d(params.vector("xyz", 3)) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d rpy =
      params.has("rpy") ? Eigen::Vector3d(params.vector("rpy", 3)) : Eigen::Vector3d::Zero();
  params.finish();
  return pinocchio::SE3(rpy_rotation(rpy), xyz);
}

/// A number >= 0 at `key` (default `fallback`).
double non_negative(Params& params, const std::string& key, double fallback) {
  const double x = params.number(key, fallback);
  if (!(x >= 0.0)) {
    std::ostringstream msg;
    msg << "expected a number >= 0, got " << x;
    throw ConfigError(params.field(key), msg.str());
  }
  return x;
}

/// One row of a DH table (docs/theory.md §6).
multibody::DhLink dh_link(Params& link) {
  multibody::DhLink row;
  const std::string type = link.choice("type", {"revolute", "prismatic"}, "revolute");
  const bool revolute = type == "revolute";
  row.type = revolute ? multibody::DhLink::Type::kRevolute : multibody::DhLink::Type::kPrismatic;
  row.name = link.string("name", "");
  // The joint variable is θ of a revolute link and d of a prismatic one; its constant part is
  // `offset`.
  if (revolute && link.has("theta")) {
    throw ConfigError(link.field("theta"),
                      "θ is the joint variable of a revolute link; give its constant part as "
                      "offset (rad)");
  }
  if (!revolute && link.has("d")) {
    throw ConfigError(link.field("d"),
                      "d is the joint variable of a prismatic link; give its constant part as "
                      "offset (m)");
  }
  if (revolute) row.d = link.number("d", 0.0);
  if (!revolute) row.theta = link.number("theta", 0.0);
  row.a = link.number("a", 0.0);
  row.alpha = link.number("alpha", 0.0);
  row.offset = link.number("offset", 0.0);
  row.lower = link.has("lower") ? link.number("lower") : -kInf;
  row.upper = link.has("upper") ? link.number("upper") : kInf;
  if (!(row.lower <= row.upper)) {
    std::ostringstream msg;
    msg << "expected upper >= lower, got " << row.upper << " < " << row.lower;
    throw ConfigError(link.field("upper"), msg.str());
  }
  row.velocity_limit = link.has("velocity_limit") ? link.positive("velocity_limit", 1.0) : kInf;
  row.mass = non_negative(link, "mass", 0.0);
  if (link.has("com")) row.com = link.vector("com", 3);
  if (link.has("inertia")) {
    // (ixx, iyy, izz, ixy, ixz, iyz) about the centre of mass, in the link frame.
    const Eigen::VectorXd i = link.vector("inertia", 6);
    row.inertia << i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2];
    const Eigen::Vector3d eig =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(row.inertia, Eigen::EigenvaluesOnly)
            .eigenvalues();
    if (!(eig.minCoeff() >= -1e-9 * row.inertia.cwiseAbs().maxCoeff())) {
      std::ostringstream msg;
      msg << "expected a positive semi-definite inertia (ixx, iyy, izz, ixy, ixz, iyz), got "
             "eigenvalues ("
          << eig.transpose() << ")";
      throw ConfigError(link.field("inertia"), msg.str());
    }
  }
  row.motor_inertia = non_negative(link, "motor_inertia", 0.0);
  row.gear_ratio = link.number("gear_ratio", 1.0);
  link.finish();
  return row;
}

/// The folder of the built-in robot descriptions (robots/*.json): the environment variable
/// GEODESIC_ROBOTS_DIR when it is set; else the installed copy, share/geodesic/robots under the
/// prefix the build was configured with or, for a tree installed elsewhere (`cmake --install
/// --prefix P`), beside the running program (P/bin/geodesic reads P/share/geodesic/robots);
/// else the source tree's robots/. The paths are compile definitions of this file alone
/// (CMakeLists.txt).
std::filesystem::path robots_dir() {
  namespace fs = std::filesystem;
  const char* env = std::getenv("GEODESIC_ROBOTS_DIR");
  if (env != nullptr && *env != '\0') return fs::path(env);
  std::error_code ec;
  const fs::path installed(GEO_ROBOTS_INSTALL_DIR);
  if (fs::is_directory(installed, ec)) return installed;
  const fs::path program = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = program.parent_path().parent_path() / "share/geodesic/robots";
    if (fs::is_directory(beside, ec)) return beside;
  }
  return fs::path(GEO_ROBOTS_SOURCE_DIR);
}

/// `file` of a URDF robot: `package://example-robot-data/<path>` in the installed
/// example-robot-data; an absolute path; else relative to `base_dir`, then to the built-in
/// robots' folder (robots_dir()).
std::filesystem::path urdf_path(Params& params, const std::string& file,
                                const std::string& base_dir) {
  namespace fs = std::filesystem;
  const std::string package = "package://example-robot-data/";
  if (file.rfind(package, 0) == 0) {
    return fs::path(EXAMPLE_ROBOT_DATA_MODEL_DIR).parent_path() / file.substr(package.size());
  }
  if (file.rfind("package://", 0) == 0) {
    throw ConfigError(params.field("file"), "unknown package in \"" + file +
                                                "\"; expected package://example-robot-data/…");
  }
  const fs::path path(file);
  if (path.is_absolute()) return path;
  std::error_code ec;
  if (!base_dir.empty() && fs::exists(fs::path(base_dir) / path, ec))
    return fs::path(base_dir) / path;
  return robots_dir() / path;
}

}  // namespace

MultibodyRobot::MultibodyRobot(std::string name, const pinocchio::Model& model,
                               const std::string& tip)
    : name_(std::move(name)), model_(std::make_unique<const pinocchio::Model>(model)) {
  const pinocchio::Model& m = *model_;
  if (m.nq != m.nv) {
    throw std::invalid_argument("robot model " + name_ +
                                ": every joint must be one coordinate (nq " + std::to_string(m.nq) +
                                ", nv " + std::to_string(m.nv) + ")");
  }
  if (!m.existFrame(tip)) {
    throw std::invalid_argument("unknown frame \"" + tip + "\" of " + name_ + "; expected " +
                                frame_list(m));
  }
  frames_.push_back(tip);
  frame_ids_.push_back(m.getFrameId(tip));
  for (std::size_t f = 0; f < m.frames.size(); ++f) {
    if (m.frames[f].name == "universe" || m.frames[f].name == tip) continue;
    frames_.push_back(m.frames[f].name);
    frame_ids_.push_back(f);
  }
  for (pinocchio::JointIndex j = 1; j < m.joints.size(); ++j) {
    const std::string type = m.joints[j].shortname();
    if (m.joints[j].nv() != 1) {
      throw std::invalid_argument("robot model " + name_ + ": joint " + m.names[j] + " (" + type +
                                  ") is not one coordinate");
    }
    JointInfo info;
    info.name = m.names[j];
    info.type = type.find("Prismatic") != std::string::npos || type.rfind("JointModelP", 0) == 0
                    ? JointType::kPrismatic
                    : JointType::kRevolute;
    const int i = m.joints[j].idx_q();
    info.lower = m.lowerPositionLimit[i];
    info.upper = m.upperPositionLimit[i];
    info.velocity_limit = m.velocityLimit[i];
    joints_.push_back(info);
  }
}

MultibodyRobot::~MultibodyRobot() = default;

void MultibodyRobot::set_drive_base(const DriveBase& drive) {
  const int n = dof();
  const auto valid = [n](int i) { return i >= 0 && i < n; };
  if (!valid(drive.x) || !valid(drive.y) || !valid(drive.phi) || drive.x == drive.y ||
      drive.x == drive.phi || drive.y == drive.phi)
    throw std::invalid_argument("drive base: X, Y and Φ must be three distinct coordinates");
  if (!(drive.wheel_radius > 0.0) || !(drive.track > 0.0))
    throw std::invalid_argument("drive base: wheel radius and track must be positive");
  drive_ = drive;
}

Eigen::VectorXd MultibodyRobot::armature() const { return model_->armature; }

Eigen::VectorXd MultibodyRobot::frame_position(VecIn q, int frame) const {
  pinocchio::Data data(*model_);
  pinocchio::forwardKinematics(*model_, data, q);
  return pinocchio::updateFramePlacement(*model_, data, frame_id(frame)).translation();
}

Eigen::Matrix3d MultibodyRobot::frame_rotation(VecIn q, int frame) const {
  pinocchio::Data data(*model_);
  pinocchio::forwardKinematics(*model_, data, q);
  return pinocchio::updateFramePlacement(*model_, data, frame_id(frame)).rotation();
}

Eigen::MatrixXd MultibodyRobot::frame_twist_jacobian(VecIn q, int frame) const {
  pinocchio::Data data(*model_);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, model_->nv);
  pinocchio::computeFrameJacobian(*model_, data, q, frame_id(frame), pinocchio::LOCAL_WORLD_ALIGNED,
                                  J);
  return J;
}

Eigen::MatrixXd MultibodyRobot::frame_jacobian(VecIn q, int frame) const {
  return frame_twist_jacobian(q, frame).topRows(3);
}

IkResult MultibodyRobot::inverse_kinematics(const IkTarget& target, VecIn seed) const {
  if (target.position.size() != 3 || seed.size() != dof()) {
    throw std::invalid_argument("IK target of " + name_ + ": expected 3 position values and " +
                                std::to_string(dof()) + " seed values, got " +
                                std::to_string(target.position.size()) + " and " +
                                std::to_string(seed.size()));
  }
  multibody::IkTarget goal;
  goal.position = target.position.head<3>();
  goal.rotation = target.rotation;
  pinocchio::Data data(*model_);
  const multibody::IkOutcome outcome =
      multibody::solve_ik(*model_, data, frame_id(target.frame), goal, seed);
  IkResult out;
  out.ok = outcome.ok;
  out.q = outcome.q;
  out.residual = outcome.residual;
  out.message = outcome.message;
  return out;
}

std::unique_ptr<RobotModel> MultibodyRobot::urdf_from_params(Params& params,
                                                             const std::string& base_dir) {
  const std::string file = params.string("file");
  const std::string tip = params.string("tip");
  const std::string base = params.string("base", "");
  const std::filesystem::path path = urdf_path(params, file, base_dir);
  const std::string name = params.string("name", path.stem().string());
  std::optional<pinocchio::SE3> tool;
  if (params.has("tool")) {
    Params tool_params = params.object("tool");
    tool = placement(tool_params);
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw ConfigError(params.field("file"), "cannot open the URDF file " + path.string());
  }
  multibody::UrdfChain chain;
  try {
    chain = multibody::load_urdf_chain(path.string(), base, tip);
  } catch (const std::invalid_argument& e) {
    // Name the field the problem is with: the tip frame, the base link or the file itself.
    const std::string what = e.what();
    const bool about_tip = what.find("frame \"" + tip + "\"") != std::string::npos;
    const bool about_base = !base.empty() && what.find("\"" + base + "\"") != std::string::npos;
    throw ConfigError(params.field(about_tip ? "tip" : about_base ? "base" : "file"), what);
  }
  if (!tool) {
    return std::make_unique<MultibodyRobot>(name, chain.model, chain.model.frames[chain.tip].name);
  }
  // A fixed tool on the tip: the frame "tool", the tip's placement composed with `tool`.
  if (chain.model.existFrame("tool")) {
    throw ConfigError(params.field("tool"), "the URDF has a frame \"tool\" already");
  }
  const pinocchio::Frame& tip_frame = chain.model.frames[chain.tip];
  chain.model.addFrame(pinocchio::Frame("tool", tip_frame.parentJoint, chain.tip,
                                        tip_frame.placement * *tool, pinocchio::OP_FRAME),
                       false);
  return std::make_unique<MultibodyRobot>(name, chain.model, "tool");
}

std::unique_ptr<RobotModel> MultibodyRobot::dh_from_params(Params& params,
                                                           const std::string& /*base_dir*/) {
  multibody::DhTable table;
  table.convention = params.choice("convention", {"standard", "modified"}, "standard") == "standard"
                         ? multibody::DhConvention::kStandard
                         : multibody::DhConvention::kModified;
  constexpr size_t kMaxLinks = 1000;
  std::vector<Params> links = params.objects("links", kMaxLinks);
  std::set<std::string> names;
  for (size_t i = 0; i < links.size(); ++i) {
    table.links.push_back(dh_link(links[i]));
    // Joint names become frame names: unique, and not those of the DH frames.
    const std::string joint =
        table.links.back().name.empty() ? "joint" + std::to_string(i + 1) : table.links.back().name;
    const bool reserved = joint == "universe" || joint == "tool" ||
                          (joint.rfind("link", 0) == 0 && joint.size() > 4 &&
                           joint.find_first_not_of("0123456789", 4) == std::string::npos);
    if (reserved || !names.insert(joint).second) {
      throw ConfigError(links[i].field("name"),
                        (reserved ? "reserved frame name \"" : "duplicate \"") + joint +
                            "\"; the DH model names its frames universe, link<i> and tool");
    }
  }
  if (params.has("base")) {
    Params base = params.object("base");
    table.base = placement(base);
  }
  if (params.has("tool")) {
    Params tool = params.object("tool");
    table.tool = placement(tool);
  }
  const std::string tip = params.string("tip", "tool");
  const std::string name = params.string("name", "dh");
  if (const std::string error = multibody::dh_table_error(table); !error.empty()) {
    throw ConfigError(params.path(), error);
  }
  const pinocchio::Model model = multibody::build_dh_model(table);
  if (!model.existFrame(tip)) {
    throw ConfigError(params.field("tip"),
                      "unknown frame \"" + tip + "\"; expected " + frame_list(model));
  }
  return std::make_unique<MultibodyRobot>(name, model, tip);
}

std::unique_ptr<RobotModel> MultibodyRobot::chain_from_params(Params& params,
                                                              const std::string& /*base_dir*/) {
  const int n = params.integer("n", 7, 1, 1000);
  return std::make_unique<MultibodyRobot>("chain" + std::to_string(n),
                                          multibody::build_chain_model(n), "tool");
}

std::unique_ptr<RobotModel> MultibodyRobot::builtin_from_params(const std::string& name,
                                                                Params& params,
                                                                const std::string& base_dir) {
  const std::filesystem::path file = robots_dir() / (name + ".json");
  std::ifstream in(file);
  if (!in) throw ConfigError(params.field("model"), "cannot open " + file.string());
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json merged = parse_config(text.str(), file.string());
  const std::string model = merged.value("model", "");
  merged.erase("model");
  merged.erase("description");
  for (const std::string& key : params.keys()) {
    if (key != "model") merged[key] = params.raw(key);
  }
  if (!merged.contains("name")) merged["name"] = name;
  Params inner = params.reread(merged);
  std::unique_ptr<RobotModel> robot;
  if (model == "dh") {
    robot = dh_from_params(inner, base_dir);
  } else if (model == "urdf") {
    // A relative `file` the config overrides is the config's, else robots/' (urdf_path).
    robot = urdf_from_params(inner, base_dir);
  } else {
    throw ConfigError(params.field("model"), file.string() + ": expected model dh or urdf");
  }
  inner.finish();
  return robot;
}

}  // namespace geo
