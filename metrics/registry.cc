#include "metrics/arc_length.h"
#include "metrics/inertial.h"
#include "metrics/kinetic_energy.h"
#include "metrics/metric.h"
#include "metrics/paper_wheel.h"
#include "metrics/penalty.h"

namespace geo {

const MetricRegistry& metric_registry() {
  static const MetricRegistry registry(
      "metric",
      {
          {"arc_length",
           "pullback JᵀJ of a frame's position (eq 18); geodesics are straight task-space lines "
           "where J is square; params frame (default the tip), regularization (λ: G + λI, needed "
           "on more than 3 joints), singular_rcond",
           &ArcLengthMetric::from_params},
          {"pose",
           "pullback J_vᵀJ_v + w² J_ωᵀJ_ω of a frame's pose (multibody robots); on 6 joints its "
           "geodesics are the position line with slerp; params frame, orientation_weight (w, "
           "m/rad, default 1), regularization (needed on more than 6 joints), singular_rcond",
           &InertialMetric::pose_from_params},
          {"kinetic_energy",
           "the mass matrix: the model's inertias and armature (CRBA; spray by ABA), or the "
           "closed-form models' point masses (assumption e); geodesics are free motions; params "
           "masses (closed-form models), regularization, singular_rcond",
           &KineticEnergyMetric::from_params},
          {"paper_wheel",
           "the paper's wheel metric, eq (16) as printed: (r²/4)(1 + (r s / b)²) I, s = θr + θl, "
           "the diagonal of the exact pullback (docs/theory.md §7, finding 2); robot "
           "differential_drive",
           &PaperWheelMetric::from_params},
          {"wheel_arc_length",
           "the exact pullback JᵀJ of eq (14), whose geodesics drive the platform along a straight "
           "line; singular at θr + θl = 0; robot differential_drive; param singular_rcond",
           &wheel_arc_length_from_params},
          {"penalty",
           "a metric of a mobile base plus the sideways velocity weighted by w: G + w aᵀa "
           "(sliding made expensive, not impossible); params penalty (w > 0), metric (default "
           "kinetic_energy)",
           &PenaltyMetric::from_params},
      });
  return registry;
}

}  // namespace geo
