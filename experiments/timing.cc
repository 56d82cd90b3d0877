#include "experiments/timing.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace geo {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// n limits from `key`: numbers > 0, or null for none.
Eigen::VectorXd read_limits(Params& params, const std::string& key, int n) {
  const nlohmann::json& raw = params.raw(key);
  if (!raw.is_array() || static_cast<int>(raw.size()) != n) {
    std::ostringstream msg;
    msg << "expected " << n << " values (null for no limit), got "
        << (raw.is_array() ? std::to_string(raw.size()) + " values" : std::string(raw.type_name()));
    throw ConfigError(params.field(key), msg.str());
  }
  Eigen::VectorXd out(n);
  for (int j = 0; j < n; ++j) {
    const nlohmann::json& x = raw[static_cast<size_t>(j)];
    if (x.is_null()) {
      out[j] = kInf;
      continue;
    }
    if (!x.is_number() || !(x.get<double>() > 0.0) || !std::isfinite(x.get<double>())) {
      throw ConfigError(params.field(key) + "[" + std::to_string(j) + "]",
                        "expected a positive number (or null for no limit), got " + x.dump());
    }
    out[j] = x.get<double>();
  }
  return out;
}

}  // namespace

TimingSpec read_timing(Params& params, const RobotModel& robot) {
  TimingSpec spec;
  spec.enabled = true;
  const int n = robot.dof();
  if (params.has("duration")) {
    if (params.has("max_velocity") || params.has("max_acceleration")) {
      throw ConfigError(params.path(), "give either duration or limits, not both");
    }
    const double T = params.number("duration");
    if (!(T > 0.0) || !std::isfinite(T)) {
      std::ostringstream msg;
      msg << "expected a positive duration (s), got " << T;
      throw ConfigError(params.field("duration"), msg.str());
    }
    spec.duration = T;
    params.finish();
    return spec;
  }
  if (params.has("max_velocity")) {
    spec.max_velocity = read_limits(params, "max_velocity", n);
  } else {
    spec.max_velocity.resize(n);
    for (int j = 0; j < n; ++j)
      spec.max_velocity[j] = robot.joints()[static_cast<size_t>(j)].velocity_limit;
  }
  spec.max_acceleration = params.has("max_acceleration")
                              ? read_limits(params, "max_acceleration", n)
                              : Eigen::VectorXd::Constant(n, kInf);
  params.finish();
  if (!spec.max_velocity.array().isFinite().any() &&
      !spec.max_acceleration.array().isFinite().any()) {
    throw ConfigError(params.path(),
                      "no finite limit: give duration, max_velocity or max_acceleration (" +
                          std::string(robot.name()) + " has no velocity limits)");
  }
  return spec;
}

TimedPlan time_scale(const TimingSpec& spec, const RobotModel& robot, const Trajectory& plan) {
  TimedPlan out;
  const Eigen::Index n = plan.q.cols();
  if (spec.duration > 0.0) {
    out.duration = spec.duration;
    out.limiting = "duration";
  } else {
    double T = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const std::string name = robot.joints()[static_cast<size_t>(j)].name;
      const double vmax = plan.qd.col(j).cwiseAbs().maxCoeff();
      const double amax = plan.qdd.col(j).cwiseAbs().maxCoeff();
      if (std::isfinite(spec.max_velocity[j]) && vmax / spec.max_velocity[j] > T) {
        T = vmax / spec.max_velocity[j];
        out.limiting = "velocity of joint " + name;
      }
      if (std::isfinite(spec.max_acceleration[j]) &&
          std::sqrt(amax / spec.max_acceleration[j]) > T) {
        T = std::sqrt(amax / spec.max_acceleration[j]);
        out.limiting = "acceleration of joint " + name;
      }
    }
    out.duration = T;
  }
  const double T = out.duration;
  if (!(T > 0.0)) {  // a plan that does not move: no time needed
    out.duration = 0.0;
    out.limiting = "no motion";
    out.time = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(plan.t.size()));
    out.qd = out.qdd = out.qddd = Eigen::MatrixXd::Zero(plan.q.rows(), n);
    return out;
  }
  out.time =
      Eigen::Map<const Eigen::VectorXd>(plan.t.data(), static_cast<Eigen::Index>(plan.t.size())) *
      T;
  out.qd = plan.qd / T;
  out.qdd = plan.qdd / (T * T);
  out.qddd = plan.qddd / (T * T * T);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double v = spec.max_velocity.size() ? spec.max_velocity[j] : kInf;
    const double a = spec.max_acceleration.size() ? spec.max_acceleration[j] : kInf;
    if (std::isfinite(v))
      out.max_velocity_ratio =
          std::max(out.max_velocity_ratio, out.qd.col(j).cwiseAbs().maxCoeff() / v);
    if (std::isfinite(a))
      out.max_acceleration_ratio =
          std::max(out.max_acceleration_ratio, out.qdd.col(j).cwiseAbs().maxCoeff() / a);
  }
  return out;
}

}  // namespace geo
