#include "core/status.h"

#include <array>
#include <utility>

namespace geo {

namespace {

constexpr std::array<std::pair<SolveStatus, std::string_view>, 14> kNames{{
    {SolveStatus::kNotRun, "not_run"},
    {SolveStatus::kConverged, "converged"},
    {SolveStatus::kMaxIterations, "max_iterations"},
    {SolveStatus::kIntegrationFailed, "integration_failed"},
    {SolveStatus::kSingularMetric, "singular_metric"},
    {SolveStatus::kSingularJacobian, "singular_jacobian"},
    {SolveStatus::kStalled, "stalled"},
    {SolveStatus::kInvalidInput, "invalid_input"},
    {SolveStatus::kInaccurate, "inaccurate"},
    {SolveStatus::kLimitsViolated, "joint_limits_violated"},
    {SolveStatus::kMissesGoal, "misses_goal"},
    {SolveStatus::kNoGeodesic, "no_geodesic"},
    {SolveStatus::kTimeLimit, "time_limit"},
    {SolveStatus::kInfeasible, "infeasible"},
}};

}  // namespace

std::string_view ToString(SolveStatus status) {
  for (const auto& [value, name] : kNames) {
    if (value == status) return name;
  }
  return "unknown";
}

std::optional<SolveStatus> SolveStatusFromString(std::string_view name) {
  for (const auto& [value, text] : kNames) {
    if (text == name) return value;
  }
  return std::nullopt;
}

}  // namespace geo
