#include "metrics/arc_length.h"
#include "metrics/kinetic_energy.h"
#include "metrics/metric.h"
#include "metrics/paper_wheel.h"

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
          {"paper_wheel",
           "the paper's wheel metric, eq (16) as printed: (r²/4)(1 + (r s / b)²) I, s = θr + θl, "
           "the diagonal of the exact pullback (model.md Finding 2); robot differential_drive",
           &PaperWheelMetric::from_params},
          {"wheel_arc_length",
           "the exact pullback JᵀJ of eq (14), whose geodesics drive the platform along a straight "
           "line; singular at θr + θl = 0; robot differential_drive; param singular_rcond",
           &wheel_arc_length_from_params},
      });
  return registry;
}

}  // namespace geo
