#include "metrics/inertial.h"

#include <sstream>
#include <stdexcept>

#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include "metrics/inertial_kernels.h"

namespace geo {

namespace {

/// The metric's workspace: the kernels' Pinocchio data.
class InertialData final : public MetricData {
 public:
  InertialData(int n, const pinocchio::Model& model) : MetricData(n), kernel(model) {}
  inertial::KernelData kernel;
};

inertial::KernelData& kernel_data(MetricData& data) {
  return static_cast<InertialData&>(data).kernel;
}

const MultibodyRobot& require_multibody(const Params& params, const RobotModel& robot,
                                        std::string_view metric) {
  const MultibodyRobot* multibody = robot.multibody();
  if (multibody == nullptr) {
    throw ConfigError(params.field("type"),
                      std::string(metric) +
                          " needs a multibody robot model (urdf, dh, chain or "
                          "a built-in); " +
                          std::string(robot.name()) + " is a closed-form model");
  }
  return *multibody;
}

/// λ >= 0 from `regularization`; refuses a metric whose G is singular everywhere without one:
/// `rank` task coordinates pulled back through more joints.
double read_regularization(Params& params, const RobotModel& robot, std::string_view metric,
                           int rank) {
  const double lambda = params.number("regularization", 0.0);
  if (!(lambda >= 0.0)) {
    std::ostringstream msg;
    msg << "expected a number >= 0 (G + λI), got " << lambda;
    throw ConfigError(params.field("regularization"), msg.str());
  }
  if (lambda == 0.0 && robot.dof() > rank) {
    std::ostringstream msg;
    msg << metric << " on " << robot.name() << " (" << robot.dof()
        << " joints) is rank-deficient everywhere: its G has rank at most " << rank
        << ", the coordinates of the frame's " << (rank == 3 ? "position" : "pose")
        << "; give \"regularization\" (λ > 0: G + λI) to plan with it";
    throw ConfigError(params.field("type"), msg.str());
  }
  return lambda;
}

std::unique_ptr<Metric> finish(std::unique_ptr<InertialMetric> metric, Params& params) {
  metric->set_singular_rcond(params.positive("singular_rcond", metric->singular_rcond()));
  return metric;
}

}  // namespace

InertialMetric::InertialMetric(const MultibodyRobot& robot, Kind kind, int frame,
                               double orientation_weight, double regularization)
    : kind_(kind),
      frame_(frame),
      orientation_weight_(orientation_weight),
      regularization_(regularization),
      n_(robot.dof()) {
  inertial::MetricModelSpec spec;
  spec.inertia = kind == Kind::kKineticEnergy ? inertial::MetricInertia::kModel
                 : kind == Kind::kArcLength   ? inertial::MetricInertia::kFramePoint
                                              : inertial::MetricInertia::kFrameBody;
  spec.frame = kind == Kind::kKineticEnergy ? 0 : robot.frame_id(frame);
  spec.orientation_weight = orientation_weight;
  spec.regularization = regularization;
  model_ =
      std::make_unique<const pinocchio::Model>(inertial::make_metric_model(robot.model(), spec));
}

InertialMetric::~InertialMetric() = default;

std::unique_ptr<Metric> InertialMetric::arc_length_from_params(Params& params,
                                                               const RobotModel& robot) {
  const MultibodyRobot& multibody = require_multibody(params, robot, "arc_length");
  const int frame = read_frame(params, robot);
  const double lambda = read_regularization(params, robot, "arc_length", 3);
  return finish(std::make_unique<InertialMetric>(multibody, Kind::kArcLength, frame, 0.0, lambda),
                params);
}

std::unique_ptr<Metric> InertialMetric::pose_from_params(Params& params, const RobotModel& robot) {
  const MultibodyRobot& multibody = require_multibody(params, robot, "pose");
  const int frame = read_frame(params, robot);
  const double w = params.positive("orientation_weight", 1.0);
  const double lambda = read_regularization(params, robot, "pose", 6);
  return finish(std::make_unique<InertialMetric>(multibody, Kind::kPose, frame, w, lambda), params);
}

std::unique_ptr<Metric> InertialMetric::kinetic_energy_from_params(Params& params,
                                                                   const RobotModel& robot) {
  const MultibodyRobot& multibody = require_multibody(params, robot, "kinetic_energy");
  const double lambda = read_regularization(params, robot, "kinetic_energy", robot.dof());
  return finish(std::make_unique<InertialMetric>(multibody, Kind::kKineticEnergy, -1, 0.0, lambda),
                params);
}

std::string_view InertialMetric::name() const {
  switch (kind_) {
    case Kind::kArcLength:
      return "arc_length";
    case Kind::kPose:
      return "pose";
    case Kind::kKineticEnergy:
      return "kinetic_energy";
  }
  return "";
}

std::unique_ptr<MetricData> InertialMetric::make_data() const {
  return std::make_unique<InertialData>(n_, *model_);
}

bool InertialMetric::straight_line_geodesics() const {
  return kind_ == Kind::kArcLength && regularization_ == 0.0 && n_ == 3;
}

bool InertialMetric::pose_line_geodesics() const {
  return kind_ == Kind::kPose && regularization_ == 0.0 && n_ == 6;
}

void InertialMetric::compute_tensor(VecIn q, MatOut G, MetricData& data) const {
  inertial::tensor(*model_, kernel_data(data), q, G);
}

void InertialMetric::compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                                MetricData& data) const {
  inertial::tensor_derivatives(*model_, kernel_data(data), q, G, dG);
}

bool InertialMetric::compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const {
  return inertial::spray(*model_, kernel_data(data), q, v, a, singular_rcond());
}

bool InertialMetric::compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                                                  MatOut da, MetricData& data) const {
  return inertial::spray_tangent(*model_, kernel_data(data), q, v, dq, dv, a, da, singular_rcond());
}

bool InertialMetric::compute_forced_acceleration(VecIn q, VecIn v, VecIn tau, VecOut a,
                                                 MetricData& data) const {
  return inertial::forced(*model_, kernel_data(data), q, v, tau, a, singular_rcond());
}

bool InertialMetric::compute_forced_acceleration_tangent(VecIn q, VecIn v, VecIn tau, MatIn dq,
                                                         MatIn dv, MatIn dtau, VecOut a, MatOut da,
                                                         MetricData& data) const {
  return inertial::forced_tangent(*model_, kernel_data(data), q, v, tau, dq, dv, dtau, a, da,
                                  singular_rcond());
}

bool InertialMetric::compute_solve(VecIn q, VecIn b, VecOut x, MetricData& data) const {
  return inertial::solve(*model_, kernel_data(data), q, b, x, singular_rcond());
}

void InertialMetric::compute_energy_gradient(VecIn q, VecIn v, VecOut g, MetricData& data) const {
  inertial::energy_gradient(*model_, kernel_data(data), q, v, g);
}

}  // namespace geo
