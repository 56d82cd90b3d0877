#include "metrics/arc_length.h"
#include "metrics/kinetic_energy.h"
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
          {"kinetic_energy",
           "mass matrix Σ mᵢ JᵢᵀJᵢ of the robot's point masses (assumption e); geodesics are "
           "free motions; params masses (one per mass point, default 1), singular_rcond",
           &KineticEnergyMetric::from_params},
      });
  return registry;
}

}  // namespace geo
