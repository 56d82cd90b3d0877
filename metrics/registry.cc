#include "metrics/arc_length.h"
#include "metrics/inertial.h"
#include "metrics/kinetic_energy.h"
#include "metrics/metric.h"
#include "metrics/paper_wheel.h"
#include "metrics/penalty.h"

namespace geo {

namespace {

constexpr const char* kSingularRcondMultibody =
    "(multibody robots) singular where the smallest articulated-body pivot of ABA is below this "
    "times the largest (≥ 1/κ₂(G), docs/theory.md §5)";
constexpr const char* kSingularRcondClosedForm =
    "(closed-form robots) G counts as singular below this reciprocal condition number";

}  // namespace

const MetricRegistry& metric_registry() {
  static const MetricRegistry registry(
      "metric",
      {
          {"arc_length",
           "the pullback JᵀJ of a frame's position (eq 18); where J is square its geodesics are "
           "straight task-space lines at constant speed",
           &ArcLengthMetric::from_params,
           {
               {"frame", "(multibody robots) the frame whose position is pulled back", "the tip"},
               {"regularization",
                "(multibody robots) λ ≥ 0: G + λI; required (> 0) on more than 3 joints, where "
                "JᵀJ is singular everywhere",
                "0"},
               {"singular_rcond",
                std::string(kSingularRcondMultibody) + "; " + kSingularRcondClosedForm, "1e-12"},
           }},
          {"pose",
           "the pullback G = J_vᵀJ_v + w² J_ωᵀJ_ω of a frame's pose (multibody robots); on 6 "
           "joints its geodesics are the position line with the slerp of the orientation",
           &InertialMetric::pose_from_params,
           {
               {"frame", "the frame whose pose is pulled back", "the tip"},
               {"orientation_weight", "w (> 0), in m/rad", "1"},
               {"regularization", "λ ≥ 0: G + λI; required (> 0) on more than 6 joints", "0"},
               {"singular_rcond", kSingularRcondMultibody, "1e-12"},
           }},
          {"kinetic_energy",
           "the mass matrix, whose geodesics are free motions: on multibody robots the model's "
           "M(q) by CRBA (inertias from the file or table, armature Jm·G²; spray by ABA), on the "
           "closed-form models their point masses (assumption e)",
           &KineticEnergyMetric::from_params,
           {
               {"masses",
                "(closed-form models) point masses at link 1's end, the elbow and the end "
                "effector (assumption e; link 1's end is on the waist axis and contributes "
                "nothing)",
                "[1, 1, 1]"},
               {"regularization", "(multibody robots) λ ≥ 0: M(q) + λI", "0"},
               {"singular_rcond",
                std::string(kSingularRcondMultibody) + "; " + kSingularRcondClosedForm, "1e-12"},
           }},
          {"paper_wheel",
           "the paper's wheel metric, eq (16) as printed: (r²/4)(1 + k) I with k = (r s / b)², "
           "s = θr + θl, the diagonal of the exact pullback (docs/theory.md §7, finding 2); never "
           "singular; robot `differential_drive`; no parameters",
           &PaperWheelMetric::from_params,
           {}},
          {"wheel_arc_length",
           "the exact pullback JᵀJ of eq (14), (r²/4)[[1+k, 1−k], [1−k, 1+k]], whose geodesics "
           "drive the platform along a straight line; singular at s = θr + θl = 0; robot "
           "`differential_drive`",
           &wheel_arc_length_from_params,
           {
               {"singular_rcond", kSingularRcondClosedForm, "1e-12"},
           }},
          {"penalty",
           "a metric of a mobile base plus the sideways velocity weighted by w: G + w aᵀa with "
           "a·q̇ the platform's sideways velocity (docs/theory.md eq T14): sliding made "
           "expensive, not impossible",
           &PenaltyMetric::from_params,
           {
               {"penalty", "w > 0", "required"},
               {"metric", "the base metric, a metric object of a multibody metric",
                "{\"type\": \"kinetic_energy\"}"},
           }},
      });
  return registry;
}

}  // namespace geo
