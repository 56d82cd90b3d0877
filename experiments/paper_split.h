#pragma once

#include <memory>
#include <string>

#include "solvers/bvp_solver.h"

namespace geo {

/// The seed paper's robot parameters the split plan needs (robots/mobile.h,
/// paper_mobile_manipulator).
struct PaperSplitSetup {
  double d = 1.0, h = 1.0, l2 = 1.0, l3 = 1.0;  ///< arm offset (eq 9) and links (eq 17)
  double r = 1.0, b = 1.0;                      ///< wheels, eq (14)
  /// The platform's metric on the wheel angles: "paper_wheel" (eq 16 as printed) or
  /// "wheel_arc_length" (the exact pullback of eq 14).
  std::string wheel_metric = "paper_wheel";
  int steps = 400;  ///< RK4 steps of both shooting solves
};

/// The paper's way of planning the mobile manipulator (docs/theory.md §7, §9): the platform and
/// the arm apart, then the plan executed by a real differential drive.
///  1. Platform: eq (14) ties the heading to the position, (X, Y) = (r s/2)(−sin Φ, cos Φ) with
///     s = θr + θl and Φ = (r/b)(θr − θl), so each whole-body endpoint gives wheel angles
///     (an endpoint whose (X, Y, Φ) breaks that tie has none: invalid input). The wheel
///     geodesic of `wheel_metric` joins them (shooting, RK4).
///  2. Arm: the paper's arc-length geodesic (eq 19) of θ1..θ3 on a fixed platform (shooting).
///  3. Execution: the planned wheel rates driven through the real kinematics from the start
///     pose, Ẋ = −v sin Φ, Ẏ = v cos Φ, v = (r/2)(θ̇r + θ̇l), Φ = (r/b)(θr − θl) (eq 14's rates;
///     X, Y by fourth-order quadrature), with the arm's plan: the whole-body trajectory a real
///     robot follows. Its derivatives are exact in the plans' derivatives.
/// The status is "misses_goal" when the executed plan ends away from q_goal (by more than 1e-6),
/// with the distance in the message; statistics give the real end error, the eq-14 plan's own
/// sideways slip ∫ (r/2)|s Φ̇| dt, and both solves' iterations. The samples must be equally
/// spaced.
class PaperSplit final : public BvpSolver {
 public:
  explicit PaperSplit(const PaperSplitSetup& setup) : setup_(setup) {}
  std::string_view name() const override { return "paper_split"; }
  bool uses_integrator() const override { return false; }
  BvpResult solve(const BvpProblem& problem) override;

  /// Wheel angles (θr, θl) of a platform pose under eq (14); false with `error` when the pose
  /// breaks eq 14's tie (|X cos Φ + Y sin Φ| > 1e-9) or sits at s = 0.
  bool wheel_angles(double X, double Y, double Phi, Eigen::Vector2d* theta,
                    std::string* error) const;

 private:
  PaperSplitSetup setup_;
};

}  // namespace geo
