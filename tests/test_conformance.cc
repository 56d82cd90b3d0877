// The conformance suite (tests/conformance.h) on every robot × metric the product ships: one
// line each. A new robot model or metric type joins here; until it does, the coverage test
// MetricConformanceCoverage fails.
//
// Singular configurations (property 9): the 3R arm's arc length is singular with the arm
// stretched or folded (θ3 ∈ {0, π}) and with the wrist on the waist axis (l2 c2 + l3 c23 = 0);
// its kinetic energy only where the elbow and the end effector are both on the waist axis
// (θ2 = π/2, θ3 ∈ {0, π}); the exact wheel metric at θr + θl = 0; the 6-joint pose metrics at
// the wrist singularity (θ5 = 0: joint axes 4 and 6 aligned) and, for the UR5, the stretched
// elbow (θ3 = 0). Regularized metrics and the mass matrices with armature or full link inertias
// are never singular and declare nothing.
#include <numbers>

#include "conformance.h"

namespace geo::conformance {
namespace {

constexpr double kPi = std::numbers::pi;

// One line per case (clang-format would wrap them).
// clang-format off
GEO_METRIC_CONFORMANCE(PaperMobile3rArcLength, .robot = R"({"model": "paper_mobile_3r"})", .metric = R"({"type": "arc_length"})", .singular = {{0.3, 0.4, 0.0}, {0.3, 0.4, kPi}, {0.3, kPi / 3, kPi / 3}, {0.3, kPi / 2, 0.0}}, .regular = paper_arm_regular(0.01));
GEO_METRIC_CONFORMANCE(PaperMobile3rKineticEnergy, .robot = R"({"model": "paper_mobile_3r"})", .metric = R"({"type": "kinetic_energy"})", .singular = {{0.3, kPi / 2, 0.0}, {0.3, kPi / 2, kPi}});
GEO_METRIC_CONFORMANCE(DifferentialDriveWheelArcLength, .robot = R"({"model": "differential_drive"})", .metric = R"({"type": "wheel_arc_length"})", .singular = {{0.3, -0.3}, {0.0, 0.0}}, .regular = wheel_regular(0.01));
GEO_METRIC_CONFORMANCE(DifferentialDrivePaperWheel, .robot = R"({"model": "differential_drive"})", .metric = R"({"type": "paper_wheel"})");
GEO_METRIC_CONFORMANCE(PaperArmArcLength, .robot = R"({"model": "paper_arm"})", .metric = R"({"type": "arc_length"})", .singular = {{0.3, 0.4, 0.0}, {0.3, 0.4, kPi}, {0.3, kPi / 3, kPi / 3}, {0.3, kPi / 2, 0.0}}, .regular = paper_arm_regular(0.01));
GEO_METRIC_CONFORMANCE(PaperArmKineticEnergy, .robot = R"({"model": "paper_arm"})", .metric = R"({"type": "kinetic_energy"})", .singular = {{0.3, kPi / 2, 0.0}, {0.3, kPi / 2, kPi}});
GEO_METRIC_CONFORMANCE(PaperArmPose, .robot = R"({"model": "paper_arm"})", .metric = R"({"type": "pose"})");
GEO_METRIC_CONFORMANCE(Puma560Pose, .robot = R"({"model": "puma560"})", .metric = R"({"type": "pose"})", .singular = {{0.1, 0.2, 0.3, 0.4, 0.0, 0.5}});
GEO_METRIC_CONFORMANCE(Puma560KineticEnergy, .robot = R"({"model": "puma560"})", .metric = R"({"type": "kinetic_energy"})");
GEO_METRIC_CONFORMANCE(Puma560ArcLength, .robot = R"({"model": "puma560"})", .metric = R"({"type": "arc_length", "regularization": 1e-3})");
GEO_METRIC_CONFORMANCE(PandaKineticEnergy, .robot = R"({"model": "panda"})", .metric = R"({"type": "kinetic_energy"})");
GEO_METRIC_CONFORMANCE(PandaArcLength, .robot = R"({"model": "panda"})", .metric = R"({"type": "arc_length", "regularization": 1e-3})");
GEO_METRIC_CONFORMANCE(PandaPose, .robot = R"({"model": "panda"})", .metric = R"({"type": "pose", "regularization": 1e-3})");
GEO_METRIC_CONFORMANCE(Ur5Pose, .robot = R"({"model": "ur5"})", .metric = R"({"type": "pose"})", .singular = {{0.1, -1.0, 1.2, 0.4, 0.0, 0.5}, {0.1, -1.0, 0.0, 0.4, 0.8, 0.5}});
GEO_METRIC_CONFORMANCE(Ur5KineticEnergy, .robot = R"({"model": "ur5"})", .metric = R"({"type": "kinetic_energy"})");
GEO_METRIC_CONFORMANCE(Chain10KineticEnergy, .robot = R"({"model": "chain", "n": 10})", .metric = R"({"type": "kinetic_energy"})");
GEO_METRIC_CONFORMANCE(Chain10ArcLength, .robot = R"({"model": "chain", "n": 10})", .metric = R"({"type": "arc_length", "regularization": 1e-3})");
GEO_METRIC_CONFORMANCE(Chain10Pose, .robot = R"({"model": "chain", "n": 10})", .metric = R"({"type": "pose", "regularization": 1e-3})");
GEO_METRIC_CONFORMANCE(Chain50KineticEnergy, .robot = R"({"model": "chain", "n": 50})", .metric = R"({"type": "kinetic_energy"})");
GEO_METRIC_CONFORMANCE(Chain50ArcLength, .robot = R"({"model": "chain", "n": 50})", .metric = R"({"type": "arc_length", "regularization": 1e-3})");
GEO_METRIC_CONFORMANCE(Chain50Pose, .robot = R"({"model": "chain", "n": 50})", .metric = R"({"type": "pose", "regularization": 1e-3})");
GEO_METRIC_CONFORMANCE(PaperMobileManipulatorKineticEnergy, .robot = R"({"model": "paper_mobile_manipulator", "d": 0.4, "h": 0.3, "platform_mass": 3.0, "platform_inertia": 0.8, "masses": [0.5, 1.2, 0.9]})", .metric = R"({"type": "kinetic_energy"})");
GEO_METRIC_CONFORMANCE(PaperMobileManipulatorPenalty, .robot = R"({"model": "paper_mobile_manipulator", "d": 0.4, "h": 0.3, "platform_mass": 3.0, "platform_inertia": 0.8, "masses": [0.5, 1.2, 0.9]})", .metric = R"({"type": "penalty", "penalty": 7.0})");
GEO_METRIC_CONFORMANCE(MobilePandaKineticEnergy, .robot = R"({"model": "mobile", "arm": {"model": "panda"}, "mount": {"xyz": [0.1, 0.0, 0.4]}})", .metric = R"({"type": "kinetic_energy"})");
GEO_METRIC_CONFORMANCE(MobilePandaPenalty, .robot = R"({"model": "mobile", "arm": {"model": "panda"}, "mount": {"xyz": [0.1, 0.0, 0.4]}})", .metric = R"({"type": "penalty", "penalty": 50.0})");
// clang-format on

}  // namespace
}  // namespace geo::conformance
