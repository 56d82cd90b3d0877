#include "metrics/arc_length.h"
#include "metrics/metric.h"

namespace geo {

const MetricRegistry& metric_registry() {
  static const MetricRegistry registry(
      "metric",
      {
          {"arc_length",
           "pullback JᵀJ of the task point's Euclidean metric (eq 18); geodesics are straight "
           "task-space lines; param singular_rcond",
           &ArcLengthMetric::from_params},
      });
  return registry;
}

}  // namespace geo
