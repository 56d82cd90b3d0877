#include "robots/robot_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "robots/closed_form.h"

namespace geo {

std::string_view ToString(JointType type) {
  return type == JointType::kRevolute ? "revolute" : "prismatic";
}

int RobotModel::find_frame(std::string_view name) const {
  const std::vector<std::string>& names = frames();
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

Eigen::Matrix3d RobotModel::frame_rotation(VecIn, int) const {
  throw std::logic_error("robot model " + std::string(name()) + " has no frame orientations");
}

Eigen::MatrixXd RobotModel::frame_twist_jacobian(VecIn, int) const {
  throw std::logic_error("robot model " + std::string(name()) + " has no frame orientations");
}

Eigen::VectorXd RobotModel::neutral() const {
  const std::vector<JointInfo>& js = joints();
  Eigen::VectorXd q(dof());
  for (int i = 0; i < dof(); ++i) {
    const JointInfo& j = js[static_cast<size_t>(i)];
    if (j.lower <= 0.0 && 0.0 <= j.upper) {
      q[i] = 0.0;
    } else if (std::isfinite(j.lower) && std::isfinite(j.upper)) {
      q[i] = 0.5 * (j.lower + j.upper);
    } else {
      q[i] = std::isfinite(j.lower) ? j.lower : j.upper;
    }
  }
  return q;
}

Eigen::VectorXd RobotModel::nearest_equivalent(VecIn q, VecIn reference) const {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const std::vector<JointInfo>& js = joints();
  Eigen::VectorXd out = q;
  for (int i = 0; i < dof(); ++i) {
    const JointInfo& j = js[static_cast<size_t>(i)];
    if (j.type != JointType::kRevolute) continue;
    const double shifted = q[i] - kTwoPi * std::round((q[i] - reference[i]) / kTwoPi);
    if (j.lower <= shifted && shifted <= j.upper) out[i] = shifted;
  }
  return out;
}

std::pair<Eigen::VectorXd, Eigen::VectorXd> RobotModel::joint_limits() const {
  const std::vector<JointInfo>& js = joints();
  const bool bounded = std::any_of(js.begin(), js.end(), [](const JointInfo& j) {
    return std::isfinite(j.lower) || std::isfinite(j.upper);
  });
  if (!bounded) return {};
  Eigen::VectorXd lower(dof()), upper(dof());
  for (int i = 0; i < dof(); ++i) {
    lower[i] = js[static_cast<size_t>(i)].lower;
    upper[i] = js[static_cast<size_t>(i)].upper;
  }
  return {lower, upper};
}

int read_frame(Params& params, const RobotModel& robot) {
  if (!params.has("frame")) return 0;
  const std::string name = params.string("frame");
  const int frame = robot.find_frame(name);
  if (frame < 0) {
    throw ConfigError(params.field("frame"), "unknown frame \"" + name + "\" of " +
                                                 std::string(robot.name()) + "; expected " +
                                                 join_alternatives(robot.frames()));
  }
  return frame;
}

Eigen::Matrix3d rpy_rotation(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

namespace closed_form {

Eigen::VectorXd ClosedFormRobot::frame_position(VecIn q, int /*frame*/) const {
  TaskJet jet;
  task_map().evaluate(q, jet);
  return jet.p;
}

Eigen::MatrixXd ClosedFormRobot::frame_jacobian(VecIn q, int /*frame*/) const {
  TaskJet jet;
  task_map().evaluate(q, jet);
  return jet.J;
}

}  // namespace closed_form

}  // namespace geo
