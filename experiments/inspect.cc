#include "experiments/inspect.h"

#include <cmath>
#include <memory>

#include <Eigen/Eigenvalues>

#include "core/params.h"
#include "metrics/metric.h"
#include "robots/robot_model.h"

namespace geo {

namespace {

nlohmann::json rows(const Eigen::MatrixXd& m) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    out.push_back(std::move(row));
  }
  return out;
}

std::vector<double> values(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

void require_size(const Eigen::VectorXd& x, int n, const char* field) {
  if (x.size() != n) {
    throw ConfigError(field,
                      "expected " + std::to_string(n) + " values, got " + std::to_string(x.size()));
  }
  if (!x.allFinite()) throw ConfigError(field, "expected finite values");
}

}  // namespace

nlohmann::json inspect(const nlohmann::json& config, const std::string& base_dir,
                       const Eigen::VectorXd& q, const std::optional<Eigen::VectorXd>& v) {
  if (!config.is_object()) throw ConfigError("", "expected an experiment config object");
  Params top(config, "", nullptr);
  Params robot_params = top.object("robot");
  const std::unique_ptr<RobotModel> robot =
      robot_registry()
          .find(robot_params.string("model"), robot_params.field("model"))
          .make(robot_params, base_dir);
  robot_params.finish();
  Params metric_params = top.object("metric");
  const std::unique_ptr<Metric> metric =
      metric_registry()
          .find(metric_params.string("type"), metric_params.field("type"))
          .make(metric_params, *robot);
  metric_params.finish();
  const int n = robot->dof();
  require_size(q, n, "--joints");
  if (v) require_size(*v, n, "--velocity");

  const auto data = metric->make_data();
  Eigen::MatrixXd G(n, n);
  metric->tensor(q, G, *data);
  const Eigen::VectorXd eig =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(G, Eigen::EigenvaluesOnly).eigenvalues();
  const double cond = eig.minCoeff() > 0.0 ? eig.maxCoeff() / eig.minCoeff()
                                           : std::numeric_limits<double>::infinity();
  nlohmann::json out;
  out["robot"] = std::string(robot->name());
  out["metric"] = std::string(metric->name());
  out["joints"] = values(q);
  out["G"] = rows(G);
  out["eigenvalues"] = values(eig);
  out["condition_number"] = std::isfinite(cond) ? nlohmann::json(cond) : nlohmann::json(nullptr);
  nlohmann::json frame;
  const int f = std::max(metric->frame(), 0);
  frame["name"] = robot->frames()[static_cast<size_t>(f)];
  frame["position"] = values(robot->frame_position(q, f));
  if (robot->has_orientation()) frame["rotation"] = rows(robot->frame_rotation(q, f));
  out["frame"] = frame;
  if (v) {
    out["velocity"] = values(*v);
    out["speed"] = metric->speed(q, *v, *data);
    Eigen::VectorXd a(n);
    const bool regular = metric->acceleration(q, *v, a, *data);
    out["acceleration"] = regular ? nlohmann::json(values(a)) : nlohmann::json(nullptr);
    if (!regular) out["message"] = "the metric is singular at q: no acceleration";
  }
  return out;
}

}  // namespace geo
