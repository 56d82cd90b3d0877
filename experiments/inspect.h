#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace geo {

/// `geodesic inspect`: the robot and metric of an experiment config at one configuration q
/// (and velocity v): G, its eigenvalues and 2-norm condition number, the tip frame's position
/// (and rotation), and with v the speed vᵀGv and the geodesic acceleration a(q, v) (null where
/// the metric is singular). Only `robot` and `metric` of the config are read. Throws ConfigError
/// for an invalid robot or metric, and for q or v of the wrong length (field `--joints`,
/// `--velocity`).
nlohmann::json inspect(const nlohmann::json& config, const std::string& base_dir,
                       const Eigen::VectorXd& q, const std::optional<Eigen::VectorXd>& v);

}  // namespace geo
